// SimNode: the Simbody world on the bus (lockstep or realtime), its
// measurements, telemetry and summary. See sim_node.hpp and docs/sim-node.md.
#include "stance/sim/sim_node.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sched.h>
#include <stdexcept>

#include "stance/bus/convert.hpp"
#include "stance/bus/latency_window.hpp"
#include "stance/bus/stamps.hpp"
#include "stance/sim/simulator.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/sim/stand_monitor.hpp"

namespace stance::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kSim = static_cast<std::size_t>(bus::Stage::kSimulator);
constexpr std::size_t kEst = static_cast<std::size_t>(bus::Stage::kEstimator);
constexpr std::size_t kP1 = static_cast<std::size_t>(bus::Stage::kPhase1);
constexpr std::size_t kP2 = static_cast<std::size_t>(bus::Stage::kPhase2);
constexpr std::size_t kAct = static_cast<std::size_t>(bus::Stage::kActuation);
/// Lockstep and startup waits assert the RobotState writer's liveliness this
/// often: stance_failover.xml gives it a 4 ms MANUAL_BY_TOPIC lease.
constexpr std::int64_t kLivelinessNs = 2'000'000;
/// PhaseStatus values of JointCommand.phase1_status (idl/stance.idl).
constexpr std::uint32_t kPhaseSolved = 0;
constexpr std::uint32_t kPhaseNone = 99;
constexpr std::uint32_t kReasonPhase1Failed = 4;
/// JointCommand.mode and .reason (idl/stance.idl): safe mode for want of inputs.
constexpr std::uint32_t kModeSafe = 2;
constexpr std::uint32_t kReasonInputsStale = 3;

timespec ToTimespec(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000LL);
  return ts;
}

