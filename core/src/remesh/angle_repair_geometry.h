#pragma once
// Small helpers shared by the angle repair's moves and flips (angle_repair.cpp) and its paired
// collapses and splits (collapse_split.cpp): angles in degrees, a triangle's unnormalised
// normal, the distance to the input searched in growing radii, and sorted triangle lists.
// Private to core/src.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "remesh/smoothing.h"

namespace bluedart::core::detail {

// The angle at `at` between the directions to p and q, in degrees.
inline double angle_degrees(const Eigen::Vector3d& at, const Eigen::Vector3d& p,
                            const Eigen::Vector3d& q) {
  const Eigen::Vector3d u = p - at;
  const Eigen::Vector3d v = q - at;
  return std::atan2(u.cross(v).norm(), u.dot(v)) * (180.0 / std::numbers::pi);
}

inline double min_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  return std::min({angle_degrees(a, b, c), angle_degrees(b, c, a), angle_degrees(c, a, b)});
}

inline Eigen::Vector3d normal_of(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c) {
  return (b - a).cross(c - a);
}

// The distance from q to the input, searched in growing radii from 1e-3 `scale` (a query's
// cost grows with its radius); at most a little over 2 `scale`.
inline double distance_to_input(const SurfaceMover& mover, const Eigen::Vector3d& q, double scale) {
  for (double r = 1e-3 * scale;; r *= 4) {
    const double d = mover.distance_to_input(q, r);
    if (d < r || r > 2 * scale) return d;
  }
}

inline void erase_value(std::vector<std::uint32_t>& list, std::uint32_t value) {
  list.erase(std::remove(list.begin(), list.end(), value), list.end());
}

inline void insert_sorted(std::vector<std::uint32_t>& list, std::uint32_t value) {
  list.insert(std::upper_bound(list.begin(), list.end(), value), value);
}

}  // namespace bluedart::core::detail
