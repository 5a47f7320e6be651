#pragma once
// Barycentric bookkeeping of points of M_sub on the input mesh, shared by the uniform
// subdivision and the refinement. Private to core/src.

#include <Eigen/Core>

#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core::detail {

/// Barycentric coordinates of a point with location `location` expressed in input face
/// `face`. Exact when the point lies on the boundary of `face` (it shares input vertices with
/// it); this is always the case for the endpoints of an edge of a sub-face of `face`.
inline Eigen::Vector3f coordinates_in(const TriangleMesh& input, const SurfaceLocation& location,
                                      FaceIndex face) {
  if (location.face == face) return location.barycentric;
  const auto& from = input.faces[location.face];
  const auto& to = input.faces[face];
  Eigen::Vector3f result = Eigen::Vector3f::Zero();
  for (int i = 0; i < 3; ++i) {
    if (location.barycentric[i] == 0.0f) continue;
    for (int j = 0; j < 3; ++j) {
      if (to[j] == from[i]) result[j] += location.barycentric[i];
    }
  }
  return result;
}

/// Location of the point a + t (b - a) of the segment between two points of the closure of
/// input face `face`. A coordinate zero at both ends stays exactly zero, so points on input
/// edges keep saying so.
inline SurfaceLocation location_between(const TriangleMesh& input, const SurfaceLocation& a,
                                        const SurfaceLocation& b, double t, FaceIndex face) {
  SurfaceLocation result;
  result.face = face;
  const Eigen::Vector3f bary_a = coordinates_in(input, a, face);
  const Eigen::Vector3f bary_b = coordinates_in(input, b, face);
  result.barycentric = static_cast<float>(1.0 - t) * bary_a + static_cast<float>(t) * bary_b;
  for (int i = 0; i < 3; ++i) {
    if (bary_a[i] == 0.0f && bary_b[i] == 0.0f) result.barycentric[i] = 0.0f;
  }
  return result;
}

}  // namespace bluedart::core::detail
