// The Phase II stage's pairing and solve (see phase2_node.hpp).
#include "stance/nodes/phase2_node.hpp"

#include <cstddef>
#include <mutex>

#include "stance/bus/convert.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/stage_input.hpp"
#include "stance/bus/tick_join.hpp"

namespace stance::nodes {

namespace {
// Slots of the join: both lead (either may come first).
constexpr std::size_t kProblem = 0, kPhase1 = 1;
}  // namespace

class Phase2Node::Stage {
 public:
  Stage(bus::Bus& dds, const bus::NodeOptions& opt, const contact::Phase2Parameters& params)
      : params_(params),
        report_(dds, bus::Stage::kPhase2, opt),
        out_(dds, report_, bus::kPhase2Topic, bus::Stage::kPhase2, opt),
        workspace_(msg::MAX_DOF, msg::MAX_CONTACTS) {}

  bus::StageReporter& report() { return report_; }
  bus::StageOutput<msg::ContactSolution>& out() { return out_; }

  void OnProblem(const msg::ContactProblem& in, std::int64_t taken_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!problems_.Take(join_, kProblem, in.header(), taken_ns)) return;
    problem_status_ =
        in.status() == 0 ? bus::FromMessage(in, problem_) : "estimator reported a bad state";
    reset_warm_start_ = reset_warm_start_ || in.contact_set_changed() != 0;
    Put(kProblem, in.header().tick(), taken_ns);
  }

  void OnPhase1(const msg::ContactSolution& in, std::int64_t taken_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!solutions_.Take(join_, kPhase1, in.header(), taken_ns)) return;
    phase1_header_ = in.header();
    phase1_status_ = bus::FromMessage(in, phase1_);
    Put(kPhase1, in.header().tick(), taken_ns);
  }

 private:
  // One side now holds `tick` (mutex held): an input it replaced, or one of
  // an older tick it overtook on the other side, is mismatched; both sides
  // holding the tick are solved.
  void Put(std::size_t slot, std::uint64_t tick, std::int64_t taken_ns) {
    const int unpaired = join_.Put(slot, tick, taken_ns).count();
    if (unpaired > 0) report_.counters().mismatched.fetch_add(unpaired, std::memory_order_relaxed);
    if (join_.Complete()) Solve();
  }

  // Both inputs of one tick are here (mutex held).
  void Solve() {
    auto& n = report_.counters();
    const std::uint64_t tick = join_.tick();
    // The latest of the two arrivals is when this stage could start.
    msg::ContactSolution& solution = out_.Begin(phase1_header_, join_.LatestTaken());
    if (!bus::Ok(problem_status_) || !bus::Ok(phase1_status_)) {
      result_.status = contact::PhaseStatus::kBadInput;
      result_.failure = contact::PhaseStatus::kBadInput;
      result_.z.setZero(0);
      result_.x.setZero(0);
      result_.lcp = lcp::LcpResult();
      report_.Rejected(bus::Ok(problem_status_) ? phase1_status_ : problem_status_, tick);
    } else {
      if (reset_warm_start_) workspace_.ResetWarmStart();
      reset_warm_start_ = false;
      contact::Phase2Solver::Solve(problem_, phase1_, params_, workspace_, result_);
      if (result_.status == contact::PhaseStatus::kFallback) {
        n.fallbacks.fetch_add(1, std::memory_order_relaxed);
        bus::Log(bus::LogLevel::kWarn, "tick %llu: Phase II fell back to Phase I (%s)",
                 static_cast<unsigned long long>(tick), contact::ToString(result_.failure));
      } else if (result_.status != contact::PhaseStatus::kSolved) {
        n.failures.fetch_add(1, std::memory_order_relaxed);
      }
    }
    bus::ToMessage(result_, solution);
    out_.Publish();
    join_.Consume();
  }

  contact::Phase2Parameters params_;
  bus::StageReporter report_;
  bus::StageOutput<msg::ContactSolution> out_;
  std::mutex mutex_;
  bus::TickJoin<2> join_;  // both inputs: one tick sequence
  bus::StageInput problems_{report_.counters(), "phase2 inputs", bus::Stage::kEstimator};
  bus::StageInput solutions_{report_.counters(), "phase2 inputs", bus::Stage::kPhase1};
  contact::Phase2Workspace workspace_;
  contact::ContactProblem problem_;
  contact::Phase1Result phase1_;
  contact::Phase2Result result_;
  msg::TickHeader phase1_header_;
  bus::ConvertError problem_status_ = nullptr, phase1_status_ = nullptr;
  bool reset_warm_start_ = true;
};

Phase2Node::Phase2Node(bus::Bus& dds, const bus::NodeOptions& options,
                       const contact::Phase2Parameters& params)
    : dds_(dds),
      stage_(std::make_unique<Stage>(dds, options, params)),
      problems_(bus::MakeStageInput<msg::ContactProblem>(
          dds, [this](const msg::ContactProblem& m, std::int64_t t) { stage_->OnProblem(m, t); },
          bus::TopicOf<msg::ContactProblem>::kDefaultTopic, bus::Stage::kEstimator, options)),
      solutions_(bus::MakeStageInput<msg::ContactSolution>(
          dds, [this](const msg::ContactSolution& m, std::int64_t t) { stage_->OnPhase1(m, t); },
          bus::kPhase1Topic, bus::Stage::kPhase1, options)) {}

Phase2Node::~Phase2Node() { Stop(); }

bus::StageReporter& Phase2Node::report() { return stage_->report(); }
bus::StageOutput<msg::ContactSolution>& Phase2Node::out() { return stage_->out(); }
void Phase2Node::Stop() { dds_.Stop(); }

}  // namespace stance::nodes
