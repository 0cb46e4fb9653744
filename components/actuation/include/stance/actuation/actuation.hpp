// Actuation: from the solutions of one tick to the joint torques sent to the
// robot. Pure (no DDS, no clock): the node decides *when* to call Decide()
// (on Phase II's arrival, after a wait for Phase II, or at the deadline),
// this decides *what* to send, from what has arrived for that tick:
//
//   Phase II solved, torques finite          → normal   (Phase II's torques)
//   Phase II fallback (it returned Phase I's) → fallback (reason: phase II failed)
//   Phase II missing, Phase I solved          → fallback (reason: phase II late)
//   Phase II failed/non-finite, Phase I ok    → fallback (reason: phase II failed / non-finite)
//   Phase I failed, or nothing arrived        → safe     (reason: phase I failed / inputs stale)
//
// Safe mode damps the joints toward the standing posture and keeps the
// torques that held the robot a moment ago (TickInputs::hold_tau),
//     τ = τ_hold + kp (q_posture − q) − kd q̇,
// from the robot state of the same tick. For a stand τ_hold carries the
// robot's weight through the feet; the PD alone sags it (Phase I killed:
// 20.9 mm and 1.27° with the PD alone, 0.0 mm with τ_hold,
// docs/robustness.md). τ_hold is zero when there is none, or with
// `safe_feedforward` off. Every command is clamped to the effort limits and
// is finite by construction (a non-finite input is never passed through;
// without a usable state the safe torque is zero).
#pragma once

#include <cstdint>

#include "stance/contact/phase_status.hpp"
#include "stance/core/types.hpp"

namespace stance::actuation {

/// Values as in idl/stance.idl, JointCommand.mode.
enum class Mode : std::uint32_t { kNormal = 0, kFallback = 1, kSafe = 2 };
/// Values as in idl/stance.idl, JointCommand.reason.
enum class Reason : std::uint32_t {
  kNone = 0,
  kPhase2Late = 1,
  kPhase2Failed = 2,
  kInputsStale = 3,
  kPhase1Failed = 4,
  kNonFinite = 5,
};
const char* ToString(Mode mode);
const char* ToString(Reason reason);

struct ActuationParameters {
  VectorX effort_limit;  ///< (nq) > 0 [N·m, N]; +inf where unlimited.
  VectorX posture;       ///< (nq) standing joint angles for safe mode [rad, m].
  double safe_kp = 60.0;  ///< Safe-mode stiffness [N·m/rad].
  double safe_kd = 3.0;   ///< Safe-mode damping [N·m·s/rad].
  /// Safe mode adds TickInputs::hold_tau; false: the PD alone.
  bool safe_feedforward = true;
};

/// One phase's solution as received (a view: `x` points at nq torques).
struct SolutionInput {
  bool present = false;
  contact::PhaseStatus status = contact::PhaseStatus::kBadInput;
  const double* x = nullptr;
};

/// Everything that has arrived for one tick.
struct TickInputs {
  SolutionInput phase1;
  SolutionInput phase2;
  /// The robot state of this tick (for safe mode); null when not usable.
  const double* q = nullptr;   ///< (nq)
  const double* qd = nullptr;  ///< (nq) joint velocities
  /// (nq) Safe mode's feed-forward [N·m, N]: the torques of a recent command
  /// from a solution that held the robot (ActuationNode: the last of a
  /// steady run, none clamped); null when there is none.
  const double* hold_tau = nullptr;
};

struct Command {
  Mode mode = Mode::kSafe;
  Reason reason = Reason::kInputsStale;
  VectorX tau;        ///< (nq), clamped, finite.
  int saturated = 0;  ///< Joints clamped this tick.
};

class Actuation {
 public:
  /// Throws std::invalid_argument when the sizes differ or a limit is ≤ 0.
  explicit Actuation(ActuationParameters params);
  Index nq() const { return params_.posture.size(); }
  const ActuationParameters& parameters() const { return params_; }
  /// Chooses and clamps the torques of one tick into `out` (sized nq once).
  /// Allocation-free after the first call.
  void Decide(const TickInputs& in, Command& out) const;

 private:
  bool Usable(const SolutionInput& s) const;
  ActuationParameters params_;
};

}  // namespace stance::actuation
