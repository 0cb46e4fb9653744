// stance-actuation: the last stage. Phase II's (or Phase I's) solution in,
// JointCommand out, one per tick of the robot state.
//
// The tick is set by stance/robot_state (straight from the simulator). For
// tick k the stage sends exactly one command, as soon as one of these holds:
//   - Phase II's solution of tick k arrived        (normal, or fallback if it failed)
//   - Phase I's arrived and Phase II's has not come within --phase2-wait-ms
//                                                   (fallback: Phase I's torques)
//   - --deadline-ms passed since state k arrived    (safe: damping toward the posture)
// What to send is stance::actuation::Actuation::Decide (pure, unit-tested);
// this file only times it. Inputs of another tick are never used: older
// ones are counted stale, a tick the simulator moved past before its
// command was sent is counted as skipped (the simulator counts it late).
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "stance/actuation/actuation.hpp"
#include "stance/bus/convert.hpp"
#include "stance/bus/node.hpp"
#include "stance/config/robot_setup.hpp"

namespace {

using namespace stance;

struct ActuationOptions {
  std::string robot;
  double phase2_wait_ms = -1.0;  // < 0: by timing mode
  double deadline_ms = -1.0;
  double safe_kp = 60.0;
  double safe_kd = 3.0;
};

// Defaults by the simulator's timing mode (RobotState.timing).
constexpr double kLockstepPhase2WaitMs = 20.0, kLockstepDeadlineMs = 30.0;
constexpr double kRealtimePhase2WaitMs = 0.3, kRealtimeDeadlineMs = 0.7;

struct Slot {
  bool present = false;
  std::uint64_t tick = 0;
  std::int64_t taken_ns = 0;
  contact::PhaseStatus status = contact::PhaseStatus::kBadInput;
  double x[msg::MAX_JOINTS] = {};
  msg::TickHeader header;
};

class ActuationStage {
 public:
  ActuationStage(bus::Bus& dds, const bus::NodeOptions& opt, const ActuationOptions& ao,
                 const config::RobotSetup& robot)
      : opt_(opt),
        ao_(ao),
        nq_(robot.model.nq()),
        actuation_(MakeParameters(ao, robot)),
        report_(dds, bus::Stage::kActuation, opt),
        out_(dds.MakeWriter<msg::JointCommand>(bus::TopicOf<msg::JointCommand>::kDefaultTopic,
                                               opt.strength)),
        again_(dds, out_, bus::TopicOf<msg::JointCommand>::kDefaultTopic, bus::Stage::kActuation,
               opt) {
    command_.tau.setZero(nq_);
  }

  bus::StageReporter& report() { return report_; }
  int matched() const { return out_.downstream(); }
  bus::Republisher<msg::JointCommand>& again() { return again_; }

