// The Phase I stage's solve (see phase1_node.hpp).
#include "stance/nodes/phase1_node.hpp"

#include <string>
#include <utility>

#include "stance/bus/convert.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/stage_input.hpp"

namespace stance::nodes {

namespace {

/// What a solve's result says, logged and counted: the dense form after a
/// factored failure; a bad input (rejected, by reason); a failure.
void Check(const contact::ContactProblem& problem, const contact::Phase1Parameters& params,
           const contact::Phase1Result& result, std::uint64_t tick, bus::StageReporter& report) {
  if (result.lcp_form != params.lcp_form) {
    bus::Log(bus::LogLevel::kInfo, "tick %llu: factored LCP %s, solved in the dense form",
             static_cast<unsigned long long>(tick), lcp::ToString(result.factored_failure));
  }
  if (result.status == contact::PhaseStatus::kBadInput) {
    // Well-formed bytes, impossible problem (M not symmetric, μ < 0, ...).
    const std::string why = contact::Validate(problem);
    report.Rejected(why.empty() ? "problem: beyond the workspace's sizes" : why.c_str(), tick);
  } else if (result.status != contact::PhaseStatus::kSolved) {
    report.counters().failures.fetch_add(1, std::memory_order_relaxed);
    bus::Log(bus::LogLevel::kWarn, "tick %llu: Phase I %s (LCP %s, %d pivots)",
             static_cast<unsigned long long>(tick), contact::ToString(result.status),
             lcp::ToString(result.lcp.status), result.lcp.pivots);
  }
}

}  // namespace

class Phase1Node::Stage {
 public:
  Stage(bus::Bus& dds, const bus::NodeOptions& opt, const contact::Phase1Parameters& params,
        Solver solver)
      : params_(params),
        solver_(std::move(solver)),
        report_(dds, bus::Stage::kPhase1, opt),
        out_(dds, report_, bus::kPhase1Topic, bus::Stage::kPhase1, opt),
        workspace_(msg::MAX_DOF, msg::MAX_CONTACTS) {}

  bus::StageReporter& report() { return report_; }
  bus::StageOutput<msg::ContactSolution>& out() { return out_; }

  /// The reader's thread.
  void OnProblem(const msg::ContactProblem& in, std::int64_t taken_ns) {
    // Stale, far ahead, or a re-send of the problem just solved: dropped.
    if (!input_.Take(in.header(), taken_ns)) return;
    const std::uint64_t tick = in.header().tick();
    msg::ContactSolution& solution = out_.Begin(in.header(), taken_ns);
    const bus::ConvertError bad =
        in.status() == 0 ? bus::FromMessage(in, problem_) : "estimator reported a bad state";
    if (!bus::Ok(bad)) {
      result_.status = contact::PhaseStatus::kBadInput;
      result_.z.setZero(0);
      result_.x.setZero(0);
      report_.Rejected(bad, tick);
    } else {
      if (solver_) {
        solver_(problem_, params_, result_);
      } else {
        if (in.contact_set_changed() != 0) workspace_.ResetWarmStart();
        contact::Phase1Solver::Solve(problem_, params_, workspace_, result_);
      }
      Check(problem_, params_, result_, tick, report_);
    }
    bus::ToMessage(result_, solution);
    out_.Publish();
  }

 private:
  const contact::Phase1Parameters params_;
  const Solver solver_;
  bus::StageReporter report_;
  bus::StageOutput<msg::ContactSolution> out_;
  bus::StageInput input_{report_.counters(), "contact_problem", bus::Stage::kEstimator};
  contact::Phase1Workspace workspace_;
  contact::ContactProblem problem_;
  contact::Phase1Result result_;
};

Phase1Node::Phase1Node(bus::Bus& dds, const bus::NodeOptions& options,
                       const contact::Phase1Parameters& params, Solver solver)
    : dds_(dds),
      stage_(std::make_unique<Stage>(dds, options, params, std::move(solver))),
      problems_(bus::MakeStageInput<msg::ContactProblem>(
          dds, [this](const msg::ContactProblem& m, std::int64_t t) { stage_->OnProblem(m, t); },
          bus::TopicOf<msg::ContactProblem>::kDefaultTopic, bus::Stage::kEstimator, options)) {}

Phase1Node::~Phase1Node() { Stop(); }

bus::StageReporter& Phase1Node::report() { return stage_->report(); }
bus::StageOutput<msg::ContactSolution>& Phase1Node::out() { return stage_->out(); }
void Phase1Node::Stop() { dds_.Stop(); }

}  // namespace stance::nodes
