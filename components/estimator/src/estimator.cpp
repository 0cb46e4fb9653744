// Estimate(): M, f, contact set, frames and Jacobians → ContactProblem.
#include "stance/estimator/estimator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

namespace stance::estimator {

struct Workspace::Simbody {
  SimTK::State state;
  SimTK::Matrix M;                            // nv × nv
  SimTK::Matrix J;                            // 3 × nv
  SimTK::Vector residual;                     // nv
  SimTK::Vector no_forces;                    // empty: "all zero"
  SimTK::Vector_<SimTK::SpatialVec> gravity;  // one per mobilized body (Ground first)
  std::vector<SimTK::MobilizedBodyIndex> mobods;
  std::vector<double> masses;
  VectorX effort_limit;  // nq, or empty when no joint is limited
  // Base task scratch (3nf rows at most).
  MatrixX Jc;      // (3nf × nv) contact rows [ŝᵀ; t̂ᵀ; n̂ᵀ] J
  MatrixX JJt;     // (3nf × 3nf)
  VectorX rhs, y;  // (3nf)
  Eigen::LLT<MatrixX> llt;
};

namespace {

bool AllFinite(const VectorX& v) { return v.allFinite(); }

/// Contact frame columns (ŝ, t̂, n̂): ŝ = world x projected onto the plane
/// (world y when the normal is along x), t̂ = n̂ × ŝ.
Matrix3 ContactFrame(const Vector3& n) {
  Vector3 s = Vector3::UnitX() - n.x() * n;
  if (s.norm() < 1e-6) s = Vector3::UnitY() - n.y() * n;
  s.normalize();
  Matrix3 R;
  R.col(0) = s;
  R.col(1) = n.cross(s);
  R.col(2) = n;
  return R;
}

}  // namespace

const char* ToString(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::kOk:
      return "ok";
    case EstimateStatus::kBadState:
      return "bad_state";
  }
  return "unknown";
}

Workspace::Workspace(const model::Model& model)
    : simbody_(std::make_unique<Simbody>()), feet_(static_cast<std::size_t>(model.num_feet())) {
  Simbody& s = *simbody_;
  s.state = model.default_state();
  const int nv = static_cast<int>(model.nv());
  s.M.resize(nv, nv);
  s.J.resize(3, nv);
  s.residual.resize(nv);
  s.gravity.resize(model.matter().getNumBodies());
  s.gravity.setToZero();
  for (Index b = 0; b < model.num_bodies(); ++b) {
    s.mobods.push_back(model.mobilized_body(b).getMobilizedBodyIndex());
    s.masses.push_back(model.description().bodies[static_cast<std::size_t>(b)].mass);
  }
  const VectorX& limits = model.effort_limits();
  if (limits.size() > 0 && limits.array().isFinite().any()) s.effort_limit = limits;
  active_.reserve(feet_.size());
  const Index m = 3 * model.num_feet();
  s.Jc.resize(m, nv);
  s.JJt.resize(m, m);
  s.rhs.resize(m);
  s.y.resize(m);
}

Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;
Workspace::~Workspace() = default;

void Workspace::ResetContacts() {
  for (FootState& f : feet_) f.active = false;
  active_.clear();
  changed_ = true;
}

