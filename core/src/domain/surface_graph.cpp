#include "bluedart/core/domain/surface_graph.h"

#include "domain/unfolded_graph.h"

#include <cstdint>
#include <vector>

namespace bluedart::core {

SurfaceGraph build_graph(const TriangleMesh& mesh) {
  const std::size_t vertex_count = mesh.positions.size();
  // Phase 1: unique undirected edges, bucketed by their smaller endpoint. A bucket holds at
  // most the number of face edges whose smaller endpoint is that vertex.
  std::vector<std::uint32_t> bucket_start(vertex_count + 1, 0);
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) ++bucket_start[std::min(face[k], face[(k + 1) % 3]) + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) bucket_start[v + 1] += bucket_start[v];
  std::vector<std::uint32_t> bucket_used(vertex_count, 0);
  std::vector<std::uint32_t> bucket_other(bucket_start[vertex_count]);
  std::vector<std::uint32_t> degree(vertex_count, 0);
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = std::min(face[k], face[(k + 1) % 3]);
      const std::uint32_t b = std::max(face[k], face[(k + 1) % 3]);
      if (a == b) continue;
      const std::uint32_t first = bucket_start[a];
      const std::uint32_t last = first + bucket_used[a];
      bool seen = false;
      for (std::uint32_t slot = first; slot < last && !seen; ++slot) seen = bucket_other[slot] == b;
      if (seen) continue;
      bucket_other[last] = b;
      ++bucket_used[a];
      ++degree[a];
      ++degree[b];
    }
  }
  // Phase 2: compressed rows in both directions, with the edge lengths.
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  for (std::size_t v = 0; v < vertex_count; ++v) graph.offsets[v + 1] = graph.offsets[v] + degree[v];
  graph.neighbors.resize(graph.offsets[vertex_count]);
  graph.lengths.resize(graph.offsets[vertex_count]);
  std::vector<std::uint32_t> fill(graph.offsets.begin(), graph.offsets.end() - 1);
  for (std::uint32_t a = 0; a < vertex_count; ++a) {
    for (std::uint32_t slot = bucket_start[a]; slot < bucket_start[a] + bucket_used[a]; ++slot) {
      const std::uint32_t b = bucket_other[slot];
      const float length = static_cast<float>((mesh.positions[a] - mesh.positions[b]).norm());
      graph.neighbors[fill[a]] = b;
      graph.lengths[fill[a]++] = length;
      graph.neighbors[fill[b]] = a;
      graph.lengths[fill[b]++] = length;
    }
  }
  return graph;
}

SurfaceGraph build_unfolded_graph(const TriangleMesh& mesh) {
  SurfaceGraph graph;
  graph.offsets.resize(mesh.positions.size() + 1);
  graph.offsets[0] = 0;
  graph.neighbors.reserve(6 * mesh.faces.size() + 16);
  graph.lengths.reserve(6 * mesh.faces.size() + 16);
  detail::build_graph_rows(mesh, /*unfolded=*/true,
                           [&](std::uint32_t v, std::span<const detail::RowEdge> row) {
                             for (const detail::RowEdge& edge : row) {
                               graph.neighbors.push_back(edge.to);
                               graph.lengths.push_back(edge.length);
                             }
                             graph.offsets[v + 1] =
                                 static_cast<std::uint32_t>(graph.neighbors.size());
                           });
  return graph;
}

}  // namespace bluedart::core
