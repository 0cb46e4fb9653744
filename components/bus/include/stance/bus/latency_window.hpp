// Durations of the last `capacity` ticks and their order statistics, for the
// stage reports (median, p99, max). Add() is O(1) and allocates nothing;
// Summarize() sorts a preallocated copy.
#pragma once

#include <cstddef>
#include <vector>

#include "stance/core/order_stats.hpp"

namespace stance::bus {

using LatencySummary = OrderStats;  ///< Same unit as Add()'s.

class LatencyWindow {
 public:
  explicit LatencyWindow(std::size_t capacity = 1000);
  void Add(double value);
  std::size_t size() const { return size_; }
  LatencySummary Summarize();
  void Clear() { size_ = next_ = 0; }

 private:
  std::vector<double> values_, scratch_;
  std::size_t size_ = 0, next_ = 0;
};

using stance::Summarize;  ///< Order statistics of all `values` (sorted in place).

}  // namespace stance::bus
