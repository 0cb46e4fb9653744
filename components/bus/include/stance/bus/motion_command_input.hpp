// stance/motion_command into a stage's tick (the estimator's): the reader
// converts, counts and logs each command on Fast DDS's thread and hands the
// valid ones over (MotionCommandInbox); the tick takes what to apply at its
// start, on its own thread, the stop after a timeout included
// (docs/topics.md, "stance/motion_command").
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>

#include "stance/bus/bus.hpp"
#include "stance/bus/motion_command_inbox.hpp"
#include "stance/core/motion_command.hpp"

namespace stance::bus {

class MotionCommandInput {
 public:
  /// `follows`: the stage's motion takes commands (a walk's gait planner);
  /// otherwise they are ignored (logged once). `timeout_s`: the silence after
  /// which the motion stops (MotionCommandInbox; ≤ 0: never).
  MotionCommandInput(Bus& dds, bool follows, double timeout_s);
  MotionCommandInput(const MotionCommandInput&) = delete;
  MotionCommandInput& operator=(const MotionCommandInput&) = delete;

  /// The tick's thread, at its start: the command to apply now (a new one,
  /// or the stop after a timeout, logged), null when the one in force stays.
  /// Allocation-free but for the log lines of a timeout or a resumption.
  const MotionCommand* Take();
  /// "commands taken N, rejected N, ignored N, timeouts N".
  std::string Counts() const;

 private:
  void OnSample(const msg::MotionCommand& in, std::int64_t taken_ns);  // the reader's thread

  const bool follows_;
  MotionCommandInbox inbox_;
  Reader<msg::MotionCommand> reader_;
  MotionCommand command_;  // the tick's thread
  // The reader's thread:
  std::atomic<std::uint64_t> rejected_{0}, ignored_{0};
  std::int64_t last_reject_log_ns_ = std::numeric_limits<std::int64_t>::min() / 2;
  bool logged_any_ = false;
  MotionCommand logged_;
};

}  // namespace stance::bus
