#pragma once
// A heap-allocation counter for tests that prove a loop allocates nothing. Every heap
// allocation of this process (operator new and Eigen's aligned_malloc both end in malloc)
// is counted while g_counting is set. glibc lets a program replace malloc; ours forwards
// to glibc's own. Not under AddressSanitizer, which replaces malloc itself.
// Include it in exactly one file of a test executable (it defines malloc).
#include <atomic>
#include <cstddef>

// GCC defines __SANITIZE_ADDRESS__ under ASan; clang 14 does not, it has __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define FES_UNDER_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FES_UNDER_ADDRESS_SANITIZER 1
#endif
#endif

#if defined(__GLIBC__) && !defined(FES_UNDER_ADDRESS_SANITIZER)
#define FES_COUNT_ALLOCATIONS 1
namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void noteAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;
void* malloc(std::size_t size) noexcept {
  noteAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  noteAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  noteAllocation();
  return __libc_realloc(pointer, size);
}
}
#endif
