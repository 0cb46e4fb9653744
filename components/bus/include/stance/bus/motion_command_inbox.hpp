// The hand-over of stance/motion_command to a stage's tick, and the
// watchdog that stops a robot whose driver went silent.
//
// The command reader's callback (a Fast DDS thread) Put()s each valid
// command; the tick's thread Take()s at the start of every tick. A mutex
// guards one slot (a copy of the newest command): Take() locks it for a
// copy of a few doubles, allocates nothing, and the tick applies what it
// took on its own thread, so the motion is only ever touched there.
//
// Timeout: once a command has been taken, a silence longer than `timeout`
// (wall clock, CLOCK_MONOTONIC) makes Take() return kTimedOut once, with the
// stop: gait stand, zero speeds, the last command's height and attitude.
// The next command after it is kResumed. Before the first command there is
// no timeout (the robot config's own motion runs), nor after a command that
// is itself a stop (gait stand, zero speeds: a driver that exited cleanly).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

#include "stance/core/motion_command.hpp"

namespace stance::bus {

class MotionCommandInbox {
 public:
  /// `timeout_s` [s] of silence after which the robot is stopped; ≤ 0: never.
  explicit MotionCommandInbox(double timeout_s);

  /// Any thread (the reader's): a valid command, taken at `taken_ns`
  /// (CLOCK_MONOTONIC), numbered `sequence` by its driver.
  void Put(const MotionCommand& command, std::uint64_t sequence, std::int64_t taken_ns);

  enum class Pick {
    kNone,      ///< Nothing new: keep the command in force.
    kNew,       ///< `out` is the newest command.
    kResumed,   ///< `out` is the newest command, the first after a timeout.
    kTimedOut,  ///< `out` is the stop (once per silence).
  };
  /// The tick's thread, at the start of a tick at `now_ns` (CLOCK_MONOTONIC).
  Pick Take(std::int64_t now_ns, MotionCommand& out);

  /// Commands Put() so far, timeouts so far (any thread).
  std::uint64_t received() const { return received_.load(std::memory_order_relaxed); }
  std::uint64_t timeouts() const { return timeouts_.load(std::memory_order_relaxed); }
  /// The driver's sequence number of the newest command (0 before any).
  std::uint64_t last_sequence() const { return last_sequence_.load(std::memory_order_relaxed); }
  double timeout_s() const { return 1e-9 * static_cast<double>(timeout_ns_); }

 private:
  const std::int64_t timeout_ns_;  // 0: never
  std::mutex mutex_;
  // Guarded by mutex_:
  MotionCommand newest_;
  bool pending_ = false;
  bool any_ = false;
  std::int64_t last_put_ns_ = 0;
  // The tick's thread only:
  MotionCommand applied_;
  bool timed_out_ = false;
  std::atomic<std::uint64_t> received_{0}, timeouts_{0}, last_sequence_{0};
};

const char* ToString(MotionCommandInbox::Pick pick);

}  // namespace stance::bus
