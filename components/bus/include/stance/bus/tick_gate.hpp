// Which ticks a stage takes on one input (or one tick sequence): pure, no
// DDS, no clock. Tests: tests/bus/stamps_test.cpp.
#pragma once

#include <cstdint>

namespace stance::bus {

/// Which ticks a stage takes on one input. Ticks come from the simulator and
/// rise by one a period; an input whose tick is older than the last one taken
/// is stale, and one more than `max_jump` ahead of it is a jump (a stray or
/// hostile sample: taking tick 10¹² would make every real tick after it look
/// stale, for good). Both are refused. But when the refused ticks themselves
/// form a steady sequence (each at or after the one before, by at most
/// max_jump) for `resync_after` inputs in a row, that sequence is the tick
/// source now (the simulator restarted, or the stage's own last tick was the
/// stray one): the gate takes it and starts over from it (resynchronized()).
/// A tick equal to the last one passes (the stage decides about repeats).
/// Pure; not thread-safe (the input's lock).
class TickGate {
 public:
  enum class Verdict { kTake, kStale, kJump };
  /// 1000 ticks: 1 s at 1 kHz; 25 inputs: 25 ms of a steady other sequence.
  static constexpr std::uint64_t kDefaultMaxJump = 1000;
  static constexpr int kDefaultResyncAfter = 25;

  explicit TickGate(std::uint64_t max_jump = kDefaultMaxJump,
                    int resync_after = kDefaultResyncAfter)
      : max_jump_(max_jump), resync_after_(resync_after) {}

  Verdict Admit(std::uint64_t tick) {
    resynchronized_ = false;
    if (!have_ || (tick >= last_ && tick - last_ <= max_jump_)) {
      Take(tick);
      return Verdict::kTake;
    }
    // Refused: does it continue the run of refused ticks?
    if (run_ > 0 && tick >= run_last_ && tick - run_last_ <= max_jump_) {
      ++run_;
    } else {
      run_ = 1;
    }
    run_last_ = tick;
    if (run_ >= resync_after_) {
      Take(tick);
      resynchronized_ = true;
      ++resyncs_;
      return Verdict::kTake;
    }
    return tick < last_ ? Verdict::kStale : Verdict::kJump;
  }
  bool have() const { return have_; }
  std::uint64_t last() const { return last_; }
  /// The last Admit() took a tick by starting over from the refused sequence.
  bool resynchronized() const { return resynchronized_; }
  std::uint64_t resyncs() const { return resyncs_; }

 private:
  void Take(std::uint64_t tick) {
    have_ = true;
    last_ = tick;
    run_ = 0;
  }
  std::uint64_t max_jump_;
  int resync_after_;
  bool have_ = false;
  std::uint64_t last_ = 0;
  int run_ = 0;  ///< Refused inputs in a row that form a steady sequence.
  std::uint64_t run_last_ = 0;
  bool resynchronized_ = false;
  std::uint64_t resyncs_ = 0;
};

}  // namespace stance::bus
