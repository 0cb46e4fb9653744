// stance-controller: several controller stages in one process (composition,
// as ROS 2's component containers). Each stage keeps its own DDS participant,
// readers and writers on the same typed topics, so stance-spy, recordings,
// ownership failover and a stronger instance started elsewhere work as with
// one process per stage; what changes is the hand-off: a stage's output
// reaches the stages beside it in-process, as a call on the writer's thread
// (bus/handoff.hpp), and is then written to DDS for everyone else; with
// --handoff dds Fast DDS delivers it (between participants of one process,
// without the shared-memory transport, but serialized). Each stage is served on a thread of its own (bus::ServeStage); SIGINT or
// SIGTERM stops them all.
#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "stance/actuation/actuation.hpp"
#include "stance/bus/handoff.hpp"
#include "stance/bus/node.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/core/cli_checks.hpp"
#include "stance/nodes/actuation_node.hpp"
#include "stance/nodes/estimator_node.hpp"
#include "stance/nodes/phase1_node.hpp"
#include "stance/nodes/phase2_node.hpp"

namespace {

using namespace stance;

const std::vector<std::string> kStages = {"estimator", "phase1", "phase2", "actuation"};

enum class HandoffKind { kInProcess, kDds };

struct ControllerOptions {
  std::vector<std::string> stages = kStages;
  HandoffKind handoff = HandoffKind::kInProcess;
  std::string robot;
  std::string motion;  // empty: the config's
  double command_timeout = 0.5;
  contact::Phase1Parameters phase1;
  contact::Phase2Parameters phase2;
  nodes::ActuationTiming timing;
  actuation::ActuationParameters actuation;  // safe-mode gains; the rest the robot's
};

bool Has(const ControllerOptions& c, const char* stage) {
  return std::find(c.stages.begin(), c.stages.end(), stage) != c.stages.end();
}

/// One stage's participant options: its own name ("stance/<stage>#<strength>"
/// unless --name), and with DDS Security the stage's own identity.
bus::NodeOptions StageOptions(const bus::NodeOptions& opt, const std::string& stage) {
  bus::NodeOptions o = opt;
  if (!opt.name.empty()) o.name = opt.name + "/" + stage;
  o.bus.identity = stage;
  return o;
}

/// The stages asked for, each on its participant; served by Serve().
class Composition {
 public:
  Composition(const bus::NodeOptions& opt, const ControllerOptions& c) {
    const bool robot = Has(c, "estimator") || Has(c, "actuation");
    if (robot) {
      config::StandConfig config =
          bus::AsInput([&] { return config::LoadStandConfigFile(c.robot); });
      if (!c.motion.empty()) config::SetMotionType(config::MotionTypeNames().at(c.motion), config);
      setup_.emplace(bus::AsInput([&] { return config::RobotSetup(config); }));
      if (setup_->model.nq() > static_cast<Index>(msg::MAX_JOINTS)) {
        throw bus::InputError(c.robot + ": the robot has more joints than a JointCommand holds");
      }
    }
    bus::NodeOptions with = opt;
    if (c.handoff == HandoffKind::kInProcess) with.handoff = std::make_shared<bus::Handoff>();
    // From the last stage to the first: an output links to the inputs made
    // before it (bus::Handoff), and is made before its own stage's inputs,
    // so it is linked before it can write its first sample.
    for (auto it = kStages.rbegin(); it != kStages.rend(); ++it) {
      const std::string& stage = *it;
      if (!Has(c, stage.c_str())) continue;
      const bus::NodeOptions o = StageOptions(with, stage);
      auto dds = std::make_unique<bus::Bus>(bus::ParticipantOptions(o, stage.c_str()));
      Served s;
      if (stage == "estimator") {
        Plain(s, *dds, std::make_shared<nodes::EstimatorNode>(*dds, o, *setup_, c.command_timeout));
      } else if (stage == "phase1") {
        Plain(s, *dds, std::make_shared<nodes::Phase1Node>(*dds, o, c.phase1));
      } else if (stage == "phase2") {
        Plain(s, *dds, std::make_shared<nodes::Phase2Node>(*dds, o, c.phase2));
      } else {
        actuation::ActuationParameters p = c.actuation;
        p.effort_limit = setup_->model.effort_limits();
        p.posture = setup_->nominal.q;
        auto node = std::make_shared<nodes::ActuationNode>(
            *dds, o, c.timing,
            bus::AsInput([&] { return actuation::Actuation(p); }, c.robot + ": "));
        s.serve = [node, d = dds.get()](bus::Signals& signals) {
          return bus::ServeStage(signals, *d, node->report(), node->out(), [node] { node->Stop(); },
                                 [node] { return node->Detail(); });
        };
        s.node = node;
      }
      s.dds = std::move(dds);
      served_.insert(served_.begin(), std::move(s));  // kept in the chain's order
    }
  }

