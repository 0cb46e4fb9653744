// Monotonic time for measuring solver and stage durations.
#pragma once

#include <chrono>

namespace stance {

/// Seconds on the monotonic clock (arbitrary origin) [s].
inline double MonotonicSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

/// Measures the time since construction or the last Restart() [s].
class Stopwatch {
 public:
  Stopwatch() : start_(MonotonicSeconds()) {}
  void Restart() { start_ = MonotonicSeconds(); }
  double Seconds() const { return MonotonicSeconds() - start_; }

 private:
  double start_;
};

}  // namespace stance
