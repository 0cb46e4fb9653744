// stance-estimator: dynamics estimation. RobotState in, ContactProblem out.
//
//   reads   stance/robot_state     (RobotState, every tick)
//           stance/motion_command  (MotionCommand, from a driver: stance-drive)
//   writes  stance/contact_problem (ContactProblem, every tick)
//           stance/stage_report    (1 Hz)
//
// Knows the robot (URDF → Simbody model, from the robot config) and the
// desired motion; the tick is stance::nodes::EstimatorNode's
// (estimator_node.hpp). This file reads the robot and the flags.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/node.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/model/model.hpp"
#include "stance/nodes/estimator_node.hpp"

namespace {

using namespace stance;

struct EstimatorOptions {
  std::string robot;
  std::string motion;  // empty: the config's
  /// The walk's forward speed [m/s] and yaw rate [rad/s]; NaN: the config's.
  double speed = std::numeric_limits<double>::quiet_NaN();
  double yaw_rate = std::numeric_limits<double>::quiet_NaN();
  /// Silence of stance/motion_command after which the walk stops [s]; 0: never.
  double command_timeout = 0.5;
};

/// --speed / --yaw-rate into the config's walk, within the planner's limits.
void OverrideWalk(const char* flag, double value, double limit, config::StandConfig& config,
                  double& field) {
  if (std::isnan(value)) return;
  if (!config::Walks(config.motion)) {
    throw bus::InputError(std::string(flag) + ": the motion is " + ToString(config.motion) +
                          "; it needs a walk (--motion crawl or trot, or a config that walks)");
  }
  if (!std::isfinite(value) || std::abs(value) > limit) {
    char text[160];
    std::snprintf(text, sizeof text, "%s: %g is outside ±%g (the config's gait limit)", flag, value,
                  limit);
    throw bus::InputError(text);
  }
  field = value;
}

config::RobotSetup LoadRobot(const EstimatorOptions& eo) {
  // The messages of ConfigError and ModelError name the file.
  config::StandConfig config = bus::AsInput([&] { return config::LoadStandConfigFile(eo.robot); });
  // Another gait than the config's walks at that gait's default speed.
  if (!eo.motion.empty()) config::SetMotionType(config::MotionTypeNames().at(eo.motion), config);
  OverrideWalk("--speed", eo.speed, config.gait.max_speed, config, config.walk.forward_speed);
  OverrideWalk("--yaw-rate", eo.yaw_rate, config.gait.max_yaw_rate, config, config.walk.yaw_rate);
  return bus::AsInput([&] { return config::RobotSetup(config); });
}

int Run(const bus::NodeOptions& opt, const EstimatorOptions& eo, bus::Signals& signals) {
  config::RobotSetup robot = LoadRobot(eo);
  const model::Model& model = robot.model;
  // What the import changed (point masses, repaired inertias) and the
  // posture's notes, as stance-sim and stance-stand report them.
  for (const std::string& w : model.description().warnings) bus::Log(bus::LogLevel::kWarn, "%s", w.c_str());
  for (const std::string& w : robot.warnings) bus::Log(bus::LogLevel::kWarn, "%s", w.c_str());
  bus::Bus dds(bus::ParticipantOptions(opt, "estimator"));
  nodes::EstimatorNode node(dds, opt, robot, eo.command_timeout);
  char walk[160] = "";
  if (robot.motion.planner() != nullptr) {
    std::snprintf(walk, sizeof walk,
                  " (%.3f m/s, yaw rate %.3f rad/s from t = %.2f s; stance/motion_command "
                  "timeout %.3f s)",
                  robot.config.walk.forward_speed, robot.config.walk.yaw_rate,
                  robot.config.walk_start, eo.command_timeout);
  }
  bus::Log(bus::LogLevel::kInfo, "ready: %s (%lld joints, %lld feet), motion %s%s, domain %d (%s)",
           model.name().c_str(), static_cast<long long>(model.nq()),
           static_cast<long long>(model.num_feet()), ToString(robot.config.motion), walk,
           opt.bus.domain, opt.bus.transport.c_str());
  const int code = bus::ServeStage(signals, dds, node.report(), node.out());
  bus::Log(bus::LogLevel::kInfo, "motion %s", node.MotionCounts().c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-estimator: dynamics estimation (M, f, contact Jacobians, q̈_des).\n"
      "Subscribes stance/robot_state and stance/motion_command, publishes "
      "stance/contact_problem."};
  bus::NodeOptions opt;
  bus::AddStageOptions(app, opt, "estimator");
  EstimatorOptions eo;
  eo.robot = config::DefaultConfigPath();
  app.add_option("--robot", eo.robot, "Robot config (docs/stand-config.md)")->capture_default_str();
  app.add_option("--motion", eo.motion,
                 "Desired motion, overriding the config's (crawl, trot: the config's walk when it "
                 "walks that gait, else the gait's default speed)")
      ->check(CLI::IsMember(config::MotionTypeNames()));
  app.add_option("--speed", eo.speed,
                 "Forward speed of the walk [m/s], overriding the config's (crawl, trot only)");
  app.add_option("--yaw-rate", eo.yaw_rate,
                 "Yaw rate of the walk [rad/s], overriding the config's (crawl, trot only)");
  app.add_option("--command-timeout", eo.command_timeout,
                 "Stop the walk (gait stand, zero speeds) when no stance/motion_command came for "
                 "this long after one did [s, wall clock]; 0: never")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  return bus::RunNode(app, argc, argv, opt, "estimator", [&] { return Run(opt, eo, signals); });
}
