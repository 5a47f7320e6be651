#include "features/feature_transfer.h"

#include "sampling/radius_field.h"

namespace bluedart::core::detail {
namespace {

// The two corners of `location`'s face that a point on one of its edges lies between.
std::pair<int, int> edge_corners(const SurfaceLocation& location) {
  int first = -1;
  int second = -1;
  for (int i = 0; i < 3; ++i) {
    if (location.barycentric[i] == 0.0f) continue;
    (first < 0 ? first : second) = i;
  }
  return {first, second};
}

}  // namespace

InputFeatures input_features_of(const TriangleMesh& input, const MeshTopology& topology,
                                const FeatureOptions& options) {
  return {options.use_features || options.use_adaptive_radius
              ? classify_vertices(input, topology, options.classification)
              : VertexFeatures{}};
}

DomainFeatures transfer_features(const TriangleMesh& input, const MeshTopology& topology,
                                 const InputFeatures& input_features,
                                 std::span<const SurfaceLocation> locations,
                                 const FeatureOptions& options) {
  const VertexFeatures& features = input_features.vertices;
  const std::vector<std::uint8_t>& edge_is_crease = features.edge_is_crease;
  const std::size_t vertex_count = locations.size();
  DomainFeatures result;
  result.classes.assign(vertex_count, VertexClass::kSmooth);
  result.radius_factor.assign(vertex_count, 1.0f);

  for (std::size_t v = 0; v < vertex_count; ++v) {
    const SurfaceLocation& location = locations[v];
    const auto& face = input.faces[location.face];
    VertexClass vertex_class = VertexClass::kSmooth;
    if (options.use_features) {
      const int support = location.support_size();
      if (support == 1) {
        int corner = 0;  // the input vertex it is
        while (corner < 2 && location.barycentric[corner] == 0.0f) ++corner;
        vertex_class = features.classes[face[corner]];
      } else if (support == 2) {
        const auto [first, second] = edge_corners(location);
        // Local edge index k joins corners k and k+1.
        const int k = (second == first + 1) ? first : second;
        if (edge_is_crease[topology.face_edge[location.face * 3 + k]]) {
          vertex_class = VertexClass::kSharp;
        }
      }
    }
    result.classes[v] = vertex_class;

    if (options.use_adaptive_radius && vertex_class != VertexClass::kCorner) {
      double lambda2 = 0;
      double lambda3 = 0;
      for (int i = 0; i < 3; ++i) {
        lambda2 += location.barycentric[i] * features.lambda2[face[i]];
        lambda3 += location.barycentric[i] * features.lambda3[face[i]];
      }
      const double c = vertex_class == VertexClass::kSharp ? options.sharp_curvature_c
                                                           : options.smooth_curvature_c;
      result.radius_factor[v] = radius_factor(c, lambda2, lambda3);
    }
  }
  return result;
}

Eigen::Vector3d blended_normal(const TriangleMesh& mesh, std::span<const FaceIndex> faces) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  for (const FaceIndex f : faces) {
    Eigen::Vector3d normal = face_normal(mesh, f);
    if (reference.squaredNorm() == 0) reference = normal;
    if (normal.dot(reference) < 0) normal = -normal;
    sum += normal;
  }
  const double length = sum.norm();
  return length > 0 ? Eigen::Vector3d(sum / length) : reference;
}

Eigen::Vector3d normal_at(const TriangleMesh& input, const MeshTopology& topology,
                          const SurfaceLocation& location) {
  const auto& face = input.faces[location.face];
  const int support = location.support_size();
  if (support == 3) return blended_normal(input, std::span<const FaceIndex>(&location.face, 1));
  if (support == 2) {
    const auto [first, second] = edge_corners(location);
    return blended_normal(input, topology.faces_of_edge(input, face[first], face[second]));
  }
  std::span<const FaceIndex> around;
  for (int i = 0; i < 3; ++i) {
    if (location.barycentric[i] == 0.0f) continue;
    around = topology.faces_of(face[i]);
  }
  return blended_normal(input, around);
}

}  // namespace bluedart::core::detail
