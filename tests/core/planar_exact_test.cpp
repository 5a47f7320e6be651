// The sampler judged with exact geodesics on its planar CAD- and scan-style shapes: on the unit
// square, whatever its tessellation (long zigzag strips, random Delaunay with face areas
// varying 10^3-10^5x), the geodesic is the straight line. So rho, coverage and the no-overlap
// guarantee are checked here with no approximation at all: without and with the gap fill
// between M_sub's vertices, and with the relaxation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"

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
  int cell(double v) const {
    return std::clamp(static_cast<int>(std::floor(v * cells_)), 0, cells_ - 1);
  }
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
      farthest = std::max(
          farthest, index.nearest(static_cast<double>(i) / kGrid, static_cast<double>(j) / kGrid));
    }
  }
  figures.coverage = farthest / d_min;
  return figures;
}

class PlanarExact : public ::testing::TestWithParam<const char*> {};

// Whether (x, y) lies in the triangle `face` of the planar mesh (within rounding).
bool in_face(const TriangleMesh& mesh, FaceIndex face, const Eigen::Vector3d& p) {
  const auto& f = mesh.faces[face];
  const Eigen::Vector3d& a = mesh.positions[f[0]];
  const Eigen::Vector3d& b = mesh.positions[f[1]];
  const Eigen::Vector3d& c = mesh.positions[f[2]];
  auto cross = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
    return (v.x() - u.x()) * (w.y() - u.y()) - (v.y() - u.y()) * (w.x() - u.x());
  };
  const double area = cross(a, b, c);
  const double tolerance = 1e-9 * std::abs(area) + 1e-15;
  const double s0 = cross(b, c, p) * area;
  const double s1 = cross(c, a, p) * area;
  const double s2 = cross(a, b, p) * area;
  return s0 >= -tolerance && s1 >= -tolerance && s2 >= -tolerance;
}

TEST_P(PlanarExact, BlueNoiseInExactGeodesics) {
  const TriangleMesh mesh = *make_shape(GetParam(), 24);
  struct Config {
    bool fill;
    int sweeps;
  };
  Exact without_fill;
  Exact with_fill;
  for (const Config config : {Config{false, 0}, Config{true, 0}, Config{true, 3}}) {
    SampleOptions options;
    options.target_count = 2500;
    options.use_adaptive_radius = false;
    options.fill_gaps = config.fill;
    options.relax_sweeps = config.sweeps;
    auto set = sample(mesh, options);
    ASSERT_TRUE(set.has_value()) << set.error().message;
    EXPECT_LE(std::abs(static_cast<double>(set->points.size()) - 2500.0), 25.0);
    const Exact figures = exact_figures(set->points);
    std::printf(
        "%-16s N=%zu fill %d relax %d: rho %.3f coverage %.3f worst pair %.4f, %zu gap fills (exact)\n",
        GetParam(), set->points.size(), config.fill, config.sweeps, figures.rho, figures.coverage,
        figures.worst_pair, set->report.gap_fills);
    EXPECT_GE(figures.worst_pair, 1.0 - 1e-5) << "two disks overlap";
    EXPECT_LE(figures.coverage, 1.3);
    for (std::size_t i = 0; i < set->points.size(); ++i) {
      ASSERT_TRUE(in_face(mesh, set->points.source_faces[i], set->points.positions[i]))
          << "sample " << i << " is not in its source face " << set->points.source_faces[i];
    }
    if (!config.fill) {
      EXPECT_EQ(set->report.gap_fills, 0u);
      EXPECT_GE(figures.rho, 0.70);
      without_fill = figures;
    } else if (config.sweeps == 0) {
      // The fill packs more samples at a radius, so the radius at N grows: the tightest pair
      // is farther apart and the largest hole smaller than without it.
      EXPECT_GT(set->report.gap_fills, 0u);
      EXPECT_GE(figures.rho, 0.75);
      EXPECT_GT(figures.rho, without_fill.rho + 0.005);
      EXPECT_LT(figures.coverage, without_fill.coverage);
      with_fill = figures;
    } else {
      // The relaxation (gap fills included) never closes the tightest gap.
      EXPECT_GT(set->report.gap_fills, 0u);
      EXPECT_GE(figures.rho, with_fill.rho - 1e-6);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Squares, PlanarExact, ::testing::Values("strip_plane", "random_delaunay"));

}  // namespace
}  // namespace bluedart::core
