#pragma once
// Compressed-row assembly of a SurfaceGraph from undirected edges, shared by the uniform
// subdivision and the refinement. Private to core/src.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
#include "common/large_array.h"
#include "common/parallel.h"

namespace bluedart::core::detail {

/// The graph of `vertex_count` vertices whose edges `for_each_edge(emit)` lists by calling
/// emit(a, b, length) once per undirected edge. It is called twice (to count, then to fill)
/// and must list the same edges both times.
template <class ForEachEdge>
SurfaceGraph graph_from_edges(std::size_t vertex_count, const ForEachEdge& for_each_edge) {
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  for_each_edge([&](std::uint32_t a, std::uint32_t b, float) {
    ++graph.offsets[a + 1];
    ++graph.offsets[b + 1];
  });
  for (std::size_t v = 0; v < vertex_count; ++v) graph.offsets[v + 1] += graph.offsets[v];
  graph.neighbors.resize(graph.offsets.back());
  graph.lengths.resize(graph.offsets.back());
  std::vector<std::uint32_t> fill(graph.offsets.begin(), graph.offsets.end() - 1);
  for_each_edge([&](std::uint32_t a, std::uint32_t b, float length) {
    graph.neighbors[fill[a]] = b;
    graph.lengths[fill[a]++] = length;
    graph.neighbors[fill[b]] = a;
    graph.lengths[fill[b]++] = length;
  });
  return graph;
}

/// One slot of slot_rows: the undirected edge (a, b), or none.
struct SlotEnds {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  bool present = false;
};

/// The graph of graph_from_edges when emit is called once per present slot, in slot order,
/// assembled in three steps so that the caller can drop what each step no longer reads (the
/// graph's arrays and the slots' data are the peak of the refinement's memory):
///  1. slot_rows: the offsets, and in `neighbors` the slot number of each entry, every row in
///     slot order; `lengths` empty. ends_of(s) gives the SlotEnds of slot s in
///     [0, slot_count), slot_count < 2^32, and must give the same answer every time it is
///     asked (to count, then to fill; once per thread, at once from several threads);
///  2. fill_slot_lengths: each entry's length from its slot;
///  3. resolve_slot_ends: each entry's slot replaced by the vertex at its far end (from the
///     rows: the slots' ends are not read again).
/// On several threads the rows are shared out as ranges of vertices, one per thread: each
/// thread reads every slot and counts, then fills, only the rows of its own range, in slot
/// order, so every row is what one thread makes and the graph is the same bytes for any
/// thread count (no shared counters, no sort; the slots are read once per thread, which costs
/// less than the rows' scattered writes that the ranges share out). The offsets serve as the
/// fill's cursors (no copy).
template <class EndsOf>
SurfaceGraph slot_rows(std::size_t vertex_count, std::size_t slot_count, unsigned threads,
                       const EndsOf& ends_of) {
  constexpr std::size_t kMinSlotsPerThread = 1 << 15;
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  const std::size_t parts =
      std::max<std::size_t>(1, std::min<std::size_t>(threads, slot_count / kMinSlotsPerThread));
  // Calls visit(v, s) for each end v of each present slot s whose row is in part p's range.
  auto for_each_end = [&](std::size_t p, auto&& visit) {
    const auto lo = static_cast<std::uint32_t>(vertex_count * p / parts);
    const auto hi = static_cast<std::uint32_t>(vertex_count * (p + 1) / parts);
    for (std::size_t s = 0; s < slot_count; ++s) {
      const SlotEnds edge = ends_of(s);
      if (!edge.present) continue;
      if (edge.a >= lo && edge.a < hi) visit(edge.a, s);
      if (edge.b >= lo && edge.b < hi) visit(edge.b, s);
    }
  };
  for_each_chunk(parts, 1, static_cast<unsigned>(parts),
                 [&](std::size_t p, std::size_t, std::size_t) {
                   for_each_end(p, [&](std::uint32_t v, std::size_t) { ++graph.offsets[v + 1]; });
                 });
  for (std::size_t v = 0; v < vertex_count; ++v) graph.offsets[v + 1] += graph.offsets[v];
  resize_advised(graph.neighbors, graph.offsets.back(), threads);
  // offsets[v] is row v's cursor: it ends at the row's end, the next row's start.
  for_each_chunk(parts, 1, static_cast<unsigned>(parts),
                 [&](std::size_t p, std::size_t, std::size_t) {
                   for_each_end(p, [&](std::uint32_t v, std::size_t s) {
                     graph.neighbors[graph.offsets[v]++] = static_cast<std::uint32_t>(s);
                   });
                 });
  for (std::size_t v = vertex_count; v > 0; --v) graph.offsets[v] = graph.offsets[v - 1];
  graph.offsets[0] = 0;
  return graph;
}

/// Step 2 of slot_rows: lengths[i] = length_of(slot of entry i), for every entry.
template <class LengthOf>
void fill_slot_lengths(SurfaceGraph& graph, unsigned threads, const LengthOf& length_of) {
  constexpr std::size_t kEntryChunk = 1 << 16;
  resize_advised(graph.lengths, graph.neighbors.size(), threads);
  parallel_for(graph.neighbors.size(), kEntryChunk, threads,
               [&](std::size_t begin, std::size_t end) {
                 for (std::size_t i = begin; i < end; ++i) {
                   graph.lengths[i] = length_of(graph.neighbors[i]);
                 }
               });
}

/// Step 3 of slot_rows: each entry's slot replaced by the vertex at its far end, found from the
/// rows themselves: a present slot is in the rows of its two ends, so the xor of the rows that
/// hold it, taken first into a table of 4 B per slot, is the far end's xor with either.
/// \pre every slot number in `neighbors` is below `slot_count`.
inline void resolve_slot_ends(SurfaceGraph& graph, std::size_t slot_count, unsigned threads) {
  constexpr std::size_t kRowChunk = 1 << 14;
  LargeVector<std::uint32_t> ends_xor(slot_count);
  parallel_for(slot_count, kRowChunk, threads, [&](std::size_t begin, std::size_t end) {
    std::fill(ends_xor.begin() + begin, ends_xor.begin() + end, 0u);
  });
  // A slot's two rows may fall to two threads: xor is order-free, so atomics keep it exact
  // there (one thread needs none: a locked xor costs several plain ones).
  if (threads > 1) {
    parallel_for(graph.vertex_count(), kRowChunk, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        for (std::uint32_t i = graph.offsets[v]; i < graph.offsets[v + 1]; ++i) {
          std::atomic_ref<std::uint32_t>(ends_xor[graph.neighbors[i]])
              .fetch_xor(static_cast<std::uint32_t>(v), std::memory_order_relaxed);
        }
      }
    });
  } else {
    for (std::size_t v = 0; v < graph.vertex_count(); ++v) {
      for (std::uint32_t i = graph.offsets[v]; i < graph.offsets[v + 1]; ++i) {
        ends_xor[graph.neighbors[i]] ^= static_cast<std::uint32_t>(v);
      }
    }
  }
  parallel_for(graph.vertex_count(), kRowChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      for (std::uint32_t i = graph.offsets[v]; i < graph.offsets[v + 1]; ++i) {
        graph.neighbors[i] = ends_xor[graph.neighbors[i]] ^ static_cast<std::uint32_t>(v);
      }
    }
  });
}

}  // namespace bluedart::core::detail
