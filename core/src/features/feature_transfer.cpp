#include "features/feature_transfer.h"

#include "sampling/radius_field.h"

namespace bluedart::core::detail {
namespace {

// The crease test of input face side f * 3 + k, stored in every slot of that edge.
void test_crease(const TriangleMesh& input, const MeshTopology& topology,
                 const FeatureOptions& options, std::size_t f, int k, InputFeatures& features) {
  const VertexIndex a = input.faces[f][k];
  const VertexIndex b = input.faces[f][(k + 1) % 3];
  const std::vector<FaceIndex> around = topology.faces_of_edge(input, a, b);
  const Eigen::Vector3d lambda = normal_tensor_eigenvalues(input, around);
  const std::int8_t crease = lambda[1] >= options.classification.sharp_threshold ? 1 : 0;
  for (const FaceIndex g : around) {
    const auto& other = input.faces[g];
    for (int j = 0; j < 3; ++j) {
      const VertexIndex u = other[j];
      const VertexIndex v = other[(j + 1) % 3];
      if ((u == a && v == b) || (u == b && v == a)) features.edge_is_crease[g * 3 + j] = crease;
    }
  }
}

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
                                const FeatureOptions& options, double split_length) {
  InputFeatures result{options.use_features || options.use_adaptive_radius
                           ? classify_vertices(input, topology, options.classification)
                           : VertexFeatures{},
                       {}};
  if (!options.use_features) return result;
  result.edge_is_crease.assign(input.faces.size() * 3, -1);
  const double split_squared = split_length * split_length;
  for (std::size_t f = 0; f < input.faces.size(); ++f) {
    const auto& face = input.faces[f];
    for (int k = 0; k < 3; ++k) {
      if (result.edge_is_crease[f * 3 + k] >= 0) continue;
      if ((input.positions[face[k]] - input.positions[face[(k + 1) % 3]]).squaredNorm() <=
          split_squared) {
        continue;
      }
      test_crease(input, topology, options, f, k, result);
    }
  }
  return result;
}

DomainFeatures transfer_features(const TriangleMesh& input, const MeshTopology& topology,
                                 InputFeatures& input_features,
                                 std::span<const SurfaceLocation> locations,
                                 const FeatureOptions& options) {
  const VertexFeatures& features = input_features.vertices;
  std::vector<std::int8_t>& edge_is_crease = input_features.edge_is_crease;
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
        if (edge_is_crease[location.face * 3 + k] < 0) {
          test_crease(input, topology, options, location.face, k, input_features);  // not foreseen
        }
        if (edge_is_crease[location.face * 3 + k] == 1) vertex_class = VertexClass::kSharp;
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
