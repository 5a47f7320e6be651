#include "remesh/feature_snap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "bluedart/core/domain/surface_location.h"
#include "features/feature_transfer.h"
#include "remesh/taken_points.h"

namespace bluedart::core::detail {

namespace {

// A piece of a feature edge, no longer than the grid's cell: [t0, t1] along edge a -> b.
struct Piece {
  VertexIndex a;
  VertexIndex b;
  double t0;
  double t1;
  bool is_crease;
};

// A sample is moved only where it stays this fraction of the disk spacing R(x) + R(s) away
// from the samples already on features (closer, the short feature edge would make slivers).
constexpr double kMinSpacing = 0.8;
// Closer than this many radii to a feature, a sample moves onto it unless that brings it within
// kMinSpacingAlmostOn (R(x) + R(s)) of a sample s there (two samples on both sides of a slit
// must not land on one point).
constexpr double kAlwaysSnap = 0.3;
constexpr double kMinSpacingAlmostOn = 0.3;

}  // namespace

std::size_t snap_to_features(const TriangleMesh& input, const MeshTopology& topology,
                             const std::vector<std::uint8_t>& edge_is_crease,
                             const std::vector<FaceIndex>& input_face,
                             double crease_distance_over_radius,
                             double boundary_distance_over_radius, PointSet& points) {
  const double max_distance_over_radius =
      std::max(crease_distance_over_radius, boundary_distance_over_radius);
  if (points.empty() || !(max_distance_over_radius > 0)) return 0;
  std::vector<int> faces_per_edge(topology.edges.size(), 0);
  for (const EdgeIndex e : topology.face_edge) ++faces_per_edge[e];

  float max_radius = 0;
  for (const float r : points.radii) max_radius = std::max(max_radius, r);
  const double cell = std::max(1e-12, max_distance_over_radius * max_radius);

  // Feature edges cut into pieces of at most one cell, bucketed by their midpoint's cell.
  std::vector<std::pair<std::array<long long, 3>, Piece>> grid;
  auto cell_of = [&](const Eigen::Vector3d& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(p.x() / cell)),
                                    static_cast<long long>(std::floor(p.y() / cell)),
                                    static_cast<long long>(std::floor(p.z() / cell))};
  };
  for (std::size_t e = 0; e < topology.edges.size(); ++e) {
    const bool crease = !edge_is_crease.empty() && edge_is_crease[e];
    if (!crease && faces_per_edge[e] != 1) continue;
    const auto [a, b] = topology.edges[e];
    const double length = (input.positions[b] - input.positions[a]).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / cell)));
    for (int i = 0; i < pieces; ++i) {
      const Piece piece{a, b, double(i) / pieces, double(i + 1) / pieces, crease};
      const Eigen::Vector3d middle =
          input.positions[a] +
          0.5 * (piece.t0 + piece.t1) * (input.positions[b] - input.positions[a]);
      grid.push_back({cell_of(middle), piece});
    }
  }
  if (grid.empty()) return 0;
  std::sort(grid.begin(), grid.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first < y.first
                              : std::tie(x.second.a, x.second.b, x.second.t0) <
                                    std::tie(y.second.a, y.second.b, y.second.t0);
  });

  // The nearest point of a feature piece within `limit` of p (pieces span one cell, their
  // midpoints are within half a cell of them: two cells around cover the limit).
  struct Nearest {
    double distance;
    const Piece* piece = nullptr;
    double t = 0;
  };
  auto nearest = [&](const Eigen::Vector3d& p, double limit) {
    Nearest out{limit};
    const auto centre = cell_of(p);
    for (long long x = centre[0] - 2; x <= centre[0] + 2; ++x)
      for (long long y = centre[1] - 2; y <= centre[1] + 2; ++y)
        for (long long z = centre[2] - 2; z <= centre[2] + 2; ++z) {
          const std::array<long long, 3> key{x, y, z};
          auto it = std::lower_bound(
              grid.begin(), grid.end(), key,
              [](const auto& entry, const std::array<long long, 3>& k) { return entry.first < k; });
          for (; it != grid.end() && it->first == key; ++it) {
            const Piece& piece = it->second;
            const Eigen::Vector3d& a = input.positions[piece.a];
            const Eigen::Vector3d ab = input.positions[piece.b] - a;
            const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300),
                                        piece.t0, piece.t1);
            const double d = (a + t * ab - p).norm();
            if (d < out.distance) out = {d, &piece, t};
          }
        }
    return out;
  };

  // Samples on features (and those moved there), bucketed, for the spacing test.
  TakenPoints on_features(2.0 * max_radius);
  std::vector<Nearest> found(points.size(), Nearest{0});
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    const double limit = max_distance_over_radius * points.radii[i];
    found[i] = nearest(points.positions[i], limit);
    if (points.classes[i] != VertexClass::kSmooth ||
        (found[i].piece != nullptr && found[i].distance <= 1e-9 * cell)) {
      on_features.add(points.positions[i], points.radii[i]);
    }
  }

  std::size_t moved = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points.classes[i] != VertexClass::kSmooth) continue;
    const Piece* best_piece = found[i].piece;
    const double best_t = found[i].t;
    if (best_piece == nullptr || found[i].distance <= 1e-9 * cell) continue;  // none, or on it
    const double factor =
        best_piece->is_crease ? crease_distance_over_radius : boundary_distance_over_radius;
    if (!(found[i].distance < factor * points.radii[i])) continue;
    // The new record: a face of the edge, coordinates exactly zero off the edge.
    const std::vector<FaceIndex> faces =
        topology.faces_of_edge(input, best_piece->a, best_piece->b);
    if (faces.empty()) continue;
    const FaceIndex face = faces.front();
    SurfaceLocation location;
    location.face = face;
    location.barycentric = Eigen::Vector3f::Zero();
    const auto& corners = input.faces[face];
    for (int k = 0; k < 3; ++k) {
      if (corners[k] == best_piece->a) location.barycentric[k] = static_cast<float>(1.0 - best_t);
      if (corners[k] == best_piece->b) location.barycentric[k] = static_cast<float>(best_t);
    }
    const Eigen::Vector3d& a = input.positions[best_piece->a];
    const Eigen::Vector3d target = a + best_t * (input.positions[best_piece->b] - a);
    // One almost on the feature already moves even closer to its neighbours there: left off it,
    // it would make a flat triangle with them.
    const bool almost_on = found[i].distance <= kAlwaysSnap * points.radii[i];
    if (on_features.near(target, points.radii[i], almost_on ? kMinSpacingAlmostOn : kMinSpacing)) {
      continue;
    }
    on_features.add(target, points.radii[i]);
    points.positions[i] = target;
    points.normals[i] = normal_at(input, topology, location);
    points.source_faces[i] = input_face[face];
    points.barycentrics[i] = location.barycentric;
    if (best_piece->is_crease) points.classes[i] = VertexClass::kSharp;
    ++moved;
  }
  return moved;
}

}  // namespace bluedart::core::detail
