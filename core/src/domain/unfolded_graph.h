#pragma once
// The graph of a triangle mesh with "unfolded" edges: besides its mesh edges, each vertex v
// is linked to the vertex d across the opposite side bc of each of its faces (v, b, c), when bc
// is a manifold interior edge and the segment v-d, with the two faces unfolded into one plane,
// crosses bc. Such an edge is the length of a real path on the surface (the straight line over
// both faces), so Dijkstra stays an upper bound of the geodesic, but the graph gains the
// directions between the mesh edges: on a regular grid the largest overestimate of the
// geodesic drops from about 40% (along the missing diagonal) to a few percent. Used by the
// sampler's M_sub graph and the spectral analysis. Private to core/src.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core::detail {

/// Length of the edge c-d across the interior edge ab of the faces (a, b, c) and (b, a, d),
/// unfolded into one plane, or a negative value when that segment does not cross ab (then the
/// straight line leaves the two faces) or the configuration is degenerate. Its length is that
/// of a real path on the surface (the straight line over both faces), so Dijkstra stays an
/// upper bound of the geodesic, but the graph gains the directions between the mesh edges and
/// its distances come much closer to the geodesic. Callers pass a < b and c < d, so that both
/// directions of an edge get the same bits.
inline float unfolded_length(const TriangleMesh& mesh, std::uint32_t a, std::uint32_t b,
                             std::uint32_t c, std::uint32_t d) {
  const Eigen::Vector3d along = mesh.positions[b] - mesh.positions[a];
  const double length = along.norm();
  if (c == d || !(length > 0)) return -1.0f;
  const Eigen::Vector3d u = along / length;
  const Eigen::Vector3d to_c = mesh.positions[c] - mesh.positions[a];
  const Eigen::Vector3d to_d = mesh.positions[d] - mesh.positions[a];
  const double xc = to_c.dot(u);
  const double xd = to_d.dot(u);
  const double hc = (to_c - xc * u).norm();
  const double hd = (to_d - xd * u).norm();
  if (!(hc + hd > 0)) return -1.0f;
  const double x = xc + hc / (hc + hd) * (xd - xc);  // where c-d' crosses line ab
  const double margin = 1e-9 * length;
  if (!(x > margin && x < length - margin)) return -1.0f;
  return static_cast<float>(std::hypot(xc - xd, hc + hd));
}

struct RowEdge {
  std::uint32_t to;
  float length;
};

/// Builds the graph row by row, in vertex order, from each vertex's faces (no intermediate
/// edge lists): calls emit_row(v, edges of v) once per vertex. Mesh edges come first in a row,
/// each neighbour once; then, with `unfolded`, the unfolded edges. Both directions of an edge
/// carry the same length bits. Faces must not repeat a vertex (check_mesh drops those).
template <class EmitRow>
void build_graph_rows(const TriangleMesh& mesh, bool unfolded, EmitRow&& emit_row) {
  const std::size_t vertex_count = mesh.positions.size();
  const VertexFaceTable star = build_vertex_faces(mesh);
  const auto has = [&](FaceIndex f, std::uint32_t v) {
    const auto& face = mesh.faces[f];
    return face[0] == v || face[1] == v || face[2] == v;
  };
  std::vector<RowEdge> row;
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    row.clear();
    for (const FaceIndex f : star.faces_of(v)) {
      for (VertexIndex w : mesh.faces[f]) {
        if (w == v) continue;
        bool seen = false;
        for (const RowEdge& edge : row) seen = seen || edge.to == w;
        if (!seen) {
          row.push_back({w, static_cast<float>((mesh.positions[v] - mesh.positions[w]).norm())});
        }
      }
    }
    if (unfolded) {
      for (const FaceIndex f : star.faces_of(v)) {
        const auto& face = mesh.faces[f];
        const int at = face[0] == v ? 0 : face[1] == v ? 1 : 2;
        const std::uint32_t b = face[(at + 1) % 3];
        const std::uint32_t c = face[(at + 2) % 3];
        // The faces on side bc other than f: exactly one for a manifold interior edge.
        FaceIndex other = 0;
        int others = 0;
        for (const FaceIndex g : star.faces_of(b)) {
          if (g != f && has(g, c)) {
            other = g;
            ++others;
          }
        }
        if (others != 1) continue;
        const auto& across = mesh.faces[other];
        const std::uint32_t d = across[0] != b && across[0] != c   ? across[0]
                                : across[1] != b && across[1] != c ? across[1]
                                                                   : across[2];
        const float length =
            unfolded_length(mesh, std::min(b, c), std::max(b, c), std::min(v, d), std::max(v, d));
        if (length >= 0) row.push_back({d, length});
      }
    }
    emit_row(v, std::span<const RowEdge>(row));
  }
}

}  // namespace bluedart::core::detail
