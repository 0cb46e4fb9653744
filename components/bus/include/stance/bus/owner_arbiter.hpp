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
// tick: a late owner alone, or a pipeline that stops, moves nothing. And an
// owner late by more than the takeover time for one tick (a process kept off
// its core a few ms on a busy 2-core machine) has its tick covered by the
// standby but keeps the input: ownership moves only when the owner stays
// silent (dead or hung) or is late several times in a row.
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
/// - a sample of another instance for a tick the input has not had is held.
///   When the owner has still not sent that tick `takeover_ns` after it
///   came, the held sample is taken and that instance **covers** for the
///   owner: its samples are taken as they come, the owner's for the ticks
///   it covered are dropped. The owner keeps the input when any sample of
///   it comes within `release_ns` of the cover's start (it was late, not
///   gone: a busy core). It loses the input for good, to the instance
///   covering, at that instance's first sample after `release_ns` without
///   one, or when it needed a cover `kMaxCoversInARow` times without
///   sending a tick first in between (alive but always late). The former
///   owner is demoted: resumed after a SIGSTOP, or back from a stall, it
///   does not take the input back by its strength, only by this rule.
/// - anything else (a tick the input already had) is dropped.
/// So a late sample alone moves nothing; a dead or frozen owner's ticks are
/// taken from its standby `takeover_ns` after the standby sent them, as
/// before, and ownership follows `release_ns` later.
/// A tick more than TickGate's maximum jump below the input's is another
/// sequence (a restart, or a rogue's far-future tick): it counts as one the
/// input has not had.
class OwnerRule {
 public:
  enum class Verdict { kTake, kHold, kDrop };
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  /// Covers in a row (the owner sent no tick first between them) after
  /// which the owner loses the input though it is alive.
  static constexpr int kMaxCoversInARow = 3;
  /// release_ns when the constructor is not given one: this many takeover times.
  static constexpr int kReleaseTakeovers = 10;
  /// What the last switch was.
  struct Switch {
    enum class Reason {
      kStronger,   ///< a stronger instance's first sample (a hot swap)
      kSilent,     ///< the owner sent nothing for release_ns of a cover
      kLateInARow  ///< the owner needed kMaxCoversInARow covers in a row
    };
    std::uint32_t from = 0, to = 0;
    std::uint64_t tick = 0;
    Reason reason = Reason::kStronger;
    /// kSilent, kLateInARow: the tick the cover that ended in the switch started at.
    std::uint64_t cover_tick = 0;
    /// kSilent: how long the owner had been silent since that cover began [ns].
    std::int64_t silent_ns = 0;
  };
  /// What the last cover was: `lender`'s tick `tick` taken for the late `owner`.
  struct Cover {
    std::uint32_t owner = 0, lender = 0;
    std::uint64_t tick = 0;
    int in_a_row = 0;  ///< covers in a row, this one included
  };

  /// release_ns < 0: kReleaseTakeovers × takeover_ns.
  explicit OwnerRule(std::int64_t takeover_ns, std::int64_t release_ns = -1)
      : takeover_ns_(takeover_ns),
        release_ns_(release_ns >= 0 ? release_ns : kReleaseTakeovers * takeover_ns) {}