void SleepUntil(std::int64_t ns) {
  const timespec ts = ToTimespec(ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// The std::chrono time point of a CLOCK_MONOTONIC stamp (steady_clock is
/// CLOCK_MONOTONIC on Linux/libstdc++).
std::chrono::steady_clock::time_point ToTimePoint(std::int64_t ns) {
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
}


/// LockstepRtPauseFor() for this process: 0 unless it runs under SCHED_FIFO/RR.
double LockstepRtPause() {
  const int policy = sched_getscheduler(0);
  if (policy != SCHED_FIFO && policy != SCHED_RR) return 0.0;
  long runtime = -1, period = 0;
  std::ifstream("/proc/sys/kernel/sched_rt_runtime_us") >> runtime;
  std::ifstream("/proc/sys/kernel/sched_rt_period_us") >> period;
  return LockstepRtPauseFor(runtime, period);
}

/// Counts a command applied in time under the instance id of each stage it
/// passed, and records a switch when an id differs from the one that stage
/// had in the previous such command.
void TrackInstances(const msg::TickHeader& h, long tick, double gap_ms, std::int64_t arrival_ns,
                    std::array<std::uint32_t, msg::STAGE_COUNT>& last, SimSummary& sum) {
  for (std::size_t s = kEst; s <= kAct; ++s) {
    if (h.received_ns()[s] <= 0) continue;  // the command did not pass this stage (safe mode)
    const std::uint32_t id = h.instance()[s];
    for (auto& slot : sum.instance_ticks[s]) {
      if (slot.second == 0 || slot.first == id) {
        slot.first = id;
        ++slot.second;
        break;
      }
    }
    if (last[s] != 0 && id != last[s]) {  // 0: none seen yet
      const std::size_t next = s == kAct ? kSim : s + 1;
      sum.Switch(sum.switch_count) = InstanceSwitch{
          static_cast<int>(s), last[s], id, tick, gap_ms, arrival_ns, h.received_ns()[next]};
      ++sum.switch_count;
    }
    last[s] = id;
  }
}

}  // namespace

double LockstepRtPauseFor(long rt_runtime_us, long rt_period_us) {
  if (rt_runtime_us < 0 || rt_period_us <= 0) return 0.0;  // throttling off
  const double duty = static_cast<double>(rt_runtime_us) / static_cast<double>(rt_period_us) - 0.05;
  return duty > 0.05 ? 1.0 / duty - 1.0 : 19.0;
}

const char* ToString(Timing timing) {
  return timing == Timing::kRealtime ? "realtime" : "lockstep";
}

const char* ToString(RunVerdict verdict) {
  switch (verdict) {
    case RunVerdict::kStood:
      return "stood";
    case RunVerdict::kOutOfBounds:
      return "out_of_bounds";
    case RunVerdict::kFell:
      return "fell";
    case RunVerdict::kControllerLost:
      return "controller_lost";
    case RunVerdict::kDiverged:
      return "diverged";
    case RunVerdict::kInterrupted:
      return "interrupted";
    case RunVerdict::kNoController:
      return "no_controller";
  }
  return "unknown";
}

int ExitCode(RunVerdict verdict) {
  switch (verdict) {
    case RunVerdict::kStood:
      return bus::kExitOk;
    case RunVerdict::kOutOfBounds:
    case RunVerdict::kFell:
    case RunVerdict::kControllerLost:
      return kExitNotStood;
    default:
      return bus::kExitFailure;
  }
}


// ---- the command slot (shared with the reader callback) ----

namespace {

struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  // Fixed at construction:
  std::uint32_t nq = 0;
  /// The joints' effort limits (nq; +inf where none) [N·m, N]: a command
  /// beyond them did not come from stance-actuation, which clamps to them.
  std::array<double, msg::MAX_JOINTS> effort_limit{};
  std::uint32_t instance = 0;
  bool realtime = false;
  // Guarded by mutex:
  bool accepting = true;     ///< False once the run ended (or the node is gone).
  std::uint64_t awaited = 0;  ///< The tick whose command the sim waits for.
  bool have = false;          ///< slot holds command `awaited`.
  msg::JointCommand slot;
  /// A command for tick awaited + 1, which came before that tick was
  /// awaited; taken when it is (Await()). An honest chain cannot send it:
  /// its state is published only then. A rogue's state of that tick can
  /// be ahead of ours, and the chain answers it: refused, that answer left
  /// the tick without a command (docs/robustness.md, "Hostile samples").
  bool have_early = false;
  msg::JointCommand early;
  std::int64_t early_taken_ns = 0;
  /// Realtime: the newest command that came after its period (a motor
  /// driver applies the newest command it has, late or not).
  bool have_late = false;
  msg::JointCommand late;
  std::vector<TelemetryRow> rows;  ///< Latency fields and `use` are written under the mutex.
  /// The simulator's stage report: its counters, and rejected commands by reason.
  bus::StageReporter* reporter = nullptr;
  long received = 0, stale = 0, duplicates = 0, rejected = 0, late_arrivals = 0, early_used = 0;

  void OnCommand(const msg::JointCommand& c, std::int64_t taken_ns) {
    const char* invalid = c.mode() > 2 ? "mode: not 0, 1 or 2"
                          : c.nq() != nq ? "nq: not the robot's joint count"
                                         : nullptr;
    for (std::size_t j = 0; invalid == nullptr && j < nq; ++j) {
      if (!std::isfinite(c.tau()[j])) {
        invalid = "tau: non-finite entry";
      } else if (std::abs(c.tau()[j]) > effort_limit[j] * (1.0 + 1e-9)) {
        invalid = "tau: beyond the effort limit";
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (!accepting) return;
    ++received;
    reporter->counters().inputs.fetch_add(1, std::memory_order_relaxed);
    if (invalid != nullptr) {
      ++rejected;
      reporter->Rejected(invalid, c.header().tick());
      return;
    }
    const std::uint64_t tick = c.header().tick();
    if (tick == awaited && !have && tick < rows.size()) {
      Fill(c, taken_ns);
      cv.notify_one();
      return;
    }
    if (tick == awaited + 1 && tick < rows.size()) {
      if (have_early) {  // of this tick: Await() empties it when the tick moves on
        reporter->counters().stale.fetch_add(1, std::memory_order_relaxed);
        ++duplicates;
        return;
      }
      early = c;
      early_taken_ns = taken_ns;
      have_early = true;
      return;
    }
    reporter->counters().stale.fetch_add(1, std::memory_order_relaxed);
    if ((tick == awaited && have) || (tick == 0 && awaited > 0 && rows[0].use == CommandUse::kOnTime)) {
      // A second command for the awaited tick, or another answer to the
      // state 0 re-sent during startup.
      ++duplicates;
    } else if (realtime && tick < awaited && tick < rows.size() &&
               rows[tick].use == CommandUse::kLate) {
      // Command k after the start of period k+1: late, discarded (its
      // latency is still recorded: it is what the tail of the statistics is).
      ++late_arrivals;
      msg::TickHeader h = c.header();
      bus::StampReceived(h, bus::Stage::kSimulator, taken_ns, instance);
      bus::ChainLatencies(h, rows[tick].latency_us);
      rows[tick].use = CommandUse::kLateArrived;
      if (!have_late || tick > late.header().tick()) {
        late = c;
        have_late = true;
      }
    } else {
      ++stale;  // any other tick: never used
    }
  }

  /// From now on the command of `tick` is awaited (mutex held): an early
  /// one of it is taken into the slot, as if it came now; any other is stale.
  void Await(std::uint64_t tick) {
    awaited = tick;
    if (!have_early) return;
    have_early = false;
    if (early.header().tick() != tick || have) {
      ++stale;
      reporter->counters().stale.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    Fill(early, early_taken_ns);
    ++early_used;
  }

  /// The slot takes `c`, the awaited tick's command, taken at `taken_ns`
  /// (mutex held): stamped, and its chain latencies in its tick's row.
  void Fill(const msg::JointCommand& c, std::int64_t taken_ns) {
    slot = c;
    bus::StampReceived(slot.header(), bus::Stage::kSimulator, taken_ns, instance);
    bus::ChainLatencies(slot.header(), rows[slot.header().tick()].latency_us);
    have = true;
  }
};

}  // namespace

// ---- SimNode ----

namespace {

config::StandConfig Adjusted(config::StandConfig c, const SimNodeOptions& o) {
  if (o.duration >= 0.0) c.duration = o.duration;
  if (o.motion) config::SetMotionType(*o.motion, c);
  return c;
}

config::RobotSetup MakeSetup(const config::StandConfig& c) {
  try {
    return config::RobotSetup(c);
  } catch (const config::ConfigError& e) {
    throw bus::InputError(e.what());
  } catch (const model::ModelError& e) {
    throw bus::InputError(c.source + ": model: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw bus::InputError(c.source + ": " + e.what());
  }
}

/// The base's start and end positions, its horizontal travel and its mean
/// horizontal velocity over the last simulated second (rows: end of each tick).
void BaseTravel(const Vector3& p_start, const std::vector<TelemetryRow>& rows, long used, double h,
                SimSummary& sum) {
  sum.base_start_p_W = {p_start.x(), p_start.y(), p_start.z()};
  sum.base_end_p_W = sum.base_start_p_W;
  if (used <= 0) return;
  const TelemetryRow& last = rows[static_cast<std::size_t>(used - 1)];
  sum.base_end_p_W = {last.base_x, last.base_y, last.base_z};
  sum.base_travel_m = std::hypot(last.base_x - p_start.x(), last.base_y - p_start.y());
  // From the end of tick used − 1 − n back to the end of tick used − 1: n ticks.
  const long n = std::min<long>(used, std::max<long>(1, std::lround(1.0 / h)));
  double x0 = p_start.x(), y0 = p_start.y();
  if (n < used) {
    const TelemetryRow& from = rows[static_cast<std::size_t>(used - 1 - n)];
    x0 = from.base_x;
    y0 = from.base_y;
  }
  const double dt = static_cast<double>(n) * h;
  sum.base_velocity_last_s = {(last.base_x - x0) / dt, (last.base_y - y0) / dt};
}

Simulator MakeSimulator(const config::RobotSetup& s) {
  try {
    // The same world as the in-process loop: the config's simulator block,
    // with h and μ copied from the control and ground sections.
    sim::SimulatorParameters p = s.config.simulator;
    p.h = s.config.h;
    p.contact.mu = s.config.mu;
    return Simulator(s.model, p);
  } catch (const std::invalid_argument& e) {
    throw bus::InputError(s.config.source + ": simulator: " + e.what());
  }
}

/// What SimNode::Impl::Run's tick loop carries from one tick to the next,
/// and how it ended.
struct TickLoop {
  TickLoop(const SimNodeOptions& o, double h_s, std::int64_t t_started)
      : realtime(o.timing == Timing::kRealtime),
        h(h_s),
        timeout_ns(static_cast<std::int64_t>(o.command_timeout_ms * 1e6)),
        state_resend_ns(static_cast<std::int64_t>(o.state_resend_ms * 1e6)),
        progress_every(std::max<long>(1, std::lround(1.0 / h_s))),
        tick_start(t_started),
        period_start(t_started),
        pace_start(t_started) {}

  const bool realtime;
  const double h;                       ///< The control period [s].
  const std::int64_t timeout_ns;        ///< Lockstep: how long a command is waited for.
  const std::int64_t state_resend_ns;   ///< Lockstep: state re-sent this often (0: never).
  const long progress_every;            ///< Ticks between progress lines (one simulated second).
  std::int64_t tick_start;              ///< Lockstep: when state k was published.
  std::int64_t period_start;            ///< Realtime: start of the period that steps tick k.
  std::int64_t pace_start;              ///< Lockstep with a maximum RTF: when tick 0 began.
  bool have_held = false;
  bool late_fresh = false;              ///< Realtime: a late command newer than the held one.
  long consecutive = 0;                 ///< Ticks in a row without a new command (realtime: neither in time nor late).
  std::array<std::uint32_t, msg::STAGE_COUNT> last_instance{};
  std::int64_t last_arrival_ns = 0;     ///< Of the previous command applied in time.
  bool stopped = false, lost = false, diverged = false, fell = false;
  std::string diverged_reason;
};

}  // namespace

struct SimNode::Impl {
  /// The run keeps one telemetry row and two step times per tick, reserved
  /// at the start so the loop allocates nothing (about 1.3 GB an hour at
  /// 1 kHz). A duration whose rows would take more than half of this host's
  /// memory is refused here, naming the sizes, rather than failing to
  /// allocate or being killed for want of memory later.
  static void CheckRowsFitInMemory(const std::string& src, double duration, double h, long ticks) {
    const double per_tick = sizeof(TelemetryRow) + 2.0 * sizeof(double);
    const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES));
    const double host = pages > 0 ? pages * static_cast<double>(sysconf(_SC_PAGESIZE)) : 0.0;
    const double need = per_tick * static_cast<double>(ticks);
    if (host > 0.0 && need > 0.5 * host) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "%s: duration: %g s at h = %g s is %ld ticks; the simulator keeps a telemetry "
                    "row of %.0f bytes per tick (%.1f GB in all), more than half of this host's "
                    "%.1f GB of memory; make the run shorter (--duration)",
                    src.c_str(), duration, h, ticks, per_tick, need * 1e-9, host * 1e-9);
      throw bus::InputError(text);
    }
  }

  Impl(const config::StandConfig& c, bus::Bus& b, const SimNodeOptions& o)
      : options(o),
        setup(MakeSetup(Adjusted(c, o))),
        simulator(MakeSimulator(setup)),
        reporter(b, bus::Stage::kSimulator, o.node),
        inbox(std::make_shared<Inbox>()) {
    const config::StandConfig& cfg = setup.config;
    const std::string& src = cfg.source;
    if (!(cfg.duration > 0.0) || !std::isfinite(cfg.duration)) {
      throw bus::InputError(src + ": duration: must be a positive number of seconds (got " +
                            std::to_string(cfg.duration) + ")");
    }
    if (!(cfg.h > 0.0)) throw bus::InputError(src + ": control.h: must be positive");
    if (!(o.command_timeout_ms > 0.0)) {
      throw bus::InputError("--command-timeout-ms: must be positive");
    }
    if (o.max_missed < 1) throw bus::InputError("--max-missed: must be at least 1");
    if (!(o.lockstep_max_rtf >= 0.0) || !std::isfinite(o.lockstep_max_rtf)) {
      throw bus::InputError("--lockstep-max-rtf: must be 0 (unpaced) or positive");
    }
    if (!(o.start_timeout > 0.0)) throw bus::InputError("--start-timeout: must be positive");
    if (!(o.start_resend_ms > 0.0)) throw bus::InputError("start_resend_ms: must be positive");
    if (!(o.state_resend_ms >= 0.0)) {
      throw bus::InputError("--state-resend-ms: must be 0 (off) or positive");
    }
    nq = setup.model.nq();
    nf = setup.model.num_feet();
    if (nq > static_cast<Index>(msg::MAX_JOINTS)) {
      throw bus::InputError(cfg.model_path + ": " + std::to_string(nq) +
                            " joints, more than RobotState carries (MAX_JOINTS " +
                            std::to_string(msg::MAX_JOINTS) + ")");
    }
    if (nf > static_cast<Index>(msg::MAX_FEET)) {
      throw bus::InputError(src + ": feet.links: " + std::to_string(nf) +
                            " feet, more than RobotState carries (MAX_FEET " +
                            std::to_string(msg::MAX_FEET) + ")");
    }
    ticks = std::max<long>(1, static_cast<long>(std::llround(cfg.duration / cfg.h)));
    CheckRowsFitInMemory(src, cfg.duration, cfg.h, ticks);
    h_ns = static_cast<std::int64_t>(std::llround(cfg.h * 1e9));

    RobotState initial = setup.nominal;
    initial.p_WB.z() += cfg.drop_height;
    simulator.Reset(initial);

    tau = VectorX::Zero(nq);
    held = VectorX::Zero(nq);
    prev_tau = VectorX::Zero(nq);
    step_us.resize(static_cast<std::size_t>(ticks), 0.0);
    scratch.reserve(static_cast<std::size_t>(ticks) + 1);
    TelemetryRow blank;
    std::fill(std::begin(blank.latency_us), std::end(blank.latency_us), kNaN);
    inbox->rows.assign(static_cast<std::size_t>(ticks), blank);
    inbox->nq = static_cast<std::uint32_t>(nq);
    inbox->instance = static_cast<std::uint32_t>(o.node.strength);
    inbox->realtime = o.timing == Timing::kRealtime;
    inbox->reporter = &reporter;
    const VectorX& limits = setup.model.effort_limits();
    for (Index j = 0; j < nq; ++j) {
      inbox->effort_limit[static_cast<std::size_t>(j)] =
          std::isfinite(limits[j]) ? limits[j] : std::numeric_limits<double>::infinity();
    }

    writer = b.MakeWriter<msg::RobotState>(bus::TopicOf<msg::RobotState>::kDefaultTopic,
                                           o.node.strength);
    std::shared_ptr<Inbox> in = inbox;
    reader = bus::MakeStageInput<msg::JointCommand>(
        b, [in](const msg::JointCommand& c, std::int64_t taken_ns) { in->OnCommand(c, taken_ns); },
        bus::TopicOf<msg::JointCommand>::kDefaultTopic, bus::Stage::kActuation, o.node);
  }

  ~Impl() {
    std::lock_guard<std::mutex> lock(inbox->mutex);
    inbox->accepting = false;
    inbox->reporter = nullptr;
  }

  SimSummary Run(const std::function<bool()>& stop);
  // Run's steps, in order.
  /// The run's identity in `sum`: robot, config, timing, motion, h.
  void Describe(SimSummary& sum) const;
  /// Startup: publishes state 0 until command 0 comes (true), the start
  /// timeout passes or `stop` says so (*stopped).
  bool AwaitController(std::int64_t run_start, const std::function<bool()>& stop, bool* stopped,
                       long* safe_answers);
  /// The summary of a run whose controller never answered tick 0.
  void EndWithoutController(bool stopped, SimSummary& sum);
  /// Lockstep under an RT policy: the share of each tick to idle (logged).
  void ChooseLockstepPause(SimSummary& sum) const;
  /// The ticks, until the last or the run ends early (`loop` says why);
  /// returns the count of ticks begun.
  long RunTicks(const std::function<bool()>& stop, sim::StandMonitor& monitor, TickLoop& loop,
                SimSummary& sum);
  /// Tick k's command into `command`: waits for it (lockstep, re-sending
  /// state k when asked) or for the period's start (realtime).
  CommandUse TakeCommand(long k, const std::function<bool()>& stop, TickLoop& loop, SimSummary& sum);
  /// τ from the command that came in time, and its counts.
  void ApplyOnTime(long k, TelemetryRow& row, TickLoop& loop, SimSummary& sum);
  /// τ without one: the held command (realtime) or none (lockstep watchdog).
  void ApplyWithoutCommand(TickLoop& loop, SimSummary& sum);
  /// The stepped state into tick k's row, and the largest |dτ/dt| [N·m/s].
  void RecordStep(long k, const RobotState& now, double rate, Index rate_joint,
                  const sim::StandMonitor& monitor, TelemetryRow& row, SimSummary& sum) const;
  /// Lockstep pause, state k + 1, the step's time and the realtime period.
  void EndTick(long k, StepStatus status, std::int64_t step_start, TickLoop& loop, SimSummary& sum);
  void LogProgress(const RobotState& now, const TelemetryRow& row, const SimSummary& sum);
  /// Stops the inbox and copies its counts.
  void CollectCommandCounts(bool realtime, SimSummary& sum);
  /// Times, the monitor's maxima, the base's travel, latencies and step times.
  void SummarizeRun(std::int64_t t_started, std::int64_t t_end, const Vector3& p_start,
                    const sim::StandMonitor& monitor, SimSummary& sum);
  /// The verdict and its reason; `k`: ticks begun.
  void Conclude(long k, const TickLoop& loop, const sim::StandMonitor& monitor, SimSummary& sum);
  void Publish(std::uint64_t tick, StepStatus status);
  /// Lockstep/startup wait for `awaited` until `deadline_ns`; true when it came.
  bool Wait(std::unique_lock<std::mutex>& lock, std::int64_t deadline_ns,
            const std::function<bool()>& stop, bool* stopped);
  void WriteCsv(const std::string& path) const;

  SimNodeOptions options;
  config::RobotSetup setup;
  Simulator simulator;
  bus::StageReporter reporter;
  std::shared_ptr<Inbox> inbox;
  bus::Writer<msg::RobotState> writer;
  bus::Reader<msg::JointCommand> reader;
  Index nq = 0, nf = 0;
  long ticks = 0;
  std::int64_t h_ns = 0;
  long rows_used = 0;
  bool ran = false;
  msg::RobotState state_msg;
  msg::JointCommand command;
  VectorX tau, held, prev_tau;
  std::vector<double> step_us, scratch;
};

