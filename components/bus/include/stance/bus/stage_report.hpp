// A stage's counters and compute times, published on stance/stage_report
// once per second and printed as one JSON line at exit (docs/topics.md says
// what each counter counts).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

#include "stance/bus/bus.hpp"
#include "stance/bus/latency_window.hpp"
#include "stance/bus/node_options.hpp"

namespace stance::bus {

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
  /// Inputs refused for their content (StageReporter::Rejected, by reason).
  std::atomic<std::uint64_t> rejected{0};
  /// Inputs refused because their tick jumped too far ahead (TickGate).
  std::atomic<std::uint64_t> tick_jumps{0};
  /// Times an input followed a new tick sequence (TickGate::resynchronized).
  std::atomic<std::uint64_t> resyncs{0};
};

/// Counters and compute times of one stage, published on stance/stage_report
/// once per second (Publish() from the main thread) and logged at exit.
class StageReporter {
 public:
  StageReporter(Bus& bus, Stage stage, const NodeOptions& options);
  StageCounters& counters() { return counters_; }
  /// One tick's compute time, input taken → output written [µs]. Any thread.
  void AddCompute(double microseconds);
  /// An input refused for its content: counted in `rejected` and by reason
  /// (the text up to its first ':' or '[', e.g. "M" for "M: non-finite
  /// entry"; at most kReasonSlots distinct, then "other"); the full text is
  /// the report's last_reject_reason. The first of each reason, and every
  /// 1000th, is logged (WARN). Any thread; allocation-free.
  void Rejected(const char* reason, std::uint64_t tick);
  /// Writes a StageReport (and returns it).
  msg::StageReport Publish();
  /// The report as one JSON line, for the log at exit.
  std::string Json();

 private:
  msg::StageReport Fill();
  static constexpr std::size_t kReasonSlots = 16, kReasonChars = 48;
  struct ReasonCount {
    char key[kReasonChars] = {};
    std::uint64_t count = 0;
  };
  Stage stage_;
  NodeOptions options_;
  Writer<msg::StageReport> writer_;
  StageCounters counters_;
  std::mutex mutex_;
  ReasonCount reasons_[kReasonSlots + 1];  // the last one: "other"
  char last_reason_[kReasonChars] = {};
  LatencyWindow window_;
  LatencySummary all_time_;
};

}  // namespace stance::bus
