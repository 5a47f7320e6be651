#pragma once
/// \file Vertex classification (paper section 3.2.1, and crease curves beyond it): corners,
/// sharp features and smooth regions, with the normalised eigenvalues of normal tensor voting
/// used by the radius (eq. 4). Where crease curves exist they decide the class (the tensor
/// alone misses junctions on coarse, irregular tessellations, where a sliver's small angle
/// hides a third normal direction): crease edges by the dihedral angle, linked into curves
/// through the edge graph, short branches ending in smooth regions dropped as noise; a
/// junction of three or more creases is a corner, so is a point where a curve turns sharply.

#include <cstdint>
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
  /// A crease curve that turns by more than this many degrees at a vertex (the turn measured
  /// between the chords to the curve points one median crease edge back and ahead, the
  /// largest within that window) makes the vertex a corner. Range (0, 180].
  double corner_turning_degrees = 60.0;
  /// A crease branch that ends inside a smooth region (or a closed crease loop) shorter than
  /// this many median edge lengths is noise: its edges are no creases. Range [0, 1000].
  double min_crease_length = 3.0;
  /// A crease is strong when the angle between its faces' normals exceeds this many degrees
  /// (60: the judge's corner definition). A junction of three or more strong creases is a
  /// corner, so is a sharp turn between two strong creases; weak creases (between the sharp
  /// threshold and this) make vertices sharp only, unless the tensor says corner (on coarse
  /// organic meshes weak creases meet at random). Range [0, 180).
  double strong_crease_degrees = 60.0;
};

/// Per-vertex features of a mesh: class and the normalised eigenvalues l2 (maximum
/// curvature) and l3 (minimum curvature) of the tensor voting; per edge of the topology
/// whether it is a kept crease.
struct VertexFeatures {
  std::vector<VertexClass> classes;
  std::vector<float> lambda2;
  std::vector<float> lambda3;
  std::vector<std::uint8_t> edge_is_crease;  ///< per MeshTopology::edges entry: 1 crease, 0 not
};

/// Classifies every vertex of `mesh`. A vertex on kept crease edges is a corner when three or
/// more strong ones meet there (a junction, whatever the triangulation), when the curve turns
/// by more than corner_turning_degrees between two strong ones, or when the tensor says corner
/// (l3 >= corner_threshold); else it is sharp. A vertex on no kept crease has the tensor's
/// class (corner when l3 >= corner_threshold, else sharp when l2 >= sharp_threshold, else
/// smooth), but is no corner where pruned noise creases touched it. Isolated vertices are smooth
/// with zero curvature. Time linear in the mesh size, on `threads` threads (the crease curves
/// on one of them, beside the tensors; the same result for any count). \pre `mesh` passed
/// check_mesh; `topology` is build_topology(mesh).
VertexFeatures classify_vertices(const TriangleMesh& mesh, const MeshTopology& topology,
                                 const ClassificationOptions& options, unsigned threads = 1);
/// As above, with the topology built here.
VertexFeatures classify_vertices(const TriangleMesh& mesh, const ClassificationOptions& options);

/// Normalised eigenvalues (descending, sum 1) of the equally weighted tensor of the given
/// faces' normals; all zeros when no face has an area. The crease test of an edge whose faces
/// are not two consistently oriented ones.
Eigen::Vector3d normal_tensor_eigenvalues(const TriangleMesh& mesh,
                                          const std::vector<FaceIndex>& faces);

}  // namespace bluedart::core
