// Midpoint subdivision: counts, area, locations on the input, the direct-graph variant, and
// the dithered mode.
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"

namespace bluedart::core {
namespace {

TriangleMesh input(const char* name = "holed_box", int resolution = 3) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value());
  return check_mesh(*mesh)->mesh;
}

Eigen::Vector3d position_of(const TriangleMesh& mesh, const SurfaceLocation& location) {
  const auto& f = mesh.faces[location.face];
  return location.barycentric[0] * mesh.positions[f[0]] +
         location.barycentric[1] * mesh.positions[f[1]] +
         location.barycentric[2] * mesh.positions[f[2]];
}

std::set<std::pair<std::uint32_t, std::uint32_t>> edge_set(const SurfaceGraph& graph) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      edges.insert({v, graph.neighbors[e]});
    }
  }
  return edges;
}

TEST(Subdivision, CountsAreaAndLocations) {
  const TriangleMesh mesh = input();
  for (const bool dithered : {false, true}) {
    SubdivisionOptions options;
    options.dithered = dithered;
    options.seed = 5;
    const SubdividedMesh sub = subdivide(mesh, 2, options);
    EXPECT_EQ(sub.mesh.faces.size(), mesh.faces.size() * 16);
    EXPECT_EQ(sub.parent_face.size(), sub.mesh.faces.size());
    EXPECT_NEAR(surface_area(sub.mesh), surface_area(mesh), 1e-9 * surface_area(mesh));
    // Euler characteristic is kept (closed genus-1 box: 0).
    const auto checked = check_mesh(sub.mesh);
    ASSERT_TRUE(checked.has_value());
    EXPECT_EQ(checked->report.boundary_edges, 0u);
    EXPECT_EQ(checked->report.non_manifold_edges, 0u);
    int by_support[4] = {0, 0, 0, 0};
    for (std::size_t v = 0; v < sub.mesh.positions.size(); ++v) {
      const SurfaceLocation& location = sub.location[v];
      EXPECT_NEAR((position_of(mesh, location) - sub.mesh.positions[v]).norm(), 0, 1e-6);
      EXPECT_NEAR(location.barycentric.sum(), 1.0f, 1e-5f);
      ++by_support[location.support_size()];
    }
    EXPECT_EQ(by_support[1], static_cast<int>(mesh.positions.size()));
    EXPECT_GT(by_support[2], 0);
    EXPECT_GT(by_support[3], 0);  // two levels put vertices inside input faces
  }
}

TEST(Subdivision, DirectGraphEqualsGraphOfSubdividedMesh) {
  const TriangleMesh mesh = input("torus", 6);
  for (const int levels : {0, 1, 3}) {
    SubdivisionOptions options;
    options.dithered = true;
    options.seed = 11;
    const SubdividedMesh sub = subdivide(mesh, levels, options);
    const SamplingDomain direct = subdivide_to_graph(mesh, levels, options);
    EXPECT_EQ(direct.positions, sub.mesh.positions) << levels;
    EXPECT_EQ(direct.stats.face_count, sub.mesh.faces.size());
    EXPECT_EQ(direct.stats.vertex_count, sub.mesh.positions.size());
    EXPECT_EQ(direct.stats.levels, levels);
    EXPECT_EQ(edge_set(direct.graph), edge_set(build_graph(sub.mesh))) << levels;
  }
}

TEST(Subdivision, DitherMovesVerticesAlongTheirEdges) {
  const TriangleMesh mesh = input("cube", 2);
  SubdivisionOptions plain;
  SubdivisionOptions dithered;
  dithered.dithered = true;
  dithered.seed = 3;
  const SubdividedMesh a = subdivide(mesh, 1, plain);
  const SubdividedMesh b = subdivide(mesh, 1, dithered);
  const SubdividedMesh c = subdivide(mesh, 1, dithered);
  ASSERT_EQ(a.mesh.positions.size(), b.mesh.positions.size());
  EXPECT_EQ(b.mesh.positions, c.mesh.positions);  // same seed, same grid
  int moved = 0;
  for (std::size_t v = mesh.positions.size(); v < a.mesh.positions.size(); ++v) {
    moved += (a.mesh.positions[v] - b.mesh.positions[v]).norm() > 1e-9;
    // Still on the same input edge: same support.
    EXPECT_EQ(a.location[v].support_size(), b.location[v].support_size());
  }
  EXPECT_GT(moved, static_cast<int>(a.mesh.positions.size() - mesh.positions.size()) / 2);
}

TEST(Subdivision, PlanFollowsTheRulesAndTheBudget) {
  const TriangleMesh mesh = input("cube", 2);  // 48 faces
  SubdivisionOptions options;
  options.min_radius_in_edges = 0;
  SubdivisionPlan plan = plan_subdivision(mesh, 0, options);
  // Area rule: 48 * 4^L >= 1 / 2.5e-5 = 40000 -> L = 5.
  EXPECT_EQ(plan.levels, 5);
  EXPECT_FALSE(plan.budget_limited);
  options.max_vertices = 2000;
  plan = plan_subdivision(mesh, 0, options);
  EXPECT_TRUE(plan.budget_limited);
  EXPECT_LE(subdivide(mesh, plan.levels, options).mesh.positions.size(), 2000u);
  // Edge rule: a radius of 1/64 of the cube with 2.5 edges per radius needs edges <= 1/160.
  options = {};
  options.max_mean_face_area_fraction = 1;
  plan = plan_subdivision(mesh, 1.0 / 64, options);
  const SubdividedMesh sub = subdivide(mesh, plan.levels, options);
  double edge_sum = 0;
  for (const auto& f : sub.mesh.faces)
    edge_sum += (sub.mesh.positions[f[0]] - sub.mesh.positions[f[1]]).norm();
  EXPECT_LE(edge_sum / sub.mesh.faces.size(),
            1.0 / 64 / 2.5 * 1.5);  // mean edge, margin for diagonals
}

}  // namespace
}  // namespace bluedart::core
