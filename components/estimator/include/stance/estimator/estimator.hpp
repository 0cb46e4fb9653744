// Dynamics estimation: from the robot's state (q, v) and a desired motion
// sample, the self-contained ContactProblem that Phase I and Phase II solve.
//
// Per tick, Estimate() computes, in the velocity layout of robot_state.hpp
// (nv = 6 + nq; base angular then linear, world frame; then the joints):
//
//   M   (nv × nv)  Σ_b J_bᵀ Φ_b J_b over the bodies (J_b the body's spatial
//                  Jacobian at its origin, Φ_b its spatial inertia, both in G),
//                  equal to Simbody's calcM.
//   f   (nv)       gravity minus Coriolis/centrifugal terms, Σ_b J_bᵀ (gravity −
//                  Simbody's cached centrifugal forces), equal to −r where r is
//                  Simbody's calcResidualForceIgnoringConstraints with zero
//                  udot, zero mobility forces and gravity as the only applied
//                  body forces. So M v̇ = f + [0; τ] + Σ J_iᵀ F_i.
//   contact set    which feet touch (ContactDetection: gap and normal-speed
//                  thresholds with hysteresis, state kept in the Workspace).
//   frames         per active foot: n̂ = ground normal (into the robot, +z on
//                  flat ground), ŝ = world x projected on the ground plane,
//                  t̂ = n̂ × ŝ (so ŝ = x, t̂ = y on flat ground).
//   N, S, T        (nv × n): column i = J_iᵀ n̂_i, J_iᵀ ŝ_i, J_iᵀ t̂_i, where J_i
//                  (3 × nv) is the station Jacobian of the body-fixed point of
//                  foot i that currently touches the ground (the sphere's
//                  lowest point P = C − r n̂).
//   qdd_des (nq)   q̈_ref + Kp (q_ref − q) + Kd (q̇_ref − q̇)  (joint PD), and,
//                  with ≥ 3 active feet and a base reference (base task),
//                  corrected to be consistent with the stance: the smallest
//                  change of the joint PD accelerations such that, after the
//                  step, the active feet do not move while the base follows
//                  a_b = a_ref + Kp_b e + Kd_b ė (saturated):
//                      J_q q̈ = −J_b a_b − J v / h      (rows of the active feet)
//                  A rigid-contact QP given joint accelerations that disagree
//                  with the feet staying put must predict feet sliding or
//                  lifting; and at touchdown a posture hold would ask for the
//                  impulse that stops the whole robot in one tick. The base
//                  task instead lets the legs yield, decelerating the base at
//                  most at max_base_acceleration.
//                  Feet the motion puts in swing add three rows each: after
//                  the step their sphere centre moves at the reference
//                  velocity plus a PD correction (SwingTask),
//                      J_q q̈ = (v_ref + h(a_ref + Kp e + Kd ė) − J v)/h − J_b a_b.
//   base_velocity_des  v_b + h a_b when the base task shaped q̈_des (Phase I's
//                  tracking target), else empty.
//   mu, v, h, effort limits.
//
// Contact i of the problem is foot Workspace::active()[i].
//
// Allocation: none once the workspace has seen each contact count
// (ContactProblem's N, S, T, mu are resized when the number of active feet
// changes). That is why M, f and the Jacobians are computed here from
// Simbody's cached kinematics (realize(), getHCol, the spatial inertias and
// centrifugal forces, which allocate nothing) rather than by Simbody's
// operators, which allocate (docs/estimator.md, "Allocation", counts them).
// Both are compared to 1e-12 in tests/estimator/estimator_test.cpp.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "stance/contact/contact_problem.hpp"
#include "stance/core/types.hpp"
#include "stance/estimator/desired_motion.hpp"
#include "stance/model/model.hpp"

