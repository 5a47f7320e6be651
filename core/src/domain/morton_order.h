#pragma once
// Renumbering of points along a Morton (Z-order) curve of their positions, so that points
// near each other on the surface get nearby indices and the searches that walk the surface
// find them in cache. Shared by the sampler's refined domain and the analysis grid. Private
// to core/src.

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace bluedart::core::detail {

/// New index of each point (old index -> new): points sorted by the Morton code of their
/// position in the points' bounding box (21 bits per axis), ties in index order. The points
/// are `first` followed by `rest` (one list held in two arrays: the refinement's input
/// vertices, which the caller's mesh holds, and the vertices its splits added).
inline std::vector<std::uint32_t> morton_order(std::span<const Eigen::Vector3d> first,
                                               std::span<const Eigen::Vector3d> rest = {}) {
  const std::size_t count = first.size() + rest.size();
  std::vector<std::uint32_t> new_index(count);
  if (count == 0) return new_index;
  auto position = [&](std::size_t v) -> const Eigen::Vector3d& {
    return v < first.size() ? first[v] : rest[v - first.size()];
  };
  Eigen::Vector3d low = position(0);
  Eigen::Vector3d high = position(0);
  for (const auto part : {first, rest}) {
    for (const auto& p : part) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
  }
  const Eigen::Vector3d extent = (high - low).cwiseMax(Eigen::Vector3d::Constant(1e-300));
  auto spread = [](std::uint64_t x) {  // 21 bits -> every third bit of 63
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(count);
  for (std::uint32_t v = 0; v < count; ++v) {
    const Eigen::Vector3d t = (position(v) - low).cwiseQuotient(extent) * 2097151.0;
    keys[v] = {spread(static_cast<std::uint64_t>(t[0])) |
                   spread(static_cast<std::uint64_t>(t[1])) << 1 |
                   spread(static_cast<std::uint64_t>(t[2])) << 2,
               v};
  }
  std::sort(keys.begin(), keys.end());
  for (std::uint32_t k = 0; k < count; ++k) new_index[keys[k].second] = k;
  return new_index;
}

}  // namespace bluedart::core::detail
