// The estimator stage's tick (see estimator_node.hpp).
#include "stance/nodes/estimator_node.hpp"

#include "stance/bus/convert.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/motion_command_input.hpp"
#include "stance/bus/stage_input.hpp"
#include "stance/estimator/estimator.hpp"

namespace stance::nodes {

class EstimatorNode::Stage {
 public:
  Stage(bus::Bus& dds, const bus::NodeOptions& opt, config::RobotSetup& robot,
        double command_timeout_s)
      : robot_(robot),
        model_(robot.model),
        params_(robot.estimator_parameters()),
        report_(dds, bus::Stage::kEstimator, opt),
        out_(dds, report_, bus::TopicOf<msg::ContactProblem>::kDefaultTopic,
             bus::Stage::kEstimator, opt),
        commands_(dds, robot.motion.planner() != nullptr, command_timeout_s),
        workspace_(model_),
        sample_(robot.motion.MakeSample()),
        state_(model_.MakeRobotState()) {}

  bus::StageReporter& report() { return report_; }
  bus::StageOutput<msg::ContactProblem>& out() { return out_; }
  std::string MotionCounts() const { return commands_.Counts(); }

  /// The reader's thread.
  void OnState(const msg::RobotState& in, std::int64_t taken_ns) {
    if (!input_.Take(in.header(), taken_ns)) return;
    msg::ContactProblem& message = out_.Begin(in.header(), taken_ns);
    bus::ConvertError bad = bus::FromMessage(in, model_.nq(), state_);
    const bool usable = bus::Ok(bad);
    if (usable) {
      bad = Estimate();
    } else {
      report_.Rejected(bad, in.header().tick());  // the input's fault: counted by reason
    }
    if (bus::Ok(bad)) bad = bus::ToMessage(problem_, workspace_.active(), message);
    if (bus::Ok(bad)) {
      Fill(message, in.header().tick());
    } else {
      // Reported downstream (status 1): Phase I answers bad input, actuation goes safe.
      message.status(static_cast<std::uint32_t>(estimator::EstimateStatus::kBadState));
      if (usable) {  // our own failure (the estimate or the message)
        report_.counters().failures.fetch_add(1, std::memory_order_relaxed);
        bus::Log(bus::LogLevel::kWarn, "tick %llu: no contact problem: %s",
                 static_cast<unsigned long long>(in.header().tick()), bad);
      }
    }
    out_.Publish();
  }

 private:
  // The tick's motion sample and contact problem from state_; null when solved.
  bus::ConvertError Estimate() {
    if (const MotionCommand* c = commands_.Take()) robot_.motion.SetCommand(*c);
    robot_.motion.Next(state_, workspace_.feet(), sample_);
    const estimator::EstimateStatus status =
        estimator::Estimate(model_, params_, state_, sample_, workspace_, problem_);
    return status == estimator::EstimateStatus::kOk ? nullptr : estimator::ToString(status);
  }
  void Fill(msg::ContactProblem& message, std::uint64_t tick) {
    message.status(static_cast<std::uint32_t>(estimator::EstimateStatus::kOk));
    message.contact_set_changed(workspace_.contact_set_changed() ? 1u : 0u);
    if (workspace_.contact_set_changed()) {
      bus::Log(bus::LogLevel::kInfo, "tick %llu: %zu feet in contact",
               static_cast<unsigned long long>(tick), workspace_.active().size());
    }
  }

  config::RobotSetup& robot_;
  const model::Model& model_;
  const estimator::EstimatorParameters params_;
  bus::StageReporter report_;
  bus::StageOutput<msg::ContactProblem> out_;
  // The simulator repeats tick 0 until the chain answers: a repeat is
  // estimated again; an older tick, or one far ahead, is dropped.
  bus::StageInput input_{report_.counters(), "robot_state"};
  bus::MotionCommandInput commands_;
  estimator::Workspace workspace_;
  estimator::MotionSample sample_;
  RobotState state_;
  contact::ContactProblem problem_;
};

EstimatorNode::EstimatorNode(bus::Bus& dds, const bus::NodeOptions& options,
                             config::RobotSetup& robot, double command_timeout_s)
    : dds_(dds),
      stage_(std::make_unique<Stage>(dds, options, robot, command_timeout_s)),
      states_(bus::MakeStageInput<msg::RobotState>(
          dds, [this](const msg::RobotState& m, std::int64_t t) { stage_->OnState(m, t); },
          bus::TopicOf<msg::RobotState>::kDefaultTopic, bus::Stage::kSimulator, options)) {}

EstimatorNode::~EstimatorNode() { Stop(); }

bus::StageReporter& EstimatorNode::report() { return stage_->report(); }
bus::StageOutput<msg::ContactProblem>& EstimatorNode::out() { return stage_->out(); }
void EstimatorNode::Stop() { dds_.Stop(); }
std::string EstimatorNode::MotionCounts() const { return stage_->MotionCounts(); }

}  // namespace stance::nodes
