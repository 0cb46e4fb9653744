// Interposes the C allocator (malloc and friends), which operator new, the
// standard containers and Eigen's aligned allocator all end in, so that every
// heap allocation of the thread is counted while a scope is active.
#include "allocation_counter.hpp"

#include <cerrno>
#include <cstdlib>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
thread_local bool g_active = false;
thread_local std::size_t g_count = 0;
inline void Count() {
  if (g_active) {
    ++g_count;
    if (std::getenv("STANCE_ABORT_ON_ALLOCATION")) std::abort();  // for gdb: where was it?
  }
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  Count();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  Count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  Count();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}

namespace stance::testing {

CountAllocations::CountAllocations() : start_(g_count), was_active_(g_active) { g_active = true; }
CountAllocations::~CountAllocations() { g_active = was_active_; }
std::size_t CountAllocations::count() const { return g_count - start_; }

}  // namespace stance::testing