void SimNode::Impl::Publish(std::uint64_t tick, StepStatus status) {
  const RobotState& s = simulator.state();
  bus::BeginTick(state_msg.header(), tick, s.time);
  bus::ToMessage(s, state_msg);  // sizes checked at construction
  state_msg.nf(static_cast<std::uint32_t>(nf));
  state_msg.timing(static_cast<std::uint32_t>(options.timing));
  state_msg.step_status(static_cast<std::uint32_t>(status));
  const std::vector<FootContact>& feet = simulator.contacts();
  for (std::size_t f = 0; f < msg::MAX_FEET; ++f) {
    const bool have = f < feet.size();
    for (std::size_t i = 0; i < 3; ++i) {
      state_msg.foot_force()[3 * f + i] = have ? feet[f].force[static_cast<Index>(i)] : 0.0;
    }
    state_msg.foot_touching()[f] = have && feet[f].touching ? 1 : 0;
    state_msg.foot_slipping()[f] = have && feet[f].slipping ? 1 : 0;
  }
  state_msg.header().instance()[kSim] = static_cast<std::uint32_t>(options.node.strength);
  bus::StampPublished(state_msg.header(), bus::Stage::kSimulator);
  writer.Write(state_msg);
  reporter.counters().outputs.fetch_add(1, std::memory_order_relaxed);
}

