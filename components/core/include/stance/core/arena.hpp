// A bump allocator of doubles for workspaces: sized once at configure time,
// then handed out as Eigen views in the tick without touching the heap.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "stance/core/types.hpp"

namespace stance {

/// Fixed-capacity storage for per-tick scratch matrices. Reset() at the start
/// of a solve, then Matrix()/Vector() carve views; exceeding the capacity is a
/// broken internal invariant (the workspace was sized too small) and throws
/// std::logic_error, which never happens for problems within the sizes the
/// owning workspace was configured for.
class Arena {
 public:
  Arena() = default;
  explicit Arena(std::size_t capacity_doubles) : storage_(capacity_doubles) {}

  void Reset() { used_ = 0; }
  std::size_t capacity() const { return storage_.size(); }
  std::size_t used() const { return used_; }

  MatrixMap Matrix(Index rows, Index cols) { return MatrixMap(Take(rows * cols), rows, cols); }
  VectorMap Vector(Index size) { return VectorMap(Take(size), size); }

 private:
  double* Take(Index count) {
    const std::size_t n = static_cast<std::size_t>(count);
    if (used_ + n > storage_.size()) {
      throw std::logic_error("stance::Arena: workspace too small (" + std::to_string(used_ + n) +
                             " > " + std::to_string(storage_.size()) + " doubles)");
    }
    double* p = storage_.data() + used_;
    used_ += n;
    return p;
  }

  std::vector<double> storage_;
  std::size_t used_ = 0;
};

}  // namespace stance