EstimateStatus Estimate(const model::Model& model, const EstimatorParameters& params,
                        const model::RobotState& state, const MotionSample& desired,
                        Workspace& workspace, contact::ContactProblem& problem) {
  const Index nq = model.nq();
  const Index nv = model.nv();
  if (state.q.size() != nq || state.v.size() != nv || desired.q.size() != nq ||
      desired.qd.size() != nq || desired.qdd.size() != nq || !AllFinite(state.q) ||
      !AllFinite(state.v) || !state.p_WB.allFinite() || !state.q_WB.coeffs().allFinite() ||
      state.q_WB.norm() < 1e-9 || !AllFinite(desired.q) || !AllFinite(desired.qd) ||
      !AllFinite(desired.qdd)) {
    return EstimateStatus::kBadState;
  }
  Workspace::Simbody& sb = *workspace.simbody_;
  const SimTK::MultibodySystem& system = model.system();
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  SimTK::State& s = sb.state;

  model::ToSimbody(state, s);
  system.realize(s, SimTK::Stage::Velocity);

  // Mass matrix.
  matter.calcM(s, sb.M);
  if (problem.M.rows() != nv || problem.M.cols() != nv) problem.M.resize(nv, nv);
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < nv; ++j) problem.M(i, j) = sb.M(i, j);
  }

  // f = gravity − Coriolis/centrifugal = −residual(udot = 0, gravity applied).
  const SimTK::Vec3 g = model::ToSimTK(model.description().gravity);
  for (std::size_t b = 0; b < sb.mobods.size(); ++b) {
    const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(sb.mobods[b]);
    const SimTK::Vec3 p_WBo = mobod.getBodyOriginLocation(s);
    const SimTK::Vec3 p_WCom =
        mobod.findStationLocationInGround(s, mobod.getBodyMassCenterStation(s));
    const SimTK::Vec3 force = sb.masses[b] * g;
    sb.gravity[sb.mobods[b]] = SimTK::SpatialVec((p_WCom - p_WBo) % force, force);
  }
  matter.calcResidualForceIgnoringConstraints(s, sb.no_forces, sb.gravity, sb.no_forces,
                                              sb.residual);
  if (problem.f.size() != nv) problem.f.resize(nv);
  for (int i = 0; i < nv; ++i) problem.f[i] = -sb.residual[i];

  // Contact set with hysteresis.
  const Vector3 n = params.ground.normal.normalized();
  const Matrix3 R_WK = ContactFrame(n);
  const model::RobotDescription& d = model.description();
  const std::size_t previous_count = workspace.active_.size();
  bool changed = false;
  workspace.active_.clear();
  for (std::size_t k = 0; k < workspace.feet_.size(); ++k) {
    const model::FootDescription& foot = d.feet[k];
    const SimTK::MobilizedBody& mobod =
        matter.getMobilizedBody(sb.mobods[static_cast<std::size_t>(foot.body)]);
    FootState& fs = workspace.feet_[k];
    fs.p_WC = model::ToEigen(mobod.findStationLocationInGround(s, model::ToSimTK(foot.p_BC)));
    fs.p_WP = fs.p_WC - foot.radius * n;
    fs.gap = n.dot(fs.p_WC) - params.ground.height - foot.radius;
    const SimTK::Vec3 p_BP = mobod.findStationAtGroundPoint(s, model::ToSimTK(fs.p_WP));
    fs.normal_speed = n.dot(model::ToEigen(mobod.findStationVelocityInGround(s, p_BP)));
    fs.R_WK = R_WK;
    const ContactDetection& cd = params.detection;
    const bool was_active = fs.active;
    if (was_active) {
      fs.active = fs.gap <= cd.release_gap && fs.normal_speed <= cd.release_speed;
    } else {
      fs.active = fs.gap <= cd.activate_gap && fs.normal_speed >= -cd.max_approach_speed &&
                  fs.normal_speed <= cd.max_activate_speed;
    }
    changed = changed || (fs.active != was_active);
    if (fs.active) workspace.active_.push_back(static_cast<Index>(k));
  }
  workspace.changed_ = changed || previous_count != workspace.active_.size();

  // Jacobian directions of the active contacts.
  const Index nc = static_cast<Index>(workspace.active_.size());
  if (problem.N.rows() != nv || problem.N.cols() != nc) {
    problem.N.resize(nv, nc);
    problem.S.resize(nv, nc);
    problem.T.resize(nv, nc);
  }
  if (problem.mu.size() != nc) problem.mu.resize(nc);
  for (Index i = 0; i < nc; ++i) {
    const std::size_t k = static_cast<std::size_t>(workspace.active_[static_cast<std::size_t>(i)]);
    const model::FootDescription& foot = d.feet[k];
    const SimTK::MobilizedBodyIndex mi = sb.mobods[static_cast<std::size_t>(foot.body)];
    const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(mi);
    const SimTK::Vec3 p_BP =
        mobod.findStationAtGroundPoint(s, model::ToSimTK(workspace.feet_[k].p_WP));
    matter.calcStationJacobian(s, mi, p_BP, sb.J);
    for (int c = 0; c < nv; ++c) {
      const Vector3 Jc(sb.J(0, c), sb.J(1, c), sb.J(2, c));
      problem.S(c, i) = Jc.dot(R_WK.col(0));
      problem.T(c, i) = Jc.dot(R_WK.col(1));
      problem.N(c, i) = Jc.dot(R_WK.col(2));
    }
    problem.mu[i] = params.ground.mu;
  }

  // The rest of the problem.
  problem.h = params.h;
  if (problem.v.size() != nv) problem.v.resize(nv);
  problem.v = state.v;
  if (problem.qdd_des.size() != nq) problem.qdd_des.resize(nq);
  problem.qdd_des = desired.qdd + params.gains.kp * (desired.q - state.q) +
                    params.gains.kd * (desired.qd - state.v.tail(nq));
  // Base task: make q̈_des consistent with the stance.
  const BaseTask& bt = params.base_task;
  workspace.base_task_active_ = bt.enabled && desired.has_base && nc >= bt.min_contacts && nc > 0;
  if (workspace.base_task_active_) {
    const Index m = 3 * nc;
    auto Jc = sb.Jc.topRows(m);
    Jc.topRows(nc) = problem.S.transpose();
    Jc.middleRows(nc, nc) = problem.T.transpose();
    Jc.bottomRows(nc) = problem.N.transpose();
    // Base acceleration target (world frame, angular first as in v).
    Vector3 a = desired.a_WB + params.base_task.gains.kp * (desired.p_WB - state.p_WB) +
                bt.gains.kd * (desired.v_WB - state.v.segment<3>(3));
    if (a.norm() > bt.max_acceleration) a *= bt.max_acceleration / a.norm();
    const Eigen::AngleAxisd error(desired.q_WB * state.q_WB.normalized().conjugate());
    Vector3 alpha = bt.gains.kp * error.angle() * error.axis() - bt.gains.kd * state.v.head<3>();
    if (alpha.norm() > bt.max_angular_acceleration)
      alpha *= bt.max_angular_acceleration / alpha.norm();
    Vector6 a_b;
    a_b << alpha, a;
    // rhs = −J_b a_b − J v / h − J_q q̈_pd, then the least-norm joint correction.
    auto rhs = sb.rhs.head(m);
    rhs.noalias() = -Jc.leftCols<6>() * a_b;
    rhs.noalias() -= (1.0 / params.h) * (Jc * state.v);
    rhs.noalias() -= Jc.rightCols(nq) * problem.qdd_des;
    auto JJt = sb.JJt.topLeftCorner(m, m);
    JJt.noalias() = Jc.rightCols(nq) * Jc.rightCols(nq).transpose();
    const double eps = 1e-10 * (1.0 + JJt.diagonal().maxCoeff());
    JJt.diagonal().array() += eps;
    sb.llt.compute(JJt);
    auto y = sb.y.head(m);
    y = rhs;
    sb.llt.solveInPlace(y);
    problem.qdd_des.noalias() += Jc.rightCols(nq).transpose() * y;
  }

  if (sb.effort_limit.size() == 0) {
    if (problem.effort_limit.size() != 0) problem.effort_limit.resize(0);
  } else {
    if (problem.effort_limit.size() != nq) problem.effort_limit.resize(nq);
    for (Index k = 0; k < nq; ++k) {
      problem.effort_limit[k] =
          std::isfinite(sb.effort_limit[k]) ? sb.effort_limit[k] : params.unlimited_effort;
    }
  }
  return EstimateStatus::kOk;
}

void ContactForces(const Workspace& workspace, const VectorX& z, double h,
                   std::vector<Vector3>& forces_per_foot) {
  const std::vector<FootState>& feet = workspace.feet();
  if (forces_per_foot.size() != feet.size()) forces_per_foot.resize(feet.size());
  for (Vector3& f : forces_per_foot) f.setZero();
  const Index n = static_cast<Index>(workspace.active().size());
  if (z.size() != 5 * n || !(h > 0.0)) return;
  for (Index i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(workspace.active()[static_cast<std::size_t>(i)]);
    const Matrix3& R = feet[k].R_WK;
    forces_per_foot[k] = (R.col(2) * z[i] + R.col(0) * (z[n + i] - z[2 * n + i]) +
                          R.col(1) * (z[3 * n + i] - z[4 * n + i])) /
                         h;
  }
}

}  // namespace stance::estimator
