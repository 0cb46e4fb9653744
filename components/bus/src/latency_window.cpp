#include "stance/bus/latency_window.hpp"

#include <algorithm>

namespace stance::bus {

LatencyWindow::LatencyWindow(std::size_t capacity)
    : values_(std::max<std::size_t>(capacity, 1)), scratch_(values_.size()) {}

void LatencyWindow::Add(double value) {
  values_[next_] = value;
  next_ = (next_ + 1) % values_.size();
  size_ = std::min(size_ + 1, values_.size());
}

LatencySummary LatencyWindow::Summarize() {
  scratch_.assign(values_.begin(), values_.begin() + static_cast<std::ptrdiff_t>(size_));
  return stance::Summarize(scratch_);
}

}  // namespace stance::bus