namespace stance::estimator {

/// A flat ground: points p with n̂ · p = height. μ is the Coulomb friction
/// coefficient the controller assumes.
struct Ground {
  Vector3 normal = Vector3::UnitZ();  ///< Unit normal pointing into the robot (world).
  double height = 0.0;                ///< [m] along the normal.
  double mu = 0.8;
};

/// Which feet touch. Gap φ = n̂·(C − ground) − r [m] (negative: penetration);
/// normal speed φ̇ = n̂·v_P [m/s] (positive: separating). A foot becomes active
/// when φ ≤ activate_gap and −max_approach_speed ≤ φ̇ ≤ max_activate_speed
/// (a foot still hitting the ground fast is left to the ground until it has
/// nearly stopped: a rigid-contact controller would ask for an impulse that no
/// actuator delivers). An active foot stays active until φ > release_gap or
/// φ̇ > release_speed. The distance between activate_gap and release_gap is
/// the hysteresis band that stops chattering.
struct ContactDetection {
  double activate_gap = 0.002;       ///< [m]
  double release_gap = 0.006;        ///< [m], ≥ activate_gap
  double max_approach_speed = 0.05;  ///< [m/s]
  double max_activate_speed = 0.05;  ///< [m/s] separation speed allowed when activating
  double release_speed = 0.25;       ///< [m/s]
};

/// PD gains on the joints: q̈_des = q̈_ref + kp (q_ref − q) + kd (q̇_ref − q̇).
struct PdGains {
  double kp = 400.0;  ///< [1/s²]
  double kd = 40.0;   ///< [1/s]
};

/// The base task (see the file comment).
struct BaseTask {
  bool enabled = true;
  PdGains gains{400.0, 40.0};               ///< On the base pose error (position and rotation).
  double max_acceleration = 20.0;           ///< [m/s²] norm of the linear part.
  /// [m/s²] norm of the horizontal part (a motion the friction cone cannot
  /// deliver is slowed down, not slid); +inf: only max_acceleration.
  double max_horizontal_acceleration = std::numeric_limits<double>::infinity();
  double max_angular_acceleration = 100.0;  ///< [rad/s²]
  int min_contacts = 3;                     ///< Needs this many active feet.
};

/// Cartesian PD on the sphere centres of swinging feet (see the file comment).
struct SwingTask {
  PdGains gains{1600.0, 80.0};
};

struct EstimatorParameters {
  double h = 0.001;  ///< Control period [s].
  Ground ground;
  ContactDetection detection;
  PdGains gains;
  BaseTask base_task;
  SwingTask swing_task;
  /// Effort limit written for joints whose URDF has none (ContactProblem
  /// needs finite limits when any joint is limited) [N·m].
  double unlimited_effort = 1e9;
};

enum class EstimateStatus : std::uint32_t {
  kOk = 0,
  kBadState = 1,  ///< Wrong sizes or non-finite entries in the state or desired sample.
};
const char* ToString(EstimateStatus status);

/// What the estimator knows about one foot after Estimate().
struct FootState {
  bool touching = false;               ///< Detected on the ground (ContactDetection).
  bool active = false;                 ///< In the contact problem: touching and not in swing.
  double gap = 0.0;                    ///< φ [m]
  double normal_speed = 0.0;           ///< φ̇ [m/s], > 0 separating
  Vector3 p_WC = Vector3::Zero();      ///< Sphere centre in W [m].
  Vector3 v_WC = Vector3::Zero();      ///< Its velocity in W [m/s].
  Vector3 p_WP = Vector3::Zero();      ///< Contact point (sphere's lowest point) in W [m].
  Matrix3 R_WK = Matrix3::Identity();  ///< Contact frame columns (ŝ, t̂, n̂) in W.
};

/// Per-tick scratch memory and the contact set carried from tick to tick.
class Workspace {
 public:
  explicit Workspace(const model::Model& model);
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  ~Workspace();

  /// Forget the contact set (all feet inactive), e.g. after a reset.
  void ResetContacts();
  const std::vector<FootState>& feet() const { return feet_; }
  /// Contact i of the last problem is foot active()[i].
  const std::vector<Index>& active() const { return active_; }
  /// The last contact set differs from the one before it.
  bool contact_set_changed() const { return changed_; }
  /// The base task shaped the last q̈_des.
  bool base_task_active() const { return base_task_active_; }

 private:
  friend EstimateStatus Estimate(const model::Model&, const EstimatorParameters&,
                                 const RobotState&, const MotionSample&, Workspace&,
                                 contact::ContactProblem&);
  struct Simbody;
  std::unique_ptr<Simbody> simbody_;
  std::vector<FootState> feet_;
  std::vector<Index> active_;
  bool changed_ = false;
  bool base_task_active_ = false;
};

/// Fills `problem` for one tick (see the file comment). Never throws; on
/// kBadState `problem` is left unchanged.
EstimateStatus Estimate(const model::Model& model, const EstimatorParameters& params,
                        const RobotState& state, const MotionSample& desired,
                        Workspace& workspace, contact::ContactProblem& problem);

/// Contact forces F_i on the robot [N], in W, of the impulses z (5n, ordering
/// of contact_problem.hpp) over the tick h, for each *foot* (nf entries; zero
/// for inactive feet), using the frames of the last Estimate().
void ContactForces(const Workspace& workspace, const VectorX& z, double h,
                   std::vector<Vector3>& forces_per_foot);

}  // namespace stance::estimator
