// Order statistics of a set of durations (or any values): what every stance
// report and benchmark prints as min / median / p99 / max.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace stance {

struct OrderStats {
  std::size_t count = 0;
  double min = 0, median = 0, p99 = 0, max = 0;  ///< Same unit as the values.
};

/// Order statistics of `values` (sorted in place). Nearest rank: the
/// smallest value with at least a fraction p of the values at or below it.
inline OrderStats Summarize(std::vector<double>& values) {
  OrderStats s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
    return values[std::min(values.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.min = values.front();
  s.median = rank(0.5);
  s.p99 = rank(0.99);
  s.max = values.back();
  return s;
}

}  // namespace stance
