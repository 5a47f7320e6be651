#include "bluedart/core/geodesic.h"

#include <cstdint>
#include <vector>

namespace bluedart::core {

SurfaceGraph build_graph(const TriangleMesh& mesh) {
  const std::size_t vertex_count = mesh.positions.size();
  // Phase 1: count each face corner's two incident edges per vertex (duplicates included),
  // fill, then sort and unique each row in place.
  std::vector<std::uint32_t> degree(vertex_count + 1, 0);
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) degree[face[k]] += 2;
  }
  std::vector<std::uint32_t> start(vertex_count + 1, 0);
  for (std::size_t v = 0; v < vertex_count; ++v) start[v + 1] = start[v] + degree[v];
  std::vector<std::uint32_t> raw(start[vertex_count]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = face[k];
      raw[fill[a]++] = face[(k + 1) % 3];
      raw[fill[a]++] = face[(k + 2) % 3];
    }
  }
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  graph.neighbors.reserve(raw.size() / 2 + vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    auto first = raw.begin() + start[v];
    auto last = raw.begin() + start[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    for (auto it = first; it != last; ++it) {
      if (*it != v) graph.neighbors.push_back(*it);
    }
    graph.offsets[v + 1] = static_cast<std::uint32_t>(graph.neighbors.size());
  }
  graph.neighbors.shrink_to_fit();
  graph.lengths.resize(graph.neighbors.size());
  for (std::size_t v = 0; v < vertex_count; ++v) {
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      graph.lengths[e] =
          static_cast<float>((mesh.positions[graph.neighbors[e]] - mesh.positions[v]).norm());
    }
  }
  return graph;
}

}  // namespace bluedart::core
