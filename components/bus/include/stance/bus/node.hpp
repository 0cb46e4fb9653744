// What every stance node shares: the common flags (DDS domain, QoS file,
// transport, ownership strength, instance name, a config file), signal
// handling for a clean shutdown, a small thread-safe logger, the stage report
// each node publishes once per second, and the exit codes:
//
//   0  stopped cleanly (SIGINT/SIGTERM, or the run finished)
//   1  runtime failure (the node could not go on)
//   2  bad input: flags, config file, robot model (the message names which)
//   3  DDS setup failed (profiles file, participant, topics)
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include <CLI/CLI.hpp>

#include "stance/bus/bus.hpp"
#include "stance/bus/latency_window.hpp"
#include "stance/bus/stamps.hpp"

namespace stance::bus {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDds = 3;

/// Thrown for bad flags or config values; what() names the flag or field.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NodeOptions {
  BusOptions bus;
  /// Ownership strength of this instance's writers; also its id in the stamps.
  int strength = 10;
  /// Re-send the last output once after this long without a newer one [ms]; 0: never.
  double republish_ms = 0.0;
  /// Instance name for logs and reports; default "<stage>#<strength>".
  std::string name;
  bool verbose = false;
};

/// Adds --domain, --qos, --transport, --strength, --name, --verbose and
/// --config FILE (CLI11's TOML/INI config: `key = value` per flag name).
void AddNodeOptions(CLI::App& app, NodeOptions& options);
/// Adds --republish-ms (the controller stages: see Republisher).
void AddRepublishOption(CLI::App& app, NodeOptions& options);

// ---- signals ----

/// Blocks SIGINT and SIGTERM in the calling thread. Construct it first in
/// main(), before any thread exists, so every thread inherits the mask and
/// only Wait() sees the signals.
class Signals {
 public:
  Signals();
  /// Waits up to `seconds`; returns the signal received, or 0 on timeout.
  int Wait(double seconds);
  bool stop_requested() const { return stop_.load(); }
  /// Lets another thread end the node as if a signal had arrived.
  void RequestStop() { stop_.store(true); }

 private:
  std::atomic<bool> stop_{false};
};

// ---- logging ----

enum class LogLevel { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };
/// Names the node in every line; lines below `level` are dropped.
void SetLogIdentity(const std::string& name, LogLevel level);
/// printf-style; one line on stderr: "12:00:01.234567 phase1#10 WARN message".
void Log(LogLevel level, const char* format, ...) __attribute__((format(printf, 2, 3)));

// ---- stage report ----

struct StageCounters {
  std::atomic<std::uint64_t> last_tick{0};
  std::atomic<std::uint64_t> inputs{0};
  std::atomic<std::uint64_t> outputs{0};
  std::atomic<std::uint64_t> stale{0};
  /// Re-sends of a sample already taken (RepeatFilter), dropped.
  std::atomic<std::uint64_t> repeats{0};
  std::atomic<std::uint64_t> mismatched{0};
  std::atomic<std::uint64_t> failures{0};
  std::atomic<std::uint64_t> fallbacks{0};
  std::atomic<std::uint64_t> safe{0};
};

/// Counters and compute times of one stage, published on stance/stage_report
/// once per second (Publish() from the main thread) and logged at exit.
class StageReporter {
 public:
  StageReporter(Bus& bus, Stage stage, const NodeOptions& options);
  StageCounters& counters() { return counters_; }
  /// One tick's compute time, input taken → output written [µs]. Any thread.
  void AddCompute(double microseconds);
  /// Writes a StageReport (and returns it).
  msg::StageReport Publish();
  /// The report as one JSON line, for the log at exit.
  std::string Json();

 private:
  msg::StageReport Fill();
  Stage stage_;
  NodeOptions options_;
  Writer<msg::StageReport> writer_;
  StageCounters counters_;
  std::mutex mutex_;
  LatencyWindow window_;
  LatencySummary all_time_;
};

