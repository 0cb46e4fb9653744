// stance-estimator: dynamics estimation. RobotState in, ContactProblem out.
//
//   reads   stance/robot_state     (RobotState, every tick)
//           stance/motion_command  (MotionCommand, from a driver: stance-drive)
//   writes  stance/contact_problem (ContactProblem, every tick)
//           stance/stage_report    (1 Hz)
//
// Knows the robot (URDF → Simbody model, from the robot config) and the
// desired motion; turns each state into the self-contained contact problem
// that Phase I and Phase II solve (docs/estimator.md). A walking motion
// (crawl, trot) takes its velocity command from stance/motion_command at the
// start of each tick and stops (gait stand) when the driver goes silent for
// --command-timeout (docs/topics.md).
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "stance/bus/convert.hpp"
#include "stance/bus/motion_command_inbox.hpp"
#include "stance/bus/node.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/model/model.hpp"
#include "stance/config/robot_setup.hpp"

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
  config::StandConfig config;
  try {
    config = config::LoadStandConfigFile(eo.robot);
  } catch (const std::exception& e) {  // ConfigError: the message names the file
    throw bus::InputError(e.what());
  }
  // Another gait than the config's walks at that gait's default speed.
  if (!eo.motion.empty()) config::SetMotionType(config::MotionTypeNames().at(eo.motion), config);
  OverrideWalk("--speed", eo.speed, config.gait.max_speed, config, config.walk.forward_speed);
  OverrideWalk("--yaw-rate", eo.yaw_rate, config.gait.max_yaw_rate, config, config.walk.yaw_rate);
  try {
    return config::RobotSetup(config);
  } catch (const std::exception& e) {  // ConfigError, ModelError: the message names the file
    throw bus::InputError(e.what());
  }
}

/// Commands on stance/motion_command: converted and handed to the tick
/// (MotionCommandInbox) on the reader's thread; counted and logged.
class CommandInput {
 public:
  CommandInput(bus::Bus& dds, bool has_planner, double timeout_s)
      : has_planner_(has_planner), inbox_(timeout_s) {
    reader_ = dds.MakeReader<msg::MotionCommand>(
        [this](const msg::MotionCommand& in, std::int64_t taken_ns) { Take(in, taken_ns); });
  }

  /// The tick's thread, before the motion's Next(): applies a new command,
  /// or the stop after a timeout.
  void Apply(estimator::DesiredMotion& motion) {
    const bus::MotionCommandInbox::Pick pick = inbox_.Take(bus::NowNs(), command_);
    if (pick == bus::MotionCommandInbox::Pick::kNone) return;
    motion.SetCommand(command_);
    if (pick == bus::MotionCommandInbox::Pick::kTimedOut) {
      bus::Log(bus::LogLevel::kWarn,
               "motion command timed out: none for %.3f s after command %llu; stopping (gait "
               "stand, zero speeds) until commands come again (%s)",
               inbox_.timeout_s(), static_cast<unsigned long long>(inbox_.last_sequence()),
               Counts().c_str());
    } else if (pick == bus::MotionCommandInbox::Pick::kResumed) {
      bus::Log(bus::LogLevel::kInfo, "motion commands resumed at command %llu (%s)",
               static_cast<unsigned long long>(inbox_.last_sequence()), Counts().c_str());
    }
  }

  /// "taken N, rejected N, ignored N, timeouts N".
  std::string Counts() const {
    char text[160];
    std::snprintf(text, sizeof text, "commands taken %llu, rejected %llu, ignored %llu, timeouts %llu",
                  static_cast<unsigned long long>(inbox_.received()),
                  static_cast<unsigned long long>(rejected_.load()),
                  static_cast<unsigned long long>(ignored_.load()),
                  static_cast<unsigned long long>(inbox_.timeouts()));
    return text;
  }

 private:
  // The reader's thread.
  void Take(const msg::MotionCommand& in, std::int64_t taken_ns) {
    MotionCommand c;
    const bus::ConvertError bad = bus::FromMessage(in, c);
    if (!bus::Ok(bad)) {
      // Logged at most once a second: a broken driver sends 20 a second.
      const std::uint64_t n = rejected_.fetch_add(1) + 1;
      if (taken_ns - last_reject_log_ns_ >= 1'000'000'000) {
        last_reject_log_ns_ = taken_ns;
        bus::Log(bus::LogLevel::kWarn, "motion command %llu rejected: %s (%llu rejected so far)",
                 static_cast<unsigned long long>(in.sequence_number()), bad,
                 static_cast<unsigned long long>(n));
      }
      return;
    }
    if (!has_planner_) {
      if (ignored_.fetch_add(1) == 0) {
        bus::Log(bus::LogLevel::kWarn,
                 "motion command %llu ignored: the motion has no gait planner (stand or sway; "
                 "--motion crawl or trot walks); further ones are ignored silently",
                 static_cast<unsigned long long>(in.sequence_number()));
      }
      return;
    }
    inbox_.Put(c, in.sequence_number(), taken_ns);
    if (!logged_any_ || Differs(c, logged_)) {
      logged_any_ = true;
      logged_ = c;
      bus::Log(bus::LogLevel::kInfo,
               "motion command %llu: %s, forward %.3f m/s, lateral %.3f m/s, yaw rate %.3f "
               "rad/s, height %.3f m (%s)",
               static_cast<unsigned long long>(in.sequence_number()), ToString(c.gait),
               c.forward_speed, c.lateral_speed, c.yaw_rate, c.base_height, Counts().c_str());
    }
  }
  static bool Differs(const MotionCommand& a, const MotionCommand& b) {
    return a.gait != b.gait || a.forward_speed != b.forward_speed ||
           a.lateral_speed != b.lateral_speed || a.yaw_rate != b.yaw_rate ||
           a.base_height != b.base_height || a.roll != b.roll || a.pitch != b.pitch;
  }

