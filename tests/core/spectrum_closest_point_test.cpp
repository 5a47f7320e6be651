// The analysis's point location pieces: the closest point on a triangle against an exact
// brute force (plane projection or the nearest of the three edges), and the face grid's query
// against a scan of every face.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"

namespace bluedart::core {
namespace {

using Eigen::Vector3d;

Vector3d closest_on_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double length_squared = ab.squaredNorm();
  if (!(length_squared > 0)) return a;
  const double t = std::clamp((p - a).dot(ab) / length_squared, 0.0, 1.0);
  return a + t * ab;
}

// Exact distance from p to the triangle abc: the projection onto its plane when it falls
// inside, else the nearest point of the three edges.
double brute_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  double best =
      std::min({(closest_on_segment(p, a, b) - p).norm(), (closest_on_segment(p, b, c) - p).norm(),
                (closest_on_segment(p, c, a) - p).norm()});
  const Vector3d normal = (b - a).cross(c - a);
  if (normal.norm() > 1e-12) {
    const Vector3d n = normal.normalized();
    const Vector3d q = p - (p - a).dot(n) * n;
    const bool inside = (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 &&
                        (a - c).cross(q - c).dot(n) >= 0;
    if (inside) best = std::min(best, (q - p).norm());
  }
  return best;
}

TEST(SpectrumClosestPoint, TriangleMatchesBruteForce) {
  std::mt19937_64 random(17);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  auto point = [&] { return Vector3d(coordinate(random), coordinate(random), coordinate(random)); };
  for (int trial = 0; trial < 20000; ++trial) {
    const Vector3d a = point();
    const Vector3d b = point();
    // Every 10th triangle is a sliver: c close to the line ab.
    const Vector3d c = trial % 10 == 0 ? Vector3d(a + 0.37 * (b - a) + 1e-4 * point()) : point();
    const Vector3d p = 2.0 * point();
    const Vector3d q = detail::closest_point_on_triangle(p, a, b, c);
    const double expected = brute_distance(p, a, b, c);
    EXPECT_NEAR((q - p).norm(), expected, 1e-9) << "trial " << trial;
    // q lies on the triangle: as far from it as rounding allows.
    EXPECT_LT(brute_distance(q, a, b, c), 1e-9) << "trial " << trial;
  }
}

TEST(SpectrumClosestPoint, VerticesAndEdgesAreTheirOwnClosestPoints) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(detail::closest_point_on_triangle(Vector3d(-1, -1, 0), a, b, c), a);
  EXPECT_EQ(detail::closest_point_on_triangle(Vector3d(2, -0.5, 3), a, b, c), b);
  EXPECT_EQ(detail::closest_point_on_triangle(Vector3d(-0.5, 2, -3), a, b, c), c);
  EXPECT_TRUE(detail::closest_point_on_triangle(Vector3d(0.5, -2, 1), a, b, c)
                  .isApprox(Vector3d(0.5, 0, 0)));
  EXPECT_TRUE(detail::closest_point_on_triangle(Vector3d(0.25, 0.25, 5), a, b, c)
                  .isApprox(Vector3d(0.25, 0.25, 0)));
}

double mean_edge(const TriangleMesh& mesh) {
  double total = 0;
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      total += (mesh.positions[face[k]] - mesh.positions[face[(k + 1) % 3]]).norm();
    }
  }
  return total / (3.0 * double(mesh.faces.size()));
}

// Every face within `radius` of the query is visited, and the nearest visited face is the
// nearest face of the mesh.
TEST(SpectrumFaceGrid, QueryFindsEveryFaceWithinTheRadius) {
  for (const char* name : {"sphere", "holed_box", "torus", "cad_cylinder"}) {
    auto made = make_shape(name, 10);
    ASSERT_TRUE(made.has_value()) << name;
    const TriangleMesh mesh = check_mesh(*made)->mesh;
    const double edge = mean_edge(mesh);
    const detail::FaceGrid grid(mesh, edge);
    const BoundingBox box = bounding_box(mesh);
    std::mt19937_64 random(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 300; ++trial) {
      Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = box.min[k] + unit(random) * (box.max[k] - box.min[k]);
      const double radius = (trial % 3 + 1) * 0.5 * edge;
      std::set<FaceIndex> visited;
      grid.query(p, radius, [&](FaceIndex f) { visited.insert(f); });
      double nearest_all = std::numeric_limits<double>::infinity();
      double nearest_visited = nearest_all;
      for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
        const double distance = (detail::closest_point_on_face(mesh, f, p) - p).norm();
        nearest_all = std::min(nearest_all, distance);
        if (visited.contains(f)) nearest_visited = std::min(nearest_visited, distance);
        if (distance <= radius) {
          EXPECT_TRUE(visited.contains(f)) << name << " trial " << trial << " face " << f;
        }
      }
      if (nearest_all <= radius) EXPECT_EQ(nearest_visited, nearest_all) << name;
    }
  }
}

}  // namespace
}  // namespace bluedart::core
