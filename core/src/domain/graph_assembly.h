#pragma once
// Compressed-row assembly of a SurfaceGraph from undirected edges, shared by the uniform
// subdivision and the refinement. Private to core/src.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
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
///     [0, slot_count), slot_count < 2^32, and must give the same answer both times it is
///     asked (count, then fill);
///  2. fill_slot_lengths: each entry's length from its slot;
///  3. resolve_slot_ends: each entry's slot replaced by the vertex at its far end.
/// On several threads, in fixed chunks, the rows are counted and filled in any order and each
/// row is then sorted by slot, so the graph is the same bytes for any thread count (one thread
/// fills the rows in slot order directly). The offsets serve as the fill's cursors (no copy).
template <class EndsOf>
SurfaceGraph slot_rows(std::size_t vertex_count, std::size_t slot_count, unsigned threads,
                       const EndsOf& ends_of) {
  constexpr std::size_t kSlotChunk = 1 << 15;
  constexpr std::size_t kRowChunk = 1 << 14;
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  const bool shared = threads > 1 && slot_count > kSlotChunk;  // counters bumped at once
  auto bump = [shared](std::uint32_t& counter) { return detail::bump(counter, shared); };
  parallel_for(slot_count, kSlotChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t s = begin; s < end; ++s) {
      const SlotEnds edge = ends_of(s);
      if (!edge.present) continue;
      bump(graph.offsets[edge.a + 1]);
      bump(graph.offsets[edge.b + 1]);
    }
  });
  for (std::size_t v = 0; v < vertex_count; ++v) graph.offsets[v + 1] += graph.offsets[v];
  graph.neighbors.resize(graph.offsets.back());
  // offsets[v] is row v's cursor: it ends at the row's end, the next row's start.
  parallel_for(shared ? slot_count : 0, kSlotChunk, threads,
               [&](std::size_t begin, std::size_t end) {
                 for (std::size_t s = begin; s < end; ++s) {
                   const SlotEnds edge = ends_of(s);
                   if (!edge.present) continue;
                   graph.neighbors[bump(graph.offsets[edge.a])] = static_cast<std::uint32_t>(s);
                   graph.neighbors[bump(graph.offsets[edge.b])] = static_cast<std::uint32_t>(s);
                 }
               });
  if (!shared) {  // one thread: the rows filled in slot order
    for (std::size_t s = 0; s < slot_count; ++s) {
      const SlotEnds edge = ends_of(s);
      if (!edge.present) continue;
      graph.neighbors[graph.offsets[edge.a]++] = static_cast<std::uint32_t>(s);
      graph.neighbors[graph.offsets[edge.b]++] = static_cast<std::uint32_t>(s);
    }
  }
  for (std::size_t v = vertex_count; v > 0; --v) graph.offsets[v] = graph.offsets[v - 1];
  graph.offsets[0] = 0;
  if (shared) {
    parallel_for(vertex_count, kRowChunk, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        sort_row(graph.neighbors.data() + graph.offsets[v],
                 graph.neighbors.data() + graph.offsets[v + 1]);
      }
    });
  }
  return graph;
}

/// Step 2 of slot_rows: lengths[i] = length_of(slot of entry i), for every entry.
template <class LengthOf>
void fill_slot_lengths(SurfaceGraph& graph, unsigned threads, const LengthOf& length_of) {
  constexpr std::size_t kEntryChunk = 1 << 16;
  graph.lengths.resize(graph.neighbors.size());
  parallel_for(graph.neighbors.size(), kEntryChunk, threads,
               [&](std::size_t begin, std::size_t end) {
                 for (std::size_t i = begin; i < end; ++i) {
                   graph.lengths[i] = length_of(graph.neighbors[i]);
                 }
               });
}

/// Step 3 of slot_rows: neighbors[i] = far_of(slot, v), the end of the slot's edge that is not
/// v (v when both are), for each entry i of row v.
template <class FarOf>
void resolve_slot_ends(SurfaceGraph& graph, unsigned threads, const FarOf& far_of) {
  constexpr std::size_t kRowChunk = 1 << 14;
  parallel_for(graph.vertex_count(), kRowChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      for (std::uint32_t i = graph.offsets[v]; i < graph.offsets[v + 1]; ++i) {
        graph.neighbors[i] = far_of(graph.neighbors[i], static_cast<std::uint32_t>(v));
      }
    }
  });
}

}  // namespace bluedart::core::detail
