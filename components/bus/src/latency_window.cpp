#include "stance/bus/latency_window.hpp"

#include <algorithm>
#include <cmath>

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
  return stance::bus::Summarize(scratch_);
}

LatencySummary Summarize(std::vector<double>& v) {
  LatencySummary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  // Nearest rank: the smallest value with at least p of the samples at or below it.
  const auto rank = [&](double p) {
    const std::size_t k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.min = v.front();
  s.median = rank(0.5);
  s.p99 = rank(0.99);
  s.max = v.back();
  return s;
}

}  // namespace stance::bus