  /// A sample of `instance` for `tick` came at `now_ns`. kTake: hand it to
  /// the stage now (switched() says whether the owner changed). kHold: keep
  /// it; Expire() at due_ns() says whether to hand it over. kDrop: discard.
  Verdict OnSample(std::uint32_t instance, std::uint64_t tick, std::int64_t now_ns) {
    switched_ = false;
    cover_started_ = false;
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
    if (instance == owner_) return OnOwnerSample(tick);
    if (instance > owner_ && !IsDemoted(instance)) {
      SwitchTo(instance, tick, Switch::Reason::kStronger);
      return Verdict::kTake;
    }
    if (!InputLacks(tick)) return Verdict::kDrop;
    if (covering_ && instance == lender_) {
      if (now_ns - cover_start_ns_ >= release_ns_) {
        SwitchTo(instance, tick, Switch::Reason::kSilent);
        last_switch_.silent_ns = now_ns - cover_start_ns_;
      } else {
        Covered(tick);
      }
      return Verdict::kTake;
    }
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
  /// now: its instance owns the input (the first owner; or switched() true,
  /// by kLateInARow), or covers for the owner (cover_started() true).
  bool Expire(std::int64_t now_ns) {
    switched_ = false;
    cover_started_ = false;
    if (!held_ || now_ns < due_ns_) return false;
    if (!have_owner_) {  // the first owner: no switch
      FirstOwner(held_instance_, held_tick_);
      return true;
    }
    if (covers_in_a_row_ + 1 >= kMaxCoversInARow) {
      cover_ = Cover{owner_, held_instance_, held_tick_, covers_in_a_row_ + 1};
      SwitchTo(held_instance_, held_tick_, Switch::Reason::kLateInARow);
      return true;
    }
    covering_ = true;
    lender_ = held_instance_;
    cover_start_ns_ = now_ns;
    ++covers_in_a_row_;
    ++covers_;
    cover_ = Cover{owner_, lender_, held_tick_, covers_in_a_row_};
    cover_started_ = true;
    Covered(held_tick_);
    return true;
  }

  bool switched() const { return switched_; }
  /// The last OnSample() or Expire() started a cover (last_cover()).
  bool cover_started() const { return cover_started_; }
  const Switch& last_switch() const { return last_switch_; }
  const Cover& last_cover() const { return cover_; }
  std::uint32_t owner() const { return owner_; }
  bool has_owner() const { return have_owner_; }
  /// An instance is covering for the owner now.
  bool covering() const { return covering_; }
  std::uint64_t switches() const { return switches_; }
  /// Covers started, and ticks taken from an instance covering, so far.
  std::uint64_t covers() const { return covers_; }
  std::uint64_t covered_ticks() const { return covered_ticks_; }
  std::int64_t release_ns() const { return release_ns_; }
  bool IsDemoted(std::uint32_t instance) const {
    for (std::size_t k = 0; k < demoted_count_; ++k) {
      if (demoted_[k] == instance) return true;
    }
    return false;
  }

 private:
  Verdict OnOwnerSample(std::uint64_t tick) {
    covering_ = false;  // alive: it keeps the input
    if (covered_ahead_ && !InputLacks(tick)) {
      // The input is ahead of the owner by covered ticks: one of those is
      // dropped; its own latest again (a re-send) is the stage's to judge.
      return tick > owner_tick_ ? Verdict::kDrop : Verdict::kTake;
    }
    if (InputLacks(tick)) covers_in_a_row_ = 0;  // it sent a tick first
    // Any other tick of the owner's sets the input's (a restart's new sequence too).
    owner_tick_ = input_tick_ = tick;
    covered_ahead_ = false;
    if (held_ && !InputLacks(held_tick_)) ClearHeld();
    return Verdict::kTake;
  }
  /// `tick` of the instance covering is handed to the stage.
  void Covered(std::uint64_t tick) {
    input_tick_ = tick;
    covered_ahead_ = true;
    ++covered_ticks_;
    ClearHeld();
  }
  /// True when the input has not had `tick` (nor a later one of the same sequence).
  bool InputLacks(std::uint64_t tick) const {
    return tick > input_tick_ || input_tick_ - tick > TickGate::kDefaultMaxJump;
  }
  void FirstOwner(std::uint32_t instance, std::uint64_t tick) {
    ClearHeld();
    have_owner_ = true;
    owner_ = instance;
    owner_tick_ = input_tick_ = tick;
  }
  /// The input goes to `instance` for good from `tick` on; the owner is
  /// demoted unless a stronger one replaces it.
  void SwitchTo(std::uint32_t instance, std::uint64_t tick, Switch::Reason reason) {
    if (reason != Switch::Reason::kStronger) {
      Demote(owner_);
      Undemote(instance);
    }
    last_switch_ = Switch{owner_, instance, tick, reason, cover_.tick};
    owner_ = instance;
    owner_tick_ = input_tick_ = tick;
    covered_ahead_ = false;
    covering_ = false;
    covers_in_a_row_ = 0;
    switched_ = true;
    ++switches_;
    ClearHeld();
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
  std::int64_t release_ns_;
  bool have_owner_ = false;
  std::uint32_t owner_ = 0;
  std::uint64_t owner_tick_ = 0;  ///< the owner's latest tick
  std::uint64_t input_tick_ = 0;  ///< the input's latest tick (the owner's or a cover's)
  bool covered_ahead_ = false;    ///< input_tick_ is a cover's, ahead of owner_tick_
  bool held_ = false;
  std::uint32_t held_instance_ = 0;
  std::uint64_t held_tick_ = 0;
  std::int64_t due_ns_ = kNever;
  bool covering_ = false;
  std::uint32_t lender_ = 0;
  std::int64_t cover_start_ns_ = 0;
  int covers_in_a_row_ = 0;
  bool switched_ = false;
  bool cover_started_ = false;
  Switch last_switch_;
  Cover cover_;
  std::uint64_t switches_ = 0, covers_ = 0, covered_ticks_ = 0;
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
  /// Called (under the lock) when an instance starts covering for a late owner.
  using OnCover = std::function<void(const OwnerRule::Cover&)>;

  /// release_ms < 0: OwnerRule's default (kReleaseTakeovers × takeover_ms).
  OwnerArbiter(Stage producer, double takeover_ms, Deliver deliver, OnSwitch on_switch = {},
               OnCover on_cover = {}, double release_ms = -1.0)
      : index_(static_cast<std::size_t>(producer)),
        rule_(static_cast<std::int64_t>(takeover_ms * 1e6),
              release_ms < 0 ? -1 : static_cast<std::int64_t>(release_ms * 1e6)),
        deliver_(std::move(deliver)),
        on_switch_(std::move(on_switch)),
        on_cover_(std::move(on_cover)),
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

  /// Samples of other instances dropped, held, changes of owner and covers
  /// for a late owner so far.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t held() const { return held_count_.load(std::memory_order_relaxed); }
  std::uint64_t switches() const { return switches_.load(std::memory_order_relaxed); }
  std::uint64_t covers() const { return covers_.load(std::memory_order_relaxed); }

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
      if (rule_.cover_started()) Covered();
      deliver_(held_, now);
    }
  }
  void Switched() {  // under the lock
    switches_.fetch_add(1, std::memory_order_relaxed);
    if (on_switch_) on_switch_(rule_.last_switch());
  }
  void Covered() {  // under the lock
    covers_.fetch_add(1, std::memory_order_relaxed);
    if (on_cover_) on_cover_(rule_.last_cover());
  }

  const std::size_t index_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  OwnerRule rule_;
  Deliver deliver_;
  OnSwitch on_switch_;
  OnCover on_cover_;
  Msg held_;
  bool stopped_ = false;
  std::atomic<std::uint64_t> dropped_{0}, held_count_{0}, switches_{0}, covers_{0};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace stance::bus
