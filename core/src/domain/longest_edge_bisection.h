#pragma once
// Rivara's longest-edge bisection of a mesh down to a target edge length, with its faces, for
// the spectral analysis (which locates points in them and weights vertices by their areas).
// Private to core/src; implemented in refinement.cpp, one triangulation for both.
//
// It runs the refinement's first phase (refinement.h), then the Delaunay flips restricted to
// edges between two faces of one input face, so that every face stays a flat triangle inside
// one input face (refine_domain's intrinsic flips across input edges are not made). Every face
// is only ever cut through its longest edge, from the opposite corner, after the neighbour
// across that edge has been bisected until the edge is its longest too; the smallest angle is
// at least half the input's, and faces already shorter than the target are left alone. When
// the budget would bind, the cuts go longest first over the whole mesh, so that where they
// stop the mesh is even. Vertices stay on the input: each new one is a point of an edge.
//
// The target is one length, or one per input face (a graded tessellation: an edge is cut while
// it is longer than the smallest target of the input faces on its sides; the conforming cuts
// grade the mesh between faces of different targets).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bluedart/core/domain/subdivision.h"

namespace bluedart::core::detail {

struct BisectionOptions {
  double max_edge_length = 0;  // target: cut until no edge is longer (mesh units), > 0
  // Per input face, each > 0 (mesh units), in place of max_edge_length; empty: max_edge_length
  // everywhere. Under the budget the cuts go by length over target, largest first.
  std::vector<double> face_max_edge_length;
  std::size_t max_vertices = 4'000'000;  // stop cutting before exceeding this
  double dither_amount = 0;              // each cut point moves by up to this fraction of its edge
  std::uint64_t seed = 0;                // of the dithering
};

// The bisected and flipped mesh: `mesh` starts with the input's vertices, `parent_face` names
// the input face of every face; `location` is left empty, `levels` 0, `budget_limited` set when
// the vertex budget stopped the cuts above the target.
// \pre `mesh` passed check_mesh; max_edge_length > 0, or face_max_edge_length has one positive
// entry per face of `mesh`.
SubdividedMesh bisect_longest_edges(const TriangleMesh& mesh, const BisectionOptions& options);

}  // namespace bluedart::core::detail