  void OnState(const msg::RobotState& in, std::int64_t taken_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& n = report_.counters();
    n.inputs.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t tick = in.header().tick();
    // An older tick, or one far ahead (a stray sample), is dropped.
    if (!bus::AdmitTick(ticks_, tick, n, "robot_state")) return;
    // The same state again before it was answered (the simulator re-sends
    // state 0 at start-up every 20 ms until command 0 comes) is taken again
    // below with a fresh deadline: keeping the first arrival's deadline sent
    // ticks 0-5 in safe mode while the chain's first samples were still on
    // their way (integration.set_stands_lockstep, 2026-12-23).
    if (have_tick_ && tick == tick_ && sent_) {
      // The same state again: the simulator re-sends a state only while it
      // waits for its command (tick 0 at its start-up, every 20 ms; any tick with
      // --state-resend-ms), so command
      // tick_ did not reach it: lost on the way, or written before the
      // simulator's reader was matched (the topic is VOLATILE; seen over a lossy
      // link, where the simulator then waited for command 0 until its start
      // timeout). Send it again; the simulator takes the first that arrives and
      // counts the others as duplicates.
      n.repeats.fetch_add(1, std::memory_order_relaxed);
      if (sent_without_solutions_) {
        // That command was safe mode for want of any solution of the tick: at
        // start-up the chain's readers match one by one, and the estimator may
        // have got only this re-send (integration.set_stands_lockstep: tick 0
        // in safe mode, 2026-12-23). Answer it again as a state not answered
        // yet: with a fresh deadline, and with the solutions that came since.
        sent_ = false;
        state_taken_ns_ = taken_ns;
        wake_.notify_one();
        return;
      }
      ++resent_;
      if (resent_ == 1 || resent_ % 1000 == 0) {
        bus::Log(bus::LogLevel::kWarn,
                 "tick %llu: the state came again, so its command did not arrive: re-sent "
                 "(%llu so far)",
                 static_cast<unsigned long long>(tick), static_cast<unsigned long long>(resent_));
      }
      bus::StampPublished(message_.header(), bus::Stage::kActuation);
      if (out_.Write(message_)) n.outputs.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (have_tick_ && tick > tick_ && !sent_) ++skipped_;  // moved on before tick_ was answered
    have_tick_ = true;
    tick_ = tick;
    sent_ = false;
    state_taken_ns_ = taken_ns;
    state_header_ = in.header();
    timing_ = in.timing();
    bool usable = static_cast<Index>(in.nq()) == nq_;
    for (Index j = 0; usable && j < nq_; ++j) {
      usable = std::isfinite(in.q()[static_cast<std::size_t>(j)]) &&
               std::isfinite(in.v()[static_cast<std::size_t>(6 + j)]);
    }
    if (usable) {
      for (Index j = 0; j < nq_; ++j) {
        q_[j] = in.q()[static_cast<std::size_t>(j)];
        qd_[j] = in.v()[static_cast<std::size_t>(6 + j)];
      }
      state_ok_ = true;
    } else {
      // Safe mode damps toward the posture from the last usable joint
      // angles, at rest (zero torque only when none ever came).
      for (Index j = 0; j < nq_; ++j) qd_[j] = 0.0;
      report_.Rejected(static_cast<Index>(in.nq()) == nq_ ? "robot_state: non-finite q or v"
                                                          : "robot_state: nq is not the robot's",
                       tick);
    }
    n.last_tick.store(tick, std::memory_order_relaxed);
    wake_.notify_one();
  }

  void OnSolution(const msg::ContactSolution& in, std::int64_t taken_ns, int phase) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& n = report_.counters();
    n.inputs.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t tick = in.header().tick();
    if (have_tick_ && tick < tick_) {
      n.stale.fetch_add(1, std::memory_order_relaxed);  // the simulator moved past its tick
      return;
    }
    // Arrived after its command went out: counted, and kept for a repeated
    // state of the tick whose command had no solution (OnState).
    if (have_tick_ && tick == tick_ && sent_) n.stale.fetch_add(1, std::memory_order_relaxed);
    Slot& s = phase == 1 ? phase1_ : phase2_;
    s.present = static_cast<Index>(in.nq()) == nq_ || in.status() != 0;
    if (!s.present) {
      n.mismatched.fetch_add(1, std::memory_order_relaxed);  // a solution for another robot
      return;
    }
    s.tick = tick;
    s.taken_ns = taken_ns;
    s.status = static_cast<contact::PhaseStatus>(in.status());
    bool finite = true;
    for (Index j = 0; j < nq_; ++j) {
      s.x[j] = in.x()[static_cast<std::size_t>(j)];
      finite = finite && std::isfinite(s.x[j]);
    }
    // Used only as Decide() allows: a non-finite solution is never sent.
    if (!finite && s.status == contact::PhaseStatus::kSolved) {
      report_.Rejected(
          phase == 1 ? "phase1_solution: non-finite x" : "phase2_solution: non-finite x", tick);
    }
    s.header = in.header();
    wake_.notify_one();
  }

  /// The timing loop (its own thread) until `stop`.
  void Loop(const std::atomic<bool>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop.load()) {
      if (!have_tick_ || sent_) {
        wake_.wait_for(lock, std::chrono::milliseconds(50));
        continue;
      }
      const bool realtime = timing_ == 1;
      const double wait_ms = ao_.phase2_wait_ms >= 0
                                 ? ao_.phase2_wait_ms
                                 : (realtime ? kRealtimePhase2WaitMs : kLockstepPhase2WaitMs);
      const double deadline_ms = ao_.deadline_ms >= 0
                                     ? ao_.deadline_ms
                                     : (realtime ? kRealtimeDeadlineMs : kLockstepDeadlineMs);
      const bool p1 = phase1_.present && phase1_.tick == tick_;
      const bool p2 = phase2_.present && phase2_.tick == tick_;
      const std::int64_t now = bus::NowNs();
      const std::int64_t deadline = state_taken_ns_ + static_cast<std::int64_t>(deadline_ms * 1e6);
      std::int64_t due = deadline;
      if (p1 && !p2) {
        due = std::min(due, phase1_.taken_ns + static_cast<std::int64_t>(wait_ms * 1e6));
      }
      if (p2 || now >= due) {
        Send(p1, p2, now);
        continue;
      }
      wake_.wait_for(lock, std::chrono::nanoseconds(due - now));
    }
  }

