// The actuation stage's timing (see actuation_node.hpp): the tick's join of
// state and solutions, and the thread that sends each tick's command.
#include "stance/nodes/actuation_node.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <utility>

#include "stance/bus/convert.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/stage_input.hpp"
#include "stance/bus/tick_join.hpp"

namespace stance::nodes {

namespace {
// Slots of the join: the state leads (it sets the tick), the solutions follow it.
constexpr std::size_t kState = 0, kPhase1 = 1, kPhase2 = 2;
}  // namespace

class ActuationNode::Stage {
 public:
  Stage(bus::Bus& dds, const bus::NodeOptions& opt, const ActuationTiming& timing,
        actuation::Actuation actuation)
      : timing_(timing),
        nq_(actuation.nq()),
        actuation_(std::move(actuation)),
        report_(dds, bus::Stage::kActuation, opt),
        out_(dds, report_, bus::TopicOf<msg::JointCommand>::kDefaultTopic, bus::Stage::kActuation,
             opt) {
    command_.tau.setZero(nq_);
  }
  bus::StageReporter& report() { return report_; }
  bus::StageOutput<msg::JointCommand>& out() { return out_; }

  void OnState(const msg::RobotState& in, std::int64_t taken_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t tick = in.header().tick();
    // An older tick, or one far ahead (a stray sample), is dropped.
    if (!state_input_.Take(join_, kState, in.header(), taken_ns)) {
      RefusedByTick(in.header(), taken_ns);
      return;
    }
    refused_pending_ = false;  // a state of its own tick: timed as any
    if (join_.consumed() && tick == join_.tick()) {
      // The state again after its command went out: the simulator re-sends a
      // state only while it waits for its command (docs/topics.md), so that
      // did not arrive. Sent again; the simulator counts extra ones as duplicates.
      report_.counters().repeats.fetch_add(1, std::memory_order_relaxed);
      if (sent_without_solutions_) {
        // That command was safe mode for want of any solution of the tick: at
        // start-up the chain's readers match one by one, and the estimator may
        // have got only this re-send (integration.set_stands_lockstep: tick 0
        // in safe mode, 2026-12-23). Answered again as a state not answered
        // yet, with a fresh deadline, so the chain's solutions can still come;
        // at once when they came first (ReopenFollowers() in Send(): in the
        // composed controller on one CPU, the chain's answer to the re-send
        // reached actuation before the re-sent state did, every time, and the
        // set never started, 2026-12-24).
        join_.Put(kState, tick, taken_ns);
        state_header_ = in.header();
        if (!SendIfComplete()) wake_.notify_one();
        return;
      }
      if (++resent_ == 1 || resent_ % 1000 == 0) {
        bus::Log(bus::LogLevel::kWarn,
                 "tick %llu: the state came again, so its command did not arrive: re-sent "
                 "(%llu so far)",
                 static_cast<unsigned long long>(tick), static_cast<unsigned long long>(resent_));
      }
      out_.Resend();
      return;
    }
    // Before its command, the same state again is taken with a fresh deadline.
    const auto put = join_.Put(kState, tick, taken_ns);
    if (put.replaced && tick > put.replaced_tick) ++skipped_;  // moved on, unanswered
    state_header_ = in.header();
    const bool realtime = in.timing() == 1;
    wait_ms_ = timing_.phase2_wait_ms >= 0 ? timing_.phase2_wait_ms
                                       : (realtime ? kRealtimePhase2WaitMs : kLockstepPhase2WaitMs);
    deadline_ms_ = timing_.deadline_ms >= 0 ? timing_.deadline_ms
                                        : (realtime ? kRealtimeDeadlineMs : kLockstepDeadlineMs);
    const bus::ConvertError bad = bus::JointsFromMessage(in, nq_, q_, qd_);
    if (bus::Ok(bad)) {
      state_ok_ = true;
    } else {
      // Safe mode damps toward the posture from the last usable joint
      // angles, at rest (zero torque only when none ever came).
      for (Index j = 0; j < nq_; ++j) qd_[j] = 0.0;
      report_.Rejected(bad, tick);
    }
    report_.counters().last_tick.store(tick, std::memory_order_relaxed);
    if (!SendIfComplete()) wake_.notify_one();
  }

