#pragma once
// After the angle repair's moves and flips: paired edge collapses and splits where a triangle
// keeps an angle below the bound, the vertex count unchanged. Private to core/src.
#include <array>
#include <cstddef>
#include <vector>

#include "bluedart/core/point_set.h"
#include "remesh/dual.h"
#include "remesh/smoothing.h"

namespace bluedart::core::detail {

/// What collapse_split_small_angles() did (every collapse is paired with a split).
struct CollapseSplitCounts {
  std::size_t collapses = 0;
  std::size_t splits = 0;
};

/// In `max_rounds` rounds at most over the triangles that keep an angle below `min_degrees`
/// after improve_small_angles() and have no `exempt` vertex (in index order): tries an edge
/// collapse paired with an edge split near it, so that the vertex count stays (the split's new
/// vertex takes the collapsed vertex's index and the two freed triangle slots): a collapse of
/// the triangle's shortest edge (either way) followed by a split of the longest edge within one
/// ring of it, or a split of the triangle's longest edge preceded by a collapse of the shortest
/// collapsible edge within one ring; then improve_small_angles() (`repair_rounds`) over the
/// two-ring, starting at the triangles the pair changed. The pair is kept when the two-ring's
/// triangles without exempt vertices have fewer angles below `min_degrees` and no smaller
/// smallest angle, the edge midpoints and centroids of the one-ring's triangles are no farther
/// from the input and the collapsed vertex's spot no farther from the mesh than the farthest
/// of those midpoints and centroids was; otherwise everything is undone. A triangle whose
/// trials failed is tried again only after a kept pair changed its one-ring.
/// A collapse removes a smooth vertex, or a vertex on exactly two `fixed_edges` along one of
/// them onto its neighbour on the chain; never a corner, a boundary vertex or a vertex of a
/// triangle with an exempt vertex, and only where the link condition holds and no vertex drops
/// below three neighbours (the mesh stays manifold, its topology and feature chains kept). A
/// split of a feature edge puts the new vertex on the crease (walking the input's crease edges),
/// of another edge on the input near the midpoint. No collapse or split turns a triangle over.
/// `fixed_edges` and `feature_edges` (sorted pairs a < b, the mesh's feature edges) follow the
/// changes, and so do `on_feature`, `mover`'s feature rings and the records in `points`.
CollapseSplitCounts collapse_split_small_angles(
    SurfaceMover& mover, std::vector<Triangle>& triangles,
    std::vector<std::array<VertexIndex, 2>>& fixed_edges,
    std::vector<std::array<VertexIndex, 2>>& feature_edges, std::vector<char>& on_feature,
    const std::vector<char>& exempt, double min_degrees, int max_rounds, int repair_rounds,
    PointSet& points);

}  // namespace bluedart::core::detail
