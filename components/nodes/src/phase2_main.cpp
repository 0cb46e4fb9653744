// stance-phase2: the Phase II stage. ContactProblem + Phase I's
// ContactSolution of the same tick in, the smoothed ContactSolution out.
//
// The two inputs travel on different topics and may arrive in either order
// (and on different Fast DDS threads). They are paired by tick number: a
// problem waits for its Phase I solution and vice versa; an input of an
// older tick than the newest taken on either topic (or one far ahead of it,
// bus::TickGate) is stale and dropped; a held input overtaken by a newer tick
// on the other topic could not be paired (mismatched).
// Both are counted and reported, never mixed.
#include <mutex>

#include "stance/bus/convert.hpp"
#include "stance/bus/node.hpp"
#include "stance/contact/phase2.hpp"

namespace {

using namespace stance;

class Phase2Stage {
 public:
  Phase2Stage(bus::Bus& dds, const bus::NodeOptions& opt, const contact::Phase2Parameters& params)
      : opt_(opt),
        params_(params),
        report_(dds, bus::Stage::kPhase2, opt),
        out_(dds.MakeWriter<msg::ContactSolution>(bus::kPhase2Topic, opt.strength)),
        again_(dds, out_, bus::kPhase2Topic, bus::Stage::kPhase2, opt),
        workspace_(msg::MAX_DOF, msg::MAX_CONTACTS) {}

  bus::StageReporter& report() { return report_; }
  int matched() const { return out_.downstream(); }
  bus::Republisher<msg::ContactSolution>& again() { return again_; }

  void OnProblem(const msg::ContactProblem& in, std::int64_t taken_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t tick = in.header().tick();
    if (!Admit(in.header(), taken_ns, have_problem_, problem_tick_, problem_repeats_)) return;
    have_problem_ = false;
    problem_status_ = in.status() == 0 ? bus::FromMessage(in, problem_) : "estimator reported a bad state";
    reset_warm_start_ = reset_warm_start_ || in.contact_set_changed() != 0;
    problem_tick_ = tick;
    problem_taken_ns_ = taken_ns;
    have_problem_ = true;
    Pair(tick, have_phase1_, phase1_tick_);
  }

  void OnPhase1(const msg::ContactSolution& in, std::int64_t taken_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t tick = in.header().tick();
    if (!Admit(in.header(), taken_ns, have_phase1_, phase1_tick_, phase1_repeats_)) return;
    phase1_header_ = in.header();
    phase1_status_ = bus::FromMessage(in, phase1_);
    phase1_tick_ = tick;
    phase1_taken_ns_ = taken_ns;
    have_phase1_ = true;
    Pair(tick, have_problem_, problem_tick_);
  }

