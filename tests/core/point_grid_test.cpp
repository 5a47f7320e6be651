// The point grid (core/src/sampling/point_grid.h): around(p) reports every point within one cell
// side of p (the brute-force neighbours are a subset of what it visits; it may visit others,
// e.g. where two cells' hashed keys collide), and erase removes exactly the point erased.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "sampling/point_grid.h"

namespace bluedart::core::detail {
namespace {

std::vector<Eigen::Vector3d> random_points(int count, double extent, std::uint32_t seed) {
  std::mt19937 random(seed);  // test data only: any generator will do
  std::uniform_real_distribution<double> coordinate(-extent, extent);
  std::vector<Eigen::Vector3d> points(count);
  for (auto& p : points) p = {coordinate(random), coordinate(random), coordinate(random)};
  return points;
}

TEST(PointGrid, FindsEveryNeighbourWithinOneCell) {
  for (const double cell : {0.05, 0.2, 1.0}) {
    const auto points = random_points(2000, 1.0, 11);
    PointGrid grid(cell);
    for (std::uint32_t i = 0; i < points.size(); ++i) grid.insert(i, points[i]);
    const auto queries = random_points(200, 1.2, 12);
    for (const auto& q : queries) {
      std::vector<std::uint32_t> visited;
      grid.around(q, [&](std::uint32_t id) { visited.push_back(id); });
      const std::set<std::uint32_t> unique(visited.begin(), visited.end());
      for (std::uint32_t i = 0; i < points.size(); ++i) {
        if ((points[i] - q).norm() <= cell) {
          ASSERT_TRUE(unique.count(i)) << "point " << i << " within " << cell << " missed";
        }
      }
    }
  }
}

TEST(PointGrid, NegativeCoordinatesAndCellBoundaries) {
  PointGrid grid(1.0);
  grid.insert(0, {-0.5, -0.5, -0.5});
  grid.insert(1, {0.5, 0.5, 0.5});
  grid.insert(2, {-1.0, 0.0, 0.0});  // exactly on a cell boundary
  std::set<std::uint32_t> seen;
  grid.around({0.0, 0.0, 0.0}, [&](std::uint32_t id) { seen.insert(id); });
  EXPECT_EQ(seen, (std::set<std::uint32_t>{0, 1, 2}));
}

TEST(PointGrid, EraseAndResetRemovePoints) {
  PointGrid grid(0.5);
  grid.insert(7, {0.1, 0.1, 0.1});
  grid.insert(8, {0.2, 0.1, 0.1});
  grid.erase(7, {0.1, 0.1, 0.1});
  std::vector<std::uint32_t> seen;
  grid.around({0.1, 0.1, 0.1}, [&](std::uint32_t id) { seen.push_back(id); });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{8}));
  grid.reset(0.25);
  seen.clear();
  grid.around({0.1, 0.1, 0.1}, [&](std::uint32_t id) { seen.push_back(id); });
  EXPECT_TRUE(seen.empty());
}

}  // namespace
}  // namespace bluedart::core::detail
