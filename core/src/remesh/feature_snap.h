#pragma once
// Smooth samples next to a crease or boundary, moved onto it. Private to core/src.
//
// The sampler keeps smooth samples R(x) + R(s) away from the crease samples s, but a smooth one
// may sit in the gap between two of them, much closer to the crease than to its neighbours: its
// triangle with the two crease samples is a sliver that no flip may remove (the crease edge
// stays). Moved onto the crease, it becomes a crease vertex between the two, and the chain of
// crease edges gets one more, well-spaced vertex. Boundaries alike: the output boundary then
// follows the input's instead of the samples' inset.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core::detail {

/// Moves every smooth sample of `points` whose distance to the nearest crease (boundary) edge
/// of `input` (checked; `edge_is_crease` per `topology` edge, may be empty) is below
/// `crease_distance_over_radius` (`boundary_distance_over_radius`) times its radius onto the
/// nearest point of that edge, in sample order, unless it would come closer than 0.8 (R(x) +
/// R(s)) to a sample s already on a feature (0.3 (R(x) + R(s)) when it lies within 0.3 R(x) of the feature); its position, normal and sample record (source
/// face in the caller's numbering through `input_face`) follow; samples moved onto a crease
/// become kSharp. Returns how many moved.
std::size_t snap_to_features(const TriangleMesh& input, const MeshTopology& topology,
                             const std::vector<std::uint8_t>& edge_is_crease,
                             const std::vector<FaceIndex>& input_face,
                             double crease_distance_over_radius,
                             double boundary_distance_over_radius, PointSet& points);

}  // namespace bluedart::core::detail
