#pragma once
/// \file Deterministic data parallelism for the core's per-element loops (SampleOptions::threads).
/// Private to core/src.
///
/// A range [0, count) is cut into chunks of a fixed size that depends on the range alone, never
/// on the thread count; each chunk is one task, and tasks write only their own outputs (their
/// own slots, or one partial result per chunk that the caller combines in chunk order). The
/// results are then the same bytes for any number of threads, one included.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace bluedart::core::detail {

/// Worker threads for `requested` (SampleOptions::threads): 0 is every core the system reports
/// (at least 1).
inline unsigned resolve_threads(unsigned requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

/// Number of chunks of at most `chunk_size` elements that cover `count` elements.
inline std::size_t chunk_count(std::size_t count, std::size_t chunk_size) {
  return (count + chunk_size - 1) / chunk_size;
}

/// Calls task(worker, chunk, begin, end) once for each chunk [begin, end) of [0, count) of
/// `chunk_size` elements (the last one shorter), on up to `threads` threads (the caller's
/// among them, worker 0; the others 1, 2, ...: an index into per-thread scratch); returns when
/// all are done. Chunks are handed out in increasing order, but may run in any order, at once
/// and on any worker: a task must touch only its chunk's outputs and its worker's scratch.
template <class Task>
void for_each_chunk_on_workers(std::size_t count, std::size_t chunk_size, unsigned threads,
                               Task&& task) {
  const std::size_t chunks = chunk_count(count, chunk_size);
  auto run_chunk = [&](std::size_t worker, std::size_t chunk) {
    const std::size_t begin = chunk * chunk_size;
    task(worker, chunk, begin, std::min(count, begin + chunk_size));
  };
  const std::size_t workers = std::min<std::size_t>(std::max(1u, threads), chunks);
  if (workers <= 1) {
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) run_chunk(0, chunk);
    return;
  }
  std::atomic<std::size_t> next{0};
  auto work = [&](std::size_t worker) {
    for (std::size_t chunk = next++; chunk < chunks; chunk = next++) run_chunk(worker, chunk);
  };
  std::vector<std::jthread> pool;
  pool.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
}

/// Calls task(chunk, begin, end) once for each chunk [begin, end) of [0, count) of
/// `chunk_size` elements (the last one shorter), on up to `threads` threads (the caller's
/// among them); returns when all are done. Chunks are handed out in increasing order, but may
/// run in any order and at once: a task must touch only its chunk's outputs.
template <class Task>
void for_each_chunk(std::size_t count, std::size_t chunk_size, unsigned threads, Task&& task) {
  for_each_chunk_on_workers(count, chunk_size, threads,
                            [&](std::size_t, std::size_t chunk, std::size_t begin,
                                std::size_t end) { task(chunk, begin, end); });
}

/// for_each_chunk with task(begin, end) over chunks of `chunk_size`: the common case of a loop
/// whose iterations write only their own element.
template <class Body>
void parallel_for(std::size_t count, std::size_t chunk_size, unsigned threads, Body&& body) {
  for_each_chunk(count, chunk_size, threads,
                 [&](std::size_t, std::size_t begin, std::size_t end) { body(begin, end); });
}

/// Where each chunk's outputs start, when chunk [begin, end) of [0, count) (chunks of
/// `chunk_size`) writes count_in_chunk(begin, end) of them: chunk_count + 1 offsets, chunk c's
/// first output at [c], the total at the back. The counts run on `threads` threads (a count
/// may also write its own chunk's elements); the offsets are the same for any thread count.
template <class Count>
std::vector<std::size_t> chunk_offsets(std::size_t count, std::size_t chunk_size, unsigned threads,
                                       Count&& count_in_chunk) {
  std::vector<std::size_t> offsets(chunk_count(count, chunk_size) + 1, 0);
  for_each_chunk(count, chunk_size, threads,
                 [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                   offsets[chunk + 1] = count_in_chunk(begin, end);
                 });
  for (std::size_t chunk = 1; chunk < offsets.size(); ++chunk) {
    offsets[chunk] += offsets[chunk - 1];
  }
  return offsets;
}

/// Adds 1 to `counter` and returns the value it had: atomically when `shared` (counters that
/// several tasks bump at once, as counting sorts over chunks do), plainly otherwise. The
/// counts are the same either way; the order in which tasks get their slots is not, so
/// callers put each row in a fixed order afterwards.
inline std::uint32_t bump(std::uint32_t& counter, bool shared) {
  if (!shared) return counter++;
  return std::atomic_ref<std::uint32_t>(counter).fetch_add(1, std::memory_order_relaxed);
}

/// Sorts [first, last) by `less`: by insertion when short (the rows of a dozen items or so
/// that counting sorts fill in any order, or a vertex's corners), with std::sort when longer
/// than 32. `less` must be a total order on the items (no two distinct items equivalent), so
/// that no standard library's choice among ties can show in the result.
template <class Iterator, class Less = std::less<>>
void sort_row(Iterator first, Iterator last, Less less = {}) {
  if (last - first < 2) return;
  if (last - first > 32) {
    std::sort(first, last, less);
    return;
  }
  for (Iterator i = first + 1; i < last; ++i) {
    auto value = std::move(*i);
    Iterator j = i;
    for (; j != first && less(value, *(j - 1)); --j) *j = std::move(*(j - 1));
    *j = std::move(value);
  }
}

}  // namespace bluedart::core::detail
