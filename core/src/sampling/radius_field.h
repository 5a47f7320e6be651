#pragma once
// The radius field of the dart thrower (paper section 3.2.3): eq. 3's minimal radius for a
// wanted count and eq. 4's per-vertex factor from the curvatures. Private to core/src.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>

namespace bluedart::core::detail {

// Eq. 3: R_min = alpha sqrt(|M| / (pi N)), the radius at which N disks cover alpha^2 of the
// surface. Mesh units.
inline double min_radius(double surface_area, std::size_t target_count, double alpha) {
  return alpha * std::sqrt(surface_area / (std::numbers::pi * static_cast<double>(target_count)));
}

// Half the packing distance d_max = sqrt(2 |M| / (sqrt(3) N)) (hexagonal packing of N
// points): the distance within which every crease point should have a sample. Mesh units.
inline float crease_cover_distance(double surface_area, std::size_t target_count) {
  return static_cast<float>(
      0.5 * std::sqrt(2.0 * surface_area / (std::sqrt(3.0) * static_cast<double>(target_count))));
}

// Eq. 4: R(v) / R_min = 1 + exp(C l2) + exp(C l3), C < 0 (sharp or smooth C by the vertex's
// class); the flatter, the wider.
inline float radius_factor(double curvature_c, double lambda2, double lambda3) {
  return static_cast<float>(1.0 + std::exp(curvature_c * lambda2) +
                            std::exp(curvature_c * lambda3));
}

// Whether the radius field is uniform over the throw's candidates: every factor equal to the
// first one's (--uniform, or a flat input in the adaptive mode, where eq. 4 gives 3
// everywhere). The gap fill's trial points per face (gap_fill.h) and the count model's weight
// for them (count_control.h) both follow it, so the count is modelled for the fill that runs.
inline bool has_uniform_radius(std::span<const float> radius_factor,
                               std::span<const std::uint32_t> candidates) {
  for (const std::uint32_t v : candidates) {
    if (radius_factor[v] != radius_factor[candidates.front()]) return false;
  }
  return true;
}

}  // namespace bluedart::core::detail