 private:
  // An input of either kind (mutex held): counted; false (dropped) when older
  // than the newest tick taken on either side, or far ahead of it (TickGate),
  // or a re-send of the last input taken on its side (repeat). One of another tick held on the same side is replaced
  // by it (mismatched). An input from another upstream instance than the
  // last one is logged (LogInputSwitch).
  bool Admit(const msg::TickHeader& header, std::int64_t taken_ns, bool have_same_side,
             std::uint64_t same_side_tick, bus::RepeatFilter& repeats) {
    const std::uint64_t tick = header.tick();
    auto& n = report_.counters();
    n.inputs.fetch_add(1, std::memory_order_relaxed);
    if (!bus::AdmitTick(ticks_, tick, n, "phase2 inputs")) return false;
    if (repeats.IsRepeat(header)) {
      n.repeats.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    bus::LogInputSwitch(repeats, header, taken_ns);
    if (have_same_side && same_side_tick != tick) n.mismatched.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  // One side now holds `tick` (mutex held): solve when the other side holds
  // the same tick; an older input held on the other side was overtaken and
  // will never be paired (mismatched, dropped).
  void Pair(std::uint64_t tick, bool& have_other, std::uint64_t other_tick) {
    if (!have_other) return;
    if (other_tick == tick) {
      Solve();
    } else if (other_tick < tick) {
      report_.counters().mismatched.fetch_add(1, std::memory_order_relaxed);
      have_other = false;
    }
  }

  // Both inputs of one tick are here (mutex held).
  void Solve() {
    auto& n = report_.counters();
    const std::uint64_t tick = phase1_tick_;
    // The latest of the two arrivals is when this stage could start.
    const std::int64_t taken = std::max(problem_taken_ns_, phase1_taken_ns_);
    solution_.header(phase1_header_);
    bus::StampReceived(solution_.header(), bus::Stage::kPhase2, taken,
                       static_cast<std::uint32_t>(opt_.strength));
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
    bus::ToMessage(result_, solution_);
    const std::int64_t sent = bus::StampPublished(solution_.header(), bus::Stage::kPhase2);
    if (out_.Write(solution_)) n.outputs.fetch_add(1, std::memory_order_relaxed);
    again_.Sent(solution_);
    report_.AddCompute(1e-3 * static_cast<double>(sent - taken));
    n.last_tick.store(tick, std::memory_order_relaxed);
    have_problem_ = have_phase1_ = false;
  }

  bus::NodeOptions opt_;
  contact::Phase2Parameters params_;
  bus::StageReporter report_;
  bus::Writer<msg::ContactSolution> out_;
  bus::Republisher<msg::ContactSolution> again_;
  bus::RepeatFilter problem_repeats_{bus::Stage::kEstimator};
  bus::RepeatFilter phase1_repeats_{bus::Stage::kPhase1};
  std::mutex mutex_;
  contact::Phase2Workspace workspace_;
  contact::ContactProblem problem_;
  contact::Phase1Result phase1_;
  contact::Phase2Result result_;
  msg::TickHeader phase1_header_;
  msg::ContactSolution solution_;
  bus::ConvertError problem_status_ = nullptr, phase1_status_ = nullptr;
  bool have_problem_ = false, have_phase1_ = false, reset_warm_start_ = true;
  std::uint64_t problem_tick_ = 0, phase1_tick_ = 0;
  bus::TickGate ticks_;  // both inputs: one tick sequence
  std::int64_t problem_taken_ns_ = 0, phase1_taken_ns_ = 0;
};

int Run(const bus::NodeOptions& opt, const contact::Phase2Parameters& params,
        bus::Signals& signals) {
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/" + bus::InstanceName(opt, "phase2");
  bus::Bus dds(bo);
  Phase2Stage stage(dds, opt, params);
  auto problems = bus::MakeStageInput<msg::ContactProblem>(
      dds, [&](const msg::ContactProblem& m, std::int64_t t) { stage.OnProblem(m, t); },
      bus::TopicOf<msg::ContactProblem>::kDefaultTopic, bus::Stage::kEstimator, opt);
  auto solutions = bus::MakeStageInput<msg::ContactSolution>(
      dds, [&](const msg::ContactSolution& m, std::int64_t t) { stage.OnPhase1(m, t); },
      bus::kPhase1Topic, bus::Stage::kPhase1, opt);
  bus::Log(bus::LogLevel::kInfo, "ready on domain %d (%s), strength %d, method %s", opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength, contact::ToString(params.method));
  return bus::ServeStage(signals, dds, stage.report(), [&] { return stage.matched(); },
                         stage.again());
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-phase2: Phase II of the contact solve (least-torque impulses in the nullspace of\n"
      "Phase I's objective). Subscribes stance/contact_problem and stance/phase1_solution,\n"
      "publishes stance/phase2_solution."};
  bus::NodeOptions opt;
  opt.bus.identity = "phase2";  // --security: its certificate and permissions
  bus::AddNodeOptions(app, opt);
  bus::AddRepublishOption(app, opt);
  contact::Phase2Parameters params;
  app.add_option("--method", params.method,
                 "newton (semismooth Newton on the generator form's dual, O(n) per iteration) or "
                 "lemke (Lemke on the design note's 6n-row LCP); the same least torques up to the "
                 "tie-break")
      ->transform(CLI::CheckedTransformer(contact::Phase2MethodNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase2Method::kNewton));
  app.add_option("--regularization", params.regularization,
                 "Tie-break weight relative to ||Y||_F^2 (newton) or ||R_q/h||_F^2 (lemke)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("!--no-warm-start", params.warm_start, "Solve every tick from scratch");
  return bus::RunNode(app, argc, argv, opt, "phase2", [&] { return Run(opt, params, signals); });
}
