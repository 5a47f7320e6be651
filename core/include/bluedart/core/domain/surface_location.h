#pragma once
/// \file Where a point of the sampling domain lies on the input mesh: an input face and
/// barycentric coordinates in it. The basis of every per-sample record (the face a sample came
/// from, its coordinates), so a plain value type: copyable, comparable, no references.

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core {

/// A point of the input: face `face` of the checked mesh and barycentric coordinates in it
/// (summing to 1, each in [0, 1]). Coordinates that are exactly 0 say the point lies on an edge
/// of that face (one zero) or is one of its vertices (two zeros); the domain builders keep
/// those zeros exact.
struct SurfaceLocation {
  FaceIndex face = 0;
  Eigen::Vector3f barycentric{1.0f, 0.0f, 0.0f};
  /// Number of non-zero coordinates: 1 input vertex, 2 on an input edge, 3 inside a face.
  int support_size() const {
    return (barycentric[0] != 0.0f) + (barycentric[1] != 0.0f) + (barycentric[2] != 0.0f);
  }
  bool operator==(const SurfaceLocation&) const = default;
};

}  // namespace bluedart::core
