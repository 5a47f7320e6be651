#include "bluedart/core/domain/surface_graph.h"

#include "bluedart/core/mesh/topology.h"
#include "domain/graph_assembly.h"
#include "domain/unfolded_graph.h"

#include <cstdint>
#include <vector>

namespace bluedart::core {

SurfaceGraph build_graph(const TriangleMesh& mesh) {
  // The mesh's unique edges (MeshTopology), each in both rows with its length.
  const MeshTopology topology = build_topology(mesh);
  return detail::graph_from_edges(mesh.positions.size(), [&](const auto& emit) {
    for (const auto& [a, b] : topology.edges) {
      emit(a, b, static_cast<float>((mesh.positions[a] - mesh.positions[b]).norm()));
    }
  });
}

SurfaceGraph build_unfolded_graph(const TriangleMesh& mesh) {
  SurfaceGraph graph;
  graph.offsets.resize(mesh.positions.size() + 1);
  graph.offsets[0] = 0;
  graph.neighbors.reserve(6 * mesh.faces.size() + 16);
  graph.lengths.reserve(6 * mesh.faces.size() + 16);
  detail::build_graph_rows(
      mesh, /*unfolded=*/true, [&](std::uint32_t v, std::span<const detail::RowEdge> row) {
        for (const detail::RowEdge& edge : row) {
          graph.neighbors.push_back(edge.to);
          graph.lengths.push_back(edge.length);
        }
        graph.offsets[v + 1] = static_cast<std::uint32_t>(graph.neighbors.size());
      });
  return graph;
}

}  // namespace bluedart::core
