#pragma once
// The throw order of the dart thrower (paper section 3.2.2): corners first, then sharp
// vertices, then smooth ones, so features are sampled before the surfaces beside them.
// Corners and smooth vertices are shuffled with the seed; sharp vertices are walked along
// their creases (from the shuffled order), so each crease is sampled at nearly even steps.
// The dart thrower throws the sharp ones as a front along the creases (dart_thrower.h) and
// takes this walk order wherever a new front has to start.
// Private to core/src.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core::detail {

struct ThrowOrder {
  std::vector<std::uint32_t> order;        // candidate vertices, in throw order
  std::array<std::size_t, 3> per_class{};  // candidates: smooth, sharp, corner
};

// The order of M_sub's vertices with classes `classes` on `graph`; isolated vertices (no
// edge) cannot hold a patch and are left out. Same seed, same order.
ThrowOrder build_throw_order(std::span<const VertexClass> classes, const SurfaceGraph& graph,
                             std::uint64_t seed);

}  // namespace bluedart::core::detail
