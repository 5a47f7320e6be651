// Replaces the global operator new/delete of the libFuzzer target with ones built on malloc and
// free, so that an allocation the sanitizer refuses throws std::bad_alloc as it does in a normal
// build. AddressSanitizer's own operator new reports a refused allocation as a fatal
// out-of-memory error instead, even with allocator_may_return_null=1.
//
// Why it matters: libdraco 1.5 sizes vectors from counts it reads from the stream (a point cloud
// that declares 572 million points asks for 2.3 GB at once). In the product that allocation
// fails inside the decoder's child process (RLIMIT_AS) and the caller gets kLimitExceeded; the
// fuzz target decodes in-process, and scripts/fuzz.sh caps single allocations
// (ASAN_OPTIONS=max_allocation_size_mb) so that the same input takes the same error path here.
// The sanitizer still checks every access: malloc and free are its own.
//
// The product's budget is on the child's whole address space, so this one also bounds the bytes
// live through operator new at once (BLUEDART_FUZZ_HEAP_MB, default 1024): several large
// vectors the decoder fills from crafted counts fail here as they would there, instead of
// adding up to libFuzzer's RSS limit.
//
// The executable's definitions take precedence over libasan's for every shared library, the
// Draco library included. Only the libFuzzer target links this file.

#include <malloc.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

std::size_t heap_budget() {
  static const std::size_t budget = [] {
    const char* text = std::getenv("BLUEDART_FUZZ_HEAP_MB");
    const long megabytes = text != nullptr ? std::atol(text) : 0;
    return (megabytes > 0 ? static_cast<std::size_t>(megabytes) : std::size_t{1024}) << 20;
  }();
  return budget;
}

std::atomic<std::size_t> live_bytes{0};

// Counts `block` against the budget; false (and the block freed) when it does not fit.
bool admit(void* block) {
  const std::size_t size = malloc_usable_size(block);
  if (live_bytes.fetch_add(size, std::memory_order_relaxed) + size > heap_budget()) {
    live_bytes.fetch_sub(size, std::memory_order_relaxed);
    std::free(block);
    return false;
  }
  return true;
}

void release(void* block) noexcept {
  if (block == nullptr) return;
  live_bytes.fetch_sub(malloc_usable_size(block), std::memory_order_relaxed);
  std::free(block);
}

template <class Malloc>
void* allocate_with(Malloc&& try_malloc) {
  for (;;) {
    if (void* block = try_malloc()) {
      if (admit(block)) return block;
      throw std::bad_alloc();  // over the budget: no new_handler can free enough of it
    }
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* allocate(std::size_t size) {
  if (size == 0) size = 1;
  return allocate_with([&] { return std::malloc(size); });
}

void* allocate_aligned(std::size_t size, std::align_val_t alignment) {
  const auto align = static_cast<std::size_t>(alignment);
  if (size == 0) size = align;
  size = (size + align - 1) / align * align;  // aligned_alloc wants a multiple of the alignment
  return allocate_with([&] { return std::aligned_alloc(align, size); });
}

template <class Allocate>
void* no_throw(Allocate&& allocate_block) noexcept {
  try {
    return allocate_block();
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return no_throw([&] { return allocate(size); });
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return no_throw([&] { return allocate(size); });
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return allocate_aligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return allocate_aligned(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return no_throw([&] { return allocate_aligned(size, alignment); });
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return no_throw([&] { return allocate_aligned(size, alignment); });
}

void operator delete(void* block) noexcept { release(block); }
void operator delete[](void* block) noexcept { release(block); }
void operator delete(void* block, std::size_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t) noexcept { release(block); }
void operator delete(void* block, const std::nothrow_t&) noexcept { release(block); }
void operator delete[](void* block, const std::nothrow_t&) noexcept { release(block); }
void operator delete(void* block, std::align_val_t) noexcept { release(block); }
void operator delete[](void* block, std::align_val_t) noexcept { release(block); }
void operator delete(void* block, std::size_t, std::align_val_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t, std::align_val_t) noexcept { release(block); }
void operator delete(void* block, std::align_val_t, const std::nothrow_t&) noexcept {
  release(block);
}
void operator delete[](void* block, std::align_val_t, const std::nothrow_t&) noexcept {
  release(block);
}
