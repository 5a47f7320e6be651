// The refined sampling domain: edge bound, vertices on the input, budget, cancellation,
// determinism, and distances close to the plane's straight lines on badly shaped input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/domain/refinement.h"
#include "bluedart/core/mesh/shapes.h"
#include "sampling_checks.h"

namespace bluedart::core {
namespace {

TriangleMesh shape(const char* name, int resolution = 24) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value()) << name;
  return *mesh;
}

SamplingDomain refine(const TriangleMesh& mesh, RefinementOptions options) {
  auto domain = refine_domain(mesh, options);
  EXPECT_TRUE(domain.has_value()) << (domain ? "" : domain.error().message);
  return domain ? *domain : SamplingDomain{};
}

TEST(Refinement, NoEdgeLongerThanTheTargetAndVerticesOnTheInput) {
  for (const char* name : {"cad_cylinder", "box12", "bracket", "strip_plane", "torus"}) {
    const TriangleMesh mesh = shape(name);
    RefinementOptions options;
    options.max_edge_length = 0.05;
    options.delaunay_flips = false;  // before the flips every edge is a straight split segment
    options.unfolded_edges = false;
    const SamplingDomain domain = refine(mesh, options);
    EXPECT_FALSE(domain.stats.budget_limited) << name;
    EXPECT_LE(domain.stats.max_edge_length, 0.05) << name;
    for (std::size_t e = 0; e < domain.graph.neighbors.size(); ++e) {
      ASSERT_LE(domain.graph.lengths[e], 0.05f * (1 + 1e-6f)) << name;
    }
    // Each input vertex is a vertex of the domain, unmoved, located at its corner; every
    // vertex is where its location says.
    std::vector<int> found(mesh.positions.size(), 0);
    for (std::size_t v = 0; v < domain.positions.size(); ++v) {
      const SurfaceLocation& at = domain.location[v];
      if (at.support_size() != 1) continue;
      for (int k = 0; k < 3; ++k) {
        if (at.barycentric[k] != 1.0f) continue;
        const VertexIndex corner = mesh.faces[at.face][k];
        ++found[corner];
        ASSERT_EQ(domain.positions[v], mesh.positions[corner]) << name;
      }
    }
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      ASSERT_EQ(found[v], 1) << name << " input vertex " << v;
    for (std::size_t v = 0; v < domain.positions.size(); v += 7) {
      const SurfaceLocation& at = domain.location[v];
      const auto& f = mesh.faces[at.face];
      const Eigen::Vector3d from_location = at.barycentric[0] * mesh.positions[f[0]] +
                                            at.barycentric[1] * mesh.positions[f[1]] +
                                            at.barycentric[2] * mesh.positions[f[2]];
      EXPECT_LT((from_location - domain.positions[v]).norm(), 1e-5) << name << " vertex " << v;
      EXPECT_LT(testing::distance_to_mesh(mesh, domain.positions[v]), 1e-9) << name;
    }
  }
}

TEST(Refinement, VertexAreasAddUpToTheSurface) {
  for (const char* name : {"cad_cylinder", "box12", "random_delaunay", "torus"}) {
    const TriangleMesh mesh = shape(name);
    RefinementOptions options;
    options.max_edge_length = 0.05;
    const SamplingDomain domain = refine(mesh, options);
    ASSERT_EQ(domain.vertex_area.size(), domain.positions.size()) << name;
    double total = 0;
    for (const float area : domain.vertex_area) {
      EXPECT_GE(area, 0.0f) << name;
      total += area;
    }
    // Splits cut input faces and intrinsic flips keep area: the total is the input's.
    EXPECT_NEAR(total, surface_area(mesh), 1e-4 * surface_area(mesh)) << name;
  }
}

// A budget half of what the refinement needs, whichever way it finds that out (sliver inputs
// need several times the vertex count estimated from their area).
TEST(Refinement, AHalfBudgetStopsItEvenlyOnAnyTessellation) {
  for (const char* name : {"cad_cylinder", "bracket", "box12", "strip_plane"}) {
    const TriangleMesh mesh = shape(name);
    RefinementOptions options;
    options.max_edge_length = 0.03;
    const std::size_t needed = refine(mesh, options).positions.size();
    options.max_vertices = needed / 2;
    const SamplingDomain domain = refine(mesh, options);
    EXPECT_TRUE(domain.stats.budget_limited) << name;
    EXPECT_EQ(domain.positions.size(), needed / 2) << name;
    // Even: half the vertices give edges about sqrt(2) h everywhere, not h in one part of the
    // mesh and the input's long edges in another.
    double input_longest = 0;
    for (const auto& f : mesh.faces) {
      for (int k = 0; k < 3; ++k) {
        input_longest =
            std::max(input_longest, (mesh.positions[f[k]] - mesh.positions[f[(k + 1) % 3]]).norm());
      }
    }
    ASSERT_GT(input_longest, 4 * 0.03) << name;
    EXPECT_GT(domain.stats.max_edge_length, 0.03) << name;
    EXPECT_LT(domain.stats.max_edge_length, 2 * 0.03) << name;
  }
}

