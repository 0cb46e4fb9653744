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
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "stance/bus/bus.hpp"
#include "stance/bus/owner_arbiter.hpp"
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
  /// Also re-send it as soon as the output topic's readers release a silent
  /// owner (Republisher::WatchOwner).
  bool republish_on_release = false;
  /// Instance name for logs and reports; default "<stage>#<strength>".
  std::string name;
  bool verbose = false;
  /// How long an input waits for its owner's sample of a tick another
  /// instance of the upstream stage has sent, before it takes that one and
  /// the other instance owns the input [ms] (OwnerArbiter).
  double takeover_ms = 3.0;
};

/// Adds --domain, --qos, --transport, --strength, --name, --security DIR,
/// --identity NAME (default: options.bus.identity as given, the program's own
/// identity), --verbose and --config FILE (CLI11's TOML/INI config: `key =
/// value` per flag name).
void AddNodeOptions(CLI::App& app, NodeOptions& options);
/// Adds --republish-ms and --republish-on-release (the controller stages: see Republisher).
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
/// After `repeats` took the input `header` (IsRepeat() false): when it came
/// from another instance of the upstream stage than the one before it
/// (RepeatFilter::switched_from()), one INFO line, "input from estimator:
/// instance 10 -> 5 at tick 927, taken at T ns" (T: CLOCK_MONOTONIC), when
/// this stage first used the new instance's output; nothing otherwise.
/// deploy/bench-set --failover reads these lines.
void LogInputSwitch(const RepeatFilter& repeats, const msg::TickHeader& header,
                    std::int64_t taken_ns);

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
  /// Inputs refused for their content (StageReporter::Rejected, by reason).
  std::atomic<std::uint64_t> rejected{0};
  /// Inputs refused because their tick jumped too far ahead (TickGate).
  std::atomic<std::uint64_t> tick_jumps{0};
  /// Times an input followed a new tick sequence (TickGate::resynchronized).
  std::atomic<std::uint64_t> resyncs{0};
};

/// TickGate on one input of a stage: true to take the sample. A stale tick
/// counts in `stale`, a jump in `tick_jumps` (and logs the first of each run);
/// a resynchronization counts in `resyncs` and logs one WARN line naming
/// `input`. Called under the input's lock.
bool AdmitTick(TickGate& gate, std::uint64_t tick, StageCounters& counters, const char* input);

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
///
/// With a watch of the output topic (--republish-on-release, WatchOwner) it
/// also re-sends as soon as the readers release a silent owner, instead of
/// only after a delay timed from its own output. The watch is a reader of
/// its own with the downstream stage's QoS: it misses the owner's deadline,
/// or loses its liveliness, when they do, give or take a few hundred µs.
/// On each such release it re-sends the pending sample unless it is of an
/// earlier tick than the last one another instance got onto the topic (this
/// instance is behind). The pending tick may be the owner's last one: the
/// owner can die while it sends a sample to its readers one after the other,
/// and the watch may have got it while a downstream reader did not. A
/// reader that took the owner's sample of that tick drops the re-send
/// (RepeatFilter: the tick again from another instance), so a release after
/// a mere gap in the owner's output costs only the re-sends. It sends a
/// later tick than the owner's kMaxReleaseResends times (at once, kRetryNs
/// and 3·kRetryNs later: for a reader whose timer fired later and dropped
/// the first; a reader that took it drops the others as repeats), the
/// owner's last tick the last two of those times. A new Sent() ends that.
/// The re-sends are written from a thread of the
/// Republisher's: the release is reported on Fast DDS's timer thread, where
/// writing could deadlock.
template <class Msg>
class Republisher {
 public:
  static constexpr int kMaxReleaseResends = 3;
  static constexpr std::int64_t kRetryNs = 500'000;

  Republisher(const Writer<Msg>& writer, double delay_ms)
      : writer_(writer), delay_ns_(static_cast<std::int64_t>(delay_ms * 1e6)) {}
  /// As the node's options say: --republish-ms, and with
  /// --republish-on-release a watch of `topic` (the writer's) on `bus`, for
  /// stage `stage` (whose instance stamp tells this instance's samples apart).
  Republisher(Bus& bus, const Writer<Msg>& writer, const std::string& topic, Stage stage,
              const NodeOptions& options)
      : Republisher(writer, options.republish_ms) {
    if (options.republish_on_release) {
      WatchOwner(bus, topic, stage, static_cast<std::uint32_t>(options.strength));
    }
  }
  ~Republisher() {
    if (!watch_) return;
    {
      std::lock_guard<std::mutex> lock(watch_->mutex);
      watch_->stop = true;
    }
    watch_->wake.notify_one();
    thread_.join();
  }
  Republisher(const Republisher&) = delete;
  Republisher& operator=(const Republisher&) = delete;

