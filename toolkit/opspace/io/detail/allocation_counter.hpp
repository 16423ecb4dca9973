#pragma once
// Counts heap allocations in the executable that includes this header. Include it in exactly
// ONE translation unit of a test or benchmark binary (test_kernel_allocations, bench_kernel);
// never in a library. Not installed.
//
// Two layers:
//   * the C allocator (malloc, calloc, realloc, aligned_alloc, posix_memalign, memalign) is
//     interposed: the executable's definitions take precedence over glibc's for every library
//     in the process, and they forward to glibc's own __libc_* entry points. This is the layer
//     that sees Eigen: its dynamic matrices allocate through std::malloc, not operator new, so
//     a counter of operator new alone reports zero for code that allocates (it did, before
//     #21: the report path's "0 allocations" was such a blind spot).
//   * the global operator new (all forms) is replaced and allocates with malloc, so a C++
//     allocation counts once.
// Under AddressSanitizer, ThreadSanitizer or HWASan (which own malloc) only operator new is
// counted: kCountsMalloc says which, and the tests that need the C layer skip without it. A
// -static link would clash with glibc's own malloc: link these binaries dynamically.

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || defined(__SANITIZE_HWADDRESS__)
#define OPSPACE_ALLOCATION_COUNTER_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define OPSPACE_ALLOCATION_COUNTER_MALLOC 0
#endif
#endif
#if !defined(OPSPACE_ALLOCATION_COUNTER_MALLOC) && defined(__GLIBC__)
#define OPSPACE_ALLOCATION_COUNTER_MALLOC 1
#endif
#if !defined(OPSPACE_ALLOCATION_COUNTER_MALLOC)
#define OPSPACE_ALLOCATION_COUNTER_MALLOC 0
#endif

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace opspace::allocation_counter {
/// True when the C allocator is counted too (every Eigen heap allocation), false when only
/// operator new is (sanitizer builds).
inline constexpr bool kCountsMalloc = OPSPACE_ALLOCATION_COUNTER_MALLOC != 0;

inline std::atomic<long>& count() {
  static std::atomic<long> n{0};
  return n;
}
inline void note() { count().fetch_add(1, std::memory_order_relaxed); }
}  // namespace opspace::allocation_counter

#if OPSPACE_ALLOCATION_COUNTER_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) noexcept {
  opspace::allocation_counter::note();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  opspace::allocation_counter::note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  opspace::allocation_counter::note();
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t align, std::size_t size) noexcept {
  opspace::allocation_counter::note();
  return __libc_memalign(align, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) noexcept {
  opspace::allocation_counter::note();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) noexcept {
  if (align < sizeof(void*) || (align & (align - 1)) != 0) return EINVAL;
  opspace::allocation_counter::note();
  void* p = __libc_memalign(align, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace opspace::allocation_counter {
inline void* allocate(std::size_t size, std::size_t align) {
  if (size == 0) size = 1;
  // With the C layer counted, malloc counts this allocation; without it, count here.
  if (!kCountsMalloc) note();
  void* p = align <= alignof(std::max_align_t) ? std::malloc(size) : std::aligned_alloc(align, (size + align - 1) / align * align);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace opspace::allocation_counter

void* operator new(std::size_t size) { return opspace::allocation_counter::allocate(size, 0); }
void* operator new[](std::size_t size) { return opspace::allocation_counter::allocate(size, 0); }
void* operator new(std::size_t size, std::align_val_t a) { return opspace::allocation_counter::allocate(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return opspace::allocation_counter::allocate(size, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
