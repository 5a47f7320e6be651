#pragma once
// Tangential smoothing of the remeshed surface that keeps vertices on the input, crease and
// boundary vertices on their creases and boundaries, and corners where they are. Private to
// core/src.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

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