  std::uint64_t skipped() {
    std::lock_guard<std::mutex> lock(mutex_);
    return skipped_;
  }

 private:
  static actuation::ActuationParameters MakeParameters(const ActuationOptions& ao,
                                                       const config::RobotSetup& robot) {
    actuation::ActuationParameters p;
    p.effort_limit = robot.model.effort_limits();
    p.posture = robot.nominal.q;
    p.safe_kp = ao.safe_kp;
    p.safe_kd = ao.safe_kd;
    return p;
  }

  // Mutex held.
  void Send(bool p1, bool p2, std::int64_t now) {
    auto& n = report_.counters();
    actuation::TickInputs in;
    if (p1) in.phase1 = {true, phase1_.status, phase1_.x};
    if (p2) in.phase2 = {true, phase2_.status, phase2_.x};
    if (state_ok_) {
      in.q = q_;
      in.qd = qd_;
    }
    actuation_.Decide(in, command_);
    // Stamps: the header of the input the torques came from.
    const Slot* used = nullptr;
    if (command_.mode == actuation::Mode::kNormal ||
        (command_.mode == actuation::Mode::kFallback && p2 &&
         phase2_.status == contact::PhaseStatus::kFallback)) {
      used = &phase2_;
    } else if (command_.mode == actuation::Mode::kFallback) {
      used = &phase1_;
    }
    message_.header(used != nullptr ? used->header : state_header_);
    const std::int64_t taken = used != nullptr ? used->taken_ns : now;
    bus::StampReceived(message_.header(), bus::Stage::kActuation, taken,
                       static_cast<std::uint32_t>(opt_.strength));
    message_.mode(static_cast<std::uint32_t>(command_.mode));
    message_.reason(static_cast<std::uint32_t>(command_.reason));
    message_.nq(static_cast<std::uint32_t>(nq_));
    message_.saturated(static_cast<std::uint32_t>(command_.saturated));
    message_.phase1_status(p1 ? static_cast<std::uint32_t>(phase1_.status) : 99u);
    message_.phase2_status(p2 ? static_cast<std::uint32_t>(phase2_.status) : 99u);
    bus::CopyOut(command_.tau, message_.tau());
    const std::int64_t sent = bus::StampPublished(message_.header(), bus::Stage::kActuation);
    if (out_.Write(message_)) n.outputs.fetch_add(1, std::memory_order_relaxed);
    again_.Sent(message_);
    report_.AddCompute(1e-3 * static_cast<double>(sent - taken));
    sent_ = true;
    sent_without_solutions_ = !p1 && !p2;
    if (command_.mode == actuation::Mode::kFallback) n.fallbacks.fetch_add(1);
    if (command_.mode == actuation::Mode::kSafe) n.safe.fetch_add(1);
    if (command_.mode != last_mode_ || command_.reason != last_reason_) {
      bus::Log(command_.mode == actuation::Mode::kNormal ? bus::LogLevel::kInfo
                                                         : bus::LogLevel::kWarn,
               "tick %llu: mode %s (%s)", static_cast<unsigned long long>(tick_),
               actuation::ToString(command_.mode), actuation::ToString(command_.reason));
      last_mode_ = command_.mode;
      last_reason_ = command_.reason;
    }
  }

  bus::NodeOptions opt_;
  ActuationOptions ao_;
  Index nq_;
  actuation::Actuation actuation_;
  bus::StageReporter report_;
  bus::Writer<msg::JointCommand> out_;
  bus::Republisher<msg::JointCommand> again_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bus::TickGate ticks_;  // of the robot state, which sets the tick
  bool have_tick_ = false, sent_ = false, state_ok_ = false;
  bool sent_without_solutions_ = false;  // the command of tick_ had neither phase's solution
  std::uint64_t tick_ = 0, skipped_ = 0;
  std::uint64_t resent_ = 0;  // commands re-sent for a repeated state
  std::uint32_t timing_ = 0;
  std::int64_t state_taken_ns_ = 0;
  msg::TickHeader state_header_;
  double q_[msg::MAX_JOINTS] = {}, qd_[msg::MAX_JOINTS] = {};
  Slot phase1_, phase2_;
  actuation::Command command_;
  msg::JointCommand message_;
  actuation::Mode last_mode_ = actuation::Mode::kNormal;
  actuation::Reason last_reason_ = actuation::Reason::kNone;
};

