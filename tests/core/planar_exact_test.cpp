// The sampler judged with exact geodesics on its planar CAD- and scan-style shapes: on the unit
// square, whatever its tessellation (long zigzag strips, random Delaunay with face areas
// varying 10^3-10^5x), the geodesic is the straight line. So rho, coverage and the no-overlap
// guarantee are checked here with no approximation at all, with and without the relaxation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/sampler.h"
#include "bluedart/core/shapes.h"

namespace bluedart::core {
namespace {

// Points of the unit square bucketed by a grid, for nearest-point queries.
class SquareIndex {
 public:
  explicit SquareIndex(const std::vector<Eigen::Vector3d>& points) : points_(points) {
    cells_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(points.size()))));
    buckets_.resize(static_cast<std::size_t>(cells_) * cells_);
    for (std::size_t i = 0; i < points.size(); ++i) {
      buckets_[bucket(cell(points[i].x()), cell(points[i].y()))].push_back(static_cast<int>(i));
    }
  }

  // Distance from (x, y) to the nearest point other than `skip`.
  double nearest(double x, double y, int skip = -1) const {
    double best = INFINITY;
    const int cx = cell(x);
    const int cy = cell(y);
    for (int ring = 0; ring < cells_; ++ring) {
      for (int dx = -ring; dx <= ring; ++dx) {
        for (int dy = -ring; dy <= ring; ++dy) {
          if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
          const int X = cx + dx;
          const int Y = cy + dy;
          if (X < 0 || Y < 0 || X >= cells_ || Y >= cells_) continue;
          for (const int j : buckets_[bucket(X, Y)]) {
            if (j == skip) continue;
            best = std::min(best, std::hypot(points_[j].x() - x, points_[j].y() - y));
          }
        }
      }
      if (best <= static_cast<double>(ring) / cells_) break;  // no farther ring can beat it
    }
    return best;
  }

 private:
  int cell(double v) const { return std::clamp(static_cast<int>(std::floor(v * cells_)), 0, cells_ - 1); }
  std::size_t bucket(int x, int y) const { return static_cast<std::size_t>(x) * cells_ + y; }

  const std::vector<Eigen::Vector3d>& points_;
  int cells_ = 1;
  std::vector<std::vector<int>> buckets_;
};

struct Exact {
  double rho = 0;
  double coverage = 0;
  double worst_pair = INFINITY;  // min over pairs of d / (R_i + R_j)
};

Exact exact_figures(const PointSet& points) {
  Exact figures;
  const SquareIndex index(points.positions);
  const std::size_t n = points.size();
  double d_min = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = points.positions[i];
    EXPECT_NEAR(p.z(), 0.0, 1e-12);
    d_min = std::min(d_min, index.nearest(p.x(), p.y(), static_cast<int>(i)));
    // Every pair against its own radii.
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = (points.positions[j] - p).norm();
      figures.worst_pair = std::min(figures.worst_pair, d / (points.radii[i] + points.radii[j]));
    }
  }
  const double d_max = std::sqrt(2.0 / (std::sqrt(3.0) * static_cast<double>(n)));  // area 1
  figures.rho = d_min / d_max;
  constexpr int kGrid = 600;
  double farthest = 0;
  for (int i = 0; i <= kGrid; ++i) {
    for (int j = 0; j <= kGrid; ++j) {
      farthest = std::max(farthest, index.nearest(static_cast<double>(i) / kGrid, static_cast<double>(j) / kGrid));
    }
  }
  figures.coverage = farthest / d_min;
  return figures;
}

class PlanarExact : public ::testing::TestWithParam<const char*> {};

TEST_P(PlanarExact, BlueNoiseInExactGeodesics) {
  const TriangleMesh mesh = *make_shape(GetParam(), 24);
  for (const int sweeps : {0, 3}) {
    SampleOptions options;
    options.target_count = 2500;
    options.use_adaptive_radius = false;
    options.relax_sweeps = sweeps;
    auto set = sample(mesh, options);
    ASSERT_TRUE(set.has_value()) << set.error().message;
    EXPECT_LE(std::abs(static_cast<double>(set->points.size()) - 2500.0), 25.0);
    const Exact figures = exact_figures(set->points);
    std::printf("%-16s N=%zu relax %d: rho %.3f coverage %.3f worst pair %.4f (exact)\n", GetParam(),
                set->points.size(), sweeps, figures.rho, figures.coverage, figures.worst_pair);
    EXPECT_GE(figures.worst_pair, 1.0 - 1e-5) << "two disks overlap";
    EXPECT_GE(figures.rho, sweeps > 0 ? 0.75 : 0.70);
    EXPECT_LE(figures.coverage, 1.3);
  }
}

INSTANTIATE_TEST_SUITE_P(Squares, PlanarExact, ::testing::Values("strip_plane", "random_delaunay"));

}  // namespace
}  // namespace bluedart::core