  const bool has_planner_;
  bus::MotionCommandInbox inbox_;
  bus::Reader<msg::MotionCommand> reader_;
  MotionCommand command_;  // the tick's thread
  // The reader's thread:
  std::atomic<std::uint64_t> rejected_{0}, ignored_{0};
  std::int64_t last_reject_log_ns_ = std::numeric_limits<std::int64_t>::min() / 2;
  bool logged_any_ = false;
  MotionCommand logged_;
};

int Run(const bus::NodeOptions& opt, const EstimatorOptions& eo, bus::Signals& signals) {
  config::RobotSetup robot = LoadRobot(eo);
  const model::Model& model = robot.model;
  // What the import changed (point masses, repaired inertias) and the
  // posture's notes, as stance-sim and stance-stand report them.
  for (const std::string& w : model.description().warnings) bus::Log(bus::LogLevel::kWarn, "%s", w.c_str());
  for (const std::string& w : robot.warnings) bus::Log(bus::LogLevel::kWarn, "%s", w.c_str());
  const estimator::EstimatorParameters params = robot.estimator_parameters();
  const std::string name = bus::InstanceName(opt, "estimator");
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/" + name;
  bus::Bus dds(bo);
  bus::StageReporter report(dds, bus::Stage::kEstimator, opt);
  auto& n = report.counters();
  bus::Writer<msg::ContactProblem> out = dds.MakeWriter<msg::ContactProblem>(
      bus::TopicOf<msg::ContactProblem>::kDefaultTopic, opt.strength);
  bus::Republisher<msg::ContactProblem> again(
      dds, out, bus::TopicOf<msg::ContactProblem>::kDefaultTopic, bus::Stage::kEstimator, opt);
  CommandInput commands(dds, robot.motion.planner() != nullptr, eo.command_timeout);

  estimator::Workspace workspace(model);
  estimator::MotionSample sample = robot.motion.MakeSample();
  RobotState state = model.MakeRobotState();
  contact::ContactProblem problem;
  msg::ContactProblem message;
  bus::TickGate ticks;

  auto on_state = [&](const msg::RobotState& in, std::int64_t taken_ns) {
    n.inputs.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t tick = in.header().tick();
    // The simulator repeats tick 0 until the chain answers: a repeat is
    // estimated again; an older tick, or one far ahead, is dropped.
    if (!bus::AdmitTick(ticks, tick, n, "robot_state")) return;
    n.last_tick.store(tick, std::memory_order_relaxed);
    message.header(in.header());
    bus::StampReceived(message.header(), bus::Stage::kEstimator, taken_ns,
                       static_cast<std::uint32_t>(opt.strength));
    bus::ConvertError bad = bus::FromMessage(in, model.nq(), state);
    const bool usable = bus::Ok(bad);
    if (!usable) {
      report.Rejected(bad, tick);  // the input's fault: counted by reason
    } else {
      commands.Apply(robot.motion);
      robot.motion.Next(state, workspace.feet(), sample);
      const estimator::EstimateStatus status =
          estimator::Estimate(model, params, state, sample, workspace, problem);
      if (status != estimator::EstimateStatus::kOk) bad = estimator::ToString(status);
    }
    if (bus::Ok(bad)) bad = bus::ToMessage(problem, workspace.active(), message);
    if (!bus::Ok(bad)) {
      // Reported downstream (status 1): Phase I answers bad input, actuation goes safe.
      message.status(static_cast<std::uint32_t>(estimator::EstimateStatus::kBadState));
      if (usable) {  // our own failure (the estimate or the message)
        n.failures.fetch_add(1, std::memory_order_relaxed);
        bus::Log(bus::LogLevel::kWarn, "tick %llu: no contact problem: %s",
                 static_cast<unsigned long long>(tick), bad);
      }
    } else {
      message.status(static_cast<std::uint32_t>(estimator::EstimateStatus::kOk));
      message.contact_set_changed(workspace.contact_set_changed() ? 1u : 0u);
      if (workspace.contact_set_changed()) {
        bus::Log(bus::LogLevel::kInfo, "tick %llu: %zu feet in contact",
                 static_cast<unsigned long long>(tick), workspace.active().size());
      }
    }
    const std::int64_t sent = bus::StampPublished(message.header(), bus::Stage::kEstimator);
    if (out.Write(message)) n.outputs.fetch_add(1, std::memory_order_relaxed);
    again.Sent(message);
    report.AddCompute(1e-3 * static_cast<double>(sent - taken_ns));
  };
  auto reader = bus::MakeStageInput<msg::RobotState>(
      dds, on_state, bus::TopicOf<msg::RobotState>::kDefaultTopic, bus::Stage::kSimulator, opt);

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
  const int code =
      bus::ServeStage(signals, dds, report, [&] { return out.downstream(); }, again);
  bus::Log(bus::LogLevel::kInfo, "motion %s", commands.Counts().c_str());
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
  opt.bus.identity = "estimator";  // --security: its certificate and permissions
  bus::AddNodeOptions(app, opt);
  bus::AddRepublishOption(app, opt);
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
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return bus::RunNode(app, argc, argv, opt, "estimator", [&] { return Run(opt, eo, signals); });
}
