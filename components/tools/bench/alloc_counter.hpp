// Heap-allocation counting for stance-bench. Linking alloc_counter.cpp into a
// binary replaces the global operator new/delete and interposes the C
// allocator (malloc, calloc, realloc, memalign family), which Eigen's aligned
// allocator and the standard containers end in; both are counted on the
// current thread while an AllocationScope is alive.
#pragma once

#include <cstddef>

namespace stance::bench {

/// Counts allocations made on this thread during its lifetime.
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  /// Calls of malloc, calloc, realloc, memalign, aligned_alloc,
  /// posix_memalign (operator new included, since it calls malloc).
  std::size_t heap_allocations() const;
  /// Calls of the global operator new / new[] (all overloads).
  std::size_t operator_new_calls() const;

 private:
  std::size_t heap_start_, new_start_;
  bool was_active_;
};

}  // namespace stance::bench
