#include "features/feature_transfer.h"

#include <limits>

#include "common/parallel.h"
#include "sampling/radius_field.h"

namespace bluedart::core::detail {
namespace {

constexpr std::uint32_t kNoRow = std::numeric_limits<std::uint32_t>::max();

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
                                const FeatureOptions& options, unsigned threads) {
  InputFeatures result;
  if (!options.use_features && !options.use_adaptive_radius) return result;
  result.vertices = classify_vertices(input, topology, options.classification, threads);
  // The crease edges as face sides: one byte per face instead of the edge table per side.
  const std::vector<std::uint8_t>& edge_is_crease = result.vertices.edge_is_crease;
  result.side_is_crease.resize(input.faces.size());
  for (std::size_t f = 0; f < input.faces.size(); ++f) {
    std::uint8_t bits = 0;
    for (int k = 0; k < 3; ++k) {
      if (edge_is_crease[topology.face_edge[f * 3 + k]]) bits |= static_cast<std::uint8_t>(1 << k);
    }
    result.side_is_crease[f] = bits;
  }
  std::vector<std::uint8_t>().swap(result.vertices.edge_is_crease);
  return result;
}

DomainFeatures transfer_features(const TriangleMesh& input, const InputFeatures& input_features,
                                 std::span<const SurfaceLocation> locations,
                                 const FeatureOptions& options, unsigned threads) {
  const VertexFeatures& features = input_features.vertices;
  const std::vector<std::uint8_t>& side_is_crease = input_features.side_is_crease;
  const std::size_t vertex_count = locations.size();
  DomainFeatures result;
  result.classes.assign(vertex_count, VertexClass::kSmooth);
  result.radius_factor.assign(vertex_count, 1.0f);

  // Each vertex on its own: chunks of vertices on `threads` threads.
  constexpr std::size_t kVertexChunk = 1 << 14;
  parallel_for(vertex_count, kVertexChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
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
          if ((side_is_crease[location.face] >> k) & 1) {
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
  });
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

std::vector<Eigen::Vector3d> normals_at(const TriangleMesh& input,
                                        std::span<const SurfaceLocation> locations) {
  // The input vertex whose faces normal_at reads: the one a location is at (support 1), or
  // the first end of the edge it lies on (support 2, whose faces with the other end are the
  // edge's); none inside a face.
  auto vertex_of = [&](const SurfaceLocation& location) -> std::uint32_t {
    const auto& face = input.faces[location.face];
    const int support = location.support_size();
    if (support == 3) return kNoRow;
    if (support == 2) return face[edge_corners(location).first];
    std::uint32_t vertex = kNoRow;
    for (int i = 0; i < 3; ++i) {
      if (location.barycentric[i] != 0.0f) vertex = face[i];
    }
    return vertex;
  };
  // Rows of the faces around those vertices, in increasing face order (as
  // MeshTopology::faces_of), counted and filled in one pass over the faces each.
  std::vector<std::uint32_t> row_of(input.positions.size(), kNoRow);
  std::uint32_t rows = 0;
  for (const SurfaceLocation& location : locations) {
    const std::uint32_t v = vertex_of(location);
    if (v != kNoRow && row_of[v] == kNoRow) row_of[v] = rows++;
  }
  std::vector<std::uint32_t> offsets(rows + 1, 0);
  for (const auto& face : input.faces) {
    for (const VertexIndex v : face) {
      if (row_of[v] != kNoRow) ++offsets[row_of[v] + 1];
    }
  }
  for (std::uint32_t r = 0; r < rows; ++r) offsets[r + 1] += offsets[r];
  std::vector<FaceIndex> around(offsets.back());
  {
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t f = 0; f < input.faces.size(); ++f) {
      for (const VertexIndex v : input.faces[f]) {
        if (row_of[v] != kNoRow) around[fill[row_of[v]]++] = static_cast<FaceIndex>(f);
      }
    }
  }
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(locations.size());
  std::vector<FaceIndex> edge_faces;
  for (const SurfaceLocation& location : locations) {
    const int support = location.support_size();
    if (support == 3) {
      normals.push_back(blended_normal(input, std::span<const FaceIndex>(&location.face, 1)));
      continue;
    }
    const std::uint32_t v = vertex_of(location);
    std::span<const FaceIndex> faces;
    if (v != kNoRow) {
      faces = {around.data() + offsets[row_of[v]], around.data() + offsets[row_of[v] + 1]};
    }
    if (support == 2) {
      const VertexIndex other = input.faces[location.face][edge_corners(location).second];
      edge_faces.clear();
      for (const FaceIndex f : faces) {
        const auto& face = input.faces[f];
        if (face[0] == other || face[1] == other || face[2] == other) edge_faces.push_back(f);
      }
      faces = edge_faces;
    }
    normals.push_back(blended_normal(input, faces));
  }
  return normals;
}

}  // namespace bluedart::core::detail
