// The simulator process's loop (stance-sim), as a library: the Simbody world
// of a robot config on the bus, publishing RobotState k and stepping with
// JointCommand k. docs/sim-node.md describes the behaviour, the telemetry CSV
// and the summary JSON; simulator/src/stance_sim_main.cpp is the thin main.
//
//   startup    RobotState tick 0 is published every start_resend_ms until
//              JointCommand tick 0 arrives (this covers discovery of the whole
//              chain) or start_timeout passes (verdict no_controller).
//   lockstep   per tick k: publish state k, wait up to command_timeout for
//              command k, step with it; when it does not come, count a missed
//              tick and step with ZERO torque (a motor driver's watchdog cuts
//              torque), and after max_missed consecutive misses end the run
//              (controller_lost).
//   realtime   a 1/h wall clock (clock_nanosleep, TIMER_ABSTIME, monotonic):
//              at the start of period k+1 step with command k if it arrived,
//              else count a late command and step with the newest command
//              that has arrived (command k-1 coming late, else the last one
//              applied; zero if none), as a motor driver holds the newest
//              command it has. Then publish state k+1. A step that ends after
//              the next period start is an overrun; the clock then restarts
//              from that moment (no back-to-back catch-up periods).
//              max_missed ticks in a row with no new command, neither in
//              time nor late, end the run (controller_lost); a controller
//              whose every command is late but comes is not lost.
//
// Commands arrive on Fast DDS's thread and are copied into a slot guarded by
// a mutex and a condition variable, keyed by tick: a command for a tick other
// than the one awaited is counted (stale, late or duplicate) and never used;
// one with non-finite torques, another joint count or a mode outside 0/1/2 is
// counted as rejected and never applied.
//
// Everything per tick is preallocated in the constructor (telemetry rows for
// duration/h ticks included): the loop allocates nothing once running.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stance/bus/bus.hpp"
#include "stance/core/order_stats.hpp"
#include "stance/bus/node.hpp"
#include "stance/model/model.hpp"
#include "stance/config/stand_config.hpp"

