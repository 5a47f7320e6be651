#pragma once
/// \file Vertex classification by normal tensor voting (paper section 3.2.1): corners, sharp
/// features and smooth regions, with the normalised eigenvalues used by the radius (eq. 4).

#include <vector>

#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core {

/// Thresholds on the normalised eigenvalues (l1 + l2 + l3 = 1, l1 >= l2 >= l3 >= 0) of the
/// normal tensor T = sum_f w_f n_f n_f^T / sum_f w_f over the faces around a vertex, weighted
/// by the face's angle at the vertex (so the result does not depend on how the faces around
/// a vertex are cut). Two equal sides meeting at dihedral angle theta give
/// l2 = (1 - |cos theta|) / 2, l3 = 0; a cube corner gives l1 = l2 = l3 = 1/3.
struct ClassificationOptions {
  /// A vertex is sharp when l2 >= sharp_threshold (and not a corner). The default 0.1 is a
  /// crease of about 37 degrees (how it was chosen: docs/classification.md). Range (0, 0.5].
  double sharp_threshold = 0.1;
  /// A vertex is a corner when l3 >= corner_threshold. A cube corner has l3 = 1/3; a smooth
  /// vertex whose normals spread over a cone of half-angle t has l3 = sin^2(t) / 2. The default
  /// 0.08 is t = 24 degrees (docs/classification.md). Range (0, 1/3].
  double corner_threshold = 0.08;
};

/// Per-vertex features of a mesh: class and the normalised eigenvalues l2 (maximum
/// curvature) and l3 (minimum curvature).
struct VertexFeatures {
  std::vector<VertexClass> classes;
  std::vector<float> lambda2;
  std::vector<float> lambda3;
};

/// Classifies every vertex of `mesh` from the faces of its one-ring (corner when
/// l3 >= corner_threshold, else sharp when l2 >= sharp_threshold, else smooth).
/// Isolated vertices are smooth with zero curvature. \pre `mesh` passed check_mesh;
/// `topology` is build_topology(mesh).
VertexFeatures classify_vertices(const TriangleMesh& mesh, const MeshTopology& topology,
                                 const ClassificationOptions& options);
/// As above, with the topology built here.
VertexFeatures classify_vertices(const TriangleMesh& mesh, const ClassificationOptions& options);

/// Normalised eigenvalues (descending, sum 1) of the equally weighted tensor of the given
/// faces' normals; all zeros when no face has an area. Used for the input edges that M_sub
/// vertices lie on (the dihedral-angle test of a crease).
Eigen::Vector3d normal_tensor_eigenvalues(const TriangleMesh& mesh,
                                          const std::vector<FaceIndex>& faces);

}  // namespace bluedart::core
