#pragma once
// Farthest-point relaxation of a dart-throwing result on M_sub (beyond the paper; optional,
// SampleOptions::relax_sweeps). Private to core/src.
//
// Each sweep visits every sample but corners and moves it to the vertex of its own class,
// within half its radius, whose nearest other disk (in straight lines, which never exceed the
// geodesic) is farthest, provided the graph confirms the move keeps every disk clear of it:
// d(j, v) >= R(v) + R(j) for every other sample j. Fixed samples between the vertices (the
// gap fill's) stay put, and a move must keep its chord to each at least R(v) + R(p). The
// smallest gap never shrinks; the closest pairs open up, which is what lifts rho.
//
// Only the disks near on the surface count in those straight-line gaps: the ones the graph
// finds within 1.5 (R(s) + R(j)) of the sample's place s, plus the half radius it may move
// (the dart thrower's chord test uses the same reach). A disk close in space but far on the
// surface (the other side of a plate thinner than the radius) is no neighbour: counting it
// pushed samples away from the far side instead of apart on their own. A disk whose normal is
// within 60 degrees of the sample's is taken as near without a search (same sheet).
//
// A move must also pass the dart thrower's chord test (dart_thrower.h): no other sample
// closer than R(v) + R(j) in a straight line that the graph reaches within 1.5 (R(v) + R(j)),
// so a relaxed set keeps the spacing of a thrown one in true geodesics. Samples with their
// radius capped by the thrower (`capped_radii`: corners, the adaptive mode's crease samples,
// crease gap samples) keep that radius, and the samples within `frozen_distance` of a sharp
// or corner vertex in the graph stay put: the crease samples, the gap samples beside them and
// the samples near corners hold the crease and corner coverage, which moves opened (rocker_arm
// uniform: judge creases 97.6% -> 93.7% with 4 sweeps).

#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/features/classification.h"
#include "sampling/radius_field.h"

namespace bluedart::core::detail {

struct RelaxationDomain {
  const SurfaceGraph& graph;
  std::span<const Eigen::Vector3d> positions;  // per M_sub vertex
  std::span<const Eigen::Vector3f> normals;    // per M_sub vertex: its input face's
  std::span<const VertexClass> classes;        // per M_sub vertex
  std::span<const float> radius_factor;        // per M_sub vertex: R(v) = unit * factor
  double radius_unit = 1;
  std::span<const Eigen::Vector3d> fixed_positions = {};  // samples that do not move
  std::span<const float> fixed_radius_factor = {};
  std::span<const std::uint32_t> fixed_anchors = {};    // per fixed sample: its nearest vertex
  std::span<const Eigen::Vector3f> fixed_normals = {};  // per fixed sample: its input face's
  // (M_sub vertex, radius in mesh units), sorted by vertex: samples whose radius the thrower
  // lowered below unit * factor (ThrowResult::capped_radii).
  std::span<const std::pair<std::uint32_t, float>> capped_radii = {};
  float frozen_distance = 0;  // mesh units, >= 0: samples this near a feature vertex stay
};

/// RelaxationDomain::frozen_distance for N samples on a surface of this area: 1.25 of the crease
/// cover distance (radius_field.h; a crease point within it of a sample lies within it of the
/// sample's nearest sharp vertex plus half an M_sub edge).
inline float relax_frozen_distance(double surface_area, std::size_t target_count) {
  return 1.25f * crease_cover_distance(surface_area, target_count);
}

/// Relaxes `samples` (M_sub vertices, moved in place; order kept) for `sweeps` sweeps.
/// `keep_going(fraction)` is asked between samples now and then; false stops (returns false).
/// Returns the number of moves made through `moves`.
bool relax_samples(const RelaxationDomain& domain, std::vector<std::uint32_t>& samples, int sweeps,
                   const std::function<bool(double)>& keep_going, std::size_t& moves);

}  // namespace bluedart::core::detail