  /// Watches `topic` (this writer's) with a reader on `bus` and re-sends on
  /// a release, as described above. `own_instance` is this instance's stamp
  /// in the headers' instance()[stage]. Once, before the first Sent().
  void WatchOwner(Bus& bus, const std::string& topic, Stage stage, std::uint32_t own_instance) {
    if (watch_) return;
    auto watch = std::make_shared<Watch>();
    watch_ = watch;
    const auto index = static_cast<std::size_t>(stage);
    // The state is shared with the reader's callbacks, which could come after
    // this Republisher is gone (until the bus is stopped).
    bus.MakeReader<Msg>(
        [watch, index, own_instance](const Msg& sample, std::int64_t) {
          // Its own samples say nothing about what the owner got through.
          if (sample.header().instance()[index] == own_instance) return;
          const std::uint64_t tick = sample.header().tick();
          if (!watch->any_seen.load() || tick > watch->latest_seen.load()) {
            watch->latest_seen.store(tick);
          }
          watch->any_seen.store(true);
        },
        topic,
        [watch] {
          {
            std::lock_guard<std::mutex> lock(watch->mutex);
            watch->released = true;
          }
          watch->wake.notify_one();
        });
    thread_ = std::thread([this] { WatchLoop(); });
  }
  bool enabled() const { return delay_ns_ > 0; }
  bool watching() const { return watch_ != nullptr; }
  /// The latest tick another instance got onto the topic, as the watch saw
  /// it (0 before any, or without a watch).
  std::uint64_t latest_tick_seen() const { return watch_ ? watch_->latest_seen.load() : 0; }
  void Sent(const Msg& sample) {
    if (!enabled() && !watching()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = sample;
    due_ns_ = enabled() ? NowNs() + delay_ns_ : std::numeric_limits<std::int64_t>::max();
    pending_ = true;
    release_resends_ = 0;
    skipped_first_ = false;
    sent_generation_.fetch_add(1);
  }
  /// Re-sends when due. Returns when to call it next (CLOCK_MONOTONIC ns):
  /// the pending re-send's time or, with none pending, the earliest a Sent()
  /// from now on could make one due. Sent() never makes one due sooner, so a
  /// loop that sleeps until then is never late.
  std::int64_t Poll() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::int64_t now = NowNs();
    if (pending_ && now >= due_ns_) {
      if (!watching()) pending_ = false;  // a watch may still re-send it on a release
      due_ns_ = std::numeric_limits<std::int64_t>::max();
      if (writer_.Write(last_)) ++count_;
    }
    return due_ns_ != std::numeric_limits<std::int64_t>::max() ? due_ns_ : now + delay_ns_;
  }
  /// Re-sends so far, timed and on a release.
  std::uint64_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }
  /// Re-sends on a release so far.
  std::uint64_t released_count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return released_count_;
  }

 private:
  struct Watch {
    std::atomic<bool> any_seen{false};
    std::atomic<std::uint64_t> latest_seen{0};  ///< latest tick of another instance
    std::mutex mutex;
    std::condition_variable wake;
    bool released = false, stop = false;
  };

  void WatchLoop() {
    std::int64_t retry_at = 0;  // the retry the last release or re-send asked for; 0: none
    std::uint64_t retry_generation = 0;  // of the output it is for (sent_generation_)
    for (;;) {
      bool retry = false;
      {
        std::unique_lock<std::mutex> lock(watch_->mutex);
        auto woken = [this] { return watch_->released || watch_->stop; };
        if (retry_at == 0) {
          watch_->wake.wait(lock, woken);
        } else {
          watch_->wake.wait_for(lock, std::chrono::nanoseconds(retry_at - NowNs()), woken);
        }
        if (watch_->stop) return;
        // A retry is for the output pending at its release. A newer output
        // voids it: retried, it would start that one's schedule of re-sends
        // with no release at all, and so on for every output after it.
        if (retry_at != 0 && sent_generation_.load() != retry_generation) retry_at = 0;
        retry = retry_at != 0 && NowNs() >= retry_at;
        // A release while a retry is due is the same one reported again (a
        // missed deadline and a lost liveliness come together): the retries
        // cover it.
        const bool release = watch_->released && retry_at == 0;
        watch_->released = false;
        if (!release && !retry) continue;
      }
      const Resend r = ResendOnRelease(retry);
      retry_at = r.retry_in_ns > 0 ? NowNs() + r.retry_in_ns : 0;
      retry_generation = r.generation;
      if (!r.sent) continue;
      Log(LogLevel::kInfo, "re-sent tick %llu on a release of the owner (%d of %d; the "
          "owner's last tick %llu)", static_cast<unsigned long long>(r.tick), r.nth, r.of,
          static_cast<unsigned long long>(r.seen));
    }
  }

  /// What a release, or a retry after it, did with the pending sample.
  struct Resend {
    bool sent = false;
    std::uint64_t tick = 0, seen = 0;  ///< the pending tick, the owner's latest one
    int nth = 0, of = 0;               ///< re-sends of it on a release so far, of how many
    std::int64_t retry_in_ns = 0;      ///< when to come back (0: only on the next release)
    std::uint64_t generation = 0;      ///< sent_generation_ of the pending output
  };

  /// On a release (`retry` false) or a retry it asked for: writes the pending
  /// sample unless it is of an earlier tick than the latest one another
  /// instance got onto the topic.
  /// - A later tick: at once, then kRetryNs and 3·kRetryNs later. Downstream
  ///   readers release the owner up to about 0.4 ms after this stage's own
  ///   reader (measured), and Fast DDS's timers are late now and then.
  /// - The owner's last tick: the same without the first, at kRetryNs and
  ///   3·kRetryNs. Only a reader the dying owner did not reach needs it, and
  ///   the standbys of every stage downstream of a dead one send it too (their
  ///   owners went quiet for want of input): the moment of the release is
  ///   left to the dead stage's standby.
  Resend ResendOnRelease(bool retry) {
    std::lock_guard<std::mutex> lock(mutex_);
    Resend r;
    r.generation = sent_generation_.load();
    if (!pending_ || release_resends_ >= kMaxReleaseResends) return r;
    r.tick = last_.header().tick();
    r.seen = watch_->latest_seen.load();
    const bool any_seen = watch_->any_seen.load();
    if (any_seen && r.tick < r.seen) return r;  // this instance is behind
    if (any_seen && r.tick == r.seen && release_resends_ == 0 && !retry) {
      release_resends_ = 1;  // the send at once, skipped
      skipped_first_ = true;
      r.retry_in_ns = kRetryNs;
      return r;
    }
    const int nth = ++release_resends_;
    if (nth < kMaxReleaseResends) r.retry_in_ns = nth == 1 ? kRetryNs : 2 * kRetryNs;
    r.nth = skipped_first_ ? nth - 1 : nth;
    r.of = skipped_first_ ? kMaxReleaseResends - 1 : kMaxReleaseResends;
    if (!writer_.Write(last_)) return r;
    ++count_;
    ++released_count_;
    r.sent = true;
    return r;
  }

  Writer<Msg> writer_;  // its own copy: the same DDS writer, its own failure count
  std::int64_t delay_ns_;
  mutable std::mutex mutex_;
  Msg last_;
  std::int64_t due_ns_ = std::numeric_limits<std::int64_t>::max();  ///< the timed re-send
  bool pending_ = false;
  int release_resends_ = 0;  ///< re-sends of last_ on a release so far, with a skipped one
  bool skipped_first_ = false;  ///< the owner's last tick: its send at once skipped
  std::atomic<std::uint64_t> sent_generation_{0};  ///< Sent() calls so far
  std::uint64_t count_ = 0, released_count_ = 0;
  std::shared_ptr<Watch> watch_;
  std::thread thread_;
};

