// Simbody world: robot + flat compliant ground, implicit contact; see simulator.hpp.
#include "stance/sim/simulator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

namespace stance::sim {

struct Simulator::Simbody {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  std::vector<SimTK::MobilizedBodyIndex> bodies;
  std::vector<double> masses;
  SimTK::State state;
  SimTK::Matrix M_s;  // nv × nv
  SimTK::Matrix J_s;  // 3 × nv
  SimTK::Vector residual, mobility, qdot, no_udot;
  SimTK::Vector_<SimTK::SpatialVec> gravity;  // one per Simbody body, Ground first

  // Eigen scratch, sized once for nv and every foot touching.
  MatrixX M;
  Eigen::LLT<MatrixX> llt;
  VectorX f, u_free, u;
  MatrixX J, MinvJt, W;          // (3nf × nv), (nv × 3nf), (3nf × 3nf)
  VectorX c_free, lambda, b, r;  // (3nf)
  VectorX tau, stop_k, stop_d;   // (nq)

  struct Foot {
    bool anchored = false;
    int row = -1;  // index among the touching feet of this step, or -1
    Vector3 anchor = Vector3::Zero();
    Vector3 lambda = Vector3::Zero();  // last impulse (warm start)
    Vector3 impulse_sum = Vector3::Zero();
    double speed_sum = 0.0;
    double slide = 0.0;
    int saturated = 0;
  };
  std::vector<Foot> feet;

