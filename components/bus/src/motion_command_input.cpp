// The estimator's stance/motion_command input (motion_command_input.hpp).
#include "stance/bus/motion_command_input.hpp"

#include <cstdio>

#include "stance/bus/convert.hpp"
#include "stance/bus/log.hpp"

namespace stance::bus {

namespace {
bool Differs(const MotionCommand& a, const MotionCommand& b) {
  return a.gait != b.gait || a.forward_speed != b.forward_speed ||
         a.lateral_speed != b.lateral_speed || a.yaw_rate != b.yaw_rate ||
         a.base_height != b.base_height || a.roll != b.roll || a.pitch != b.pitch;
}
}  // namespace

MotionCommandInput::MotionCommandInput(Bus& dds, bool follows, double timeout_s)
    : follows_(follows), inbox_(timeout_s) {
  reader_ = dds.MakeReader<msg::MotionCommand>(
      [this](const msg::MotionCommand& in, std::int64_t taken_ns) { OnSample(in, taken_ns); });
}

const MotionCommand* MotionCommandInput::Take() {
  const MotionCommandInbox::Pick pick = inbox_.Take(NowNs(), command_);
  if (pick == MotionCommandInbox::Pick::kNone) return nullptr;
  if (pick == MotionCommandInbox::Pick::kTimedOut) {
    Log(LogLevel::kWarn,
        "motion command timed out: none for %.3f s after command %llu; stopping (gait "
        "stand, zero speeds) until commands come again (%s)",
        inbox_.timeout_s(), static_cast<unsigned long long>(inbox_.last_sequence()),
        Counts().c_str());
  } else if (pick == MotionCommandInbox::Pick::kResumed) {
    Log(LogLevel::kInfo, "motion commands resumed at command %llu (%s)",
        static_cast<unsigned long long>(inbox_.last_sequence()), Counts().c_str());
  }
  return &command_;
}

std::string MotionCommandInput::Counts() const {
  char text[160];
  std::snprintf(text, sizeof text, "commands taken %llu, rejected %llu, ignored %llu, timeouts %llu",
                static_cast<unsigned long long>(inbox_.received()),
                static_cast<unsigned long long>(rejected_.load()),
                static_cast<unsigned long long>(ignored_.load()),
                static_cast<unsigned long long>(inbox_.timeouts()));
  return text;
}

void MotionCommandInput::OnSample(const msg::MotionCommand& in, std::int64_t taken_ns) {
  MotionCommand c;
  const ConvertError bad = FromMessage(in, c);
  if (!Ok(bad)) {
    // Logged at most once a second: a broken driver sends 20 a second.
    const std::uint64_t n = rejected_.fetch_add(1) + 1;
    if (taken_ns - last_reject_log_ns_ >= 1'000'000'000) {
      last_reject_log_ns_ = taken_ns;
      Log(LogLevel::kWarn, "motion command %llu rejected: %s (%llu rejected so far)",
          static_cast<unsigned long long>(in.sequence_number()), bad,
          static_cast<unsigned long long>(n));
    }
    return;
  }
  if (!follows_) {
    if (ignored_.fetch_add(1) == 0) {
      Log(LogLevel::kWarn,
          "motion command %llu ignored: the motion has no gait planner (stand or sway; "
          "--motion crawl or trot walks); further ones are ignored silently",
          static_cast<unsigned long long>(in.sequence_number()));
    }
    return;
  }
  inbox_.Put(c, in.sequence_number(), taken_ns);
  if (!logged_any_ || Differs(c, logged_)) {
    logged_any_ = true;
    logged_ = c;
    Log(LogLevel::kInfo,
        "motion command %llu: %s, forward %.3f m/s, lateral %.3f m/s, yaw rate %.3f "
        "rad/s, height %.3f m (%s)",
        static_cast<unsigned long long>(in.sequence_number()), ToString(c.gait),
        c.forward_speed, c.lateral_speed, c.yaw_rate, c.base_height, Counts().c_str());
  }
}

}  // namespace stance::bus
