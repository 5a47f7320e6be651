#pragma once
// Delaunay edge flips on the remeshed surface (3-D angles). Private to core/src.
#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "remesh/dual.h"

namespace bluedart::core::detail {

/// Flips edge ab of the triangles (a, b, c) and (b, a, d) into cd while the angles at c and d
/// sum to more than 180 degrees, in sweeps over the triangles in index order, until a sweep
/// flips nothing or `max_sweeps` have run. Never flips an edge listed in `fixed_edges`
/// (sorted pairs a < b), never makes an edge that exists, never folds: both new triangles face
/// the side of the two old ones and of those of their corners' `normals` that face it too (a
/// crease sample's normal may come from the far side of its crease). Returns the flips made.
std::size_t delaunay_flips(std::vector<Triangle>& triangles,
                           const std::vector<Eigen::Vector3d>& positions,
                           const std::vector<Eigen::Vector3d>& normals,
                           const std::vector<std::array<VertexIndex, 2>>& fixed_edges,
                           int max_sweeps);

}  // namespace bluedart::core::detail
