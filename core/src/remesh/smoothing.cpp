#include "remesh/smoothing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"
#include "bluedart/core/domain/surface_location.h"
#include "features/feature_transfer.h"

namespace bluedart::core::detail {

namespace {

// Fraction of the way to the ring's centroid that one iteration moves.
constexpr double kStep = 0.5;

Eigen::Vector3f barycentric_of(const TriangleMesh& mesh, FaceIndex f, const Eigen::Vector3d& q) {
  const auto& face = mesh.faces[f];
  const Eigen::Vector3d& a = mesh.positions[face[0]];
  const Eigen::Vector3d& b = mesh.positions[face[1]];
  const Eigen::Vector3d& c = mesh.positions[face[2]];
  const Eigen::Vector3d normal = (b - a).cross(c - a);
  const double area = normal.squaredNorm();
  if (!(area > 0)) return {1.0f, 0.0f, 0.0f};
  Eigen::Vector3d w{(b - q).cross(c - q).dot(normal) / area,
                    (c - q).cross(a - q).dot(normal) / area, 0.0};
  w = w.cwiseMax(0.0);
  w[2] = std::max(0.0, 1.0 - w[0] - w[1]);
  w /= w.sum();
  return w.cast<float>();
}

// The input vertices joined to each vertex by a crease or boundary edge.
std::vector<std::vector<VertexIndex>> feature_neighbours(const ProjectionTarget& target) {
  std::vector<int> faces_per_edge(target.topology.edges.size(), 0);
  for (const EdgeIndex e : target.topology.face_edge) ++faces_per_edge[e];
  std::vector<std::vector<VertexIndex>> out(target.input.positions.size());
  for (std::size_t e = 0; e < target.topology.edges.size(); ++e) {
    const bool crease = !target.edge_is_crease.empty() && target.edge_is_crease[e];
    if (!crease && faces_per_edge[e] != 1) continue;
    out[target.topology.edges[e][0]].push_back(target.topology.edges[e][1]);
    out[target.topology.edges[e][1]].push_back(target.topology.edges[e][0]);
  }
  return out;
}

}  // namespace

SurfaceMover::SurfaceMover(const ProjectionTarget& target,
                           const std::vector<std::array<VertexIndex, 2>>& feature_edges,
                           std::size_t vertex_count)
    : target_(target),
      feature_ring_(vertex_count),
      crease_next_(feature_neighbours(target)),
      grid_(target.input, [&] {
        double mean_edge = 0;
        for (const auto& f : target.input.faces)
          mean_edge += (target.input.positions[f[0]] - target.input.positions[f[1]]).norm();
        mean_edge /= std::max<std::size_t>(1, target.input.faces.size());
        return std::max(mean_edge, 1e-300);
      }()) {
  for (const auto& [a, b] : feature_edges) {
    feature_ring_[a].push_back(b);
    feature_ring_[b].push_back(a);
  }
}

bool SurfaceMover::movable(const PointSet& points, const std::vector<char>& on_feature,
                           VertexIndex v) const {
  if (points.classes[v] == VertexClass::kCorner) return false;
  return !on_feature[v] || feature_ring_[v].size() == 2;
}

bool SurfaceMover::propose(const PointSet& points, const std::vector<char>& on_feature,
                           VertexIndex v, const Eigen::Vector3d& move, Eigen::Vector3d& to,
                           SurfaceLocation& location) const {
  if (!movable(points, on_feature, v)) return false;
  const TriangleMesh& input = target_.input;
  const Eigen::Vector3d& p = points.positions[v];
  if (on_feature[v]) {
    // Along the crease: walk the input's feature edges from the vertex's own.
    const Eigen::Vector3d chord =
        points.positions[feature_ring_[v][1]] - points.positions[feature_ring_[v][0]];
    if (!(chord.norm() > 0)) return false;
    const Eigen::Vector3d direction = chord.normalized();
    double remaining = move.dot(direction);
    const Eigen::Vector3d heading = remaining >= 0 ? direction : Eigen::Vector3d(-direction);
    remaining = std::abs(remaining);
    const FaceIndex face = target_.checked_face_of_input[points.source_faces[v]];
    const Eigen::Vector3f& bary = points.barycentrics[v];
    const auto& corners = input.faces[face];
    // The current spot: input vertex `from`, or a point of edge from -> ahead.
    VertexIndex from = corners[0];
    VertexIndex ahead = corners[0];
    double t = 0;
    const int support = (bary[0] != 0.0f) + (bary[1] != 0.0f) + (bary[2] != 0.0f);
    if (support == 2) {
      const int off = bary[0] == 0.0f ? 0 : bary[1] == 0.0f ? 1 : 2;
      from = corners[(off + 1) % 3];
      ahead = corners[(off + 2) % 3];
      t = bary[(off + 2) % 3];
      const Eigen::Vector3d along = input.positions[ahead] - input.positions[from];
      if (along.dot(heading) < 0) {
        std::swap(from, ahead);
        t = 1 - t;
      }
    } else if (support == 1) {
      from = corners[bary[0] != 0.0f ? 0 : bary[1] != 0.0f ? 1 : 2];
      ahead = from;
    } else {
      return false;  // not on an input edge: leave it
    }
    for (int step = 0; step < 64 && remaining > 0; ++step) {
      if (ahead == from || t >= 1) {
        if (ahead != from) from = ahead;
        // Next feature edge out of `from`, the best aligned with the heading.
        VertexIndex best = from;
        double best_alignment = 0.5;
        for (const VertexIndex w : crease_next_[from]) {
          const Eigen::Vector3d out = (input.positions[w] - input.positions[from]).normalized();
          if (out.dot(heading) > best_alignment) {
            best_alignment = out.dot(heading);
            best = w;
          }
        }
        if (best == from) break;
        ahead = best;
        t = 0;
      }
      const double length = (input.positions[ahead] - input.positions[from]).norm();
      if (!(length > 0)) break;
      const double room = (1 - t) * length;
      if (remaining >= room) {
        remaining -= room;
        t = 1;
      } else {
        t += remaining / length;
        remaining = 0;
      }
    }
    if (ahead == from) {
      to = input.positions[from];
    } else {
      to = input.positions[from] + t * (input.positions[ahead] - input.positions[from]);
    }
    const VertexIndex end_a = t >= 1 ? ahead : from;
    const std::vector<FaceIndex> faces =
        ahead == from || t >= 1 || t <= 0
            ? std::vector<FaceIndex>(target_.topology.faces_of(end_a).begin(),
                                     target_.topology.faces_of(end_a).end())
            : target_.topology.faces_of_edge(input, from, ahead);
    if (faces.empty()) return false;
    location.face = faces.front();
    location.barycentric = Eigen::Vector3f::Zero();
    const auto& c = input.faces[location.face];
    for (int k = 0; k < 3; ++k) {
      if (ahead == from || t >= 1 || t <= 0) {
        if (c[k] == end_a) location.barycentric[k] = 1.0f;
      } else {
        if (c[k] == from) location.barycentric[k] = static_cast<float>(1 - t);
        if (c[k] == ahead) location.barycentric[k] = static_cast<float>(t);
      }
    }
  } else {
    const Eigen::Vector3d& normal = points.normals[v];
    const Eigen::Vector3d tangent = move - move.dot(normal) * normal;
    const Eigen::Vector3d goal = p + tangent;
    const double radius = tangent.norm() + 1e-9;
    FaceIndex best = 0;
    double best_distance = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_point = goal;
    grid_.query(goal, radius, [&](FaceIndex f) {
      if (!(face_normal(input, f).dot(normal) > 0.5)) return;
      const Eigen::Vector3d q = closest_point_on_face(input, f, goal);
      const double d = (q - goal).norm();
      if (d < best_distance || (d == best_distance && f < best)) {
        best_distance = d;
        best = f;
        best_point = q;
      }
    });
    if (!(best_distance <= radius)) return false;
    to = best_point;
    location.face = best;
    location.barycentric = barycentric_of(input, best, best_point);
  }
  return (to - p).norm() > 0;
}

double SurfaceMover::distance_to_input(const Eigen::Vector3d& q, double within) const {
  double best = within;
  grid_.query(q, within, [&](FaceIndex f) {
    best = std::min(best, (closest_point_on_face(target_.input, f, q) - q).norm());
  });
  return best;
}

void SurfaceMover::apply(VertexIndex v, const Eigen::Vector3d& to, const SurfaceLocation& location,
                         PointSet& points) const {
  points.positions[v] = to;
  points.normals[v] = normal_at(target_.input, target_.topology, location);
  points.source_faces[v] = target_.input_face[location.face];
  points.barycentrics[v] = location.barycentric;
}

std::size_t smooth_tangentially(const ProjectionTarget& target,
                                const std::vector<Triangle>& triangles,
                                const std::vector<std::array<VertexIndex, 2>>& feature_edges,
                                const std::vector<char>& on_feature, int iterations,
                                PointSet& points) {
  const std::size_t vertex_count = points.size();
  if (iterations <= 0 || triangles.empty()) return 0;
  const VertexFans fans = triangles_around(triangles, vertex_count);
  const std::vector<std::uint32_t>& offsets = fans.offsets;
  const std::vector<std::uint32_t>& around = fans.around;
  const SurfaceMover mover(target, feature_edges, vertex_count);

  auto normal_of = [&](const Triangle& t, VertexIndex moved, const Eigen::Vector3d& at) {
    auto p = [&](VertexIndex v) -> const Eigen::Vector3d& {
      return v == moved ? at : points.positions[v];
    };
    return Eigen::Vector3d((p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])));
  };
  auto folds = [&](VertexIndex v, const Eigen::Vector3d& to) {
    for (std::uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) {
      const Triangle& t = triangles[around[k]];
      if (!(normal_of(t, v, to).dot(normal_of(t, v, points.positions[v])) > 0)) return true;
    }
    return false;
  };

  std::size_t moves = 0;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    for (VertexIndex v = 0; v < vertex_count; ++v) {
      if (offsets[v] == offsets[v + 1] || !mover.movable(points, on_feature, v)) continue;
      const Eigen::Vector3d& p = points.positions[v];
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      double total = 0;
      for (std::uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) {
        const Triangle& t = triangles[around[k]];
        const Eigen::Vector3d& a = points.positions[t[0]];
        const Eigen::Vector3d& b = points.positions[t[1]];
        const Eigen::Vector3d& c = points.positions[t[2]];
        const double area = 0.5 * (b - a).cross(c - a).norm();
        centroid += area * (a + b + c) / 3.0;
        total += area;
      }
      if (!(total > 0)) continue;
      const Eigen::Vector3d move = kStep * (centroid / total - p);
      SurfaceLocation location;
      Eigen::Vector3d to;
      if (!mover.propose(points, on_feature, v, move, to, location) || folds(v, to)) continue;
      mover.apply(v, to, location, points);
      ++moves;
    }
  }
  return moves;
}

}  // namespace bluedart::core::detail
