#pragma once
/// \file A triangle mesh whose vertices carry the fields of a point set (normal, class, radius,
/// sample record, UV, colour, material): what the remesh stage returns and the mesh writers
/// take.

#include <array>
#include <vector>

#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core {

/// `vertices.positions` are the mesh's vertices; every other field of `vertices` is empty or
/// one value per vertex (PointSet's rule). Faces are counter-clockwise seen from outside
/// (the input's winding), indices into `vertices`.
struct AttributedMesh {
  PointSet vertices;
  std::vector<std::array<VertexIndex, 3>> faces;
  /// Optional: the undirected edges (a < b) that lie on the input's creases, corners or
  /// boundaries, as the remesh stage kept them; writers ignore it.
  std::vector<std::array<VertexIndex, 2>> feature_edges;

  /// The triangles alone (positions and faces).
  TriangleMesh triangles() const { return TriangleMesh{vertices.positions, faces}; }
};

}  // namespace bluedart::core
