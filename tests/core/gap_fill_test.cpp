// The gap fill's face test (core/src/sampling/gap_fill.h, corner_disks_cover): when it says
// the corners' disks cover a triangle, no point of the triangle lies outside all of them (checked
// on dense points, on random triangles and radii); it decides the cases a hand computation
// settles (an equilateral triangle's centroid lies 1 / sqrt(3) of a side from each corner); and it
// misses few of the covered triangles (those it leaves undecided are only tested point by point
// by the fill, so a miss costs time, never samples).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "common/random.h"
#include "sampling/gap_fill.h"

namespace bluedart::core::detail {
namespace {

bool covers(const std::array<Eigen::Vector3d, 3>& triangle, const std::array<double, 3>& radii) {
  return corner_disks_cover({&triangle[0], &triangle[1], &triangle[2]}, radii);
}

// The largest over `points` uniform points of the triangle (and its corners and side midpoints)
// of min_k |p - c_k| - r_k over the disks with r_k > 0: negative when every point is covered.
double largest_gap(const std::array<Eigen::Vector3d, 3>& triangle,
                   const std::array<double, 3>& radii, RandomEngine& random, int points) {
  auto gap = [&](const Eigen::Vector3d& p) {
    double lowest = INFINITY;
    for (int k = 0; k < 3; ++k) {
      if (radii[k] > 0) lowest = std::min(lowest, (p - triangle[k]).norm() - radii[k]);
    }
    return lowest;
  };
  double largest = -INFINITY;
  for (int k = 0; k < 3; ++k) {
    largest = std::max(largest, gap(triangle[k]));
    largest = std::max(largest, gap(0.5 * (triangle[k] + triangle[(k + 1) % 3])));
  }
  for (int i = 0; i < points; ++i) {
    const double r1 = std::sqrt(unit_draw(random));
    const double r2 = unit_draw(random);
    largest = std::max(
        largest, gap((1 - r1) * triangle[0] + r1 * (1 - r2) * triangle[1] + r1 * r2 * triangle[2]));
  }
  return largest;
}

TEST(GapFillCover, EquilateralTriangleByHand) {
  const std::array<Eigen::Vector3d, 3> triangle = {
      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.5, std::sqrt(0.75), 0)};
  const double circumradius = 1 / std::sqrt(3.0);
  EXPECT_TRUE(covers(triangle, {1.01 * circumradius, 1.01 * circumradius, 1.01 * circumradius}));
  EXPECT_FALSE(covers(triangle, {0.99 * circumradius, 0.99 * circumradius, 0.99 * circumradius}));
  // One disk as large as the longest side covers the whole triangle alone.
  EXPECT_TRUE(covers(triangle, {1.01, -0.2, 0}));
  EXPECT_FALSE(covers(triangle, {0.99, -0.2, 0}));
  // Two disks that meet on their side but leave the third corner out.
  EXPECT_FALSE(covers(triangle, {0.6, 0.6, 0}));
  EXPECT_FALSE(covers(triangle, {-1, -1, -1}));
}

TEST(GapFillCover, NeverClaimsAnUncoveredTriangleAndMissesFew) {
  RandomEngine random(20);
  int covered = 0;  // by the dense points, with a margin of 1% of the longest side
  int decided = 0;  // of those, by corner_disks_cover
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<Eigen::Vector3d, 3> triangle;
    for (auto& corner : triangle) {
      corner = {unit_draw(random), unit_draw(random), 0.3 * unit_draw(random)};
      corner += Eigen::Vector3d(100, -50, 7);  // away from the origin, as meshes may be
    }
    const double longest =
        std::max({(triangle[0] - triangle[1]).norm(), (triangle[1] - triangle[2]).norm(),
                  (triangle[2] - triangle[0]).norm()});
    std::array<double, 3> radii;
    for (double& radius : radii) radius = (1.1 * unit_draw(random) - 0.1) * longest;
    const bool claimed = covers(triangle, radii);
    const double gap = largest_gap(triangle, radii, random, 4000);
    if (claimed) {
      EXPECT_LT(gap, 0) << "trial " << trial << ": a point outside every disk";
    }
    if (gap < -0.01 * longest) {
      ++covered;
      decided += claimed ? 1 : 0;
    }
  }
  ASSERT_GT(covered, 300);
  EXPECT_GE(decided, covered * 99 / 100) << decided << " of " << covered;
}

// A flat input in the adaptive mode has one radius factor everywhere (eq. 4 gives 3): its
// radius field is uniform, so the gap fill tries as many points per face as with --uniform
// and the count model expects that fill (both ask has_uniform_radius). The two modes then
// throw the same disks: the same samples at the same radii. (Until both asked the same
// question, the fill took 7 trials there while the count was modelled for 24.)
TEST(GapFillCount, FlatInputsFillAsInTheUniformMode) {
  for (const char* name : {"plane", "strip_plane", "random_delaunay"}) {
    const auto mesh = make_shape(name, 24);
    ASSERT_TRUE(mesh.has_value()) << name;
    for (const std::uint64_t seed : {1}) {
      SampleOptions options;
      options.target_count = 800;
      options.seed = seed;
      const auto adaptive = sample(*mesh, options);
      options.use_adaptive_radius = false;
      const auto uniform = sample(*mesh, options);
      ASSERT_TRUE(adaptive.has_value()) << adaptive.error().message;
      ASSERT_TRUE(uniform.has_value()) << uniform.error().message;
      EXPECT_EQ(adaptive->report.gap_fills, uniform->report.gap_fills) << name << " seed " << seed;
      ASSERT_EQ(adaptive->points.size(), uniform->points.size()) << name << " seed " << seed;
      double farthest = 0;
      for (std::size_t i = 0; i < adaptive->points.size(); ++i) {
        farthest = std::max(farthest,
                            (adaptive->points.positions[i] - uniform->points.positions[i]).norm());
      }
      EXPECT_LT(farthest, 1e-9) << name << " seed " << seed;
    }
  }
}

}  // namespace
}  // namespace bluedart::core::detail