/// A reader of a control topic written by `producer`, its samples chosen by
/// an OwnerArbiter (options.takeover_ms) before `callback` sees them: when a
/// standby or a hot swap's old and new instance write the topic too, the
/// stage takes one instance's output and changes instance only at a real
/// failure. Each change of owner is logged with its reason.
template <class Msg>
Reader<Msg> MakeStageInput(Bus& bus, typename Reader<Msg>::Callback callback,
                           const std::string& topic, Stage producer, const NodeOptions& options) {
  auto arbiter = std::make_shared<OwnerArbiter<Msg>>(
      producer, options.takeover_ms, std::move(callback),
      [topic, takeover_ms = options.takeover_ms](const OwnerRule::Switch& s) {
        if (s.by_strength) {
          Log(LogLevel::kInfo, "owner of %s: instance %u -> %u at tick %llu (stronger)",
              topic.c_str(), s.from, s.to, static_cast<unsigned long long>(s.tick));
        } else {
          Log(LogLevel::kInfo,
              "owner of %s: instance %u -> %u at tick %llu (no sample of it from %u within %.1f ms)",
              topic.c_str(), s.from, s.to, static_cast<unsigned long long>(s.tick), s.from,
              takeover_ms);
        }
      });
  bus.OnStop([arbiter] { arbiter->Stop(); });
  return bus.MakeReader<Msg>(
      [arbiter](const Msg& sample, std::int64_t taken_ns) { arbiter->OnSample(sample, taken_ns); },
      topic);
}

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

/// The end of a one-output stage's main(): ServeUntilStopped (polling
/// `again` when it is enabled), then the bus stopped, a last report and the
/// "stopped" log line with the counters. Returns kExitOk.
template <class Msg>
int ServeStage(Signals& signals, Bus& dds, StageReporter& report,
               const std::function<int()>& output_matched, Republisher<Msg>& again) {
  ServeUntilStopped(signals, report, output_matched, PollOf(again));
  dds.Stop();
  report.Publish();
  LogResends(again);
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
