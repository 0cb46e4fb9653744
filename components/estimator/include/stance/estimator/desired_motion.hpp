// Desired joint motion: a reference (q_ref, q̇_ref, q̈_ref) per tick, which the
// estimator turns into q̈_des through PD gains.
//
//  - Posture: hold the standing joint angles (q̇_ref = q̈_ref = 0) and, when
//    built from a nominal state, the base pose.
//  - Sway: move the base by d(t) along a horizontal world direction ê while
//    the feet stay where they are in the nominal stance,
//        d(t) = A · s(t) · sin(2π f t),  s = smoothstep ramp over `ramp` s,
//    as a base trajectory (p_WB(t) = nominal + d ê, with ḋ, d̈) and, for the
//    joints: at configure time the legs' inverse kinematics
//    is solved (Newton, on the model with the base at its nominal pose + d ê)
//    at `samples` offsets in [−A, A], together with dq/dd; Evaluate()
//    interpolates that table with cubic Hermite polynomials, so
//        q_ref = q(d), q̇_ref = q'(d) ḋ, q̈_ref = q''(d) ḋ² + q'(d) d̈.
//  - Gait: a GaitPlanner (gait.hpp) turns a MotionCommand into the base
//    trajectory and the feet's schedule and swing references; the joints
//    hold the standing angles as the estimator's regularizer (its base and
//    swing tasks set the legs' accelerations). Stateful: Next() feeds it the
//    state and the estimator's feet every tick.
//
// Construction allocates and may throw (std::invalid_argument, or
// model::ModelError when the IK does not converge); Evaluate() and Next() do
// neither.
#pragma once

#include <memory>
#include <vector>

#include "stance/core/motion_command.hpp"
#include "stance/core/types.hpp"
#include "stance/model/model.hpp"

namespace stance::estimator {

/// What a foot is scheduled to do. A foot in kStance is in the contact
/// problem once the estimator detects it touching; a foot in kSwing is left
/// out of it even while it still touches (lift-off) and follows its
/// reference.
enum class FootPhase : std::uint8_t { kStance = 0, kSwing = 1 };

/// Reference of one foot's sphere centre C, world frame. Used in kSwing only.
struct FootReference {
  FootPhase phase = FootPhase::kStance;
  Vector3 p_WC = Vector3::Zero();  ///< [m]
  Vector3 v_WC = Vector3::Zero();  ///< [m/s]
  Vector3 a_WC = Vector3::Zero();  ///< [m/s²]
};

/// One reference sample: joints (sizes nq) and, when `has_base`, the base
/// pose trajectory (world frame; v and a of the base origin, ω and ω̇).
struct MotionSample {
  VectorX q;    ///< [rad, m]
  VectorX qd;   ///< [rad/s, m/s]
  VectorX qdd;  ///< [rad/s², m/s²]
  bool has_base = false;
  Vector3 p_WB = Vector3::Zero();  ///< [m]
  Vector3 v_WB = Vector3::Zero();  ///< [m/s]
  Vector3 a_WB = Vector3::Zero();  ///< [m/s²]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< Base orientation.
  Vector3 w_WB = Vector3::Zero();   ///< Base angular velocity, W [rad/s].
  Vector3 dw_WB = Vector3::Zero();  ///< Base angular acceleration, W [rad/s²].
  /// Per foot (nf, the model's foot order), or empty: no foot plan (every
  /// touching foot stands).
  std::vector<FootReference> feet;
};

struct SwayParameters {
  Vector3 direction = Vector3::UnitY();  ///< World direction (made horizontal, unit).
  double amplitude = 0.02;               ///< A [m]
  double frequency = 0.5;                ///< f [Hz]
  double ramp = 1.0;                     ///< [s] over which the amplitude grows from 0 to A.
  int samples = 41;                      ///< IK table size (odd, ≥ 3).
};

struct FootState;
struct FootFeedback;
class GaitPlanner;
struct GaitParameters;

class DesiredMotion {
 public:
  /// Hold `q_stand` (nq); no base reference.
  static DesiredMotion Posture(const VectorX& q_stand);
  /// Hold the joints at nominal.q and the base at nominal's pose.
  static DesiredMotion Posture(const RobotState& nominal);
  /// Sway the base about `nominal` (base pose and q_stand in nominal.q; the
  /// feet's nominal positions are those of this state).
  static DesiredMotion Sway(const model::Model& model, const RobotState& nominal,
                            const SwayParameters& sway);
  /// Walk: a gait planner started at `nominal` (its base pose and posture),
  /// on flat ground at world z `ground_height`, standing until time `start`
  /// [s], then running `command` (unless SetCommand() came first).
  static DesiredMotion Walk(const model::Model& model, const RobotState& nominal,
                            double ground_height, const GaitParameters& gait,
                            const MotionCommand& command, double start);

  DesiredMotion(DesiredMotion&&) noexcept;
  DesiredMotion& operator=(DesiredMotion&&) noexcept;
  ~DesiredMotion();

  /// The sample for this tick: Evaluate(state.time) for posture and sway; the
  /// planner's step, fed the state and the estimator's feet of the last
  /// Estimate() (nf), for a walk.
  void Next(const RobotState& state, const std::vector<FootState>& feet, MotionSample& out);
  /// A walk takes the command from the next Next() on; false (ignored) for
  /// posture and sway.
  bool SetCommand(const MotionCommand& command);
  /// The walk's planner, or nullptr.
  const GaitPlanner* planner() const { return planner_.get(); }

  Index nq() const { return q_stand_.size(); }
  /// Base offset d(t) along the sway direction [m] and the direction (world).
  double Offset(double t) const;
  const Vector3& direction() const { return direction_; }

  /// Sample at time t [s] into `out` (resized only if its sizes differ).
  void Evaluate(double t, MotionSample& out) const;
  /// A sample sized for this motion.
  MotionSample MakeSample() const;

 private:
  DesiredMotion() = default;
  void Offsets(double t, double* d, double* dd, double* ddd) const;

  VectorX q_stand_;
  bool has_base_ = false;
  Vector3 p_WB_ = Vector3::Zero();
  Eigen::Quaterniond q_WB_ = Eigen::Quaterniond::Identity();
  bool sway_ = false;
  SwayParameters params_;
  Vector3 direction_ = Vector3::UnitY();
  // IK table: column k at offset d_k = −A + k·step.
  MatrixX table_q_;   // (nq × samples)
  MatrixX table_dq_;  // (nq × samples) dq/dd
  double step_ = 0.0;
  // Walk.
  std::unique_ptr<GaitPlanner> planner_;
  std::vector<FootFeedback> feedback_;
  std::unique_ptr<MotionCommand> scheduled_;  // applied at scheduled_time_
  double scheduled_time_ = 0.0;
};

/// Solves the legs' inverse kinematics: joint angles (nq) that put the feet
/// at `p_WC_target` (nf sphere centres) with the base held at (p_WB, q_WB) of
/// `guess`, starting from guess.q. Least-squares Newton (min-norm steps).
/// Throws model::ModelError when the residual stays above `tolerance` [m].
VectorX SolveFootIk(const model::Model& model, const RobotState& guess,
                    const std::vector<Vector3>& p_WC_target, double tolerance = 1e-9,
                    int max_iterations = 50);

}  // namespace stance::estimator