bool SimNode::Impl::Wait(std::unique_lock<std::mutex>& lock, std::int64_t deadline_ns,
                         const std::function<bool()>& stop, bool* stopped) {
  while (!inbox->have) {
    if (stop && stop()) {
      *stopped = true;
      return false;
    }
    const std::int64_t now = bus::NowNs();
    if (now >= deadline_ns) return false;
    inbox->cv.wait_until(lock, ToTimePoint(std::min(deadline_ns, now + kLivelinessNs)));
    if (!inbox->have) writer.AssertLiveliness();
  }
  return true;
}

SimSummary SimNode::Impl::Run(const std::function<bool()>& stop) {
  if (ran) throw std::logic_error("SimNode::Run: runs once");
  ran = true;
  SimSummary sum;
  Describe(sum);
  sim::StandMonitor monitor(setup.config.criteria, setup.height, nf);
  const std::int64_t run_start = bus::NowNs();

  bool stopped = false;
  const bool started = AwaitController(run_start, stop, &stopped, &sum.startup_safe_commands);
  const std::int64_t t_started = bus::NowNs();
  sum.startup_s = 1e-9 * static_cast<double>(t_started - run_start);
  if (!started) {
    EndWithoutController(stopped, sum);
    return sum;
  }
  bus::Log(bus::LogLevel::kInfo, "controller found after %.3f s; running %ld ticks (%s)",
           sum.startup_s, ticks, ToString(options.timing));

  ChooseLockstepPause(sum);
  TickLoop loop(options, setup.config.h, t_started);
  const Vector3 p_start = simulator.state().p_WB;
  const long k = RunTicks(stop, monitor, loop, sum);
  rows_used = std::min<long>(k, ticks);
  const std::int64_t t_end = bus::NowNs();
  CollectCommandCounts(loop.realtime, sum);
  SummarizeRun(t_started, t_end, p_start, monitor, sum);
  Conclude(k, loop, monitor, sum);
  return sum;
}

void SimNode::Impl::Describe(SimSummary& sum) const {
  const config::StandConfig& cfg = setup.config;
  sum.robot = setup.model.name();
  sum.config = cfg.source;
  sum.timing = options.timing;
  sum.motion = ToString(cfg.motion);
  sum.h = cfg.h;
  sum.nominal_height_m = setup.height;
}

