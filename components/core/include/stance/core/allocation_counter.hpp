// Heap-allocation counting for tests and benchmarks. Linking the static
// library stance_allocation_counter into an executable replaces the global
// operator new/delete and interposes the C allocator (malloc, calloc, realloc,
// memalign family), which Eigen's aligned allocator and the standard
// containers end in; both are counted on the current thread while a
// CountAllocations scope is alive. Never link it into a library. Under ASan
// or TSan the sanitizer keeps the C allocator and the counter counts through
// its allocation hook instead (the same calls).
//
// STANCE_TRAP_ON_ALLOCATION=1 traps on the first counted allocation, so that
// a debugger shows where a tick path allocates.
#pragma once

#include <cstddef>

namespace stance {

/// Counts allocations made on this thread during its lifetime.
class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

  /// Calls of malloc, calloc, realloc, memalign, aligned_alloc,
  /// posix_memalign (operator new included, since it calls malloc).
  std::size_t count() const;
  /// Calls of the global operator new / new[] (all overloads).
  std::size_t operator_new_calls() const;

 private:
  std::size_t heap_start_, new_start_;
  bool was_active_;
};

}  // namespace stance
