// MotionCommandInbox: newest command slot and the silent-driver timeout.
#include "stance/bus/motion_command_inbox.hpp"

#include <cmath>

namespace stance::bus {

MotionCommandInbox::MotionCommandInbox(double timeout_s)
    : timeout_ns_(std::isfinite(timeout_s) && timeout_s > 0.0
                      ? static_cast<std::int64_t>(std::llround(timeout_s * 1e9))
                      : 0) {}

void MotionCommandInbox::Put(const MotionCommand& command, std::uint64_t sequence,
                             std::int64_t taken_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    newest_ = command;
    pending_ = true;
    any_ = true;
    last_put_ns_ = taken_ns;
  }
  last_sequence_.store(sequence, std::memory_order_relaxed);
  received_.fetch_add(1, std::memory_order_relaxed);
}

MotionCommandInbox::Pick MotionCommandInbox::Take(std::int64_t now_ns,
                                                  MotionCommand& out) {
  bool fresh = false, silent = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) {
      applied_ = newest_;
      pending_ = false;
      fresh = true;
    } else {
      silent = any_ && timeout_ns_ > 0 && now_ns - last_put_ns_ > timeout_ns_;
    }
  }
  if (fresh) {
    out = applied_;
    const bool resumed = timed_out_;
    timed_out_ = false;
    return resumed ? Pick::kResumed : Pick::kNew;
  }
  // A driver that said stop and went quiet needs no stop of ours.
  const bool moving = applied_.gait != Gait::kStand || applied_.forward_speed != 0.0 ||
                      applied_.lateral_speed != 0.0 || applied_.yaw_rate != 0.0;
  if (!silent || timed_out_ || !moving) return Pick::kNone;
  timed_out_ = true;
  timeouts_.fetch_add(1, std::memory_order_relaxed);
  out = applied_;
  out.gait = Gait::kStand;
  out.forward_speed = out.lateral_speed = out.yaw_rate = 0.0;
  return Pick::kTimedOut;
}

const char* ToString(MotionCommandInbox::Pick pick) {
  switch (pick) {
    case MotionCommandInbox::Pick::kNone:
      return "none";
    case MotionCommandInbox::Pick::kNew:
      return "new";
    case MotionCommandInbox::Pick::kResumed:
      return "resumed";
    case MotionCommandInbox::Pick::kTimedOut:
      return "timed out";
  }
  return "unknown";
}

}  // namespace stance::bus
