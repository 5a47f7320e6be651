#pragma once
// Feature transfer from the input to M_sub (paper section 3.2.1 on M_sub's vertices): the
// input's vertex classes and curvatures, and which of its edges are creases, found once on the
// input; then every M_sub vertex gets a class (input vertices keep theirs, a vertex on a crease
// edge is sharp, one inside a face smooth) and its eq. 4 radius factor from the barycentric
// interpolation of the input's curvatures. Private to core/src.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/features/classification.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core::detail {

struct FeatureOptions {
  bool use_features = true;          // classify; false: every vertex is smooth
  bool use_adaptive_radius = true;   // eq. 4; false: radius factor 1 everywhere
  double sharp_curvature_c = -8.0;   // eq. 4 C on sharp features
  double smooth_curvature_c = -6.0;  // eq. 4 C elsewhere
  ClassificationOptions classification;
};

// What the input alone decides: its vertex features (classify_vertices; empty when neither
// features nor the adaptive radius are used) and its crease edges as face sides, so that the
// transfer needs no edge table: bit k of side_is_crease[f] is set when side k of face f (its
// corners k and k + 1) is a crease. vertices.edge_is_crease is left empty.
struct InputFeatures {
  VertexFeatures vertices;
  std::vector<std::uint8_t> side_is_crease;
};

// The input's features, on `threads` threads (the same result for any count). Safe to run
// on a second thread while the domain is built (it reads `input` and `topology` only).
InputFeatures input_features_of(const TriangleMesh& input, const MeshTopology& topology,
                                const FeatureOptions& options, unsigned threads = 1);

// Class and radius factor (R(v) / R_min) of every M_sub vertex.
struct DomainFeatures {
  std::vector<VertexClass> classes;
  std::vector<float> radius_factor;
};

// Transfers `features` to the M_sub vertices at `locations`, each vertex on its own, in
// chunks on `threads` threads (the same result for any count).
DomainFeatures transfer_features(const TriangleMesh& input, const InputFeatures& features,
                                 std::span<const SurfaceLocation> locations,
                                 const FeatureOptions& options, unsigned threads = 1);

// Unit normal that is the sum of the given face normals, each oriented to agree with the
// first one (so non-orientable or inconsistently wound inputs still average sensibly).
Eigen::Vector3d blended_normal(const TriangleMesh& mesh, std::span<const FaceIndex> faces);

// The normal of the input at `location`: its face's inside a face, the blend of the faces
// around the input edge or vertex it lies on otherwise (across a crease, the mean of both
// sides).
Eigen::Vector3d normal_at(const TriangleMesh& input, const MeshTopology& topology,
                          const SurfaceLocation& location);

// normal_at of every location, the same vectors, without the input's topology: the faces
// around the few input vertices the locations lie on or next to are gathered in one pass over
// the faces (for the output's samples, after the refinement consumed the tables).
std::vector<Eigen::Vector3d> normals_at(const TriangleMesh& input,
                                        std::span<const SurfaceLocation> locations);

}  // namespace bluedart::core::detail
