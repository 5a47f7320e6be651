#pragma once
// Points bucketed by a uniform grid of cubes hashed by their integer coordinates, for the
// straight-line neighbour queries of the dart thrower's chord test, the gap fill and the
// relaxation. Private to core/src.
//
// around(p) visits the points of the 27 cells around p's cell: every point within one cell
// side of p is among them (and others farther away).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace bluedart::core::detail {

class PointGrid {
 public:
  explicit PointGrid(double cell = 1.0) : cell_(cell) {}

  // Empties the grid and sets its cell side (> 0).
  void reset(double cell) {
    cells_.clear();
    cell_ = cell;
  }

  void insert(std::uint32_t id, const Eigen::Vector3d& p) { cells_[key_of(p)].push_back(id); }

  // Removes `id`, inserted at p.
  void erase(std::uint32_t id, const Eigen::Vector3d& p) {
    auto& list = cells_[key_of(p)];
    list.erase(std::find(list.begin(), list.end(), id));
  }

  template <class Visit>
  void around(const Eigen::Vector3d& p, Visit&& visit) const {
    const std::int64_t x = coordinate(p.x());
    const std::int64_t y = coordinate(p.y());
    const std::int64_t z = coordinate(p.z());
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(x + dx, y + dy, z + dz));
          if (it == cells_.end()) continue;
          for (const std::uint32_t id : it->second) visit(id);
        }
      }
    }
  }

 private:
  std::int64_t coordinate(double v) const {
    return static_cast<std::int64_t>(std::floor(v / cell_));
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL) ^
           (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL) ^
           (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ULL);
  }
  std::uint64_t key_of(const Eigen::Vector3d& p) const {
    return key(coordinate(p.x()), coordinate(p.y()), coordinate(p.z()));
  }

  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace bluedart::core::detail