bool SimNode::Impl::AwaitController(std::int64_t run_start, const std::function<bool()>& stop,
                                    bool* stopped, long* safe_answers) {
  bool started = false;
  const std::int64_t resend_ns = static_cast<std::int64_t>(options.start_resend_ms * 1e6);
  const std::int64_t give_up = run_start + static_cast<std::int64_t>(options.start_timeout * 1e9);
  std::unique_lock<std::mutex> lock(inbox->mutex);
  inbox->awaited = 0;
  while (!started && !*stopped) {
    // Never write while holding the slot: in one process Fast DDS may
    // deliver synchronously, and the answer comes back on this thread.
    lock.unlock();
    Publish(0, StepStatus::kOk);
    lock.lock();
    const std::int64_t until = std::min(give_up, bus::NowNs() + resend_ns);
    started = Wait(lock, until, stop, stopped);
    if (started && inbox->slot.mode() == kModeSafe && inbox->slot.reason() == kReasonInputsStale &&
        until < give_up) {
      // Command 0 in safe mode for want of inputs: actuation has the state,
      // but not yet the chain (at start-up, and with DDS Security, readers
      // match one by one; a secured set ran its first 19 ticks in safe mode).
      // Not the controller yet: state 0 again at the next re-send, until a
      // command with the chain's solutions comes (or the start timeout,
      // when this one is taken).
      if ((*safe_answers)++ == 0) {
        bus::Log(bus::LogLevel::kInfo,
                 "command 0 came in safe mode (inputs stale): not every controller stage has "
                 "the state yet; state 0 again every %g ms",
                 options.start_resend_ms);
      }
      inbox->have = false;
      started = false;
      lock.unlock();
      SleepUntil(until);
      lock.lock();
      continue;
    }
    if (!started && bus::NowNs() >= give_up) break;
  }
  return started;
}

void SimNode::Impl::EndWithoutController(bool stopped, SimSummary& sum) {
  {
    std::lock_guard<std::mutex> lock(inbox->mutex);
    inbox->accepting = false;
  }
  if (stopped) {
    sum.verdict = RunVerdict::kInterrupted;
    sum.reason = "stopped before the controller answered tick 0";
  } else {
    char text[160];
    std::snprintf(text, sizeof text, "controller not found: no command for tick 0 within %g s",
                  options.start_timeout);
    sum.verdict = RunVerdict::kNoController;
    sum.reason = text;
  }
  sum.commands_received = inbox->received;
  sum.rejected_commands = inbox->rejected;
  sum.stale_commands = inbox->stale;
}

void SimNode::Impl::ChooseLockstepPause(SimSummary& sum) const {
  const bool realtime = options.timing == Timing::kRealtime;
  sum.lockstep_rt_pause =
      realtime ? 0.0 : (options.lockstep_rt_pause >= 0.0 ? options.lockstep_rt_pause : LockstepRtPause());
  sum.lockstep_max_rtf = realtime ? 0.0 : options.lockstep_max_rtf;
  if (sum.lockstep_max_rtf > 0.0) {
    bus::Log(bus::LogLevel::kInfo, "lockstep: at most %g times real time", sum.lockstep_max_rtf);
  }
  if (sum.lockstep_rt_pause > 0.0) {
    bus::Log(bus::LogLevel::kInfo,
             "lockstep: idling %.1f %% of each tick's time before the next state (under an RT "
             "policy: keeps the set under the kernel's RT throttling limit, sched_rt_runtime_us)",
             100.0 * sum.lockstep_rt_pause);
  }
}

long SimNode::Impl::RunTicks(const std::function<bool()>& stop, sim::StandMonitor& monitor,
                             TickLoop& loop, SimSummary& sum) {
  bus::StageCounters& counters = reporter.counters();
  std::vector<TelemetryRow>& rows = inbox->rows;
  long k = 0;
  for (; k < ticks; ++k) {
    if (stop && stop()) {
      loop.stopped = true;
      break;
    }
    const CommandUse use = TakeCommand(k, stop, loop, sum);
    if (loop.stopped) break;
    const std::int64_t step_start = bus::NowNs();
    TelemetryRow& row = rows[static_cast<std::size_t>(k)];
    row.tick = static_cast<std::uint64_t>(k);
    row.t = simulator.time();
    const int switches_before = sum.switch_count;
    if (use == CommandUse::kOnTime) {
      ApplyOnTime(k, row, loop, sum);
    } else {
      ApplyWithoutCommand(loop, sum);
    }
    for (Index j = 0; j < nq; ++j) row.tau[static_cast<std::size_t>(j)] = tau[j];
    // |τ_k − τ_{k−1}|∞ / h and its joint, once per tick: for the switches and
    // both maxima below.
    double rate = 0.0;
    Index rate_joint = -1;
    if (k > 0 && nq > 0) rate = (tau - prev_tau).cwiseAbs().maxCoeff(&rate_joint) / loop.h;
    if (k > 0) {
      // Compared over the stand criteria's window (after landing), as max_dtau_dt.
      if (sum.switch_count == switches_before && monitor.in_window()) {
        sum.max_dtau_dt_without_switch = std::max(sum.max_dtau_dt_without_switch, rate);
      }
      for (int i = switches_before; i < sum.switch_count; ++i) sum.Switch(i).dtau_dt = rate;
    }

    const StepStatus status = simulator.Step(tau);
    ++sum.ticks;
    counters.last_tick.store(static_cast<std::uint64_t>(k), std::memory_order_relaxed);
    if (status != StepStatus::kOk) {
      loop.diverged = true;
      loop.diverged_reason = std::string("simulator: ") + ToString(status) + " at tick " +
                             std::to_string(k);
      ++k;
      break;
    }
    const RobotState& now = simulator.state();
    const bool standing = monitor.Update(now, simulator.contacts());
    RecordStep(k, now, rate, rate_joint, monitor, row, sum);
    prev_tau = tau;
    if (!standing) {
      loop.fell = true;
      ++k;
      break;
    }
    if (loop.consecutive >= options.max_missed) {
      loop.lost = true;
      ++k;
      break;
    }
    EndTick(k, status, step_start, loop, sum);
    if (options.progress && (k + 1) % loop.progress_every == 0) LogProgress(now, row, sum);
  }
  return k;
}

CommandUse SimNode::Impl::TakeCommand(long k, const std::function<bool()>& stop, TickLoop& loop,
                                      SimSummary& sum) {
  std::unique_lock<std::mutex> lock(inbox->mutex);
  if (loop.realtime) {
    if (k > 0) {
      lock.unlock();
      SleepUntil(loop.period_start);
      lock.lock();
    }
  } else if (k > 0) {
    const std::int64_t deadline = bus::NowNs() + loop.timeout_ns;
    if (loop.state_resend_ns > 0) {
      // Re-publish state k every state_resend_ms until command k comes
      // (a lossy link: the state or the command was lost), or the timeout.
      bool resent = false;
      while (!Wait(lock, std::min(deadline, bus::NowNs() + loop.state_resend_ns), stop,
                   &loop.stopped) &&
             !loop.stopped && bus::NowNs() < deadline) {
        lock.unlock();  // never write while holding the slot (AwaitController)
        bus::StampPublished(state_msg.header(), bus::Stage::kSimulator);
        writer.Write(state_msg);
        lock.lock();
        ++sum.state_resends;
        resent = true;
      }
      if (resent) ++sum.resent_ticks;
    } else {
      Wait(lock, deadline, stop, &loop.stopped);
    }
    if (loop.stopped) return CommandUse::kMissed;
  }
  CommandUse use = CommandUse::kMissed;
  loop.late_fresh = false;
  if (inbox->have) {
    command = inbox->slot;
    inbox->have = false;
    inbox->have_late = false;
    use = CommandUse::kOnTime;
  } else {
    use = loop.realtime ? CommandUse::kLate : CommandUse::kMissed;
    if (loop.realtime && inbox->have_late) {
      command = inbox->late;  // command k-1 (or older): newer than what is held
      inbox->have_late = false;
      loop.late_fresh = true;
    }
  }
  inbox->rows[static_cast<std::size_t>(k)].use = use;
  inbox->Await(static_cast<std::uint64_t>(k + 1));
  return use;
}

