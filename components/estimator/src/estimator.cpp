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
  std::vector<SimTK::MobilizedBodyIndex> mobods;
  std::vector<double> masses;
  // The tree, from Simbody, for our own allocation-free operators: bodies in
  // topological order (parents first), each body's parent (our index, −1 for
  // Ground) and its mobilities [first_u, first_u + num_u).
  std::vector<Index> order, parent, first_u, num_u;
  MatrixX body_jacobians;  // (6 nb × nv): rows 6b.. of body b, angular then linear, at Bo, in G
  Matrix6 phi;             // one body's spatial inertia about Bo in G
  MatrixX phi_j;           // (6 × nv) Φ_b J_b
  VectorX effort_limit;  // nq, or empty when no joint is limited
  // Base task scratch (3nf rows at most).
  MatrixX Jc;      // (3nf × nv) contact rows [ŝᵀ; t̂ᵀ; n̂ᵀ] J
  MatrixX JJt;     // (3nf × 3nf)
  VectorX rhs, y;  // (3nf)
  Eigen::LLT<MatrixX> llt;
};

namespace {

Vector3 ToEigen3(const SimTK::Vec3& v) { return Vector3(v[0], v[1], v[2]); }

/// Column c of the station Jacobian (world frame) of the point at r from a
/// body's origin, from that body's Jacobian Jb (6 × nv, angular then linear,
/// at its origin): v = v_Bo + ω × r.
template <typename BodyJacobian>
Vector3 StationColumn(const BodyJacobian& Jb, Index c, const Vector3& r) {
  return Jb.template block<3, 1>(3, c) + Jb.template block<3, 1>(0, c).cross(r);
}

/// Our own M, f and body Jacobians from Simbody's cached kinematics (the state
/// realized to Velocity), allocating nothing: Simbody's calcM, residual and
/// station-Jacobian operators allocate (145 times per tick with four feet).
///   J_b (6 × nv), at the body origin Bo, in G: the parent's shifted to Bo
///       plus this mobilizer's hinge columns (getHCol, i.e. V_PB_G = H u);
///   M = Σ_b J_bᵀ Φ_b J_b with Φ_b the spatial inertia about Bo in G;
///   f = Σ_b J_bᵀ (F_gravity,b − F_centrifugal,b), the latter Simbody's cached
///       Φ_b·(Coriolis acceleration) + gyroscopic force (about Bo, in G).
/// tests/estimator/estimator_test.cpp checks all three against Simbody's own
/// operators.
/// (Scratch: Workspace::Simbody, deduced, being private to Workspace.)
template <typename Scratch>
void TreeDynamics(const model::Model& model, const SimTK::State& s, Scratch& sb,
                  const SimTK::Vec3& g, MatrixX& M, VectorX& f) {
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  MatrixX& J = sb.body_jacobians;
  M.setZero();
  f.setZero();
  for (const Index b : sb.order) {
    const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(sb.mobods[static_cast<std::size_t>(b)]);
    auto Jb = J.middleRows(6 * b, 6);
    const Vector3 p_WBo = ToEigen3(mobod.getBodyOriginLocation(s));
    const Index parent = sb.parent[static_cast<std::size_t>(b)];
    if (parent >= 0) {
      const SimTK::MobilizedBody& pm =
          matter.getMobilizedBody(sb.mobods[static_cast<std::size_t>(parent)]);
      const Vector3 r = p_WBo - ToEigen3(pm.getBodyOriginLocation(s));  // Po → Bo
      const auto Jp = J.middleRows(6 * parent, 6);
      Jb.topRows<3>() = Jp.topRows<3>();
      for (Index c = 0; c < Jb.cols(); ++c) {
        Jb.block<3, 1>(3, c) = StationColumn(Jp, c, r);
      }
    } else {
      Jb.setZero();
    }
    const Index u0 = sb.first_u[static_cast<std::size_t>(b)];
    for (Index k = 0; k < sb.num_u[static_cast<std::size_t>(b)]; ++k) {
      const SimTK::SpatialVec H = mobod.getHCol(s, SimTK::MobilizerUIndex(static_cast<int>(k)));
      Jb.block<3, 1>(0, u0 + k) = ToEigen3(H[0]);
      Jb.block<3, 1>(3, u0 + k) = ToEigen3(H[1]);
    }
    // Φ_b about Bo, in G, acting on (ω, v_Bo): [m G, m [c]×; −m [c]×, m 1] with
    // c the mass centre from Bo and G the unit inertia about Bo.
    const SimTK::SpatialInertia& inertia = mobod.getBodySpatialInertiaInGround(s);
    const double m = inertia.getMass();
    const SimTK::Mat33 unit = inertia.getUnitInertia().toMat33();
    const Matrix3 c_cross = Skew(ToEigen3(inertia.getMassCenter()));
    Matrix6& phi = sb.phi;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) phi(r, k) = m * unit(r, k);
    }
    phi.topRightCorner<3, 3>() = m * c_cross;
    phi.bottomLeftCorner<3, 3>() = -m * c_cross;
    phi.bottomRightCorner<3, 3>() = m * Matrix3::Identity();
    sb.phi_j.noalias() = sb.phi * Jb;
    M.noalias() += Jb.transpose() * sb.phi_j;
    const SimTK::SpatialVec& centrifugal = matter.getTotalCentrifugalForces(s, mobod.getMobilizedBodyIndex());
    const double mass = sb.masses[static_cast<std::size_t>(b)];
    const Vector3 p_WCom =
        ToEigen3(mobod.findStationLocationInGround(s, mobod.getBodyMassCenterStation(s)));
    const Vector3 weight = mass * ToEigen3(g);
    Vector6 wrench;  // about Bo, in G: gravity minus the centrifugal forces
    wrench.head<3>() = (p_WCom - p_WBo).cross(weight) - ToEigen3(centrifugal[0]);
    wrench.tail<3>() = weight - ToEigen3(centrifugal[1]);
    f.noalias() += Jb.transpose() * wrench;
  }
}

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
  const Index nb = model.num_bodies();
  s.body_jacobians.setZero(6 * nb, nv);
  s.phi_j.setZero(6, nv);
  std::vector<Index> ours(static_cast<std::size_t>(model.matter().getNumBodies()), -1);
  for (Index b = 0; b < nb; ++b) {
    const SimTK::MobilizedBody& mobod = model.mobilized_body(b);
    s.mobods.push_back(mobod.getMobilizedBodyIndex());
    s.masses.push_back(model.description().bodies[static_cast<std::size_t>(b)].mass);
    ours[static_cast<std::size_t>(static_cast<int>(mobod.getMobilizedBodyIndex()))] = b;
    s.first_u.push_back(static_cast<Index>(static_cast<int>(mobod.getFirstUIndex(s.state))));
    s.num_u.push_back(static_cast<Index>(mobod.getNumU(s.state)));
  }
  for (Index b = 0; b < nb; ++b) {
    const SimTK::MobilizedBody& parent = model.mobilized_body(b).getParentMobilizedBody();
    s.parent.push_back(parent.isGround()
                           ? Index{-1}
                           : ours[static_cast<std::size_t>(static_cast<int>(parent.getMobilizedBodyIndex()))]);
  }
  for (const Index b : ours) {  // MobilizedBodyIndex order: parents first
    if (b >= 0) s.order.push_back(b);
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
  for (FootState& f : feet_) f.active = f.touching = false;
  active_.clear();
  changed_ = true;
}