  void OnSolution(const msg::ContactSolution& in, std::int64_t taken_ns, std::size_t slot) {
    std::lock_guard<std::mutex> lock(mutex_);
    Solution& s = solutions_[slot - kPhase1];
    // Older than the state, or after its command went out: stale.
    if (!s.input.Take(join_, slot, in.header(), taken_ns)) return;
    if (static_cast<Index>(in.nq()) != nq_ && in.status() == 0) {
      join_.Drop(slot);
      report_.counters().mismatched.fetch_add(1, std::memory_order_relaxed);  // another robot's
      return;
    }
    s.status = static_cast<contact::PhaseStatus>(in.status());
    // Used only as Decide() allows: a non-finite solution is never sent.
    if (!bus::CopyTorques(in, nq_, s.x) && s.status == contact::PhaseStatus::kSolved) {
      report_.Rejected(slot == kPhase1 ? "phase1_solution: non-finite x"
                                       : "phase2_solution: non-finite x",
                       in.header().tick());
    }
    s.header = in.header();
    join_.Put(slot, in.header().tick(), taken_ns);  // one it replaces is no count (see skipped_)
    if (!SendIfComplete()) wake_.notify_one();
  }

  /// The timing loop (its own thread) until `stop`.
  void Loop(const std::atomic<bool>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop.load()) {
      if (refused_pending_) {
        const std::int64_t now = bus::NowNs();
        const std::int64_t due = refused_ns_ + static_cast<std::int64_t>(deadline_ms_ * 1e6);
        if (now >= due) {
          SendForRefusedState(now);
        } else {
          wake_.wait_for(lock, std::chrono::nanoseconds(due - now));
        }
        continue;
      }
      if (!join_.has_tick() || join_.consumed()) {
        wake_.wait_for(lock, std::chrono::milliseconds(50));
        continue;
      }
      const bool p1 = join_.Holds(kPhase1, join_.tick()), p2 = join_.Holds(kPhase2, join_.tick());
      const std::int64_t now = bus::NowNs();
      std::int64_t due = join_.taken_ns(kState) + static_cast<std::int64_t>(deadline_ms_ * 1e6);
      if (p1 && !p2) {
        due = std::min(due, join_.taken_ns(kPhase1) + static_cast<std::int64_t>(wait_ms_ * 1e6));
      }
      if (p2 || now >= due) {
        Send(p1, p2, now);
        continue;
      }
      wake_.wait_for(lock, std::chrono::nanoseconds(due - now));
    }
  }