void SimNode::Impl::ApplyOnTime(long k, TelemetryRow& row, TickLoop& loop, SimSummary& sum) {
  bus::StageCounters& counters = reporter.counters();
  loop.consecutive = 0;
  const std::int64_t arrival = command.header().received_ns()[kSim];
  const double gap_ms =
      loop.last_arrival_ns > 0 ? 1e-6 * static_cast<double>(arrival - loop.last_arrival_ns) : 0.0;
  if (k > 0) sum.max_gap_ms = std::max(sum.max_gap_ms, gap_ms);
  TrackInstances(command.header(), k, gap_ms, arrival, loop.last_instance, sum);
  loop.last_arrival_ns = arrival;
  for (Index j = 0; j < nq; ++j) tau[j] = command.tau()[static_cast<std::size_t>(j)];
  held = tau;
  loop.have_held = true;
  row.mode = static_cast<int>(command.mode());
  row.reason = static_cast<int>(command.reason());
  switch (command.mode()) {
    case 0:
      ++sum.normal;
      break;
    case 1:
      ++sum.fallback;
      counters.fallbacks.fetch_add(1, std::memory_order_relaxed);
      break;
    default:
      ++sum.safe;
      counters.safe.fetch_add(1, std::memory_order_relaxed);
      break;
  }
  const std::uint32_t p1 = command.phase1_status();
  if ((p1 != kPhaseSolved && p1 != kPhaseNone) || command.reason() == kReasonPhase1Failed) {
    ++sum.solver_failures;
  }
}

void SimNode::Impl::ApplyWithoutCommand(TickLoop& loop, SimSummary& sum) {
  reporter.counters().failures.fetch_add(1, std::memory_order_relaxed);
  if (loop.realtime) {
    ++sum.late_commands;
    if (loop.late_fresh) {
      for (Index j = 0; j < nq; ++j) held[j] = command.tau()[static_cast<std::size_t>(j)];
      loop.have_held = true;
      ++sum.late_applied;
      // A late command that came since the last tick: the controller is
      // there, only slower than the period (a link whose round trip is
      // longer than h makes every command late). Only ticks with no new
      // command at all count toward controller_lost.
      loop.consecutive = 0;
    } else {
      ++loop.consecutive;
    }
    if (loop.have_held) {
      tau = held;
    } else {
      tau.setZero();
    }
  } else {
    ++loop.consecutive;
    ++sum.missed_ticks;
    tau.setZero();  // the watchdog cuts torque
  }
  sum.max_consecutive_missed = std::max(sum.max_consecutive_missed, loop.consecutive);
}

void SimNode::Impl::RecordStep(long k, const RobotState& now, double rate, Index rate_joint,
                               const sim::StandMonitor& monitor, TelemetryRow& row,
                               SimSummary& sum) const {
  row.base_x = now.p_WB.x();
  row.base_y = now.p_WB.y();
  row.base_z = now.p_WB.z();
  row.height_error = now.p_WB.z() - setup.height;
  row.tilt_deg = monitor.tilt_deg();
  if (monitor.in_window() && k > 0 && rate > sum.max_dtau_dt) {
    sum.max_dtau_dt = rate;
    sum.max_dtau_joint = static_cast<int>(rate_joint);
    sum.max_dtau_time = row.t;
  }
}

void SimNode::Impl::EndTick(long k, StepStatus status, std::int64_t step_start, TickLoop& loop,
                            SimSummary& sum) {
  std::int64_t paused_ns = 0;  // not part of the step's time
  if (sum.lockstep_rt_pause > 0.0) {
    const std::int64_t now_ns = bus::NowNs();
    SleepUntil(now_ns + static_cast<std::int64_t>(sum.lockstep_rt_pause *
                                                  static_cast<double>(now_ns - loop.tick_start)));
    loop.tick_start = bus::NowNs();
    paused_ns = loop.tick_start - now_ns;
  }
  if (sum.lockstep_max_rtf > 0.0) {  // not before tick k + 1's wall time at that rate
    const std::int64_t now_ns = bus::NowNs();
    const std::int64_t due =
        loop.pace_start + static_cast<std::int64_t>(static_cast<double>((k + 1) * h_ns) /
                                                     sum.lockstep_max_rtf);
    if (due > now_ns) {
      SleepUntil(due);
      loop.tick_start = bus::NowNs();
      paused_ns += loop.tick_start - now_ns;
    }
  }
  if (k + 1 < ticks) Publish(static_cast<std::uint64_t>(k + 1), status);
  const std::int64_t step_end = bus::NowNs();
  const double us = 1e-3 * static_cast<double>(step_end - step_start - paused_ns);
  step_us[static_cast<std::size_t>(k)] = us;
  reporter.AddCompute(us);
  if (loop.realtime) {
    loop.period_start += h_ns;  // the period that steps tick k + 1
    if (step_end > loop.period_start) {
      ++sum.overruns;
      loop.period_start = step_end + h_ns;  // restart the clock: no catch-up bursts
    }
    if (k + 1 < ticks) {
      inbox->rows[static_cast<std::size_t>(k + 1)].budget_us =
          1e-3 * static_cast<double>(loop.period_start - step_end);
    }
  }
}

void SimNode::Impl::LogProgress(const RobotState& now, const TelemetryRow& row,
                                const SimSummary& sum) {
  long late_arrivals = 0;
  {
    std::lock_guard<std::mutex> lock(inbox->mutex);
    late_arrivals = inbox->late_arrivals;
  }
  bus::Log(bus::LogLevel::kInfo,
           "t %6.2f s  height error %+8.5f m  tilt %6.3f deg  modes %ld/%ld/%ld  "
           "missed %ld  late %ld (arrived %ld)  overruns %ld",
           now.time, row.height_error, row.tilt_deg, sum.normal, sum.fallback, sum.safe,
           sum.missed_ticks, sum.late_commands, late_arrivals, sum.overruns);
}

void SimNode::Impl::CollectCommandCounts(bool realtime, SimSummary& sum) {
  {
    std::lock_guard<std::mutex> lock(inbox->mutex);
    inbox->accepting = false;
    sum.commands_received = inbox->received;
    sum.stale_commands = inbox->stale;
    sum.duplicate_commands = inbox->duplicates;
    sum.rejected_commands = inbox->rejected;
    sum.late_arrivals = inbox->late_arrivals;
    sum.early_commands = inbox->early_used;
  }
  if (realtime) sum.missed_ticks = std::max<long>(0, sum.late_commands - sum.late_arrivals);
  sum.safe_ticks = sum.safe;
  sum.fallback_ticks = sum.fallback;
}

