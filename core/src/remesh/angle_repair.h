#pragma once
// The last improvement of the remesh: local moves and flips where a triangle keeps an angle
// below a bound after the Delaunay flips (next to creases, boundaries and repaired cells).
// Where they leave one, collapse_split.h goes on. Private to core/src.
#include <array>
#include <cstddef>
#include <vector>

#include "bluedart/core/point_set.h"
#include "remesh/dual.h"
#include "remesh/smoothing.h"

namespace bluedart::core::detail {

/// What improve_small_angles() did.
struct AngleRepairCounts {
  std::size_t moves = 0;  ///< vertex moves made
  std::size_t flips = 0;  ///< edge flips made
  std::size_t rounds = 0;
};

/// In rounds over the triangles that have an angle below `min_degrees` and no vertex with
/// `exempt[v]` set (in index order), until a round changes nothing or `max_rounds` have run:
/// each of a bad triangle's vertices that `mover` may move is tried at candidate spots (its
/// ring's centroids and steps in eight tangent directions) and moved to the one that most
/// raises the smallest angle of its ring's non-exempt triangles (or keeps it and lowers their
/// summed squared shortfall below `min_degrees`), if any does; each of its edges that is not
/// in `fixed_edges` (sorted pairs a < b) and has two triangles is
/// flipped when that raises the smaller of the two triangles' smallest angles. No move or flip
/// turns a triangle over (against its old normal or its corners' normals), makes an edge that
/// exists, or lowers an angle of an exempt triangle below the smaller of its old value and
/// `min_degrees`; no move takes the midpoints of the vertex's edges and the centroids of its
/// triangles farther from the input than the farthest of them was. Positions, normals and
/// records follow the moves (as SurfaceMover::apply). With `touched` (per vertex; empty: all),
/// a triangle with no touched vertex is first tried only once a move or flip changed one of
/// its vertices (it was tried before, as the collapse-split's repair knows).
AngleRepairCounts improve_small_angles(const SurfaceMover& mover, std::vector<Triangle>& triangles,
                                       const std::vector<std::array<VertexIndex, 2>>& fixed_edges,
                                       const std::vector<char>& on_feature,
                                       const std::vector<char>& exempt, double min_degrees,
                                       int max_rounds, PointSet& points,
                                       const std::vector<char>& touched = {});

}  // namespace bluedart::core::detail
