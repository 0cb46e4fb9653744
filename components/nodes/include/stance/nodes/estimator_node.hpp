// The estimator stage on the bus: RobotState in, ContactProblem out.
//
//   reads   stance/robot_state     (RobotState, every tick)
//           stance/motion_command  (MotionCommand, from a driver: stance-drive)
//   writes  stance/contact_problem (ContactProblem, every tick)
//
// Each state becomes the self-contained contact problem that Phase I and
// Phase II solve (docs/estimator.md). A walking motion (crawl, trot) takes
// its velocity command from stance/motion_command at the start of each tick
// and stops (gait stand) when the driver goes silent for the command timeout
// (docs/topics.md). A state that cannot be used (another robot's, non-finite)
// or a failed estimate is answered with a problem of status 1 (bad state):
// Phase I answers bad input and actuation goes safe, so the tick is not lost.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "stance/bus/bus.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/stage_output.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/msg/stance.h"

namespace stance::nodes {

/// The stage: its input stance/robot_state (one instance of the simulator,
/// as bus::MakeStageInput picks it), the motion commands, its output
/// stance/contact_problem and its stage report. Estimates on the reader's
/// thread, from construction until Stop() or destruction; allocation-free
/// per tick but for the log lines of a change of contact set.
class EstimatorNode {
 public:
  /// `dds` and `robot` must outlive the node; the node drives robot.motion.
  /// `command_timeout_s`: silence of stance/motion_command after which a
  /// walk stops [s, wall clock]; ≤ 0: never.
  EstimatorNode(bus::Bus& dds, const bus::NodeOptions& options, config::RobotSetup& robot,
                double command_timeout_s);
  ~EstimatorNode();  // Stop()
  EstimatorNode(const EstimatorNode&) = delete;
  EstimatorNode& operator=(const EstimatorNode&) = delete;

  bus::StageReporter& report();
  bus::StageOutput<msg::ContactProblem>& out();
  /// Stops the participant's callbacks (bus::Bus::Stop): no problem is
  /// written after it returns. Idempotent.
  void Stop();
  /// "commands taken N, rejected N, ignored N, timeouts N" (the motion's).
  std::string MotionCounts() const;

 private:
  class Stage;
  bus::Bus& dds_;
  std::unique_ptr<Stage> stage_;
  bus::Reader<msg::RobotState> states_;
};

}  // namespace stance::nodes
