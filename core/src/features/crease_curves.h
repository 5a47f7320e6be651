#pragma once
// Crease curves of an input mesh (beyond the paper's per-vertex tensor voting): the crease
// edges (dihedral-angle test), linked through the edge graph into curves between nodes (a
// vertex where one or three or more crease edges meet), with the branches that are noise
// pruned, and the corners the curves imply: junctions of three or more creases and the points
// where a curve turns sharply, the turn measured along the curve over a window of arc length.
// Private to core/src.

#include <array>
#include <cstdint>
#include <vector>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core::detail {

struct CreaseCurves {
  std::vector<std::uint8_t> edge_is_crease;     // per topology edge: kept crease (1) or not (0)
  std::vector<std::uint8_t> vertex_degree;      // kept crease edges at each vertex (capped 255)
  std::vector<std::uint8_t> strong_degree;      // of them, above strong_crease_degrees
  std::vector<std::uint8_t> touched_by_noise;   // 1 where a pruned crease branch touched a vertex
  std::vector<std::uint8_t> is_turning_corner;  // 1 where a curve turns sharply
};

// Crease edges, linked and pruned. The crease test of an input edge, from the faces around
// it: two consistently oriented faces are a crease when the angle between their normals is at
// least the angle whose tensor l2 = (1 - cos) / 2 reaches options.sharp_threshold (0.1: 36.9
// degrees; knife edges past 90 degrees included), strong above options.strong_crease_degrees;
// other fans (inconsistent orientation, non-manifold) by the tensor of their normals, with
// 1 - 2 l2 as their cosine. A boundary edge is no crease. Then the pruning (branches ending in a smooth region, or closed loops,
// shorter than options.min_crease_length median edge lengths), and the turning corners (turn
// above options.corner_turning_degrees over a window of one median crease edge on each side,
// the largest turn within the window, at a vertex between two strong creases). Time linear in
// the mesh size.
CreaseCurves find_crease_curves(const TriangleMesh& mesh, const MeshTopology& topology,
                                const ClassificationOptions& options);

// The faces on each topology edge's sides: how many, and the first two in face order (the
// rest, on non-manifold edges, are looked up).
struct EdgeSides {
  std::vector<std::uint32_t> count;
  std::vector<std::array<FaceIndex, 2>> first_two;
};
EdgeSides edge_sides(const MeshTopology& topology);

}  // namespace bluedart::core::detail
