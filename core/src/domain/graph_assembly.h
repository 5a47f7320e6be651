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

/// One slot of graph_from_slots: the undirected edge (a, b) of that length, or none.
struct SlotEdge {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  float length = 0;
  bool present = false;
};

/// The graph of graph_from_edges when emit is called once per present slot, in slot order:
/// edge_of(s) gives the SlotEdge of slot s in [0, slot_count), slot_count < 2^32, and must
/// give the same answer every time (it is asked three times). On several threads,
/// in fixed chunks: the rows are counted and filled with slot numbers in any order, each row
/// is then sorted by slot and its slots replaced by their edges' far ends and lengths, so the
/// graph is the same bytes for any thread count (one thread fills the rows in slot order).
template <class EdgeOf>
SurfaceGraph graph_from_slots(std::size_t vertex_count, std::size_t slot_count, unsigned threads,
                              const EdgeOf& edge_of) {
  constexpr std::size_t kSlotChunk = 1 << 15;
  constexpr std::size_t kRowChunk = 1 << 14;
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  const bool shared = threads > 1 && slot_count > kSlotChunk;  // counters bumped at once
  auto bump = [shared](std::uint32_t& counter) { return detail::bump(counter, shared); };
  parallel_for(slot_count, kSlotChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t s = begin; s < end; ++s) {
      const SlotEdge edge = edge_of(s);
      if (!edge.present) continue;
      bump(graph.offsets[edge.a + 1]);
      bump(graph.offsets[edge.b + 1]);
    }
  });
  for (std::size_t v = 0; v < vertex_count; ++v) graph.offsets[v + 1] += graph.offsets[v];
  graph.neighbors.resize(graph.offsets.back());
  graph.lengths.resize(graph.offsets.back());
  std::vector<std::uint32_t> fill(graph.offsets.begin(), graph.offsets.end() - 1);
  if (!shared) {  // one thread: the rows filled in slot order directly
    for (std::size_t s = 0; s < slot_count; ++s) {
      const SlotEdge edge = edge_of(s);
      if (!edge.present) continue;
      graph.neighbors[fill[edge.a]] = edge.b;
      graph.lengths[fill[edge.a]++] = edge.length;
      graph.neighbors[fill[edge.b]] = edge.a;
      graph.lengths[fill[edge.b]++] = edge.length;
    }
    return graph;
  }
  {
    parallel_for(slot_count, kSlotChunk, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t s = begin; s < end; ++s) {
        const SlotEdge edge = edge_of(s);
        if (!edge.present) continue;
        graph.neighbors[bump(fill[edge.a])] = static_cast<std::uint32_t>(s);
        graph.neighbors[bump(fill[edge.b])] = static_cast<std::uint32_t>(s);
      }
    });
    decltype(fill)().swap(fill);
  }
  parallel_for(vertex_count, kRowChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      std::uint32_t* const first = graph.neighbors.data() + graph.offsets[v];
      std::uint32_t* const last = graph.neighbors.data() + graph.offsets[v + 1];
      sort_row(first, last);
      for (std::uint32_t* i = first; i < last; ++i) {
        const SlotEdge edge = edge_of(*i);
        graph.lengths[i - graph.neighbors.data()] = edge.length;
        *i = edge.a == v ? edge.b : edge.a;
      }
    }
  });
  return graph;
}

}  // namespace bluedart::core::detail
