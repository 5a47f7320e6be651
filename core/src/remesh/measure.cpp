#include "remesh/measure.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"
#include "bluedart/core/mesh/topology.h"
#include "common/disjoint_sets.h"
#include "common/parallel.h"

namespace bluedart::core::detail {

namespace {

double mean_edge_length(const TriangleMesh& mesh) {
  double total = 0;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k)
      total += (mesh.positions[f[k]] - mesh.positions[f[(k + 1) % 3]]).norm();
  }
  return mesh.faces.empty() ? 1.0 : total / (3.0 * static_cast<double>(mesh.faces.size()));
}

}  // namespace

TopologyMeasure measure_topology(const TriangleMesh& mesh) {
  TopologyMeasure out;
  const std::size_t vertex_count = mesh.positions.size();
  bool repeats = false;
  for (const auto& f : mesh.faces)
    repeats = repeats || f[0] == f[1] || f[1] == f[2] || f[0] == f[2];
  DisjointSets components(vertex_count);
  for (const auto& f : mesh.faces) {
    components.unite(f[0], f[1]);
    components.unite(f[1], f[2]);
  }
  for (std::uint32_t v = 0; v < vertex_count; ++v) out.components += components.find(v) == v;
  if (repeats) return out;  // not a valid triangle mesh: nothing more is measured

  const MeshTopology topology = build_topology(mesh);
  const std::size_t edge_count = topology.edges.size();
  out.euler = static_cast<long long>(vertex_count) - static_cast<long long>(edge_count) +
              static_cast<long long>(mesh.faces.size());
  // Per edge: number of faces and the sum of winding signs (+1 along a < b, -1 against).
  std::vector<int> faces_per_edge(edge_count, 0);
  std::vector<int> winding(edge_count, 0);
  for (std::size_t slot = 0; slot < 3 * mesh.faces.size(); ++slot) {
    const EdgeIndex e = topology.face_edge[slot];
    const auto& f = mesh.faces[slot / 3];
    ++faces_per_edge[e];
    winding[e] += f[slot % 3] < f[(slot + 1) % 3] ? 1 : -1;
  }
  bool manifold = true;
  DisjointSets loops(vertex_count);
  std::vector<char> on_boundary(vertex_count, 0);
  for (std::size_t e = 0; e < edge_count; ++e) {
    if (faces_per_edge[e] > 2 || (faces_per_edge[e] == 2 && winding[e] != 0)) manifold = false;
    if (faces_per_edge[e] == 1) {
      loops.unite(topology.edges[e][0], topology.edges[e][1]);
      on_boundary[topology.edges[e][0]] = on_boundary[topology.edges[e][1]] = 1;
    }
  }
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    out.boundary_loops += on_boundary[v] && loops.find(v) == v;
  }
  // One fan per vertex: the faces around v joined across their edges at v.
  for (std::uint32_t v = 0; v < vertex_count && manifold; ++v) {
    const auto faces = topology.faces_of(v);
    if (faces.size() < 2) continue;
    std::vector<std::uint32_t> group(faces.size());
    std::iota(group.begin(), group.end(), 0u);
    auto find = [&](std::uint32_t x) {
      while (group[x] != x) x = group[x] = group[group[x]];
      return x;
    };
    for (std::size_t i = 0; i < faces.size(); ++i) {
      for (std::size_t j = i + 1; j < faces.size(); ++j) {
        int shared = 0;
        for (const VertexIndex a : mesh.faces[faces[i]])
          for (const VertexIndex b : mesh.faces[faces[j]]) shared += a == b;
        if (shared >= 2) group[std::max(find(i), find(j))] = std::min(find(i), find(j));
      }
    }
    std::size_t fans = 0;
    for (std::uint32_t i = 0; i < faces.size(); ++i) fans += find(i) == i;
    if (fans > 1) manifold = false;
  }
  out.manifold = manifold;
  return out;
}

double corner_angle_degrees(const TriangleMesh& mesh, FaceIndex f, int k) {
  const auto& face = mesh.faces[f];
  const Eigen::Vector3d& at = mesh.positions[face[k]];
  const Eigen::Vector3d u = mesh.positions[face[(k + 1) % 3]] - at;
  const Eigen::Vector3d v = mesh.positions[face[(k + 2) % 3]] - at;
  return std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / std::numbers::pi;
}

AngleMeasure measure_angles(const TriangleMesh& mesh) {
  AngleMeasure out;
  out.min_degrees = mesh.faces.empty() ? 0.0 : 180.0;
  for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const double angle = corner_angle_degrees(mesh, f, k);
      ++out.histogram[std::clamp(static_cast<int>(angle / 10.0), 0, 17)];
      out.min_degrees = std::min(out.min_degrees, angle);
      out.max_degrees = std::max(out.max_degrees, angle);
      out.below_30 += angle < 30.0;
    }
  }
  return out;
}

double one_sided_hausdorff(const TriangleMesh& from, const TriangleMesh& to, double spacing,
                           unsigned threads) {
  if (from.faces.empty() || to.faces.empty()) return 0.0;
  const double cell = mean_edge_length(to);
  const FaceGrid grid(to, cell);
  // Small boxes first (most points lie far closer to `to` than an edge), doubled until the
  // nearest face found lies within the box.
  auto distance_to = [&](const Eigen::Vector3d& p) {
    double radius = 0.125 * cell;
    for (;;) {
      double best = std::numeric_limits<double>::infinity();
      grid.query(p, radius, [&](FaceIndex f) {
        best = std::min(best, (closest_point_on_face(to, f, p) - p).norm());
      });
      if (best <= radius || radius > 1e30) return best;
      radius *= 2;
    }
  };
  // One partial maximum per chunk of faces (a maximum does not depend on the order anyway).
  constexpr std::size_t kChunk = 256;
  std::vector<double> worst(chunk_count(from.faces.size(), kChunk), 0.0);
  for_each_chunk(
      from.faces.size(), kChunk, threads,
      [&](std::size_t chunk, std::size_t begin, std::size_t end) {
        for (std::size_t f = begin; f < end; ++f) {
          const auto& face = from.faces[f];
          const Eigen::Vector3d& a = from.positions[face[0]];
          const Eigen::Vector3d& b = from.positions[face[1]];
          const Eigen::Vector3d& c = from.positions[face[2]];
          const double longest = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
          const int steps = std::clamp(static_cast<int>(std::ceil(longest / spacing)), 1, 256);
          for (int i = 0; i <= steps; ++i) {
            for (int j = 0; i + j <= steps; ++j) {
              const double u = double(i) / steps;
              const double v = double(j) / steps;
              worst[chunk] = std::max(worst[chunk], distance_to(a + u * (b - a) + v * (c - a)));
            }
          }
        }
      });
  return worst.empty() ? 0.0 : *std::max_element(worst.begin(), worst.end());
}

}  // namespace bluedart::core::detail
