// The actuation stage on the bus: Phase II's (or Phase I's) solution in,
// JointCommand out, one per tick of the robot state.
//
// The tick is set by stance/robot_state (straight from the simulator). For
// tick k the stage sends exactly one command, as soon as one of these holds:
//   - Phase II's solution of tick k arrived        (normal, or fallback if it failed)
//   - Phase I's arrived and Phase II's has not come within the Phase II wait
//                                                   (fallback: Phase I's torques)
//   - the deadline passed since state k arrived     (safe: damping toward the posture)
// A state refused by its tick (stale, far ahead) after command k − 1 went
// out counts as state k, unusable: safe at its deadline.
// What to send is stance::actuation::Actuation::Decide (pure, unit-tested);
// this class only times it. Inputs of another tick are never used: older
// ones are counted stale, a tick the simulator moved past before its command
// was sent is counted as skipped (the simulator counts it late).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "stance/actuation/actuation.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/stage_output.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/msg/stance.h"

namespace stance::nodes {

/// How long the stage waits, by the simulator's timing mode (RobotState.timing).
struct ActuationTiming {
  /// After Phase I's solution, how long to wait for Phase II's before falling
  /// back to Phase I's torques [ms]; < 0: by timing mode.
  double phase2_wait_ms = -1.0;
  /// After the state, when no usable solution came: safe mode [ms]; < 0: by
  /// timing mode.
  double deadline_ms = -1.0;
};

/// The defaults by timing mode [ms].
inline constexpr double kLockstepPhase2WaitMs = 20.0, kLockstepDeadlineMs = 30.0;
inline constexpr double kRealtimePhase2WaitMs = 0.3, kRealtimeDeadlineMs = 0.7;

/// The stage: its three inputs (stance/robot_state, stance/phase1_solution,
/// stance/phase2_solution, each from one instance of its producer, as
/// bus::MakeStageInput picks it), its output stance/joint_command and its
/// stage report, and the timing thread that sends each tick's command.
/// Running from construction until Stop() or destruction.
class ActuationNode {
 public:
  /// `dds` must outlive the node. `actuation` holds the robot's effort
  /// limits, posture and safe-mode gains; its nq() is the commands' size
  /// (≤ msg::MAX_JOINTS).
  ActuationNode(bus::Bus& dds, const bus::NodeOptions& options, const ActuationTiming& timing,
                actuation::Actuation actuation);
  ~ActuationNode();  // Stop()
  ActuationNode(const ActuationNode&) = delete;
  ActuationNode& operator=(const ActuationNode&) = delete;

  bus::StageReporter& report();
  bus::StageOutput<msg::JointCommand>& out();
  /// Stops the participant's callbacks (bus::Bus::Stop) and the timing
  /// thread; no command is sent after it returns. Idempotent.
  void Stop();
  /// Ticks the simulator moved past before their command went out.
  std::uint64_t skipped() const;
  /// The exit line's detail: "N ticks skipped; inputs: robot_state 1200/1,
  /// phase1 ..., phase2 ..." (samples taken / most writers matched at once:
  /// an instance that never served shows which input never came).
  std::string Detail() const;

 private:
  class Stage;
  bus::Bus& dds_;
  std::unique_ptr<Stage> stage_;
  bus::Reader<msg::RobotState> states_;
  bus::Reader<msg::ContactSolution> phase1_, phase2_;
  std::atomic<bool> stop_{false};
  std::thread timing_;
};

}  // namespace stance::nodes
