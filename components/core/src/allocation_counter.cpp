// See stance/core/allocation_counter.hpp. The C allocator is interposed by defining malloc and
// friends in the executable and forwarding to glibc's __libc_* entry points;
// the global operator new/delete are replaced by versions that count and call
// malloc/free.
#include "stance/core/allocation_counter.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <new>

// glibc's own entry points (reserved names, by design of the interposition).
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}
// NOLINTEND(bugprone-reserved-identifier)

// Under ASan or TSan (deploy/sanitize.sh) the sanitizer owns malloc: forwarding
// to glibc's entry points would hand sanitizer-tracked pointers to glibc's
// free and back. There the C allocator is left to the sanitizer and counted
// through its allocation hook, which sees the same calls (malloc, calloc,
// realloc, the memalign family, and operator new through malloc).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define STANCE_SANITIZER_OWNS_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define STANCE_SANITIZER_OWNS_MALLOC 1
#endif
#endif
#ifdef STANCE_SANITIZER_OWNS_MALLOC
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));
#endif

namespace {
thread_local bool g_active = false;
thread_local std::size_t g_heap = 0;
thread_local std::size_t g_new = 0;
const bool g_trap = [] {
  const char* v = std::getenv("STANCE_TRAP_ON_ALLOCATION");
  return v != nullptr && v[0] == '1';
}();
inline void CountHeap() {
  if (g_active) {
    ++g_heap;
    if (g_trap) __builtin_trap();
  }
}
inline void CountNew() {
  if (g_active) ++g_new;
}

void* NewOrThrow(std::size_t size) {
  CountNew();
  for (;;) {
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void* AlignedNewOrThrow(std::size_t size, std::align_val_t align) {
  CountNew();
  void* p = nullptr;
  const std::size_t a = std::max(static_cast<std::size_t>(align), sizeof(void*));
  if (posix_memalign(&p, a, size == 0 ? 1 : size) != 0) throw std::bad_alloc();
  return p;
}
}  // namespace

#ifdef STANCE_SANITIZER_OWNS_MALLOC
namespace {
void OnMalloc(const volatile void*, std::size_t) { CountHeap(); }
void OnFree(const volatile void*) {}
[[maybe_unused]] const int g_hooks = __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
extern "C" {
void* malloc(std::size_t size) {
  CountHeap();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  CountHeap();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  CountHeap();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  CountHeap();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  CountHeap();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  CountHeap();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif  // STANCE_SANITIZER_OWNS_MALLOC

void* operator new(std::size_t size) { return NewOrThrow(size); }
void* operator new[](std::size_t size) { return NewOrThrow(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return NewOrThrow(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return NewOrThrow(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) { return AlignedNewOrThrow(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return AlignedNewOrThrow(size, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace stance {

CountAllocations::CountAllocations() : heap_start_(g_heap), new_start_(g_new), was_active_(g_active) {
  g_active = true;
}
CountAllocations::~CountAllocations() { g_active = was_active_; }
std::size_t CountAllocations::count() const { return g_heap - heap_start_; }
std::size_t CountAllocations::operator_new_calls() const { return g_new - new_start_; }

}  // namespace stance
