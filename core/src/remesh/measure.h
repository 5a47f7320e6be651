#pragma once
// The remesh report's measures: topology (manifoldness, components, Euler characteristic,
// boundary loops), interior angles, and the symmetric Hausdorff distance between two meshes.
// Private to core/src.
#include <array>
#include <cstddef>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core::detail {

/// Topology of a triangle mesh, counting every vertex (an isolated one is a component).
struct TopologyMeasure {
  bool manifold = false;           // edges in <= 2 triangles, opposite windings; one fan per vertex
  int components = 0;              // by shared vertices
  long long euler = 0;             // V - E + F
  std::size_t boundary_loops = 0;  // connected components of the boundary edges
};
TopologyMeasure measure_topology(const TriangleMesh& mesh);

/// Interior angles of the faces in degrees: 10-degree bins, extremes, and the count below 30.
struct AngleMeasure {
  std::array<std::size_t, 18> histogram{};
  double min_degrees = 0;
  double max_degrees = 0;
  std::size_t below_30 = 0;
};
AngleMeasure measure_angles(const TriangleMesh& mesh);

/// One angle of face `f` at its corner `k`, degrees.
double corner_angle_degrees(const TriangleMesh& mesh, FaceIndex f, int k);

/// Largest distance from points spread over `from` (its vertices and points on its faces at
/// about `spacing` apart) to the surface `to`, on up to `threads` threads (the same value for
/// any count). \pre spacing > 0.
double one_sided_hausdorff(const TriangleMesh& from, const TriangleMesh& to, double spacing,
                           unsigned threads);

}  // namespace bluedart::core::detail
