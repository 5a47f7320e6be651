#pragma once
// Tangential smoothing of the remeshed surface that keeps vertices on the input, crease and
// boundary vertices on their creases and boundaries, and corners where they are. Private to
// core/src.
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "analysis/closest_point_grid.h"
#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/point_set.h"
#include "remesh/dual.h"

namespace bluedart::core::detail {

/// The input as the smoothing projects onto it: the checked mesh, its topology and creases
/// (per topology edge, may be empty), and the face maps between it and the caller's mesh.
struct ProjectionTarget {
  const TriangleMesh& input;
  const MeshTopology& topology;
  const std::vector<std::uint8_t>& edge_is_crease;
  const std::vector<FaceIndex>& input_face;             // checked face -> caller's face
  const std::vector<FaceIndex>& checked_face_of_input;  // caller's face -> checked face
};

/// Moves single vertices of the remesh over the input: a smooth vertex tangentially (the
/// normal component of the move removed), projected onto the nearest input face whose normal
/// agrees with the vertex's; a vertex on exactly two `feature_edges` along the input's crease
/// or boundary edges, towards the chord direction between its two feature neighbours (walking
/// over input vertices). Corners and other feature vertices do not move.
class SurfaceMover {
 public:
  SurfaceMover(const ProjectionTarget& target,
               const std::vector<std::array<VertexIndex, 2>>& feature_edges,
               std::size_t vertex_count);
  /// Whether vertex v may move at all (`on_feature[v]`: it lies on a crease or boundary).
  bool movable(const PointSet& points, const std::vector<char>& on_feature, VertexIndex v) const;
  /// Where v lands when moved by `move` (mesh units): `to` on the input and its `location`
  /// (checked numbering). False when v may not move, no input face is near, or it stays put.
  bool propose(const PointSet& points, const std::vector<char>& on_feature, VertexIndex v,
               const Eigen::Vector3d& move, Eigen::Vector3d& to, SurfaceLocation& location) const;
  /// Distance from q to the input, or `within` when no input face lies closer than that.
  double distance_to_input(const Eigen::Vector3d& q, double within) const;
  /// Moves v there: position, normal and sample record (caller's numbering) follow.
  void apply(VertexIndex v, const Eigen::Vector3d& to, const SurfaceLocation& location,
             PointSet& points) const;
  /// The feature-edge neighbours of v, as the moves read them; set when an edge collapse or
  /// split changes the feature edges at v.
  const std::vector<VertexIndex>& feature_ring(VertexIndex v) const { return feature_ring_[v]; }
  void set_feature_ring(VertexIndex v, std::vector<VertexIndex> ring) {
    feature_ring_[v] = std::move(ring);
  }

 private:
  const ProjectionTarget& target_;
  std::vector<std::vector<VertexIndex>> feature_ring_;  // feature-edge neighbours per vertex
  std::vector<std::vector<VertexIndex>> crease_next_;   // input feature neighbours per input vertex
  FaceGrid grid_;
};

/// `iterations` Gauss-Seidel sweeps in vertex order: each vertex moves towards the
/// area-weighted centroid of its ring, the move made tangent to its normal and projected onto
/// the input (the nearest input face whose normal agrees with the vertex's). A vertex on
/// exactly two `feature_edges` moves along the input's crease or boundary edges only, towards
/// the chord direction between its two feature neighbours (walking over input vertices); other
/// feature vertices and corners stay. A move that would turn one of the vertex's triangles
/// over is not made. Positions, normals and sample records (caller's numbering) follow.
/// `on_feature[v]`: vertex v lies on a crease or boundary. Returns the moves made.
std::size_t smooth_tangentially(const ProjectionTarget& target,
                                const std::vector<Triangle>& triangles,
                                const std::vector<std::array<VertexIndex, 2>>& feature_edges,
                                const std::vector<char>& on_feature, int iterations,
                                PointSet& points);

}  // namespace bluedart::core::detail