/// Re-sends a stage's last output once when no newer one followed within a
/// delay (--republish-ms; 0: off). For failover: a standby's output for the
/// tick in flight when its primary died was dropped by the readers (the
/// primary still owned the topic); re-sent after the primary's deadline and
/// liveliness lease have expired, it is the standby's and gets through, and
/// that tick is not lost. The delay must exceed the deadline (a re-send
/// before it is dropped too). A downstream stage recognizes a re-send of a
/// sample it already took (RepeatFilter) and drops it, so a re-send never
/// makes a tick be computed twice. Sent() on the thread that wrote, Poll()
/// from the main loop.
template <class Msg>
class Republisher {
 public:
  Republisher(const Writer<Msg>& writer, double delay_ms)
      : writer_(writer), delay_ns_(static_cast<std::int64_t>(delay_ms * 1e6)) {}
  bool enabled() const { return delay_ns_ > 0; }
  void Sent(const Msg& sample) {
    if (!enabled()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = sample;
    due_ns_ = NowNs() + delay_ns_;
    pending_ = true;
  }
  /// Re-sends when due. Returns when to call it next (CLOCK_MONOTONIC ns):
  /// the pending re-send's time or, with none pending, the earliest a Sent()
  /// from now on could make one due. Sent() never makes one due sooner, so a
  /// loop that sleeps until then is never late.
  std::int64_t Poll() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::int64_t now = NowNs();
    if (pending_ && now >= due_ns_) {
      pending_ = false;
      if (writer_.Write(last_)) ++count_;
    }
    return pending_ ? due_ns_ : now + delay_ns_;
  }
  std::uint64_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }

 private:
  Writer<Msg> writer_;  // its own copy: the same DDS writer, its own failure count
  std::int64_t delay_ns_;
  mutable std::mutex mutex_;
  Msg last_;
  std::int64_t due_ns_ = 0;
  bool pending_ = false;
  std::uint64_t count_ = 0;
};

/// A stage's main loop, until SIGINT/SIGTERM: a StageReport every second,
/// and one log line "INFO serving: ..." as soon as the stage's output writer
/// has been matched by a reader (`output_matched()` > 0) and has written
/// since. That line is what a hot swap waits for before it retires the old
/// instance: "ready" only says the entities exist, "serving" that the
/// downstream stage receives this instance's output.
/// `poll`, when given, is called when it last said it is next due
/// (CLOCK_MONOTONIC ns: a Republisher's Poll), and at least every 50 ms.
void ServeUntilStopped(Signals& signals, StageReporter& report,
                       const std::function<int()>& output_matched,
                       const std::function<std::int64_t()>& poll = {});

/// `again.Poll` for ServeUntilStopped; empty when it has nothing to do.
template <class Msg>
std::function<std::int64_t()> PollOf(Republisher<Msg>& again) {
  if (!again.enabled()) return {};
  return [&again] { return again.Poll(); };
}

/// The end of a one-output stage's main(): ServeUntilStopped (polling
/// `again` when it is enabled), then the bus stopped, a last report and the
/// "stopped" log line with the counters. Returns kExitOk.
template <class Msg>
int ServeStage(Signals& signals, Bus& dds, StageReporter& report,
               const std::function<int()>& output_matched, Republisher<Msg>& again) {
  ServeUntilStopped(signals, report, output_matched, PollOf(again));
  dds.Stop();
  report.Publish();
  Log(LogLevel::kInfo, "stopped: %s", report.Json().c_str());
  return kExitOk;
}

/// Runs `body` and maps exceptions to exit codes (InputError and CLI errors
/// 2, BusError 3, anything else 1), logging the message.
int RunGuarded(const std::function<int()>& body);

/// The node's instance name: options.name or "<stage>#<strength>".
std::string InstanceName(const NodeOptions& options, const char* stage);

/// The end of every stage's main(): parses the command line (--help exits 0,
/// a bad option 2), names the log lines after the instance, then runs `body`
/// under RunGuarded.
int RunNode(CLI::App& app, int argc, char** argv, const NodeOptions& options, const char* stage,
            const std::function<int()>& body);

}  // namespace stance::bus
