#include "bluedart/core/features/classification.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Eigenvalues>

#include "features/crease_curves.h"

namespace bluedart::core {
namespace {

// Eigenvalues of a symmetric tensor, descending, clamped at 0 and normalised to sum 1.
Eigen::Vector3d normalised_eigenvalues(const Eigen::Matrix3d& tensor) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(tensor, Eigen::EigenvaluesOnly);
  Eigen::Vector3d values = solver.eigenvalues().cwiseMax(0.0);  // ascending
  std::swap(values[0], values[2]);
  const double sum = values.sum();
  if (!(sum > 0)) return Eigen::Vector3d::Zero();
  return values / sum;
}

double corner_angle(const Eigen::Vector3d& at, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d u = b - at;
  const Eigen::Vector3d v = c - at;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

}  // namespace

Eigen::Vector3d normal_tensor_eigenvalues(const TriangleMesh& mesh,
                                          const std::vector<FaceIndex>& faces) {
  Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();
  for (const FaceIndex f : faces) {
    const Eigen::Vector3d normal = face_normal(mesh, f);
    if (normal.squaredNorm() == 0) continue;
    tensor += normal * normal.transpose();
  }
  return normalised_eigenvalues(tensor);
}

VertexFeatures classify_vertices(const TriangleMesh& mesh, const ClassificationOptions& options) {
  return classify_vertices(mesh, build_topology(mesh), options);
}

VertexFeatures classify_vertices(const TriangleMesh& mesh, const MeshTopology& topology,
                                 const ClassificationOptions& options) {
  const std::size_t vertex_count = mesh.positions.size();
  VertexFeatures features;
  features.classes.assign(vertex_count, VertexClass::kSmooth);
  features.lambda2.assign(vertex_count, 0.0f);
  features.lambda3.assign(vertex_count, 0.0f);

  // One tensor per vertex from the faces around it, each face's normal computed at each of
  // its corners: a table of them (24 B a face) would be the features' largest scratch,
  // resident beside the domain when they run on a second thread.
  for (std::size_t v = 0; v < vertex_count; ++v) {
    Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();
    double weight = 0;
    for (const FaceIndex f : topology.faces_of(static_cast<VertexIndex>(v))) {
      const auto& face = mesh.faces[f];
      const Eigen::Vector3d normal = face_normal(mesh, f);
      if (normal.squaredNorm() == 0) continue;
      const int k = face[0] == v ? 0 : (face[1] == v ? 1 : 2);
      const double angle = corner_angle(mesh.positions[face[k]], mesh.positions[face[(k + 1) % 3]],
                                        mesh.positions[face[(k + 2) % 3]]);
      tensor += angle * (normal * normal.transpose());
      weight += angle;
    }
    if (!(weight > 0)) continue;
    const Eigen::Vector3d lambda = normalised_eigenvalues(tensor / weight);
    features.lambda2[v] = static_cast<float>(lambda[1]);
    features.lambda3[v] = static_cast<float>(lambda[2]);
    if (lambda[2] >= options.corner_threshold) {
      features.classes[v] = VertexClass::kCorner;
    } else if (lambda[1] >= options.sharp_threshold) {
      features.classes[v] = VertexClass::kSharp;
    }
  }

  // Where crease curves exist they decide the class.
  const detail::CreaseCurves curves = detail::find_crease_curves(mesh, topology, options);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    VertexClass& vertex_class = features.classes[v];
    if (curves.vertex_degree[v] >= 1) {
      if (curves.strong_degree[v] >= 3 || curves.is_turning_corner[v]) {
        vertex_class = VertexClass::kCorner;
      } else if (vertex_class != VertexClass::kCorner) {
        vertex_class = VertexClass::kSharp;
      }
    } else if (curves.touched_by_noise[v] && vertex_class == VertexClass::kCorner) {
      vertex_class = VertexClass::kSharp;
    }
  }
  features.edge_is_crease = curves.edge_is_crease;
  return features;
}

}  // namespace bluedart::core