namespace {

/// The contact set with hysteresis: each foot's contact point, gap and
/// speeds into `feet` with its touching and active flags (a planned swing
/// foot is never active), the active feet's indices into `active`. Returns
/// whether the set changed. `n`: the ground normal; `R_WK`: the contact
/// frame (ŝ, t̂, n̂); `planned`: desired.feet holds one reference per foot.
/// (Scratch: Workspace::Simbody, deduced, being private to Workspace.)
template <typename Scratch>
bool UpdateContactSet(const model::Model& model, const EstimatorParameters& params,
                      const SimTK::State& s, const Scratch& sb, const MotionSample& desired,
                      bool planned, const Vector3& n, const Matrix3& R_WK,
                      std::vector<FootState>& feet, std::vector<Index>& active) {
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  const model::RobotDescription& d = model.description();
  const std::size_t previous_count = active.size();
  bool changed = false;
  active.clear();
  for (std::size_t k = 0; k < feet.size(); ++k) {
    const model::FootDescription& foot = d.feet[k];
    const SimTK::MobilizedBody& mobod =
        matter.getMobilizedBody(sb.mobods[static_cast<std::size_t>(foot.body)]);
    FootState& fs = feet[k];
    fs.p_WC = model::ToEigen(mobod.findStationLocationInGround(s, model::ToSimTK(foot.p_BC)));
    fs.p_WP = fs.p_WC - foot.radius * n;
    fs.gap = n.dot(fs.p_WC) - params.ground.height - foot.radius;
    const SimTK::Vec3 p_BP = mobod.findStationAtGroundPoint(s, model::ToSimTK(fs.p_WP));
    fs.normal_speed = n.dot(model::ToEigen(mobod.findStationVelocityInGround(s, p_BP)));
    fs.v_WC = model::ToEigen(mobod.findStationVelocityInGround(s, model::ToSimTK(foot.p_BC)));
    fs.R_WK = R_WK;
    const ContactDetection& cd = params.detection;
    if (fs.touching) {
      fs.touching = fs.gap <= cd.release_gap && fs.normal_speed <= cd.release_speed;
    } else {
      fs.touching = fs.gap <= cd.activate_gap && fs.normal_speed >= -cd.max_approach_speed &&
                    fs.normal_speed <= cd.max_activate_speed;
    }
    const bool was_active = fs.active;
    fs.active = fs.touching && !(planned && desired.feet[k].phase == FootPhase::kSwing);
    changed = changed || (fs.active != was_active);
    if (fs.active) active.push_back(static_cast<Index>(k));
  }
  return changed || previous_count != active.size();
}

/// The active contacts' Jacobian directions into problem.S, T and N (nv × nc:
/// the ŝ, t̂ and n̂ rows of each contact point's station Jacobian, R_WK's
/// columns) and their friction coefficients into problem.mu (nc).
template <typename Scratch>
void ContactDirections(const model::Model& model, const EstimatorParameters& params,
                       const SimTK::State& s, const Scratch& sb, const std::vector<FootState>& feet,
                       const std::vector<Index>& active, const Matrix3& R_WK,
                       contact::ContactProblem& problem) {
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  const model::RobotDescription& d = model.description();
  const Index nv = model.nv();
  const Index nc = static_cast<Index>(active.size());
  if (problem.N.rows() != nv || problem.N.cols() != nc) {
    problem.N.resize(nv, nc);
    problem.S.resize(nv, nc);
    problem.T.resize(nv, nc);
  }
  if (problem.mu.size() != nc) problem.mu.resize(nc);
  for (Index i = 0; i < nc; ++i) {
    const std::size_t k = static_cast<std::size_t>(active[static_cast<std::size_t>(i)]);
    const model::FootDescription& foot = d.feet[k];
    const SimTK::MobilizedBody& mobod =
        matter.getMobilizedBody(sb.mobods[static_cast<std::size_t>(foot.body)]);
    // Station Jacobian of the contact point P: v_P = v_Bo + ω × (P − Bo).
    const Vector3 r = feet[k].p_WP - ToEigen3(mobod.getBodyOriginLocation(s));
    const auto Jb = sb.body_jacobians.middleRows(6 * foot.body, 6);
    for (int c = 0; c < nv; ++c) {
      const Vector3 Jc = StationColumn(Jb, c, r);
      problem.S(c, i) = Jc.dot(R_WK.col(0));
      problem.T(c, i) = Jc.dot(R_WK.col(1));
      problem.N(c, i) = Jc.dot(R_WK.col(2));
    }
    problem.mu[i] = params.ground.mu;
  }
}

/// The base task's acceleration target a_b (world frame, angular first as
/// in v) [rad/s², m/s²]: the desired motion plus PD on the base pose, its
/// horizontal part, its whole and its angular part each capped. `n`: the
/// ground normal.
Vector6 BaseAccelerationTarget(const BaseTask& bt, const MotionSample& desired,
                               const RobotState& state, const Vector3& n) {
  Vector3 a = desired.a_WB + bt.gains.kp * (desired.p_WB - state.p_WB) +
              bt.gains.kd * (desired.v_WB - state.v.segment<3>(3));
  const double horizontal = (a - n.dot(a) * n).norm();
  if (horizontal > bt.max_horizontal_acceleration) {
    const Vector3 a_n = n.dot(a) * n;
    a = a_n + (a - a_n) * (bt.max_horizontal_acceleration / horizontal);
  }
  if (a.norm() > bt.max_acceleration) a *= bt.max_acceleration / a.norm();
  const Eigen::AngleAxisd error(desired.q_WB * state.q_WB.normalized().conjugate());
  Vector3 alpha = desired.dw_WB + bt.gains.kp * error.angle() * error.axis() +
                  bt.gains.kd * (desired.w_WB - state.v.head<3>());
  if (alpha.norm() > bt.max_angular_acceleration)
    alpha *= bt.max_angular_acceleration / alpha.norm();
  Vector6 a_b;
  a_b << alpha, a;
  return a_b;
}

/// Makes problem.qdd_des (nq) consistent with the feet's tasks by the
/// least-norm joint correction: with the base task, 3 rows per stance foot
/// (its contact point at rest under the base acceleration a_b, 6); with a
/// plan, 3 rows per swing foot that follow its reference. The rows go into
/// sb.Jc (m × nv) and sb.rhs (m), m ≤ 3nf.
template <typename Scratch>
void ApplyFootTasks(const model::Model& model, const EstimatorParameters& params,
                    const SimTK::State& s, Scratch& sb, const RobotState& state,
                    const MotionSample& desired, bool base_task, bool planned,
                    const std::vector<FootState>& feet, const Vector6& a_b,
                    contact::ContactProblem& problem) {
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  const model::RobotDescription& d = model.description();
  const Index nq = model.nq(), nv = model.nv();
  const Index nc = problem.N.cols();  // the active contacts
  Index m = 0;  // task rows: 3 per stance foot (with the base task), 3 per swing foot
  if (base_task) {
    // rhs = −J_b a_b − J v / h for the stance feet.
    m = 3 * nc;
    auto Jc = sb.Jc.topRows(m);
    Jc.topRows(nc) = problem.S.transpose();
    Jc.middleRows(nc, nc) = problem.T.transpose();
    Jc.bottomRows(nc) = problem.N.transpose();
    sb.rhs.head(m).noalias() = -(1.0 / params.h) * (Jc * state.v);
  }
  if (planned) {
    const PdGains& sg = params.swing_task.gains;
    for (std::size_t k = 0; k < feet.size(); ++k) {
      const FootReference& ref = desired.feet[k];
      const FootState& fs = feet[k];
      if (ref.phase != FootPhase::kSwing || fs.active) continue;
      const model::FootDescription& foot = d.feet[k];
      const SimTK::MobilizedBody& mobod =
          matter.getMobilizedBody(sb.mobods[static_cast<std::size_t>(foot.body)]);
      const Vector3 r = fs.p_WC - ToEigen3(mobod.getBodyOriginLocation(s));
      const auto Jb = sb.body_jacobians.middleRows(6 * foot.body, 6);
      for (int c = 0; c < nv; ++c) {
        sb.Jc.template block<3, 1>(m, c) = StationColumn(Jb, c, r);
      }
      const Vector3 v_target = ref.v_WC + params.h * (ref.a_WC + sg.kp * (ref.p_WC - fs.p_WC) +
                                                      sg.kd * (ref.v_WC - fs.v_WC));
      sb.rhs.template segment<3>(m) = (v_target - fs.v_WC) / params.h;
      m += 3;
    }
  }
  if (m > 0) {
    // rhs −= J_b a_b + J_q q̈_pd, then the least-norm joint correction.
    auto Jc = sb.Jc.topRows(m);
    auto rhs = sb.rhs.head(m);
    rhs.noalias() -= Jc.template leftCols<6>() * a_b;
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
}

}  // namespace

EstimateStatus Estimate(const model::Model& model, const EstimatorParameters& params,
                        const RobotState& state, const MotionSample& desired,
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
  SimTK::State& s = sb.state;

  model::ToSimbody(state, s);
  system.realize(s, SimTK::Stage::Velocity);

  // M, and f = gravity − Coriolis/centrifugal terms.
  if (problem.M.rows() != nv || problem.M.cols() != nv) problem.M.resize(nv, nv);
  if (problem.f.size() != nv) problem.f.resize(nv);
  TreeDynamics(model, s, sb, model::ToSimTK(model.description().gravity), problem.M, problem.f);

  const Vector3 n = params.ground.normal.normalized();
  const Matrix3 R_WK = ContactFrame(n);
  const bool planned = desired.feet.size() == workspace.feet_.size();
  workspace.changed_ = UpdateContactSet(model, params, s, sb, desired, planned, n, R_WK,
                                        workspace.feet_, workspace.active_);
  ContactDirections(model, params, s, sb, workspace.feet_, workspace.active_, R_WK, problem);
  const Index nc = static_cast<Index>(workspace.active_.size());

  // The rest of the problem.
  problem.h = params.h;
  if (problem.v.size() != nv) problem.v.resize(nv);
  problem.v = state.v;
  if (problem.qdd_des.size() != nq) problem.qdd_des.resize(nq);
  problem.qdd_des = desired.qdd + params.gains.kp * (desired.q - state.q) +
                    params.gains.kd * (desired.qd - state.v.tail(nq));
  // Base task: make q̈_des consistent with the stance; swing feet follow
  // their references.
  const BaseTask& bt = params.base_task;
  workspace.base_task_active_ = bt.enabled && desired.has_base && nc >= bt.min_contacts && nc > 0;
  const Vector6 a_b = workspace.base_task_active_ ? BaseAccelerationTarget(bt, desired, state, n)
                                                  : Vector6::Zero();
  ApplyFootTasks(model, params, s, sb, state, desired, workspace.base_task_active_, planned,
                 workspace.feet_, a_b, problem);
  if (workspace.base_task_active_) {
    if (problem.base_velocity_des.size() != 6) problem.base_velocity_des.resize(6);
    problem.base_velocity_des = state.v.head<6>() + params.h * a_b;
  } else if (problem.base_velocity_des.size() != 0) {
    problem.base_velocity_des.resize(0);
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
