// stance-phase2: the Phase II stage. ContactProblem + Phase I's
// ContactSolution of the same tick in, the smoothed ContactSolution out.
//
// The two inputs travel on different topics and may arrive in either order
// (and on different Fast DDS threads). They are paired by tick number: a
// problem waits for its Phase I solution and vice versa; an input of an
// older tick than the newest taken on either topic (or one far ahead of it,
// bus::TickGate) is stale and dropped; a held input replaced on its topic, or
// overtaken by a newer tick on the other, could not be paired (mismatched;
// bus::TickJoin). Both are counted and reported, never mixed.
#include <cstddef>
#include <mutex>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/convert.hpp"
#include "stance/bus/node.hpp"
#include "stance/contact/phase2.hpp"

namespace {

using namespace stance;

// Slots of the join: both lead (either may come first).
constexpr std::size_t kProblem = 0, kPhase1 = 1;

class Phase2Stage {
 public:
  Phase2Stage(bus::Bus& dds, const bus::NodeOptions& opt, const contact::Phase2Parameters& params)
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

int Run(const bus::NodeOptions& opt, const contact::Phase2Parameters& params,
        bus::Signals& signals) {
  bus::Bus dds(bus::ParticipantOptions(opt, "phase2"));
  Phase2Stage stage(dds, opt, params);
  auto problems = bus::MakeStageInput<msg::ContactProblem>(
      dds, [&](const msg::ContactProblem& m, std::int64_t t) { stage.OnProblem(m, t); },
      bus::TopicOf<msg::ContactProblem>::kDefaultTopic, bus::Stage::kEstimator, opt);
  auto solutions = bus::MakeStageInput<msg::ContactSolution>(
      dds, [&](const msg::ContactSolution& m, std::int64_t t) { stage.OnPhase1(m, t); },
      bus::kPhase1Topic, bus::Stage::kPhase1, opt);
  bus::Log(bus::LogLevel::kInfo, "ready on domain %d (%s), strength %d, method %s", opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength, contact::ToString(params.method));
  return bus::ServeStage(signals, dds, stage.report(), stage.out());
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-phase2: Phase II of the contact solve (least-torque impulses in the nullspace of\n"
      "Phase I's objective). Subscribes stance/contact_problem and stance/phase1_solution,\n"
      "publishes stance/phase2_solution."};
  bus::NodeOptions opt;
  bus::AddStageOptions(app, opt, "phase2");
  contact::Phase2Parameters params;
  app.add_option("--method", params.method,
                 "newton (semismooth Newton on the generator form's dual, O(n) per iteration) or "
                 "lemke (Lemke on the design note's 6n-row LCP); the same least torques up to the "
                 "tie-break")
      ->transform(CLI::CheckedTransformer(contact::Phase2MethodNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase2Method::kNewton));
  app.add_option("--regularization", params.regularization,
                 "Tie-break weight relative to ||Y||_F^2 (newton) or ||R_q/h||_F^2 (lemke)")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_flag("!--no-warm-start", params.warm_start, "Solve every tick from scratch");
  return bus::RunNode(app, argc, argv, opt, "phase2", [&] { return Run(opt, params, signals); });
}