config::RobotSetup LoadRobot(const std::string& path) {
  try {
    return config::RobotSetup(config::LoadStandConfigFile(path));
  } catch (const std::exception& e) {
    throw bus::InputError(e.what());
  }
}

int Run(const bus::NodeOptions& opt, const ActuationOptions& ao, bus::Signals& signals) {
  const config::RobotSetup robot = LoadRobot(ao.robot);
  if (robot.model.nq() > static_cast<Index>(msg::MAX_JOINTS)) {
    throw bus::InputError(ao.robot + ": the robot has more joints than a JointCommand holds");
  }
  bus::BusOptions bo = opt.bus;
  bo.name = "stance/" + bus::InstanceName(opt, "actuation");
  bus::Bus dds(bo);
  std::unique_ptr<ActuationStage> stage;
  try {
    stage = std::make_unique<ActuationStage>(dds, opt, ao, robot);
  } catch (const std::invalid_argument& e) {
    throw bus::InputError(ao.robot + ": " + e.what());
  }
  auto states = bus::MakeStageInput<msg::RobotState>(
      dds, [&](const msg::RobotState& m, std::int64_t t) { stage->OnState(m, t); },
      bus::TopicOf<msg::RobotState>::kDefaultTopic, bus::Stage::kSimulator, opt);
  auto phase1 = bus::MakeStageInput<msg::ContactSolution>(
      dds, [&](const msg::ContactSolution& m, std::int64_t t) { stage->OnSolution(m, t, 1); },
      bus::kPhase1Topic, bus::Stage::kPhase1, opt);
  auto phase2 = bus::MakeStageInput<msg::ContactSolution>(
      dds, [&](const msg::ContactSolution& m, std::int64_t t) { stage->OnSolution(m, t, 2); },
      bus::kPhase2Topic, bus::Stage::kPhase2, opt);
  std::atomic<bool> stop{false};
  std::thread timing([&] { stage->Loop(stop); });
  bus::Log(bus::LogLevel::kInfo, "ready: %s, %lld joints, domain %d (%s), strength %d",
           robot.model.name().c_str(), static_cast<long long>(robot.model.nq()), opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength);
  bus::ServeUntilStopped(signals, stage->report(), [&] { return stage->matched(); },
                         bus::PollOf(stage->again()));
  dds.Stop();
  stop.store(true);
  timing.join();
  stage->report().Publish();
  bus::LogResends(stage->again());
  // Per input (samples taken / the most writers matched at once), so that an
  // instance that never served shows which input never came, and whether its
  // reader had found a writer at all.
  bus::Log(bus::LogLevel::kInfo,
           "stopped (%llu ticks skipped; inputs: robot_state %llu/%d, phase1 %llu/%d, phase2 "
           "%llu/%d): %s",
           static_cast<unsigned long long>(stage->skipped()),
           static_cast<unsigned long long>(states.counters().samples.load()),
           states.counters().most_matched_writers.load(),
           static_cast<unsigned long long>(phase1.counters().samples.load()),
           phase1.counters().most_matched_writers.load(),
           static_cast<unsigned long long>(phase2.counters().samples.load()),
           phase2.counters().most_matched_writers.load(), stage->report().Json().c_str());
  return bus::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-actuation: joint commands from Phase II (falling back to Phase I, then to a safe\n"
      "damping mode), clamped to the effort limits. Subscribes stance/robot_state,\n"
      "stance/phase1_solution and stance/phase2_solution; publishes stance/joint_command."};
  bus::NodeOptions opt;
  opt.bus.identity = "actuation";  // --security: its certificate and permissions
  bus::AddNodeOptions(app, opt);
  bus::AddRepublishOption(app, opt);
  ActuationOptions ao;
  ao.robot = config::DefaultConfigPath();
  app.add_option("--robot", ao.robot, "Robot config (effort limits, standing posture)")
      ->capture_default_str();
  app.add_option("--phase2-wait-ms", ao.phase2_wait_ms,
                 "After Phase I's solution, wait this long for Phase II's before falling back "
                 "(default: 20 lockstep, 0.3 realtime)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--deadline-ms", ao.deadline_ms,
                 "Safe mode when no usable solution came this long after the state "
                 "(default: 30 lockstep, 0.7 realtime)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--safe-kp", ao.safe_kp, "Safe-mode stiffness [N*m/rad]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--safe-kd", ao.safe_kd, "Safe-mode damping [N*m*s/rad]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return bus::RunNode(app, argc, argv, opt, "actuation", [&] { return Run(opt, ao, signals); });
}
