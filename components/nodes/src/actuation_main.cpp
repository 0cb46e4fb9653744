// stance-actuation: the last stage. Phase II's (or Phase I's) solution in,
// JointCommand out, one per tick of the robot state; how it is timed is
// stance::nodes::ActuationNode's (actuation_node.hpp), what it sends
// stance::actuation::Actuation's. This file reads the robot and the flags.
#include <string>

#include "stance/core/cli_checks.hpp"
#include "stance/actuation/actuation.hpp"
#include "stance/bus/node.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/nodes/actuation_node.hpp"

namespace {

using namespace stance;

struct ActuationOptions {
  std::string robot;
  nodes::ActuationTiming timing;
  actuation::ActuationParameters params;  // safe_kp, safe_kd from the flags; the rest the robot's
};

int Run(const bus::NodeOptions& opt, ActuationOptions ao, bus::Signals& signals) {
  const config::RobotSetup robot =
      bus::AsInput([&] { return config::RobotSetup(config::LoadStandConfigFile(ao.robot)); });
  if (robot.model.nq() > static_cast<Index>(msg::MAX_JOINTS)) {
    throw bus::InputError(ao.robot + ": the robot has more joints than a JointCommand holds");
  }
  ao.params.effort_limit = robot.model.effort_limits();
  ao.params.posture = robot.nominal.q;
  bus::Bus dds(bus::ParticipantOptions(opt, "actuation"));
  nodes::ActuationNode node(dds, opt, ao.timing,
                            bus::AsInput([&] { return actuation::Actuation(ao.params); },
                                         ao.robot + ": "));
  bus::Log(bus::LogLevel::kInfo, "ready: %s, %lld joints, domain %d (%s), strength %d",
           robot.model.name().c_str(), static_cast<long long>(robot.model.nq()), opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength);
  return bus::ServeStage(signals, dds, node.report(), node.out(), [&] { node.Stop(); },
                         [&] { return node.Detail(); });
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-actuation: joint commands from Phase II (falling back to Phase I, then to a safe\n"
      "damping mode), clamped to the effort limits. Subscribes stance/robot_state,\n"
      "stance/phase1_solution and stance/phase2_solution; publishes stance/joint_command."};
  bus::NodeOptions opt;
  bus::AddStageOptions(app, opt, "actuation");
  ActuationOptions ao;
  ao.robot = config::DefaultConfigPath();
  app.add_option("--robot", ao.robot, "Robot config (effort limits, standing posture)")
      ->capture_default_str();
  app.add_option("--phase2-wait-ms", ao.timing.phase2_wait_ms,
                 "After Phase I's solution, wait this long for Phase II's before falling back "
                 "(default: 20 lockstep, 0.3 realtime)")
      ->check(stance::cli::NonNegative());
  app.add_option("--deadline-ms", ao.timing.deadline_ms,
                 "Safe mode when no usable solution came this long after the state "
                 "(default: 30 lockstep, 0.7 realtime)")
      ->check(stance::cli::NonNegative());
  app.add_option("--safe-kp", ao.params.safe_kp, "Safe-mode stiffness [N*m/rad]")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--safe-kd", ao.params.safe_kd, "Safe-mode damping [N*m*s/rad]")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--safe-feedforward", ao.params.safe_feedforward,
                 "Safe mode adds the torques of the last command from a solution to its PD "
                 "(false: the PD toward the posture alone)")
      ->capture_default_str();
  return bus::RunNode(app, argc, argv, opt, "actuation", [&] { return Run(opt, ao, signals); });
}