namespace stance::sim {

enum class Timing : std::uint32_t { kLockstep = 0, kRealtime = 1 };
const char* ToString(Timing timing);

/// How a run ended.
enum class RunVerdict : std::uint32_t {
  kStood = 0,           ///< Ran its duration; every stand criterion held.
  kOutOfBounds = 1,     ///< Ran its duration; a criterion was violated.
  kFell = 2,            ///< Beyond the fall limits (stopped early), or never landed.
  kControllerLost = 3,  ///< max_missed ticks in a row got no new command.
  kDiverged = 4,        ///< The simulation became non-finite.
  kInterrupted = 5,     ///< SIGINT/SIGTERM (or the caller's stop) before the end.
  kNoController = 6,    ///< No command for tick 0 within start_timeout.
};
const char* ToString(RunVerdict verdict);

/// stance-sim's exit code for a finished run: 0 stood; 4 out_of_bounds, fell,
/// controller_lost; 1 diverged, interrupted, no_controller.
inline constexpr int kExitNotStood = 4;
int ExitCode(RunVerdict verdict);

/// What was applied in a tick.
enum class CommandUse : int {
  kOnTime = 0,  ///< Command k, in time.
  kMissed = 1,  ///< Lockstep: no command k within the timeout; zero torque.
  kLate = 2,    ///< Realtime: no command k at the period start; the newest one held.
  kLateArrived = 3,  ///< As kLate, and command k came afterwards (discarded).
};

// The per-tick latencies (bus::Metric), in the order of the telemetry
// columns and the summary's "latency" object.
using bus::kMetricCount;
using bus::kStateToCommand;
using bus::kHopCommand;
using bus::MetricName;

/// The kernel's RT throttling lets SCHED_FIFO/RR tasks run at most
/// sched_rt_runtime_us of every sched_rt_period_us (950 of 1000 ms by
/// default), then stops them for the rest of the period. A lockstep set whose
/// stages are all SCHED_FIFO runs flat out, hits that limit and stalls for
/// about 50 ms once a second: long enough for the failover QoS's deadlines
/// and leases to expire on every topic. So a lockstep simulator under an RT
/// policy idles after each tick, with the whole set waiting on it, for the
/// fraction of the tick's wall time returned here, which keeps the set's RT
/// share 5 points under the limit: 1/(runtime/period − 0.05) − 1, i.e. 0.111
/// for the default limit; 0 when throttling is off (runtime < 0).
double LockstepRtPauseFor(long rt_runtime_us, long rt_period_us);

struct SimNodeOptions {
  bus::NodeOptions node;  ///< Strength (writer strength, instance id), name.
  Timing timing = Timing::kLockstep;
  double duration = -1.0;                   ///< [s]; < 0: the robot config's.
  std::optional<config::MotionType> motion;  ///< Overrides the config's motion.
  double command_timeout_ms = 50.0;         ///< Lockstep: wait for command k.
  long max_missed = 200;  ///< Consecutive ticks without a new command → controller_lost.
  double start_timeout = 30.0;     ///< [s] for command 0.
  double start_resend_ms = 20.0;   ///< State 0 is re-published this often at startup.
  /// Lockstep: while command k has not come, state k is re-published this
  /// often (0: off), for a lossy link: a lost state or command then costs one
  /// re-send, not the whole command timeout. Actuation answers a repeated state
  /// it already answered by sending that command again.
  double state_resend_ms = 0.0;
  bool progress = true;            ///< One log line per simulated second.
  /// Lockstep: idle this fraction of each tick's wall time before publishing
  /// the next state; < 0: automatic (enough to stay under the kernel's RT
  /// throttling limit when the simulator runs under SCHED_FIFO/RR, else 0).
  double lockstep_rt_pause = -1.0;
  /// Lockstep: never faster than this many times real time (0: as fast as
  /// the controller answers). A run that a stage is killed, frozen or swapped
  /// in at a wall-clock time needs it: on an idle host the 3 s runs of those
  /// tests ended in 1.1 s, before the kill.
  double lockstep_max_rtf = 0.0;
};

/// One tick k: the command used over [t, t + h] and the state at t + h.
struct TelemetryRow {
  std::uint64_t tick = 0;
  double t = 0.0;             ///< Simulated time at the start of the tick [s].
  double base_x = 0.0, base_y = 0.0;  ///< Base origin, W, at the end of the tick [m] (the CSV's last columns).
  double base_z = 0.0;        ///< At the end of the tick [m].
  double height_error = 0.0;  ///< base_z − nominal height (signed) [m].
  double tilt_deg = 0.0;
  int mode = -1;    ///< Mode of command k (−1: none in time).
  int reason = -1;  ///< Its reason (−1: none).
  CommandUse use = CommandUse::kMissed;
  /// Metric values [µs] from command k's stamps; NaN when a stamp is missing
  /// or the command never came.
  double latency_us[kMetricCount] = {};
  std::array<double, msg::MAX_JOINTS> tau{};  ///< Applied torques (first nq) [N·m, N].
  /// Realtime: from state k's publish to the start of the period that steps
  /// tick k, the controller's time to answer it [µs] (the period minus the
  /// simulator's own wake-up and step before); NaN in lockstep and for tick 0.
  /// A late command with a short budget was late for the simulator's sake.
  double budget_us = std::numeric_limits<double>::quiet_NaN();
};


/// The controller instance of a stage changed between two commands applied
/// in time (failover to a standby, or a hot swap): from the stamps
/// TickHeader.instance (each instance's --strength).
struct InstanceSwitch {
  int stage = 0;  ///< bus::Stage index (1 estimator … 4 actuation).
  std::uint32_t from = 0, to = 0;
  long tick = 0;        ///< First tick whose command came through `to`.
  double gap_ms = 0.0;  ///< Wall time since the previous command in time arrived.
  /// When that command arrived (CLOCK_MONOTONIC, ns: the clock of every
  /// process on the host, so a launcher's kill time can be subtracted).
  std::int64_t arrival_ns = 0;
  /// When the next stage on this command's path took `to`'s output as its
  /// input (CLOCK_MONOTONIC, ns: TickHeader.received_ns of the stage after,
  /// the command's arrival for actuation): when the new instance's output was
  /// first used, before the stages further down computed on it.
  std::int64_t used_ns = 0;
  double dtau_dt = 0.0;  ///< |τ_k − τ_{k−1}|∞ / h of the applied torques at that tick [N·m/s].
};
inline constexpr int kMaxInstanceSwitches = 256;
inline constexpr int kMaxInstancesPerStage = 4;

struct SimSummary {
  RunVerdict verdict = RunVerdict::kFell;
  std::string reason;
  std::string robot;
  std::string config;  ///< The robot config file.
  Timing timing = Timing::kLockstep;
  std::string motion;
  long ticks = 0;  ///< Ticks stepped.
  double h = 0.0;
  double simulated_s = 0.0;
  double wall_s = 0.0;     ///< From command 0's arrival to the end.
  double startup_s = 0.0;  ///< From Run() until command 0 arrived (discovery).
  double real_time_factor = 0.0;
  // Stand criteria, over the window after landing + settle (as stance-stand):
  double nominal_height_m = 0.0;
  double window_start_s = 0.0;
  double base_height_error_m = 0.0;
  double tilt_deg = 0.0;
  double foot_slip_m = 0.0;         ///< Over one slip window of a stance.
  double foot_slip_window_s = 0.0;  ///< criteria.slip_window.
  double foot_slip_stance_m = 0.0;  ///< Over a whole stance.
  double foot_slide_m = 0.0;
  // Where the base went (walking), world frame:
  std::array<double, 3> base_start_p_W{};  ///< Base origin before tick 0 [m].
  std::array<double, 3> base_end_p_W{};    ///< After the last tick stepped [m].
  double base_travel_m = 0.0;              ///< Horizontal distance start → end [m].
  /// Mean horizontal velocity (x, y) over the last simulated second (the
  /// whole run when shorter) [m/s].
  std::array<double, 2> base_velocity_last_s{};
  // Largest |τ_k − τ_{k−1}|∞ / h of the applied torques, over the window:
  double max_dtau_dt = 0.0;  ///< [N·m/s]
  int max_dtau_joint = -1;
  std::string max_dtau_joint_name;
  double max_dtau_time = 0.0;  ///< Start of tick k [s].
  std::array<OrderStats, kMetricCount> latency{};  ///< [µs]
  // Commands:
  long commands_received = 0;  ///< Every valid or invalid sample taken.
  long missed_ticks = 0;       ///< Lockstep: timeouts; realtime: commands that never came.
  long late_commands = 0;      ///< Realtime: ticks whose command was not there in time.
  long late_arrivals = 0;      ///< Realtime: commands that came after their period.
  long late_applied = 0;       ///< Realtime: late ticks stepped with such a late command.
  long stale_commands = 0;     ///< For a tick other than the one awaited.
  long duplicate_commands = 0;  ///< A second command for a tick (e.g. answers to state 0 re-sent).
  /// Commands for tick k + 1 that came while the simulator awaited command
  /// k, kept and applied at tick k + 1 (in commands_received): answers to a
  /// state of tick k + 1 that this simulator had not published yet, a sign
  /// of another writer on stance/robot_state.
  long early_commands = 0;
  /// Commands 0 in safe mode for want of inputs before the run started (not
  /// the controller yet: state 0 was sent again); in commands_received.
  long startup_safe_commands = 0;
  long rejected_commands = 0;   ///< Non-finite torque, wrong nq, mode not 0/1/2.
  /// The longest run of ticks without a new command: lockstep, missed
  /// ticks; realtime, late ticks on which no late command came either.
  long max_consecutive_missed = 0;
  long state_resends = 0;   ///< Lockstep: states re-published while waiting (state_resend_ms).
  long resent_ticks = 0;    ///< Ticks whose state was re-published at least once.
  long overruns = 0;  ///< Realtime: steps that ended after the next period start.
  long normal = 0, fallback = 0, safe = 0;  ///< Modes of the commands applied in time.
  long solver_failures = 0;
  long safe_ticks = 0, fallback_ticks = 0;
  double step_median_us = 0.0, step_max_us = 0.0;  ///< Simulator::Step + measurements.
  /// Commands applied in time, per stage and instance id (first ids seen).
  std::array<std::array<std::pair<std::uint32_t, long>, kMaxInstancesPerStage>, msg::STAGE_COUNT>
      instance_ticks{};
  /// Instance switches, in order: the first kMaxInstanceSwitches / 2 and the
  /// latest kMaxInstanceSwitches / 2 are kept (a failover's takeover comes
  /// last, after any storm of flaps), the ones between are only counted.
  std::array<InstanceSwitch, kMaxInstanceSwitches> switches{};
  int switch_count = 0;  ///< All switches, kept or not.
  /// Storage of switch number `index` (the latest half is a ring); read it
  /// only when IsSwitchKept(index).
  static std::size_t SwitchSlot(int index) {
    constexpr int half = kMaxInstanceSwitches / 2;
    return static_cast<std::size_t>(index < half ? index : half + (index - half) % half);
  }
  InstanceSwitch& Switch(int index) { return switches[SwitchSlot(index)]; }
  const InstanceSwitch& Switch(int index) const { return switches[SwitchSlot(index)]; }
  bool IsSwitchKept(int index) const {
    constexpr int half = kMaxInstanceSwitches / 2;
    return index >= 0 && index < switch_count && (index < half || index >= switch_count - half);
  }
  /// Lockstep under SCHED_FIFO/RR: the fraction of each tick's wall time the
  /// simulator idled to keep the set under the kernel's RT throttling limit.
  double lockstep_rt_pause = 0.0;
  double lockstep_max_rtf = 0.0;  ///< SimNodeOptions::lockstep_max_rtf (0 in realtime)
  double max_gap_ms = 0.0;  ///< Longest wall time between two commands applied in time.
  /// Largest |τ_k − τ_{k−1}|∞ / h over the window's ticks at which no
  /// instance switched: what a switch's dtau_dt compares with [N·m/s].
  double max_dtau_dt_without_switch = 0.0;
};

/// One JSON object on one line (docs/sim-node.md lists the keys).
std::string ToJson(const SimSummary& summary);

class SimNode {
 public:
  /// Builds the robot (RobotSetup), the simulator (h, μ of the config) at the
  /// nominal posture plus the drop height, the RobotState writer and the
  /// JointCommand reader on `bus`, and every per-tick buffer. Throws
  /// bus::InputError (bad options; the config's or model's errors, with the
  /// file and field) or bus::BusError. `bus` must outlive the node.
  SimNode(const config::StandConfig& config, bus::Bus& bus, const SimNodeOptions& options);
  ~SimNode();
  SimNode(const SimNode&) = delete;
  SimNode& operator=(const SimNode&) = delete;

  /// Runs once (startup, then duration / h ticks or until the run ends).
  /// `stop`, polled every tick and while waiting, ends the run early
  /// (verdict interrupted).
  SimSummary Run(const std::function<bool()>& stop = {});

  /// Rows of the ticks run (valid after Run()).
  const std::vector<TelemetryRow>& telemetry() const;
  /// The telemetry as CSV (docs/sim-node.md). Throws std::runtime_error.
  void WriteTelemetryCsv(const std::string& path) const;

  /// Live counters (atomics, any thread): last_tick, inputs (commands taken),
  /// outputs (states published), stale (stale, late and duplicate commands),
  /// mismatched (rejected commands), failures (missed or late ticks),
  /// fallbacks and safe (commands applied in those modes).
  bus::StageCounters& counters();
  /// Publishes the simulator's StageReport on stance/stage_report (any
  /// thread; stance-sim does it once per second from its signal thread), its
  /// compute time being Simulator::Step plus the measurements.
  void PublishReport();
  std::string ReportJson();

  const model::Model& model() const;
  const RobotState& nominal() const;
  double nominal_height() const;
  long planned_ticks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stance::sim
