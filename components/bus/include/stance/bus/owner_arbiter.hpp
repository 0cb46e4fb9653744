// Whose samples a stage takes when several instances of the upstream stage
// write its input topic: a primary and its hot standby (the failover QoS
// shares the topics), or a hot swap's old and new instance.
//
// DDS's exclusive ownership hands a topic to another writer whenever the
// owner misses its deadline, and back to the stronger one at its next
// sample. A deadline cannot tell a dead owner from a stalled pipeline: when
// the simulator is late for one tick on a busy machine every writer is
// silent, every reader releases its owner, and the next tick goes to
// whichever instance answers first. That flapped 3205 times in a 6 s
// failover run without a kill (docs/benchmarks.md, "Ownership"). The rule
// here judges an owner only against another instance's output for the same
// tick: a late owner alone, or a pipeline that stops, moves nothing.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

#include "stance/bus/stamps.hpp"

namespace stance::bus {

/// The ownership rule for one reader, without DDS, threads or clocks (times
/// are passed in, CLOCK_MONOTONIC ns), so it is tested on its own.
/// Instances are told apart by their stamp (the writer's --strength):
/// - the first instance heard owns the input, after `takeover_ns` or its
///   next sample without a stronger one (its first sample is held; a
///   stronger one's is taken at once), so that a standby that answers first
///   at start-up does not own the input for a tick;
/// - the owner's samples are taken;
/// - a stronger instance takes over at its first sample (a hot swap), unless
///   it lost the input before by falling behind (demoted);
/// - a sample of another instance for a tick the owner has not delivered is
///   held; it is taken, and its instance becomes the owner, when the owner
///   has still not delivered that tick `takeover_ns` after it came. The
///   former owner is demoted: resumed after a SIGSTOP, or back from a stall,
///   it does not take the input back by its strength, only by this rule.
/// - anything else (a tick the owner already delivered) is dropped.
/// A tick more than TickGate's maximum jump below the owner's is another
/// sequence (a restart, or a rogue's far-future tick): it counts as one the
/// owner has not delivered.
class OwnerRule {
 public:
  enum class Verdict { kTake, kHold, kDrop };
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  /// What the last switch was (Expire's or a stronger instance's).
  struct Switch {
    std::uint32_t from = 0, to = 0;
    std::uint64_t tick = 0;
    bool by_strength = false;  ///< a stronger instance's first sample, not a takeover
  };

  explicit OwnerRule(std::int64_t takeover_ns) : takeover_ns_(takeover_ns) {}

  /// A sample of `instance` for `tick` came at `now_ns`. kTake: hand it to
  /// the stage now (switched() says whether the owner changed). kHold: keep
  /// it; Expire() at due_ns() says whether to hand it over. kDrop: discard.
  Verdict OnSample(std::uint32_t instance, std::uint64_t tick, std::int64_t now_ns) {
    switched_ = false;
    if (!have_owner_) {
      if (held_ && instance < held_instance_) return Verdict::kDrop;
      if (held_) {  // the stronger of the first two, or the same one again: it owns
        FirstOwner(instance, tick);
        return Verdict::kTake;
      }
      due_ns_ = now_ns + takeover_ns_;
      held_ = true;
      held_instance_ = instance;
      held_tick_ = tick;
      return Verdict::kHold;
    }
    if (instance == owner_) {
      owner_tick_ = tick;
      if (held_ && !OwnerLacks(held_tick_)) ClearHeld();
      return Verdict::kTake;
    }
    if (instance > owner_ && !IsDemoted(instance)) {
      SwitchTo(instance, tick, true);
      ClearHeld();
      return Verdict::kTake;
    }
    if (!OwnerLacks(tick)) return Verdict::kDrop;
    if (held_ && tick < held_tick_) return Verdict::kDrop;  // an older one is held already
    if (!held_) due_ns_ = now_ns + takeover_ns_;  // the owner is silent since the first one held
    held_ = true;
    held_instance_ = instance;
    held_tick_ = tick;
    return Verdict::kHold;
  }

  /// When a held sample is due (kNever: none held).
  std::int64_t due_ns() const { return held_ ? due_ns_ : kNever; }
  /// At or after due_ns(): true when the held sample is to be handed over
  /// now, its instance owning the input from here on (switched() is true,
  /// unless it is the first owner).
  bool Expire(std::int64_t now_ns) {
    switched_ = false;
    if (!held_ || now_ns < due_ns_) return false;
    if (!have_owner_) {  // the first owner: no switch
      FirstOwner(held_instance_, held_tick_);
      return true;
    }
    Demote(owner_);
    Undemote(held_instance_);
    SwitchTo(held_instance_, held_tick_, false);
    ClearHeld();
    return true;
  }

  bool switched() const { return switched_; }
  const Switch& last_switch() const { return last_switch_; }
  std::uint32_t owner() const { return owner_; }
  bool has_owner() const { return have_owner_; }
  std::uint64_t switches() const { return switches_; }
  bool IsDemoted(std::uint32_t instance) const {
    for (std::size_t k = 0; k < demoted_count_; ++k) {
      if (demoted_[k] == instance) return true;
    }
    return false;
  }