  std::uint64_t skipped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return skipped_;
  }

 private:
  struct Solution {  // the tick and its arrival: the join's
    Solution(bus::StageCounters& counters, const char* name) : input(counters, name) {}
    bus::StageInput input;
    contact::PhaseStatus status = contact::PhaseStatus::kBadInput;
    double x[msg::MAX_JOINTS] = {};
    msg::TickHeader header;
  };

  // Mutex held. A state refused by its tick (stale, or a jump) after the
  // command of tick k went out: the next state, k + 1, came unusable. Timed
  // like a state of tick k + 1, it gets a safe command at the deadline.
  // Under the default QoS's exclusive ownership a stronger writer's states
  // are the only ones delivered, the simulator's own hidden: a rogue's tick
  // 500 in the past once left 20 ticks without a command (20 timeouts of
  // the lockstep simulator, a gap of 1 s) instead of one safe tick
  // (docs/robustness.md, "Hostile samples on the bus").
  void RefusedByTick(const msg::TickHeader& header, std::int64_t taken_ns) {
    if (!join_.has_tick() || !join_.consumed() || refused_pending_) return;
    refused_pending_ = true;
    refused_ns_ = taken_ns;
    refused_header_ = header;
    wake_.notify_one();
  }
  // Mutex held; refused_pending_ and the deadline passed.
  void SendForRefusedState(std::int64_t now) {
    refused_pending_ = false;
    const std::uint64_t tick = join_.tick() + 1;
    ++refused_ticks_;
    if (refused_ticks_ == 1 || refused_ticks_ % 1000 == 0) {
      bus::Log(bus::LogLevel::kWarn,
               "tick %llu: its state came with tick %llu (refused): safe command for tick %llu at "
               "the deadline (%llu such ticks so far)",
               static_cast<unsigned long long>(tick),
               static_cast<unsigned long long>(refused_header_.tick()),
               static_cast<unsigned long long>(tick),
               static_cast<unsigned long long>(refused_ticks_));
    }
    join_.Put(kState, tick, refused_ns_);
    state_header_ = refused_header_;
    state_header_.tick(tick);
    for (Index j = 0; j < nq_; ++j) qd_[j] = 0.0;  // at rest, as for a state refused by content
    Send(false, false, now);
  }

  // Mutex held. Phase II's solution of the state's tick is here: nothing is
  // left to wait for, so the command goes out at once on the thread that
  // took the last input, as Loop() would send it. Waking Loop() for it was a
  // second wake-up per tick: in the composed set (issue 21) the late ticks
  // of 60 s realtime runs had waited 350-490 µs more in actuation, on
  // average, for that thread to run. Loop() keeps the timed cases (Phase I
  // alone after the wait, safe mode at the deadline).
  bool SendIfComplete() {
    if (!join_.has_tick() || join_.consumed() || !join_.Holds(kPhase2, join_.tick())) return false;
    Send(join_.Holds(kPhase1, join_.tick()), true, bus::NowNs());
    return true;
  }

  // Mutex held.
  void Send(bool p1, bool p2, std::int64_t now) {
    auto& n = report_.counters();
    const Solution &phase1 = solutions_[0], &phase2 = solutions_[1];
    actuation::TickInputs in;
    if (p1) in.phase1 = {true, phase1.status, phase1.x};
    if (p2) in.phase2 = {true, phase2.status, phase2.x};
    if (state_ok_) {
      in.q = q_;
      in.qd = qd_;
    }
    if (have_hold_) in.hold_tau = hold_tau_;
    actuation_.Decide(in, command_);
    // Safe mode's feed-forward from now on: a command from a solution, only
    // in a steady run of them (kSteadyTicks in a row, none clamped). While
    // a rogue owns an input, commands from its samples come between safe
    // ticks; holding those through the safe ticks after them tilted the
    // robot 3.6° where the PD alone tilted it 1.1° (docs/robustness.md).
    steady_ = command_.mode != actuation::Mode::kSafe && command_.saturated == 0 ? steady_ + 1 : 0;
    if (steady_ >= kSteadyTicks) {
      for (Index j = 0; j < nq_; ++j) hold_tau_[j] = command_.tau[j];
      have_hold_ = true;
    }
    // Stamps: the header of the input the torques came from.
    const actuation::Mode mode = command_.mode;
    const bool from_phase2 = mode == actuation::Mode::kNormal ||
                             (mode == actuation::Mode::kFallback && p2 &&
                              phase2.status == contact::PhaseStatus::kFallback);
    const std::size_t used =
        from_phase2 ? kPhase2 : (mode == actuation::Mode::kFallback ? kPhase1 : kState);
    msg::JointCommand& m =
        out_.Begin(used == kState ? state_header_ : solutions_[used - kPhase1].header,
                   used == kState ? now : join_.taken_ns(used));
    m.mode(static_cast<std::uint32_t>(mode));
    m.reason(static_cast<std::uint32_t>(command_.reason));
    m.nq(static_cast<std::uint32_t>(nq_));
    m.saturated(static_cast<std::uint32_t>(command_.saturated));
    m.phase1_status(p1 ? static_cast<std::uint32_t>(phase1.status) : 99u);
    m.phase2_status(p2 ? static_cast<std::uint32_t>(phase2.status) : 99u);
    bus::CopyOut(command_.tau, m.tau());
    // Counted before it goes out: a reader of the command that then reads the
    // counters sees it counted (ActuationNode's safe-mode test under TSan did not).
    if (mode == actuation::Mode::kFallback) n.fallbacks.fetch_add(1);
    if (mode == actuation::Mode::kSafe) n.safe.fetch_add(1);
    out_.Publish();
    join_.Consume();
    sent_without_solutions_ = !p1 && !p2;
    if (sent_without_solutions_) join_.ReopenFollowers();
    if (mode == last_mode_ && command_.reason == last_reason_) return;
    bus::Log(mode == actuation::Mode::kNormal ? bus::LogLevel::kInfo : bus::LogLevel::kWarn,
             "tick %llu: mode %s (%s)", static_cast<unsigned long long>(join_.tick()),
             actuation::ToString(mode), actuation::ToString(command_.reason));
    last_mode_ = mode;
    last_reason_ = command_.reason;
  }

  const ActuationTiming timing_;
  Index nq_;
  actuation::Actuation actuation_;
  bus::StageReporter report_;
  bus::StageOutput<msg::JointCommand> out_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bus::TickJoin<3> join_{1u << kState};
  bus::StageInput state_input_{report_.counters(), "robot_state"};
  Solution solutions_[2] = {{report_.counters(), "phase1_solution"},
                            {report_.counters(), "phase2_solution"}};
  bool state_ok_ = false;
  bool sent_without_solutions_ = false;  // the last command had neither phase's solution
  // A state refused by its tick after a command, not answered yet (RefusedByTick).
  bool refused_pending_ = false;
  std::int64_t refused_ns_ = 0;
  msg::TickHeader refused_header_;
  std::uint64_t refused_ticks_ = 0;  // safe commands sent for such states
  std::uint64_t skipped_ = 0, resent_ = 0;  // ticks moved past unanswered; commands re-sent
  double wait_ms_ = 0.0, deadline_ms_ = 0.0;  // of the state's timing mode
  msg::TickHeader state_header_;
  double q_[msg::MAX_JOINTS] = {}, qd_[msg::MAX_JOINTS] = {};
  static constexpr int kSteadyTicks = 10;
  double hold_tau_[msg::MAX_JOINTS] = {};  // the last steady command from a solution
  bool have_hold_ = false;
  int steady_ = 0;  // commands from a solution in a row, none clamped
  actuation::Command command_;
  actuation::Mode last_mode_ = actuation::Mode::kNormal;
  actuation::Reason last_reason_ = actuation::Reason::kNone;
};

