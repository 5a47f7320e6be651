#include "bluedart/core/mesh/topology.h"

#include <algorithm>
#include <utility>

namespace bluedart::core {

std::vector<FaceIndex> MeshTopology::faces_of_edge(const TriangleMesh& mesh, VertexIndex a,
                                                   VertexIndex b) const {
  std::vector<FaceIndex> faces;
  for (const FaceIndex f : faces_of(a)) {
    const auto& face = mesh.faces[f];
    if (face[0] == b || face[1] == b || face[2] == b) faces.push_back(f);
  }
  return faces;
}

VertexFaceTable build_vertex_faces(const TriangleMesh& mesh) {
  // A counting sort of the face corners by vertex.
  const std::size_t vertex_count = mesh.positions.size();
  VertexFaceTable table;
  table.offsets.assign(vertex_count + 1, 0);
  for (const auto& face : mesh.faces) {
    for (const VertexIndex v : face) ++table.offsets[v + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) table.offsets[v + 1] += table.offsets[v];
  table.faces.resize(table.offsets.back());
  std::vector<std::uint32_t> fill(table.offsets.begin(), table.offsets.end() - 1);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (const VertexIndex v : mesh.faces[f]) table.faces[fill[v]++] = static_cast<FaceIndex>(f);
  }
  return table;
}

MeshTopology build_topology(const TriangleMesh& mesh) {
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t face_count = mesh.faces.size();
  MeshTopology topology;
  topology.vertex_faces = build_vertex_faces(mesh);

  // Edges: face sides grouped by their smaller vertex (a counting sort), sorted by the larger
  // one within each group (a handful of entries), equal neighbours merged.
  std::vector<std::uint32_t> group(vertex_count + 1, 0);
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) ++group[std::min(face[k], face[(k + 1) % 3]) + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) group[v + 1] += group[v];
  std::vector<std::pair<VertexIndex, std::uint32_t>> sides(group.back());  // (larger, slot)
  {
    std::vector<std::uint32_t> fill(group.begin(), group.end() - 1);
    for (std::uint32_t f = 0; f < face_count; ++f) {
      for (std::uint32_t k = 0; k < 3; ++k) {
        const VertexIndex a = mesh.faces[f][k];
        const VertexIndex b = mesh.faces[f][(k + 1) % 3];
        sides[fill[std::min(a, b)]++] = {std::max(a, b), f * 3 + k};
      }
    }
  }
  topology.face_edge.resize(face_count * 3);
  topology.edges.reserve(sides.size() / 2 + 16);
  for (VertexIndex a = 0; a < vertex_count; ++a) {
    const auto first = sides.begin() + group[a];
    const auto last = sides.begin() + group[a + 1];
    std::sort(first, last);
    for (auto it = first; it != last; ++it) {
      if (it == first || it->first != (it - 1)->first) topology.edges.push_back({a, it->first});
      topology.face_edge[it->second] = static_cast<EdgeIndex>(topology.edges.size() - 1);
    }
  }
  return topology;
}

}  // namespace bluedart::core