 private:
  /// True when the owner has not delivered `tick` (nor a later one of the same sequence).
  bool OwnerLacks(std::uint64_t tick) const {
    return tick > owner_tick_ || owner_tick_ - tick > TickGate::kDefaultMaxJump;
  }
  void FirstOwner(std::uint32_t instance, std::uint64_t tick) {
    ClearHeld();
    have_owner_ = true;
    owner_ = instance;
    owner_tick_ = tick;
  }
  void SwitchTo(std::uint32_t instance, std::uint64_t tick, bool by_strength) {
    last_switch_ = Switch{owner_, instance, tick, by_strength};
    owner_ = instance;
    owner_tick_ = tick;
    switched_ = true;
    ++switches_;
  }
  void ClearHeld() {
    held_ = false;
    due_ns_ = kNever;
  }
  void Demote(std::uint32_t instance) {
    if (IsDemoted(instance)) return;
    if (demoted_count_ < demoted_.size()) {
      demoted_[demoted_count_++] = instance;
    } else {  // more instances than slots: forget the oldest
      for (std::size_t k = 1; k < demoted_.size(); ++k) demoted_[k - 1] = demoted_[k];
      demoted_.back() = instance;
    }
  }
  void Undemote(std::uint32_t instance) {
    for (std::size_t k = 0; k < demoted_count_; ++k) {
      if (demoted_[k] != instance) continue;
      for (std::size_t j = k + 1; j < demoted_count_; ++j) demoted_[j - 1] = demoted_[j];
      --demoted_count_;
      return;
    }
  }

  std::int64_t takeover_ns_;
  bool have_owner_ = false;
  std::uint32_t owner_ = 0;
  std::uint64_t owner_tick_ = 0;
  bool held_ = false;
  std::uint32_t held_instance_ = 0;
  std::uint64_t held_tick_ = 0;
  std::int64_t due_ns_ = kNever;
  bool switched_ = false;
  Switch last_switch_;
  std::uint64_t switches_ = 0;
  std::array<std::uint32_t, 8> demoted_{};
  std::size_t demoted_count_ = 0;
};

/// OwnerRule in front of a reader's callback: takes the samples as they come
/// (on the reader's thread) and hands the owner's to `deliver`; keeps one
/// held sample (preallocated) and a thread that hands it over when it is
/// due. `deliver` is called under this object's lock, from either thread,
/// one call at a time, so it must not call OnSample or Stop; the counters
/// are atomics and take no lock (a caller may hold a lock `deliver` takes).
/// Stop() ends the thread; after it nothing is delivered. `Msg` has a TickHeader header() whose instance()[producer]
/// tells the writing instance.
template <class Msg>
class OwnerArbiter {
 public:
  using Deliver = std::function<void(const Msg&, std::int64_t taken_ns)>;
  /// Called (under the lock) at every change of owner, for a log line.
  using OnSwitch = std::function<void(const OwnerRule::Switch&)>;

  OwnerArbiter(Stage producer, double takeover_ms, Deliver deliver, OnSwitch on_switch = {})
      : index_(static_cast<std::size_t>(producer)),
        rule_(static_cast<std::int64_t>(takeover_ms * 1e6)),
        deliver_(std::move(deliver)),
        on_switch_(std::move(on_switch)),
        thread_([this] { Loop(); }) {}
  ~OwnerArbiter() { Stop(); }
  OwnerArbiter(const OwnerArbiter&) = delete;
  OwnerArbiter& operator=(const OwnerArbiter&) = delete;

  void OnSample(const Msg& sample, std::int64_t taken_ns) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (stopped_) return;
    const auto instance = static_cast<std::uint32_t>(sample.header().instance()[index_]);
    switch (rule_.OnSample(instance, sample.header().tick(), taken_ns)) {
      case OwnerRule::Verdict::kTake:
        if (rule_.switched()) Switched();
        deliver_(sample, taken_ns);
        break;
      case OwnerRule::Verdict::kHold:
        held_ = sample;
        held_count_.fetch_add(1, std::memory_order_relaxed);
        lock.unlock();
        wake_.notify_one();
        break;
      case OwnerRule::Verdict::kDrop:
        dropped_.fetch_add(1, std::memory_order_relaxed);
        break;
    }
  }

  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopped_) return;
      stopped_ = true;
    }
    wake_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

  /// Samples of other instances dropped, held, and changes of owner so far.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t held() const { return held_count_.load(std::memory_order_relaxed); }
  std::uint64_t switches() const { return switches_.load(std::memory_order_relaxed); }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopped_) {
      const std::int64_t due = rule_.due_ns();
      if (due == OwnerRule::kNever) {
        wake_.wait(lock);
        continue;
      }
      const std::int64_t now = NowNs();
      if (now < due) {
        wake_.wait_for(lock, std::chrono::nanoseconds(due - now));
        continue;
      }
      if (!rule_.Expire(now)) continue;
      if (rule_.switched()) Switched();
      deliver_(held_, now);
    }
  }
  void Switched() {  // under the lock
    switches_.fetch_add(1, std::memory_order_relaxed);
    if (on_switch_) on_switch_(rule_.last_switch());
  }

  const std::size_t index_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  OwnerRule rule_;
  Deliver deliver_;
  OnSwitch on_switch_;
  Msg held_;
  bool stopped_ = false;
  std::atomic<std::uint64_t> dropped_{0}, held_count_{0}, switches_{0};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace stance::bus