TEST(Refinement, TheBudgetStopsItEvenly) {
  const TriangleMesh mesh = shape("box12");
  RefinementOptions options;
  options.max_edge_length = 0.01;
  options.max_vertices = 5000;
  options.delaunay_flips = false;
  options.unfolded_edges = false;
  const SamplingDomain domain = refine(mesh, options);
  EXPECT_TRUE(domain.stats.budget_limited);
  EXPECT_EQ(domain.positions.size(), 5000u);
  EXPECT_GT(domain.stats.max_edge_length, 0.01);
  // Longest first: what is left is even, no edge much longer than the reported one.
  float longest = 0;
  for (const float length : domain.graph.lengths) longest = std::max(longest, length);
  EXPECT_LE(longest, domain.stats.max_edge_length * (1 + 1e-6));
  EXPECT_GT(longest, 0.5 * domain.stats.max_edge_length);
}

// On planar inputs tessellated badly (strips, a random Delaunay of wildly varying density,
// fans), graph distances over the refined, flipped domain with unfolded edges come close to
// the straight lines: the domain no longer inherits the input's triangles.
TEST(Refinement, GraphDistancesFollowStraightLinesOnBadPlanarTessellations) {
  for (const char* name : {"strip_plane", "random_delaunay"}) {
    const TriangleMesh mesh = shape(name);
    RefinementOptions options;
    options.max_edge_length = 0.02;
    const SamplingDomain domain = refine(mesh, options);
    EXPECT_GT(domain.stats.flips, 0u) << name;
    double worst = 0;
    double sum = 0;
    int count = 0;
    std::mt19937 random(3);
    for (int source_pick = 0; source_pick < 5; ++source_pick) {
      const auto source = static_cast<std::uint32_t>(random() % domain.positions.size());
      const auto dist = testing::graph_distances(domain.graph, source, 0.4);
      for (std::size_t v = 0; v < dist.size(); ++v) {
        const double straight = (domain.positions[v] - domain.positions[source]).norm();
        if (!std::isfinite(dist[v]) || straight < 0.1) continue;
        worst = std::max(worst, dist[v] / straight - 1);
        sum += dist[v] / straight - 1;
        ++count;
      }
    }
    ASSERT_GT(count, 100) << name;
    std::printf("%s: graph over straight line, worst %.3f, mean %.4f\n", name, worst, sum / count);
    EXPECT_LT(worst, 0.08) << name;
    EXPECT_LT(sum / count, 0.02) << name;
    // And without flips and unfolded edges the same graph is markedly worse.
    options.delaunay_flips = false;
    options.unfolded_edges = false;
    const SamplingDomain plain = refine(mesh, options);
    double plain_worst = 0;
    const auto dist = testing::graph_distances(plain.graph, 0, 0.4);
    for (std::size_t v = 0; v < dist.size(); ++v) {
      const double straight = (plain.positions[v] - plain.positions[0]).norm();
      if (std::isfinite(dist[v]) && straight >= 0.1)
        plain_worst = std::max(plain_worst, dist[v] / straight - 1);
    }
    EXPECT_GT(plain_worst, worst) << name;
  }
}

TEST(Refinement, SameSeedSameDomainOtherSeedOther) {
  const TriangleMesh mesh = shape("bracket");
  RefinementOptions options;
  options.max_edge_length = 0.05;
  options.seed = 4;
  const SamplingDomain a = refine(mesh, options);
  const SamplingDomain b = refine(mesh, options);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.graph.neighbors, b.graph.neighbors);
  options.seed = 5;
  EXPECT_NE(refine(mesh, options).positions, a.positions);
}

TEST(Refinement, ProgressIsReportedAndCancelStops) {
  const TriangleMesh mesh = shape("cad_cylinder");
  RefinementOptions options;
  options.max_edge_length = 0.004;
  int calls = 0;
  double last = 0;
  bool monotone = true;
  options.progress = [&](double fraction) {
    monotone = monotone && fraction >= last;
    last = fraction;
    return ++calls < 5;
  };
  const auto result = refine_domain(mesh, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kCancelled);
  EXPECT_EQ(calls, 5);
  EXPECT_TRUE(monotone);
}

TEST(Refinement, BadOptionsAreNamed) {
  const TriangleMesh mesh = shape("box12");
  for (const auto& [options, field] :
       {std::pair{RefinementOptions{.max_edge_length = 0}, "max_edge_length"},
        std::pair{RefinementOptions{.max_edge_length = NAN}, "max_edge_length"},
        std::pair{RefinementOptions{.max_vertices = 2}, "max_vertices"},
        std::pair{RefinementOptions{.dither_amount = 0.5}, "dither_amount"}}) {
    const auto result = refine_domain(mesh, options);
    ASSERT_FALSE(result.has_value()) << field;
    EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(result.error().message.find(field), std::string::npos) << result.error().message;
  }
}

}  // namespace
}  // namespace bluedart::core
