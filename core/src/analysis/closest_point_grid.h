#pragma once
// Closest points on a triangle mesh: the closest point of one triangle, and a sparse uniform
// grid over a mesh's faces that lists the faces near a query point. The analysis locates its
// points with them (point_location.h). Private to core/src.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core::detail {

/// Closest point to `p` on the triangle abc (Voronoi-region walk of the vertex, edge and face
/// regions). A degenerate triangle gives one of its points.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Closest point to `p` on face `f` of `mesh`.
Eigen::Vector3d closest_point_on_face(const TriangleMesh& mesh, FaceIndex f,
                                      const Eigen::Vector3d& p);

/// Sparse uniform grid over the faces of a mesh: (cell key, face) pairs sorted by key. Cell
/// size is the smallest power-of-two multiple of `mean_edge` (the mesh's mean edge length)
/// for which the faces' bounding boxes cover at most about 8 cells each, so long thin faces
/// do not blow it up. The mesh must outlive the grid.
class FaceGrid {
 public:
  FaceGrid(const TriangleMesh& mesh, double mean_edge);

  /// Calls visit(face) for every face whose cells meet the box [p - radius, p + radius]
  /// (a superset of the faces within `radius` of p; a face may come more than once).
  template <class Visitor>
  void query(const Eigen::Vector3d& p, double radius, Visitor&& visit) const {
    const auto low = cell_of(p - Eigen::Vector3d::Constant(radius));
    const auto high = cell_of(p + Eigen::Vector3d::Constant(radius));
    for (std::int64_t x = low[0]; x <= high[0]; ++x)
      for (std::int64_t y = low[1]; y <= high[1]; ++y)
        for (std::int64_t z = low[2]; z <= high[2]; ++z) {
          const std::uint64_t k = key(x, y, z);
          auto it = std::lower_bound(entries_.begin(), entries_.end(),
                                     std::pair<std::uint64_t, FaceIndex>{k, 0});
          for (; it != entries_.end() && it->first == k; ++it) visit(it->second);
        }
  }

 private:
  using Cell = std::array<std::int64_t, 3>;
  Cell cell_of(const Eigen::Vector3d& p) const {
    Cell cell{};
    for (int k = 0; k < 3; ++k) {
      const double t = std::floor((p[k] - origin_[k]) / cell_size_);
      cell[k] = static_cast<std::int64_t>(std::clamp(t, -1.0, double(kMaxCell)));
    }
    return cell;
  }
  std::pair<Cell, Cell> face_cells(FaceIndex f) const;
  std::size_t count_entries() const;
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (std::uint64_t(x + 1) << 42) | (std::uint64_t(y + 1) << 21) | std::uint64_t(z + 1);
  }
  static constexpr std::int64_t kMaxCell = (std::int64_t{1} << 21) - 3;

  const TriangleMesh* mesh_;
  Eigen::Vector3d origin_;
  double cell_size_ = 1;
  std::vector<std::pair<std::uint64_t, FaceIndex>> entries_;
};

}  // namespace bluedart::core::detail
