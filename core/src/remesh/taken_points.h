#pragma once
// Points with their radii, bucketed in cubes, for the remesh's spacing tests: may a sample go
// at p without coming closer than factor (R(p) + R(q)) to a point q already taken? Private to
// core/src/remesh (feature_snap, cell_repair).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace bluedart::core::detail {

// Points (with their radii) taken so far, bucketed by a cube of side `cell`.
class TakenPoints {
 public:
  explicit TakenPoints(double cell) : cell_(std::max(cell, 1e-300)) {}
  void add(const Eigen::Vector3d& p, float radius) { buckets_[key(p)].push_back({p, radius}); }
  // True when a taken point q lies closer than factor (radius + R(q)) (<= cell) to p.
  bool near(const Eigen::Vector3d& p, float radius, double factor) const {
    const auto centre = key(p);
    for (std::int64_t x = centre[0] - 1; x <= centre[0] + 1; ++x)
      for (std::int64_t y = centre[1] - 1; y <= centre[1] + 1; ++y)
        for (std::int64_t z = centre[2] - 1; z <= centre[2] + 1; ++z) {
          const auto it = buckets_.find({x, y, z});
          if (it == buckets_.end()) continue;
          for (const auto& [q, r] : it->second)
            if ((q - p).norm() < factor * (radius + r)) return true;
        }
    return false;
  }

 private:
  std::array<std::int64_t, 3> key(const Eigen::Vector3d& p) const {
    const auto c = [&](double x) { return static_cast<std::int64_t>(std::floor(x / cell_)); };
    return {c(p.x()), c(p.y()), c(p.z())};
  }
  double cell_;
  std::map<std::array<std::int64_t, 3>, std::vector<std::pair<Eigen::Vector3d, float>>> buckets_;
};

}  // namespace bluedart::core::detail
