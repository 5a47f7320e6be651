#include "bluedart/core/features/classification.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

#include <Eigen/Eigenvalues>

#include "common/parallel.h"
#include "features/crease_curves.h"
#include "features/recent_normals.h"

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

// Vertices per chunk of the tensors on several threads.
constexpr std::size_t kVertexChunk = 1 << 14;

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
                                 const ClassificationOptions& options, unsigned threads) {
  const std::size_t vertex_count = mesh.positions.size();
  VertexFeatures features;
  features.classes.assign(vertex_count, VertexClass::kSmooth);
  features.lambda2.assign(vertex_count, 0.0f);
  features.lambda3.assign(vertex_count, 0.0f);

  // One tensor per vertex from the faces around it, their normals through a cache of recent
  // faces (one per thread).
  auto tensors_of = [&](std::size_t begin, std::size_t end, detail::RecentNormals& normals) {
    for (std::size_t v = begin; v < end; ++v) {
      Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();
      double weight = 0;
      for (const FaceIndex f : topology.faces_of(static_cast<VertexIndex>(v))) {
        const auto& face = mesh.faces[f];
        const Eigen::Vector3d& normal = normals.of(f);
        if (normal.squaredNorm() == 0) continue;
        const int k = face[0] == v ? 0 : (face[1] == v ? 1 : 2);
        const double angle =
            corner_angle(mesh.positions[face[k]], mesh.positions[face[(k + 1) % 3]],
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
  };
  // The crease curves (one thread's work) and the tensors (each vertex on its own) do not
  // read each other: with threads > 1 the calling thread finds the curves, then takes chunks
  // of the tensors that are left, as the other threads do from the start. The other threads
  // allocate nothing (their normals' caches are the calling thread's): the curves' scratch
  // stays in the calling thread's heap, whose free pages release_free_heap returns (a
  // thread's own heap keeps its freed top).
  detail::CreaseCurves curves;
  if (threads < 2) {
    detail::RecentNormals normals(mesh);
    tensors_of(0, vertex_count, normals);
    curves = detail::find_crease_curves(mesh, topology, options);
  } else {
    const std::size_t chunks = detail::chunk_count(vertex_count, kVertexChunk);
    std::atomic<std::size_t> next_chunk{0};
    std::vector<detail::RecentNormals> normals(threads, detail::RecentNormals(mesh));
    auto take_chunks = [&](unsigned thread) {
      for (std::size_t chunk = next_chunk++; chunk < chunks; chunk = next_chunk++) {
        tensors_of(chunk * kVertexChunk, std::min(vertex_count, (chunk + 1) * kVertexChunk),
                   normals[thread]);
      }
    };
    std::vector<std::jthread> helpers;
    helpers.reserve(threads - 1);
    for (unsigned helper = 1; helper < threads; ++helper) {
      helpers.emplace_back(take_chunks, helper);
    }
    curves = detail::find_crease_curves(mesh, topology, options);
    take_chunks(0);
  }

  // Where crease curves exist they decide the class.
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