ActuationNode::ActuationNode(bus::Bus& dds, const bus::NodeOptions& options,
                             const ActuationTiming& timing, actuation::Actuation actuation)
    : dds_(dds),
      stage_(std::make_unique<Stage>(dds, options, timing, std::move(actuation))),
      states_(bus::MakeStageInput<msg::RobotState>(
          dds, [this](const msg::RobotState& m, std::int64_t t) { stage_->OnState(m, t); },
          bus::TopicOf<msg::RobotState>::kDefaultTopic, bus::Stage::kSimulator, options)),
      phase1_(bus::MakeStageInput<msg::ContactSolution>(
          dds,
          [this](const msg::ContactSolution& m, std::int64_t t) { stage_->OnSolution(m, t, kPhase1); },
          bus::kPhase1Topic, bus::Stage::kPhase1, options)),
      phase2_(bus::MakeStageInput<msg::ContactSolution>(
          dds,
          [this](const msg::ContactSolution& m, std::int64_t t) { stage_->OnSolution(m, t, kPhase2); },
          bus::kPhase2Topic, bus::Stage::kPhase2, options)),
      timing_([this] { stage_->Loop(stop_); }) {}

ActuationNode::~ActuationNode() { Stop(); }

bus::StageReporter& ActuationNode::report() { return stage_->report(); }
bus::StageOutput<msg::JointCommand>& ActuationNode::out() { return stage_->out(); }

void ActuationNode::Stop() {
  dds_.Stop();  // no callback into the stage after this
  stop_.store(true);
  if (timing_.joinable()) timing_.join();
}

std::uint64_t ActuationNode::skipped() const { return stage_->skipped(); }

std::string ActuationNode::Detail() const {
  return std::to_string(skipped()) + " ticks skipped; inputs: " +
         bus::InputCounts({{"robot_state", states_.counters()},
                           {"phase1", phase1_.counters()},
                           {"phase2", phase2_.counters()}});
}

}  // namespace stance::nodes
