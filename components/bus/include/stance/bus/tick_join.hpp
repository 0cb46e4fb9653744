// Pairs a stage's inputs by tick: Phase II's problem and Phase I's solution,
// actuation's state and both solutions. Pure: no DDS, no clock (arrival
// times are passed in), no allocation; not thread-safe (the stage's lock).
// It says what is stale and what could not be paired; the stage counts it
// (docs/topics.md, "How stages pair their inputs"). Tests:
// tests/bus/tick_join_test.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stance/bus/tick_gate.hpp"

namespace stance::bus {

/// The newest input of each of N slots, by tick. Some slots lead: their
/// ticks form one sequence (one TickGate for all of them) and set the join's
/// tick, the one being collected. The others follow it: their inputs are
/// paired with the leaders' tick, and may come before it.
///
/// - Admit(): a leader's input is stale when older than the newest tick a
///   leader took, a jump when far ahead of it (TickGate, with its
///   resynchronization). A follower's is stale when older than the join's
///   tick, or of that tick once its output went out (Consume()), unless the
///   stage reopened it (ReopenFollowers()).
/// - Put(): the slot now holds the input. Its own input of another tick,
///   never paired, is replaced; a leader's newer tick overtakes the inputs of
///   older ticks held on the other slots, which are dropped. Put() says how
///   many: the inputs that could not be paired.
/// - Complete(): every slot holds the join's tick. Consume() empties the
///   slots of that tick once its output is made.
///
/// Phase II: both slots lead (problem and solution of tick k, in either
/// order). Actuation: the state leads, the solutions follow (one command per
/// state; a solution after its tick's command is stale).
template <std::size_t N>
class TickJoin {
  static_assert(N >= 1 && N <= 32, "one bit per slot in the leaders' mask");

 public:
  using Verdict = TickGate::Verdict;
  static constexpr std::uint32_t kAllSlots =
      static_cast<std::uint32_t>((std::uint64_t{1} << N) - 1);

  /// What a Put() did to the inputs held before it.
  struct Unpaired {
    bool replaced = false;           ///< the slot held an input of another tick, never paired
    std::uint64_t replaced_tick = 0;  ///< its tick
    int overtaken = 0;               ///< inputs of older ticks on other slots, dropped
    int count() const { return (replaced ? 1 : 0) + overtaken; }
  };

  /// `leaders`: bit s set when slot s leads (at least one should).
  explicit TickJoin(std::uint32_t leaders = kAllSlots,
                    std::uint64_t max_jump = TickGate::kDefaultMaxJump,
                    int resync_after = TickGate::kDefaultResyncAfter)
      : leaders_(leaders & kAllSlots), gate_(max_jump, resync_after) {}

  bool Leads(std::size_t slot) const { return ((leaders_ >> slot) & 1u) != 0; }

  /// Whether to take an input of `tick` on `slot` (before the stage looks
  /// at it further, e.g. for a repeat).
  Verdict Admit(std::size_t slot, std::uint64_t tick) {
    resynchronized_ = false;
    if (Leads(slot)) {
      const Verdict v = gate_.Admit(tick);
      resynchronized_ = gate_.resynchronized();
      return v;
    }
    if (have_tick_ && (tick < tick_ || (tick == tick_ && consumed_ && !reopened_))) {
      return Verdict::kStale;
    }
    return Verdict::kTake;
  }
  /// The last Admit() of a leader took its tick by following a new sequence.
  bool resynchronized() const { return resynchronized_; }
  /// The leaders' gate (its last tick, before an Admit, names a jump).
  const TickGate& gate() const { return gate_; }

  /// `slot` now holds the input of `tick` taken at `taken_ns` (one Admit()
  /// took). On a leader it is the join's tick from now on, not consumed.
  Unpaired Put(std::size_t slot, std::uint64_t tick, std::int64_t taken_ns) {
    Unpaired u;
    Slot& s = slots_[slot];
    if (s.held && s.tick != tick) {
      u.replaced = true;
      u.replaced_tick = s.tick;
    }
    s.held = true;
    s.tick = tick;
    s.taken_ns = taken_ns;
    if (!Leads(slot)) return u;
    have_tick_ = true;
    tick_ = tick;
    consumed_ = false;
    reopened_ = false;
    for (std::size_t k = 0; k < N; ++k) {
      if (k != slot && slots_[k].held && slots_[k].tick < tick) {
        slots_[k].held = false;
        ++u.overtaken;
      }
    }
    return u;
  }
  /// Empties `slot` (an input the stage refused after all).
  void Drop(std::size_t slot) { slots_[slot].held = false; }

  /// A leader's input was put: tick() is the one being collected.
  bool has_tick() const { return have_tick_; }
  std::uint64_t tick() const { return tick_; }
  /// Consume() was called for tick() and no leader's input was put since.
  bool consumed() const { return consumed_; }
  bool Holds(std::size_t slot) const { return slots_[slot].held; }
  bool Holds(std::size_t slot, std::uint64_t tick) const {
    return slots_[slot].held && slots_[slot].tick == tick;
  }
  /// Every slot holds an input of tick().
  bool Complete() const {
    if (!have_tick_) return false;
    for (const Slot& s : slots_) {
      if (!s.held || s.tick != tick_) return false;
    }
    return true;
  }
  /// The tick held on `slot` and when it came (meaningful when Holds(slot)).
  std::uint64_t tick(std::size_t slot) const { return slots_[slot].tick; }
  std::int64_t taken_ns(std::size_t slot) const { return slots_[slot].taken_ns; }
  /// The latest arrival among the inputs of tick(): when the stage could
  /// start on it. 0 when none is held.
  std::int64_t LatestTaken() const {
    std::int64_t latest = 0;
    bool any = false;
    for (const Slot& s : slots_) {
      if (!s.held || s.tick != tick_) continue;
      if (!any || s.taken_ns > latest) latest = s.taken_ns;
      any = true;
    }
    return latest;
  }

  /// The output of tick() is made: the inputs of it are emptied, and a
  /// follower's input of it is stale from now on (a leader's is admitted:
  /// the stage decides what the same tick again means).
  void Consume() {
    for (Slot& s : slots_) {
      if (s.held && s.tick == tick_) s.held = false;
    }
    consumed_ = true;
    reopened_ = false;
  }
  /// After Consume(): the followers' inputs of tick() are admitted and held
  /// again, until a leader's input is put. For an output made without any
  /// follower's input (actuation's safe command for want of both solutions)
  /// whose leader may come again: the simulator re-sends the state of tick 0
  /// until it gets a command not in safe mode, and the chain's solutions of
  /// that re-send can come before the re-sent state itself.
  void ReopenFollowers() {
    if (consumed_) reopened_ = true;
  }

 private:
  struct Slot {
    bool held = false;
    std::uint64_t tick = 0;
    std::int64_t taken_ns = 0;
  };
  std::uint32_t leaders_;
  TickGate gate_;
  std::array<Slot, N> slots_{};
  bool have_tick_ = false, consumed_ = false, reopened_ = false, resynchronized_ = false;
  std::uint64_t tick_ = 0;
};

}  // namespace stance::bus
