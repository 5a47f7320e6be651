#pragma once
/// \file An allocator for the core's largest scratch arrays (the refinement's triangulation,
/// hundreds of MB on scan-sized inputs). Private to core/src.
///
/// Blocks of at least 4 MB are aligned to 2 MB and, on Linux, advised as transparent huge
/// pages (madvise MADV_HUGEPAGE; the default "madvise" mode of most distributions only gives
/// huge pages to regions that ask): one page fault per 2 MB instead of per 4 KB when the
/// arrays are first written, which was about a fifth of the time of a 5.5M-face job (README,
/// "Benchmark"). On Linux they are mapped and unmapped directly (mmap/munmap), so freeing one
/// returns its memory to the system at once: from the heap, a freed block below a live one
/// stays resident (glibc serves blocks under its adaptive mmap threshold, up to 32 MB, from
/// the heap), which cost tens of MB at the refinement's peak (docs/performance.md, "Memory").
/// Smaller blocks come from operator new. Elements made without a value (resize,
/// the size constructor) are default-initialised: trivial types are left unset, so every array
/// must be written before it is read.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "common/parallel.h"

namespace bluedart::core::detail {

template <class T>
class LargeArrayAllocator {
 public:
  using value_type = T;
  LargeArrayAllocator() = default;
  template <class U>
  LargeArrayAllocator(const LargeArrayAllocator<U>&) {}  // NOLINT: rebinding, implicit

  T* allocate(std::size_t count) {
    const std::size_t bytes = count * sizeof(T);
    if (bytes < kLargeBytes) return static_cast<T*>(::operator new(bytes));
    const std::size_t rounded = rounded_bytes(bytes);
#if defined(__linux__)
    // Map 2 MB more than needed and unmap the unaligned head and the tail.
    void* mapped = mmap(nullptr, rounded + kPageBytes, PROT_READ | PROT_WRITE,
                        MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) throw std::bad_alloc();
    const auto start = reinterpret_cast<std::uintptr_t>(mapped);
    const std::uintptr_t aligned = (start + kPageBytes - 1) / kPageBytes * kPageBytes;
    if (aligned > start) munmap(mapped, aligned - start);
    const std::uintptr_t tail = aligned + rounded;
    if (start + rounded + kPageBytes > tail)
      munmap(reinterpret_cast<void*>(tail), start + rounded + kPageBytes - tail);
    void* block = reinterpret_cast<void*>(aligned);
    madvise(block, rounded, MADV_HUGEPAGE);  // advice only: a refusal changes nothing
#else
    void* block = std::aligned_alloc(kPageBytes, rounded);
    if (block == nullptr) throw std::bad_alloc();
#endif
    return static_cast<T*>(block);
  }

  void deallocate(T* block, std::size_t count) {
    const std::size_t bytes = count * sizeof(T);
    if (bytes < kLargeBytes) {
      ::operator delete(block);
    } else {
#if defined(__linux__)
      munmap(block, rounded_bytes(bytes));
#else
      std::free(block);
#endif
    }
  }

  // Elements made without a value are default-initialised, not zeroed: the arrays are written
  // in full before they are read, and the fresh pages are zero already.
  template <class U>
  void construct(U* element) {
    ::new (static_cast<void*>(element)) U;
  }
  template <class U, class... Args>
  void construct(U* element, Args&&... args) {
    ::new (static_cast<void*>(element)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const LargeArrayAllocator<U>&) const {
    return true;
  }

 private:
  static std::size_t rounded_bytes(std::size_t bytes) {
    return (bytes + kPageBytes - 1) / kPageBytes * kPageBytes;
  }
  static constexpr std::size_t kPageBytes = std::size_t{2} << 20;
  static constexpr std::size_t kLargeBytes = std::size_t{4} << 20;
};

/// Returns the heap's free pages to the system (glibc: malloc_trim, which also releases free
/// blocks below live ones; elsewhere nothing). For the stages that free tables of std::vector
/// (glibc serves blocks of up to 32 MB from the heap) just before their peak of memory.
inline void release_free_heap() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

/// Advises the 2 MB pages inside a std::vector's capacity as transparent huge pages, as the
/// allocator does for its own blocks (for tables that must be plain vectors, to be moved into
/// a public result). Advice only: nothing changes when it is refused.
template <class Vector>
void advise_huge_pages(Vector& vector) {
#if defined(__linux__)
  constexpr std::uintptr_t kPage = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(vector.data());
  const std::uintptr_t end = begin + vector.capacity() * sizeof(*vector.data());
  const std::uintptr_t first = (begin + kPage - 1) / kPage * kPage;
  const std::uintptr_t last = end / kPage * kPage;
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)vector;
#endif
}

/// Faults in the pages of [data, data + bytes) ahead of their first write, on `threads`
/// threads in pieces of 8 MB (Linux 5.14+: madvise MADV_POPULATE_WRITE; elsewhere, or when it
/// is refused, nothing: the first write faults them as before). A page fault zeroes its page,
/// and a value-initialising resize would take them all on one thread.
inline void populate_pages(void* data, std::size_t bytes, unsigned threads) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  constexpr std::uintptr_t kSmallPage = 4096;
  constexpr std::uintptr_t kPiece = std::uintptr_t{8} << 20;
  const auto start = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (start + kSmallPage - 1) / kSmallPage * kSmallPage;
  const std::uintptr_t last = (start + bytes) / kSmallPage * kSmallPage;
  if (threads < 2 || last <= first || last - first < 2 * kPiece) return;
  const std::uintptr_t base = first / kPiece * kPiece;  // pieces on 8 MB boundaries
  for_each_chunk((last - base + kPiece - 1) / kPiece, 1, threads,
                 [&](std::size_t piece, std::size_t, std::size_t) {
                   const std::uintptr_t from = std::max(first, base + piece * kPiece);
                   const std::uintptr_t to = std::min(last, base + (piece + 1) * kPiece);
                   if (to > from)
                     madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);
                 });
#else
  (void)data;
  (void)bytes;
  (void)threads;
#endif
}

/// Sizes an empty std::vector to `count` elements for a table that is written in full next,
/// its storage advised as huge pages before the value-initialisation first touches it (one
/// page fault per 2 MB instead of per 4 KB, as the allocator's own blocks), and with `threads`
/// above 1 faulted in on that many threads first (populate_pages), so that the one-thread
/// zeroing of the resize finds its pages present.
template <class Vector>
void resize_advised(Vector& vector, std::size_t count, unsigned threads = 1) {
  vector.reserve(count);
  advise_huge_pages(vector);
  populate_pages(vector.data(), count * sizeof(*vector.data()), threads);
  vector.resize(count);
}

/// A std::vector of the large-array allocator.
template <class T>
using LargeVector = std::vector<T, LargeArrayAllocator<T>>;

}  // namespace bluedart::core::detail