void SimNode::Impl::SummarizeRun(std::int64_t t_started, std::int64_t t_end, const Vector3& p_start,
                                 const sim::StandMonitor& monitor, SimSummary& sum) {
  const std::vector<TelemetryRow>& rows = inbox->rows;
  sum.simulated_s = simulator.time();
  sum.wall_s = 1e-9 * static_cast<double>(t_end - t_started);
  sum.real_time_factor = sum.wall_s > 0.0 ? sum.simulated_s / sum.wall_s : 0.0;
  sum.window_start_s = monitor.window_start();
  sum.base_height_error_m = monitor.max_height_error();
  sum.tilt_deg = monitor.max_tilt_deg();
  sum.foot_slip_m = monitor.max_foot_slip();
  sum.foot_slip_window_s = monitor.slip_window();
  sum.foot_slip_stance_m = monitor.max_foot_slip_stance();
  sum.foot_slide_m = monitor.max_foot_slide();
  BaseTravel(p_start, rows, rows_used, setup.config.h, sum);
  if (sum.max_dtau_joint >= 0) {
    sum.max_dtau_joint_name = setup.model.joint_names()[static_cast<std::size_t>(sum.max_dtau_joint)];
  }
  for (int m = 0; m < kMetricCount; ++m) {
    scratch.clear();
    // From tick 1: command 0 answers one of the states re-sent during
    // discovery, so its latency measures the startup, not the chain.
    for (long i = 1; i < rows_used; ++i) {
      const double v = rows[static_cast<std::size_t>(i)].latency_us[static_cast<std::size_t>(m)];
      if (std::isfinite(v)) scratch.push_back(v);
    }
    sum.latency[static_cast<std::size_t>(m)] = Summarize(scratch);
  }
  scratch.clear();
  for (long i = 0; i < rows_used; ++i) {
    if (step_us[static_cast<std::size_t>(i)] > 0.0) scratch.push_back(step_us[static_cast<std::size_t>(i)]);
  }
  const bus::LatencySummary st = bus::Summarize(scratch);
  sum.step_median_us = st.median;
  sum.step_max_us = st.max;
}

void SimNode::Impl::Conclude(long k, const TickLoop& loop, const sim::StandMonitor& monitor,
                             SimSummary& sum) {
  if (loop.stopped) {
    sum.verdict = RunVerdict::kInterrupted;
    sum.reason = "stopped at tick " + std::to_string(k) + " of " + std::to_string(ticks);
  } else if (loop.diverged) {
    sum.verdict = RunVerdict::kDiverged;
    sum.reason = loop.diverged_reason;
  } else if (loop.fell) {
    sum.verdict = RunVerdict::kFell;
    sum.reason = monitor.reason();
  } else if (loop.lost) {
    sum.verdict = RunVerdict::kControllerLost;
    sum.reason = "controller lost: " + std::to_string(loop.consecutive) +
                 " consecutive ticks without a command, at t = " +
                 std::to_string(simulator.time()) + " s";
  } else {
    std::string reason;
    const sim::Verdict v = monitor.Finish("", &reason);
    sum.verdict = v == sim::Verdict::kStood        ? RunVerdict::kStood
                  : v == sim::Verdict::kOutOfBounds ? RunVerdict::kOutOfBounds
                                                      : RunVerdict::kFell;
    sum.reason = reason;
  }
}

namespace {
/// One CSV field of µs: ",12.345", or ",nan" when unknown (the plots' missing value).
void PrintMicroseconds(FILE* f, double us) {
  if (std::isfinite(us)) {
    std::fprintf(f, ",%.3f", us);
  } else {
    std::fprintf(f, ",nan");
  }
}
}  // namespace

void SimNode::Impl::WriteCsv(const std::string& path) const {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error(path + ": cannot write the telemetry file");
  std::fprintf(f, "tick,t,base_z,height_error,tilt_deg,mode,reason,command");
  for (int m = 0; m < kMetricCount; ++m) std::fprintf(f, ",%s_us", MetricName(m));
  // tau_<joint name>: the plot's legend names the joints (model joint order).
  for (Index j = 0; j < nq; ++j) {
    std::fprintf(f, ",tau_%s", setup.model.joint_names()[static_cast<std::size_t>(j)].c_str());
  }
  // Last, so the plots' column numbers hold.
  std::fprintf(f, ",base_x,base_y,budget_us\n");
  std::lock_guard<std::mutex> lock(inbox->mutex);
  for (long i = 0; i < rows_used; ++i) {
    const TelemetryRow& r = inbox->rows[static_cast<std::size_t>(i)];
    std::fprintf(f, "%llu,%.6f,%.9g,%.9g,%.6g,%d,%d,%d", static_cast<unsigned long long>(r.tick),
                 r.t, r.base_z, r.height_error, r.tilt_deg, r.mode, r.reason,
                 static_cast<int>(r.use));
    for (double v : r.latency_us) PrintMicroseconds(f, v);
    for (Index j = 0; j < nq; ++j) std::fprintf(f, ",%.9g", r.tau[static_cast<std::size_t>(j)]);
    std::fprintf(f, ",%.9g,%.9g", r.base_x, r.base_y);
    PrintMicroseconds(f, r.budget_us);
    std::fputc('\n', f);
  }
  // A full disk shows as a failed write (ENOSPC), here or at the close's flush:
  // the error names the file and the reason, it is never ignored.
  int err = std::ferror(f) != 0 ? errno : 0;
  if (std::fflush(f) != 0 && err == 0) err = errno != 0 ? errno : EIO;
  if (std::fclose(f) != 0 && err == 0) err = errno != 0 ? errno : EIO;
  if (err != 0) {
    throw std::runtime_error(path + ": writing the telemetry failed: " + std::strerror(err));
  }
}

SimNode::SimNode(const config::StandConfig& config, bus::Bus& bus, const SimNodeOptions& options)
    : impl_(std::make_unique<Impl>(config, bus, options)) {}
SimNode::~SimNode() = default;
SimSummary SimNode::Run(const std::function<bool()>& stop) { return impl_->Run(stop); }
const std::vector<TelemetryRow>& SimNode::telemetry() const { return impl_->inbox->rows; }
void SimNode::WriteTelemetryCsv(const std::string& path) const { impl_->WriteCsv(path); }
bus::StageCounters& SimNode::counters() { return impl_->reporter.counters(); }
void SimNode::PublishReport() { impl_->reporter.Publish(); }
std::string SimNode::ReportJson() { return impl_->reporter.Json(); }
const model::Model& SimNode::model() const { return impl_->setup.model; }
const RobotState& SimNode::nominal() const { return impl_->setup.nominal; }
double SimNode::nominal_height() const { return impl_->setup.height; }
long SimNode::planned_ticks() const { return impl_->ticks; }