  /// Every stage on a thread of its own until SIGINT/SIGTERM; the worst exit code.
  int Serve(bus::Signals& signals) {
    std::vector<int> codes(served_.size(), 0);
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < served_.size(); ++i) {
      threads.emplace_back([&, i] { codes[i] = bus::RunGuarded([&] { return served_[i].serve(signals); }); });
    }
    for (auto& t : threads) t.join();
    return *std::max_element(codes.begin(), codes.end());
  }

 private:
  // Members go in reverse order: serve's copy of the node and the node before
  // the participant its callbacks use.
  struct Served {
    std::unique_ptr<bus::Bus> dds;
    std::shared_ptr<void> node;
    std::function<int(bus::Signals&)> serve;
  };

  // A stage whose serving needs nothing beyond its report and output.
  template <class Node>
  static void Plain(Served& s, bus::Bus& dds, std::shared_ptr<Node> node) {
    s.serve = [node, d = &dds](bus::Signals& signals) {
      return bus::ServeStage(signals, *d, node->report(), node->out());
    };
    s.node = std::move(node);
  }
  std::optional<config::RobotSetup> setup_;
  std::vector<Served> served_;
};

int Run(const bus::NodeOptions& opt, const ControllerOptions& c, bus::Signals& signals) {
  Composition composition(opt, c);
  std::string stages;
  for (const std::string& s : c.stages) stages += (stages.empty() ? "" : ", ") + s;
  bus::Log(bus::LogLevel::kInfo,
           "ready: %s in one process, domain %d (%s), strength %d, hand-off %s", stages.c_str(),
           opt.bus.domain, opt.bus.transport.c_str(), opt.strength,
           c.handoff == HandoffKind::kInProcess ? "in-process" : "dds");
  return composition.Serve(signals);
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-controller: controller stages in one process (composition), each on its own DDS\n"
      "participant and the usual topics, so observing, recording and failover work as for one\n"
      "process per stage (docs/launch.md, \"Composition\")."};
  bus::NodeOptions opt;
  bus::AddStageOptions(app, opt, "controller");
  ControllerOptions c;
  c.robot = config::DefaultConfigPath();
  app.add_option("--stages", c.stages, "The stages to run here, comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember(kStages))
      ->default_str("estimator,phase1,phase2,actuation");
  app.add_option("--handoff", c.handoff,
                 "How a stage's output reaches the stages beside it: in-process (a call on the "
                 "writer's thread, then written to DDS for the rest) or dds (Fast DDS delivers it)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, HandoffKind>{{"in-process", HandoffKind::kInProcess},
                                             {"dds", HandoffKind::kDds}}))
      ->default_str("in-process");
  app.add_option("--robot", c.robot, "Robot config (the estimator's and actuation's)")
      ->capture_default_str();
  app.add_option("--motion", c.motion, "The estimator's motion, overriding the config's")
      ->check(CLI::IsMember(config::MotionTypeNames()));
  app.add_option("--command-timeout", c.command_timeout,
                 "The estimator's: stop a walk after this long without stance/motion_command [s]; 0: never")
      ->check(stance::cli::NonNegative())
      ->capture_default_str();
  app.add_option("--objective", c.phase1.objective, "Phase I's objective: tracking or paper")
      ->transform(CLI::CheckedTransformer(contact::Phase1ObjectiveNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase1Objective::kTracking));
  app.add_option("--method", c.phase2.method, "Phase II's method: newton or lemke")
      ->transform(CLI::CheckedTransformer(contact::Phase2MethodNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase2Method::kNewton));
  app.add_option("--phase2-wait-ms", c.timing.phase2_wait_ms,
                 "Actuation: after Phase I's solution, wait this long for Phase II's (default by timing)")
      ->check(stance::cli::NonNegative());
  app.add_option("--deadline-ms", c.timing.deadline_ms,
                 "Actuation: safe mode when no usable solution came this long after the state "
                 "(default by timing)")
      ->check(stance::cli::NonNegative());
  app.add_option("--safe-feedforward", c.actuation.safe_feedforward,
                 "Actuation: safe mode adds the torques of the last command from a solution to "
                 "its PD (false: the PD toward the posture alone)")
      ->capture_default_str();
  return bus::RunNode(app, argc, argv, opt, "controller", [&] { return Run(opt, c, signals); });
}
