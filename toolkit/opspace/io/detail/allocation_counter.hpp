#pragma once
// Counts heap allocations by replacing the global operator new (all forms) of the executable
// that includes this header. Include it in exactly ONE translation unit of a test or benchmark
// binary (test_kernel_allocations, bench_kernel); never in a library. Not installed.

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace opspace::allocation_counter {
inline std::atomic<long>& count() {
  static std::atomic<long> n{0};
  return n;
}
inline void* allocate(std::size_t size, std::size_t align) {
  count().fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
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
