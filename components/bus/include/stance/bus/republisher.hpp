// Re-sending a stage's last output (--republish-ms, --republish-on-release):
// for failover with exclusive ownership (docs/launch.md, "Re-sending the last
// output").
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "stance/bus/bus.hpp"
#include "stance/bus/log.hpp"
#include "stance/bus/node_options.hpp"

namespace stance::bus {

/// Re-sends a stage's last output once when no newer one followed within a
/// delay (--republish-ms; 0: off) and, with a watch of the output topic
/// (--republish-on-release, WatchOwner), as soon as the topic's readers
/// release a silent owner. Why: with exclusive ownership a standby's output
/// for the tick in flight when its primary died is dropped by the readers
/// (the primary still owned the topic); re-sent once the owner is released,
/// it gets through and that tick is not lost. A downstream stage drops a
/// re-send of a sample it already took (RepeatFilter), so no tick is
/// computed twice. The schedule of re-sends on a release (kMaxReleaseResends,
/// kRetryNs) and what was measured: docs/launch.md, "Re-sending the last
/// output". Sent() on the thread that wrote, Poll() from the main loop; the
/// re-sends on a release are written from a thread of the Republisher's (the
/// release is reported on Fast DDS's timer thread, where writing could
/// deadlock).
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
  /// instance got onto the topic. A later tick: at once, then kRetryNs and
  /// 3·kRetryNs later; the owner's last tick: the same without the first
  /// (docs/launch.md says why).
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

}  // namespace stance::bus
