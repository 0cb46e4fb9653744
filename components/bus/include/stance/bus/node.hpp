// What every stance node shares. The parts, each in its header:
//
//   node_options.hpp  the common flags, InputError and the exit codes
//   log.hpp           the log lines
//   stage_report.hpp  the counters and the stage report (1 Hz, and at exit)
//   stage_input.hpp   an input: its reader (one upstream instance, by an
//                     OwnerArbiter) and the first steps of its callback
//                     (StageInput: tick admitted, re-sends dropped)
//   tick_join.hpp     inputs of several topics paired by tick (TickJoin)
//   stage_output.hpp  the output: writer, stamps, re-sends (republisher.hpp)
//
// and here: signal handling, the main loop of a stage and its main().
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

#include <CLI/CLI.hpp>

#include "stance/bus/bus.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/owner_arbiter.hpp"
#include "stance/bus/republisher.hpp"
#include "stance/bus/stage_input.hpp"
#include "stance/bus/stage_output.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/bus/stamps.hpp"
#include "stance/bus/tick_join.hpp"

namespace stance::bus {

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

/// One log line with a Republisher's re-sends, when it is on.
template <class Msg>
void LogResends(const Republisher<Msg>& again) {
  if (!again.enabled() && !again.watching()) return;
  Log(LogLevel::kInfo, "re-sent %llu outputs (%llu on a release of the owner)",
      static_cast<unsigned long long>(again.count()),
      static_cast<unsigned long long>(again.released_count()));
}

/// The end of a stage's main(): ServeUntilStopped (polling `out`'s
/// Republisher when it is enabled), then the bus stopped, `stopped` (when
/// given: what else the stage must stop once no callback runs), a last
/// report, the re-sends and the "stopped" log line with the counters
/// (`detail`, when given, before them: "stopped (DETAIL): {...}"). Returns
/// kExitOk.
template <class Msg>
int ServeStage(Signals& signals, Bus& dds, StageReporter& report, StageOutput<Msg>& out,
               const std::function<void()>& stopped = {},
               const std::function<std::string()>& detail = {}) {
  ServeUntilStopped(signals, report, [&out] { return out.downstream(); }, PollOf(out.again()));
  dds.Stop();
  if (stopped) stopped();
  report.Publish();
  LogResends(out.again());
  if (detail) {
    Log(LogLevel::kInfo, "stopped (%s): %s", detail().c_str(), report.Json().c_str());
  } else {
    Log(LogLevel::kInfo, "stopped: %s", report.Json().c_str());
  }
  return kExitOk;
}

/// Runs `body` and maps exceptions to exit codes (InputError and CLI errors
/// 2, BusError 3, anything else 1), logging the message.
int RunGuarded(const std::function<int()>& body);

/// The end of every stage's main(): parses the command line (--help exits 0,
/// a bad option 2), names the log lines after the instance, then runs `body`
/// under RunGuarded.
int RunNode(CLI::App& app, int argc, char** argv, const NodeOptions& options, const char* stage,
            const std::function<int()>& body);

}  // namespace stance::bus