// ---- summary ----

std::string ToJson(const SimSummary& s) {
  nlohmann::json j;
  j["verdict"] = ToString(s.verdict);
  j["reason"] = s.reason;
  j["robot"] = s.robot;
  j["config"] = s.config;
  j["timing"] = ToString(s.timing);
  j["motion"] = s.motion;
  j["ticks"] = s.ticks;
  j["h_s"] = s.h;
  j["simulated_s"] = s.simulated_s;
  j["wall_s"] = s.wall_s;
  j["startup_s"] = s.startup_s;
  j["real_time_factor"] = s.real_time_factor;
  j["nominal_height_m"] = s.nominal_height_m;
  j["window_start_s"] = s.window_start_s;
  j["base_height_error_m"] = s.base_height_error_m;
  j["tilt_deg"] = s.tilt_deg;
  j["foot_slip_m"] = s.foot_slip_m;
  j["foot_slip_window_s"] = s.foot_slip_window_s;
  j["foot_slip_stance_m"] = s.foot_slip_stance_m;
  j["foot_slide_m"] = s.foot_slide_m;
  j["base_start_p_W_m"] = {s.base_start_p_W[0], s.base_start_p_W[1], s.base_start_p_W[2]};
  j["base_end_p_W_m"] = {s.base_end_p_W[0], s.base_end_p_W[1], s.base_end_p_W[2]};
  j["base_travel_m"] = s.base_travel_m;
  j["base_velocity_last_s_m_s"] = {s.base_velocity_last_s[0], s.base_velocity_last_s[1]};
  j["max_dtau_dt_Nm_per_s"] = s.max_dtau_dt;
  j["max_dtau_dt_joint"] = s.max_dtau_joint_name;
  j["max_dtau_dt_t_s"] = s.max_dtau_time;
  nlohmann::json lat = nlohmann::json::object();
  for (int m = 0; m < kMetricCount; ++m) {
    const OrderStats& l = s.latency[static_cast<std::size_t>(m)];
    lat[MetricName(m)] = {{"count", l.count},
                          {"min_us", l.min},
                          {"median_us", l.median},
                          {"p99_us", l.p99},
                          {"max_us", l.max}};
  }
  j["latency"] = lat;
  j["commands_received"] = s.commands_received;
  j["missed_ticks"] = s.missed_ticks;
  j["late_commands"] = s.late_commands;
  j["late_arrivals"] = s.late_arrivals;
  j["late_applied"] = s.late_applied;
  j["stale_commands"] = s.stale_commands;
  j["duplicate_commands"] = s.duplicate_commands;
  j["early_commands"] = s.early_commands;
  j["startup_safe_commands"] = s.startup_safe_commands;
  j["rejected_commands"] = s.rejected_commands;
  j["max_consecutive_missed"] = s.max_consecutive_missed;
  j["state_resends"] = s.state_resends;
  j["resent_ticks"] = s.resent_ticks;
  j["overruns"] = s.overruns;
  j["modes"] = {{"normal", s.normal}, {"fallback", s.fallback}, {"safe", s.safe}};
  j["solver_failures"] = s.solver_failures;
  j["safe_ticks"] = s.safe_ticks;
  j["fallback_ticks"] = s.fallback_ticks;
  j["step_us"] = {{"median", s.step_median_us}, {"max", s.step_max_us}};
  j["max_command_gap_ms"] = s.max_gap_ms;
  j["lockstep_rt_pause"] = s.lockstep_rt_pause;
  j["lockstep_max_rtf"] = s.lockstep_max_rtf;
  j["max_dtau_dt_without_switch_Nm_per_s"] = s.max_dtau_dt_without_switch;
  nlohmann::json inst = nlohmann::json::object();
  for (std::size_t st = kEst; st <= kAct; ++st) {
    nlohmann::json per = nlohmann::json::object();
    for (const auto& slot : s.instance_ticks[st]) {
      if (slot.second > 0) per[std::to_string(slot.first)] = slot.second;
    }
    inst[bus::ToString(static_cast<bus::Stage>(st))] = per;
  }
  j["instances"] = inst;
  // A stage's instance that changed and came back within kCoverWindowNs is
  // a cover (bus::OwnerRule: a standby answered a late owner's ticks, the
  // owner kept its input); covers are listed apart from the switches that
  // stayed. Only a pair of consecutive listed switches of one stage counts.
  constexpr std::int64_t kCoverWindowNs = 200'000'000;
  std::vector<bool> in_cover(static_cast<std::size_t>(std::max(s.switch_count, 0)), false);
  nlohmann::json covers = nlohmann::json::array();
  for (int i = 0; i < s.switch_count; ++i) {
    if (!s.IsSwitchKept(i) || in_cover[static_cast<std::size_t>(i)]) continue;
    const InstanceSwitch& x = s.Switch(i);
    for (int k = i + 1; k < s.switch_count && s.IsSwitchKept(k); ++k) {
      const InstanceSwitch& y = s.Switch(k);
      if (y.stage != x.stage) continue;
      if (y.from == x.to && y.to == x.from && y.arrival_ns - x.arrival_ns <= kCoverWindowNs) {
        in_cover[static_cast<std::size_t>(i)] = in_cover[static_cast<std::size_t>(k)] = true;
        covers.push_back({{"stage", bus::ToString(static_cast<bus::Stage>(x.stage))},
                          {"owner", x.from},
                          {"by", x.to},
                          {"tick", x.tick},
                          {"ticks", y.tick - x.tick},
                          {"ms", 1e-6 * static_cast<double>(y.arrival_ns - x.arrival_ns)}});
      }
      break;  // the stage's next switch: a cover's end or not
    }
  }
  nlohmann::json sw = nlohmann::json::array();
  for (int i = 0; i < s.switch_count; ++i) {
    if (!s.IsSwitchKept(i) || in_cover[static_cast<std::size_t>(i)]) continue;
    const InstanceSwitch& x = s.Switch(i);
    sw.push_back({{"stage", bus::ToString(static_cast<bus::Stage>(x.stage))},
                  {"from", x.from},
                  {"to", x.to},
                  {"tick", x.tick},
                  {"gap_ms", x.gap_ms},
                  {"arrival_monotonic_ns", x.arrival_ns},
                  {"used_monotonic_ns", x.used_ns},
                  {"dtau_dt_Nm_per_s", x.dtau_dt}});
  }
  j["instance_switches"] = sw;
  j["instance_covers"] = covers;
  j["instance_switch_count"] = s.switch_count;
  j["instance_switches_not_kept"] =
      s.switch_count - static_cast<int>(sw.size()) - 2 * static_cast<int>(covers.size());
  return j.dump();
}

}  // namespace stance::sim
