// stance-estimator: dynamics estimation. RobotState in, ContactProblem out.
//
// Knows the robot (URDF → Simbody model, from the robot config) and the
// desired motion; turns each state into the self-contained contact problem
// that Phase I and Phase II solve (docs/estimator.md).
#include <cstdio>

#include "stance/bus/convert.hpp"
#include "stance/bus/node.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/model/model.hpp"
#include "stance/stand/robot_setup.hpp"

namespace {

using namespace stance;

struct EstimatorOptions {
  std::string robot;
  std::string motion;  // empty: the config's
};

stand::RobotSetup LoadRobot(const EstimatorOptions& eo) {
  try {
    stand::StandConfig config = stand::LoadStandConfigFile(eo.robot);
    if (eo.motion == "stand") config.motion = stand::MotionType::kStand;
    if (eo.motion == "sway") config.motion = stand::MotionType::kSway;
    return stand::RobotSetup(config);
  } catch (const std::exception& e) {  // ConfigError, ModelError: the message names the file
    throw bus::InputError(e.what());
  }
}

int Run(const bus::NodeOptions& opt, const EstimatorOptions& eo, bus::Signals& signals) {
  stand::RobotSetup robot = LoadRobot(eo);
  const model::Model& model = robot.model;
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

  estimator::Workspace workspace(model);
  estimator::MotionSample sample = robot.motion.MakeSample();
  model::RobotState state = model.MakeRobotState();
  contact::ContactProblem problem;
  msg::ContactProblem message;
  std::uint64_t last_tick = 0;
  bool any = false;

  auto reader = dds.MakeReader<msg::RobotState>([&](const msg::RobotState& in,
                                                    std::int64_t taken_ns) {
    n.inputs.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t tick = in.header().tick();
    // The simulator repeats tick 0 until the chain answers: a repeat is
    // estimated again; an older tick is dropped.
    if (any && tick < last_tick) {
      n.stale.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    any = true;
    last_tick = tick;
    n.last_tick.store(tick, std::memory_order_relaxed);
    message.header(in.header());
    bus::StampReceived(message.header(), bus::Stage::kEstimator, taken_ns,
                       static_cast<std::uint32_t>(opt.strength));
    bus::ConvertError bad = bus::FromMessage(in, model.nq(), state);
    estimator::EstimateStatus status = estimator::EstimateStatus::kBadState;
    if (bus::Ok(bad)) {
      robot.motion.Next(state, workspace.feet(), sample);
      status = estimator::Estimate(model, params, state, sample, workspace, problem);
      if (status != estimator::EstimateStatus::kOk) bad = estimator::ToString(status);
    }
    if (bus::Ok(bad)) bad = bus::ToMessage(problem, workspace.active(), message);
    if (!bus::Ok(bad)) {
      // Reported downstream (status 1): Phase I answers bad input, actuation goes safe.
      message.status(static_cast<std::uint32_t>(estimator::EstimateStatus::kBadState));
      n.failures.fetch_add(1, std::memory_order_relaxed);
      bus::Log(bus::LogLevel::kWarn, "tick %llu: no contact problem: %s",
               static_cast<unsigned long long>(tick), bad);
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
  });

  bus::Log(bus::LogLevel::kInfo, "ready: %s (%lld joints, %lld feet), motion %s, domain %d (%s)",
           model.name().c_str(), static_cast<long long>(model.nq()),
           static_cast<long long>(model.num_feet()), stand::ToString(robot.config.motion),
           opt.bus.domain, opt.bus.transport.c_str());
  return bus::ServeStage(signals, dds, report, [&] { return out.downstream(); }, again);
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-estimator: dynamics estimation (M, f, contact Jacobians, q̈_des).\n"
      "Subscribes stance/robot_state, publishes stance/contact_problem."};
  bus::NodeOptions opt;
  bus::AddNodeOptions(app, opt);
  bus::AddRepublishOption(app, opt);
  EstimatorOptions eo;
  eo.robot = stand::DefaultConfigPath();
  app.add_option("--robot", eo.robot, "Robot config (docs/stand-config.md)")->capture_default_str();
  app.add_option("--motion", eo.motion, "Desired motion, overriding the config's")
      ->check(CLI::IsMember({"stand", "sway"}));
  return bus::RunNode(app, argc, argv, opt, "estimator", [&] { return Run(opt, eo, signals); });
}