  explicit Simbody(const model::Model& model)
      : matter(system), llt(static_cast<Index>(model.nv())) {
    const model::RobotDescription& d = model.description();
    bodies = model::AddBodies(d, matter);
    system.realizeTopology();
    state = system.getDefaultState();
    system.realizeModel(state);
    model::CheckLayout(matter, state, bodies);
    for (const model::BodyDescription& b : d.bodies) masses.push_back(b.mass);
    const Index nv = model.nv(), m = 3 * model.num_feet();
    M_s.resize(static_cast<int>(nv), static_cast<int>(nv));
    J_s.resize(3, static_cast<int>(nv));
    residual.resize(static_cast<int>(nv));
    mobility.resize(static_cast<int>(nv));
    qdot.resize(state.getNQ());
    gravity.resize(matter.getNumBodies());
    gravity.setToZero();
    M.resize(nv, nv);
    f.resize(nv);
    u_free.resize(nv);
    u.resize(nv);
    J.resize(m, nv);
    MinvJt.resize(nv, m);
    W.resize(m, m);
    c_free.resize(m);
    lambda.resize(m);
    b.resize(m);
    r.resize(m);
    tau = VectorX::Zero(model.nq());
    stop_k = VectorX::Zero(model.nq());
    stop_d = VectorX::Zero(model.nq());
    feet.resize(d.feet.size());
  }
};

const char* ToString(StepStatus status) {
  switch (status) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kBadInput:
      return "bad_input";
    case StepStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

Simulator::Simulator(const model::Model& model, const SimulatorParameters& params)
    : model_(&model), params_(params) {
  const ContactParameters& c = params_.contact;
  if (!(params_.h > 0.0) || params_.substeps < 1 || !(c.modulus > 0.0) || !(c.damping >= 0.0) ||
      !(c.tangential_stiffness > 0.0) || !(c.tangential_damping >= 0.0) || !(c.mu >= 0.0) ||
      !(params_.joint_damping >= 0.0) || !std::isfinite(params_.ground_height) ||
      params_.max_iterations < 1 || !(params_.tolerance > 0.0)) {
    throw std::invalid_argument(
        "SimulatorParameters: need h > 0, substeps >= 1, modulus > 0, tangential stiffness > 0, "
        "non-negative damping and mu, max_iterations >= 1, tolerance > 0");
  }
  simbody_ = std::make_unique<Simbody>(model);
  contacts_.resize(static_cast<std::size_t>(model.num_feet()));
  Reset(model.MakeRobotState());
}

Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;
Simulator::~Simulator() = default;

void Simulator::Reset(const RobotState& initial) {
  if (initial.q.size() != model_->nq() || initial.v.size() != model_->nv()) {
    throw std::invalid_argument("Simulator::Reset: expected q (" + std::to_string(model_->nq()) +
                                ") and v (" + std::to_string(model_->nv()) + ")");
  }
  Simbody& sb = *simbody_;
  model::ToSimbody(initial, sb.state);
  sb.system.realize(sb.state, SimTK::Stage::Position);
  // Joint stops sized on each joint's own inertia at this configuration.
  sb.matter.calcM(sb.state, sb.M_s);
  const double w = params_.stop_frequency;
  for (Index k = 0; k < model_->nq(); ++k) {
    const double inertia = sb.M_s(static_cast<int>(6 + k), static_cast<int>(6 + k));
    const bool limited =
        std::isfinite(model_->lower_limits()[k]) || std::isfinite(model_->upper_limits()[k]);
    const bool on = params_.joint_limit_stops && limited;
    sb.stop_k[k] = on ? w * w * inertia : 0.0;
    sb.stop_d[k] = on ? 2.0 * params_.stop_damping_ratio * w * inertia : 0.0;
  }
  for (Simbody::Foot& f : sb.feet) f = Simbody::Foot();
  sb.tau.setZero();
  sb.system.realize(sb.state, SimTK::Stage::Velocity);
  state_ = initial;
  model::FromSimbody(sb.state, state_);
  for (FootContact& c : contacts_) c = FootContact();
  stats_ = SimulatorStats();
}

void Simulator::Substep(double dt) {
  simbody_->system.realize(simbody_->state, SimTK::Stage::Velocity);
  FreeVelocity(dt);
  const Index n = TouchingFeet(dt);
  if (n > 0) SolveContactImpulses(n);
  ++stats_.steps;
  UpdateFeet(dt);
  Integrate(dt);
}

void Simulator::FreeVelocity(double dt) {
  Simbody& sb = *simbody_;
  const SimTK::State& s = sb.state;
  const model::RobotDescription& d = model_->description();
  const Index nv = model_->nv(), nq = model_->nq();

  // Generalized forces: torques, joint friction, limit stops, gravity, minus
  // Coriolis/centrifugal terms (f = −residual at u̇ = 0).
  const SimTK::Vector& q = s.getQ();
  const SimTK::Vector& u = s.getU();
  for (int i = 0; i < 6; ++i) sb.mobility[i] = 0.0;
  for (Index j = 0; j < nq; ++j) {
    const int iu = static_cast<int>(6 + j);
    const double qj = q[static_cast<int>(7 + j)];
    double t = sb.tau[j] - params_.joint_damping * u[iu];
    const double lo = model_->lower_limits()[j], hi = model_->upper_limits()[j];
    if (qj > hi) t -= sb.stop_k[j] * (qj - hi) + sb.stop_d[j] * std::max(0.0, u[iu]);
    if (qj < lo) t -= sb.stop_k[j] * (qj - lo) + sb.stop_d[j] * std::min(0.0, u[iu]);
    sb.mobility[iu] = t;
  }
  const SimTK::Vec3 g = model::ToSimTK(d.gravity);
  for (std::size_t b = 0; b < sb.bodies.size(); ++b) {
    const SimTK::MobilizedBody& mobod = sb.matter.getMobilizedBody(sb.bodies[b]);
    const SimTK::Vec3 p_WBo = mobod.getBodyOriginLocation(s);
    const SimTK::Vec3 p_WCom =
        mobod.findStationLocationInGround(s, mobod.getBodyMassCenterStation(s));
    const SimTK::Vec3 force = sb.masses[b] * g;
    sb.gravity[sb.bodies[b]] = SimTK::SpatialVec((p_WCom - p_WBo) % force, force);
  }
  sb.matter.calcResidualForceIgnoringConstraints(s, sb.mobility, sb.gravity, sb.no_udot,
                                                 sb.residual);
  sb.matter.calcM(s, sb.M_s);
  for (Index i = 0; i < nv; ++i) {
    sb.f[i] = -sb.residual[static_cast<int>(i)];
    sb.u[i] = u[static_cast<int>(i)];
    for (Index j = 0; j < nv; ++j) sb.M(i, j) = sb.M_s(static_cast<int>(i), static_cast<int>(j));
  }
  sb.llt.compute(sb.M);
  sb.u_free = sb.f;
  sb.llt.solveInPlace(sb.u_free);
  sb.u_free = sb.u + dt * sb.u_free;  // velocity without contact
}

Index Simulator::TouchingFeet(double dt) {
  Simbody& sb = *simbody_;
  const SimTK::State& s = sb.state;
  const ContactParameters& cp = params_.contact;
  const model::RobotDescription& d = model_->description();
  const Index nv = model_->nv();

  // Touching feet: Jacobian rows (x, y tangential; z normal) and the
  // linearized spring-damper laws v⁺ = b − R λ.
  Index n = 0;
  const double k_t = cp.tangential_stiffness;
  for (std::size_t k = 0; k < d.feet.size(); ++k) {
    const model::FootDescription& foot = d.feet[k];
    Simbody::Foot& ft = sb.feet[k];
    const SimTK::MobilizedBody& mobod =
        sb.matter.getMobilizedBody(sb.bodies[static_cast<std::size_t>(foot.body)]);
    const Vector3 C =
        model::ToEigen(mobod.findStationLocationInGround(s, model::ToSimTK(foot.p_BC)));
    const double delta = foot.radius - (C.z() - params_.ground_height);
    ft.row = -1;
    if (delta <= 0.0) {
      ft.anchored = false;
      ft.slide = 0.0;
      ft.lambda.setZero();
      continue;
    }
    const Vector3 P(C.x(), C.y(), C.z() - foot.radius);
    if (!ft.anchored) {
      ft.anchored = true;
      ft.anchor = Vector3(P.x(), P.y(), params_.ground_height);
    }
    const SimTK::Vec3 p_BP = mobod.findStationAtGroundPoint(s, model::ToSimTK(P));
    sb.matter.calcStationJacobian(s, mobod.getMobilizedBodyIndex(), p_BP, sb.J_s);
    for (int row = 0; row < 3; ++row) {
      for (Index c = 0; c < nv; ++c) sb.J(3 * n + row, c) = sb.J_s(row, static_cast<int>(c));
    }
    const double k_h = 4.0 / 3.0 * cp.modulus * std::sqrt(foot.radius);
    const double F0 = k_h * std::pow(delta, 1.5);
    const double k_n = 1.5 * k_h * std::sqrt(delta);
    const double an = k_n * dt + cp.damping, at = k_t * dt + cp.tangential_damping;
    const Eigen::Vector2d e(P.x() - ft.anchor.x(), P.y() - ft.anchor.y());
    sb.b.segment<2>(3 * n) = -k_t * e / at;
    sb.b[3 * n + 2] = F0 / an;
    sb.r.segment<2>(3 * n).setConstant(1.0 / (dt * at));
    sb.r[3 * n + 2] = 1.0 / (dt * an);
    sb.lambda.segment<3>(3 * n) = ft.lambda;
    ft.row = static_cast<int>(n);
    ++n;
  }
  return n;
}

void Simulator::SolveContactImpulses(Index n) {
  Simbody& sb = *simbody_;
  const ContactParameters& cp = params_.contact;
  const Index m = 3 * n;
  auto J = sb.J.topRows(m);
  auto MinvJt = sb.MinvJt.leftCols(m);
  MinvJt = J.transpose();
  sb.llt.solveInPlace(MinvJt);
  auto W = sb.W.topLeftCorner(m, m);
  W.noalias() = J * MinvJt;
  auto c_free = sb.c_free.head(m);
  c_free.noalias() = J * sb.u_free;
  // Projected block Gauss–Seidel on  (W + R) λ = b − c_free,  λ_i in the cone.
  auto lambda = sb.lambda.head(m);
  int sweep = 0;
  for (; sweep < params_.max_iterations; ++sweep) {
    double change = 0.0, scale = 0.0;
    for (Index i = 0; i < n; ++i) {
      const Index o = 3 * i;
      Vector3 g = c_free.segment<3>(o) - sb.b.segment<3>(o);
      g.noalias() += W.middleRows<3>(o) * lambda;
      Matrix3 A = W.block<3, 3>(o, o);
      A.diagonal() += sb.r.segment<3>(o);
      g.noalias() += sb.r.segment<3>(o).cwiseProduct(lambda.segment<3>(o));
      const Vector3 old = lambda.segment<3>(o);
      Vector3 x = old;
      x[2] = std::max(0.0, x[2] - g[2] / A(2, 2));
      const Eigen::Vector2d gt = g.head<2>() + A.block<2, 1>(0, 2) * (x[2] - old[2]);
      x.head<2>() -= A.block<2, 2>(0, 0).inverse() * gt;
      const double limit = cp.mu * x[2];
      const double norm_t = x.head<2>().norm();
      if (norm_t > limit) {
        x.head<2>() *= norm_t > 0.0 ? limit / norm_t : 0.0;
        lambda.segment<3>(o) = x;
        // A foot that really slides (faster than slip_speed): friction opposes
        // the slip velocity after the step (maximum dissipation) rather than
        // the direction of the elastic trial, which W's anisotropy tilts.
        const Eigen::Vector2d slip = c_free.segment<2>(o) + W.middleRows<2>(o) * lambda;
        const double speed = slip.norm();
        if (speed > params_.slip_speed) x.head<2>() = -limit * slip / speed;
      }
      lambda.segment<3>(o) = x;
      change = std::max(change, (x - old).cwiseAbs().maxCoeff());
      scale = std::max(scale, x.cwiseAbs().maxCoeff());
    }
    if (change <= params_.tolerance * (1.0 + scale)) {
      ++sweep;
      break;
    }
  }
  stats_.sweeps += sweep;
  stats_.max_sweeps = std::max(stats_.max_sweeps, sweep);
  if (sweep >= params_.max_iterations) ++stats_.unconverged;
  sb.u_free.noalias() += MinvJt * lambda;
}

void Simulator::UpdateFeet(double dt) {
  Simbody& sb = *simbody_;
  const SimTK::State& s = sb.state;
  const ContactParameters& cp = params_.contact;
  const model::RobotDescription& d = model_->description();
  const double k_t = cp.tangential_stiffness;

  // Contact bookkeeping: impulses, anchors dragged by sliding feet.
  for (std::size_t k = 0; k < d.feet.size(); ++k) {
    Simbody::Foot& ft = sb.feet[k];
    if (ft.row < 0) continue;
    const Index o = 3 * ft.row;
    ft.lambda = sb.lambda.segment<3>(o);
    ft.impulse_sum += ft.lambda;
    const Vector3 v_P = sb.J.middleRows<3>(o) * sb.u_free;
    ft.speed_sum += v_P.head<2>().norm();
    const double limit = cp.mu * ft.lambda.z();
    if (ft.lambda.head<2>().norm() >= limit * (1.0 - 1e-9) && ft.lambda.z() > 0.0) {
      ++ft.saturated;
      // Sliding: the spring alone carries the friction force after the step.
      const model::FootDescription& foot = d.feet[k];
      const SimTK::MobilizedBody& mobod =
          sb.matter.getMobilizedBody(sb.bodies[static_cast<std::size_t>(foot.body)]);
      const Vector3 C =
          model::ToEigen(mobod.findStationLocationInGround(s, model::ToSimTK(foot.p_BC)));
      // The anchor trails the slip velocity, so the spring pulls against the
      // slip from the next step on (Coulomb: friction opposes sliding).
      const Eigen::Vector2d P_next = C.head<2>() + dt * v_P.head<2>();
      const double speed = v_P.head<2>().norm();
      const Eigen::Vector2d anchor =
          speed > 1e-6 ? Eigen::Vector2d(P_next - limit / (dt * k_t) * v_P.head<2>() / speed)
                       : Eigen::Vector2d(P_next + ft.lambda.head<2>() / (dt * k_t));
      ft.slide += (anchor - ft.anchor.head<2>()).norm();
      ft.anchor.head<2>() = anchor;
    }
  }
}

void Simulator::Integrate(double dt) {
  Simbody& sb = *simbody_;
  SimTK::State& s = sb.state;
  const Index nv = model_->nv();
  // Semi-implicit Euler: u⁺ then q⁺ = q + dt N(q) u⁺.
  SimTK::Vector& u_out = s.updU();
  for (Index i = 0; i < nv; ++i) u_out[static_cast<int>(i)] = sb.u_free[i];
  sb.matter.multiplyByN(s, false, s.getU(), sb.qdot);
  SimTK::Vector& q_out = s.updQ();
  for (int i = 0; i < q_out.size(); ++i) q_out[i] += dt * sb.qdot[i];
  sb.matter.normalizeQuaternions(s);
}

StepStatus Simulator::Step(const VectorX& tau) {
  if (tau.size() != model_->nq() || !tau.allFinite()) return StepStatus::kBadInput;
  Simbody& sb = *simbody_;
  sb.tau = tau;
  for (Simbody::Foot& f : sb.feet) {
    f.impulse_sum.setZero();
    f.speed_sum = 0.0;
    f.saturated = 0;
  }
  const int n = params_.substeps;
  const double dt = params_.h / n;
  const double t0 = sb.state.getTime();
  for (int step = 0; step < n; ++step) {
    Substep(dt);
    sb.state.setTime(t0 + (step + 1) * dt);
  }
  sb.system.realize(sb.state, SimTK::Stage::Velocity);
  model::FromSimbody(sb.state, state_);
  if (!state_.q.allFinite() || !state_.v.allFinite() || !state_.p_WB.allFinite()) {
    return StepStatus::kDiverged;
  }
  const model::RobotDescription& d = model_->description();
  for (std::size_t k = 0; k < d.feet.size(); ++k) {
    const model::FootDescription& foot = d.feet[k];
    const Simbody::Foot& f = sb.feet[k];
    FootContact& out = contacts_[k];
    const SimTK::MobilizedBody& mobod =
        sb.matter.getMobilizedBody(sb.bodies[static_cast<std::size_t>(foot.body)]);
    out.p_WC =
        model::ToEigen(mobod.findStationLocationInGround(sb.state, model::ToSimTK(foot.p_BC)));
    out.p_WP = out.p_WC - Vector3(0.0, 0.0, foot.radius);
    out.penetration = foot.radius - (out.p_WC.z() - params_.ground_height);
    out.touching = out.penetration > 0.0;
    out.force = f.impulse_sum / params_.h;
    out.p_WA = f.anchor;
    out.slide = f.slide;
    out.saturated_fraction = static_cast<double>(f.saturated) / n;
    out.slip_speed = f.speed_sum / n;
    out.slipping = 2 * f.saturated >= n && out.slip_speed > params_.slip_speed;
  }
  return StepStatus::kOk;
}

double Simulator::MechanicalEnergy() const {
  const Simbody& sb = *simbody_;
  const double kinetic = sb.matter.calcKineticEnergy(sb.state);
  const Vector3 com = model::ToEigen(sb.matter.calcSystemMassCenterLocationInGround(sb.state));
  return kinetic - model_->total_mass() * model_->description().gravity.dot(com);
}

}  // namespace stance::sim
