// Counts heap allocations (malloc, hence operator new and Eigen) while a
// CountAllocations scope is alive on the current thread. Linking
// stance_test_alloc interposes malloc/free in the binary.
#pragma once

#include <cstddef>

namespace stance::testing {

/// Allocations counted on this thread since the scope began.
class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  std::size_t count() const;

 private:
  std::size_t start_;
  bool was_active_;
};

}  // namespace stance::testing
