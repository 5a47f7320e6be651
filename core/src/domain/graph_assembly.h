#pragma once
// Compressed-row assembly of a SurfaceGraph from undirected edges, shared by the uniform
// subdivision and the refinement. Private to core/src.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"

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

}  // namespace bluedart::core::detail
