// Properties of the dart thrower: samples on the surface, patch spacing checked by an
// independent Dijkstra, counts, determinism, maximality, features kept.
#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "sampling_checks.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

using testing::distance_to_mesh;
using testing::expect_patch_spacing;
using testing::locate_samples;
using testing::point_triangle_distance;
using testing::SampledGraph;

TriangleMesh shape(const char* name, int resolution = 12) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value()) << name;
  return *mesh;
}

// The paper's domain and metric (uniform midpoint levels, M_sub's edges, graph distance
// alone), whose invariants these tests check in M_sub's own graph; the default domain is
// judged in a reference metric by spacing_reference_test.
SampleOptions levels(SampleOptions options) {
  options.domain.kind = DomainKind::kSubdivisionLevels;
  options.domain.unfolded_edges = false;
  options.chord_test = false;
  return options;
}

SampleSet run(const TriangleMesh& mesh, SampleOptions options) {
  auto result = sample(mesh, options);
  EXPECT_TRUE(result.has_value()) << (result ? "" : result.error().message);
  return result ? *result : SampleSet{};
}

TEST(Sampler, SamplesLieOnTheInputSurface) {
  std::size_t gap_fills = 0;  // samples between M_sub's vertices, checked here too
  for (const char* name : {"cube", "torus", "holed_box", "cylinder"}) {
    const TriangleMesh mesh = shape(name, 8);
    SampleOptions options;
    options.target_count = 300;
    const SampleSet set = run(mesh, options);
    ASSERT_GT(set.points.size(), 0u) << name;
    const double scale = bounding_box(mesh).diagonal();
    for (std::size_t i = 0; i < set.points.size(); ++i) {
      EXPECT_LT(distance_to_mesh(mesh, set.points.positions[i]), 1e-9 * scale) << name << " " << i;
      // The source face holds the sample.
      const auto& f = mesh.faces[set.points.source_faces[i]];
      EXPECT_LT(point_triangle_distance(set.points.positions[i], mesh.positions[f[0]],
                                        mesh.positions[f[1]], mesh.positions[f[2]]),
                1e-9 * scale);
      EXPECT_NEAR(set.points.normals[i].norm(), 1.0, 1e-9);
    }
    gap_fills += set.report.gap_fills;
  }
  EXPECT_GT(gap_fills, 0u);
}

TEST(Sampler, SourceFacesIndexTheCallersMesh) {
  // Faces dropped by the check (a degenerate one first, a duplicate later) must not shift the
  // source face numbers reported to the caller.
  TriangleMesh mesh = shape("cube", 4);
  mesh.faces.insert(mesh.faces.begin(), {0, 0, 1});
  mesh.faces.push_back(mesh.faces[5]);
  SampleOptions options;
  options.target_count = 200;
  const SampleSet set = run(mesh, options);
  ASSERT_GT(set.points.size(), 0u);
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const auto& f = mesh.faces[set.points.source_faces[i]];
    EXPECT_LT(point_triangle_distance(set.points.positions[i], mesh.positions[f[0]],
                                      mesh.positions[f[1]], mesh.positions[f[2]]),
              1e-12);
    EXPECT_NE(set.points.source_faces[i], 0u);  // the degenerate face holds nothing
  }
}

TEST(Sampler, PatchesNeverOverlapUniform) {
  SampleOptions options = levels({});
  options.target_count = 400;
  options.use_adaptive_radius = false;
  const TriangleMesh mesh = shape("torus", 12);
  expect_patch_spacing(mesh, run(mesh, options), options);
}

TEST(Sampler, PatchesNeverOverlapAdaptiveWithFeatures) {
  SampleOptions options = levels({});
  options.target_count = 400;
  for (const char* name : {"holed_box", "cylinder"}) {
    const TriangleMesh mesh = shape(name, 8);
    expect_patch_spacing(mesh, run(mesh, options), options);
  }
}

TEST(Sampler, ResultIsMaximalOnTheGrid) {
  // No vertex of M_sub could take one more sample: every vertex lies within R(s) + R of some
  // sample s.
  SampleOptions options = levels({});
  options.target_count = 300;
  options.use_adaptive_radius = false;
  options.count_tolerance = 0.05;
  const TriangleMesh mesh = shape("sphere", 8);
  const SampleSet set = run(mesh, options);
  ASSERT_FALSE(set.report.truncated);
  const SampledGraph located = locate_samples(mesh, set, options);
  const auto distances = [&](int source, double limit) {
    return located.graph.distances(source, limit);
  };
  EXPECT_EQ(testing::free_vertices(set, located.sample_vertex, located.graph.positions.size(), 1,
                                   distances),
            0);
  // And not trivially: the same check with 1.8 R finds vertices no disk would block.
  SampleSet shrunk = set;
  for (float& r : shrunk.points.radii) r *= 0.9f;
  EXPECT_GT(testing::free_vertices(shrunk, located.sample_vertex, located.graph.positions.size(), 1,
                                   distances),
            0);
}

// Samples `target` points with unfolded edges and checks the set in that metric; returns the
// subdivision level the sampler chose.
int expect_unfolded_set(const TriangleMesh& mesh, std::size_t target) {
  SampleOptions options = levels({});
  options.target_count = target;
  options.use_adaptive_radius = false;
  options.count_tolerance = 0.05;
  options.domain.unfolded_edges = true;
  const SampleSet set = run(mesh, options);
  EXPECT_FALSE(set.report.truncated);
  EXPECT_LE(std::abs(static_cast<double>(set.points.size()) - double(target)), 0.05 * target);
  // Unfolded distances are at most the plain ones, so the plain-metric bound still holds.
  expect_patch_spacing(mesh, set, options);

  // Spaced and maximal in the unfolded metric, which the plain graph's sets are not bound to
  // be: more than 2R between samples, every vertex within 2R of one.
  auto checked = check_mesh(mesh);
  EXPECT_TRUE(checked.has_value());
  if (!checked) return -1;
  SubdivisionOptions subdivision = subdivision_options(options.domain);
  subdivision.seed ^= options.seed;
  const auto sub = subdivide(checked->mesh, set.report.domain.levels, subdivision);
  const SurfaceGraph graph = build_unfolded_graph(sub.mesh);
  const auto within = [&](int source, double limit) {
    return testing::graph_distances(graph, static_cast<std::uint32_t>(source), limit);
  };
  const SampledGraph located = locate_samples(mesh, set, options);
  EXPECT_EQ(testing::free_vertices(set, located.sample_vertex, graph.vertex_count(), 1, within), 0);
  EXPECT_EQ(testing::spacing_violations(set, located.sample_vertex, within), 0);

  // And it is a different metric: the same seed gives another set than the plain graph.
  options.domain.unfolded_edges = false;
  EXPECT_NE(run(mesh, options).points.positions, set.points.positions);
  return set.report.domain.levels;
}

TEST(Sampler, UnfoldedEdgesKeepSpacingAndAreMaximalInTheirMetric) {
  EXPECT_GT(expect_unfolded_set(shape("sphere", 8), 300), 0);
  // A fine input is M_sub itself (level 0), whose graph is built from the input's own faces.
  EXPECT_EQ(expect_unfolded_set(shape("sphere", 50), 150), 0);
}

TEST(Sampler, NearestNeighboursAreEvenOnAPlane) {
  // On a plane geodesics are straight lines, so the sampler's spacing shows directly in the
  // Euclidean nearest-neighbour distances (in units of d_max, the hexagonal packing's). M_sub's
  // graph overestimates distances; dithering its vertices too far (+-25% of each edge,
  // compounded over four levels) bent its paths enough that some pairs sat at 0.34 d_max and a
  // hundredth of them below 0.52 (median 0.79). The default keeps both far higher.
  const TriangleMesh mesh = shape("plane", 24);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SampleOptions options;
    options.target_count = 2000;
    options.use_adaptive_radius = false;
    options.seed = seed;
    const SampleSet set = run(mesh, options);
    const std::size_t n = set.points.size();
    ASSERT_GT(n, 1900u);
    const double d_max = std::sqrt(2.0 * surface_area(mesh) / (std::sqrt(3.0) * n));
    std::vector<double> nearest(n, INFINITY);
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const double d = (set.points.positions[a] - set.points.positions[b]).norm() / d_max;
        nearest[a] = std::min(nearest[a], d);
        nearest[b] = std::min(nearest[b], d);
      }
    }
    std::sort(nearest.begin(), nearest.end());
    EXPECT_GE(nearest.front(), 0.45) << "seed " << seed;
    EXPECT_GE(nearest[n / 100], 0.57) << "seed " << seed;
    EXPECT_LE(nearest[n / 2], 0.95) << "seed " << seed;  // and not a sparse set either
  }
}

TEST(Sampler, CountWithinOnePercent) {
  for (std::size_t target : {200u, 1000u, 3000u}) {
    for (const char* name : {"torus", "holed_box"}) {
      SampleOptions options;
      options.target_count = target;
      const SampleSet set = run(shape(name, 12), options);
      EXPECT_LE(std::abs(static_cast<double>(set.points.size()) - target), 0.01 * target)
          << name << " N=" << target << " passes=" << set.report.passes;
    }
  }
}

TEST(Sampler, ExactCount) {
  for (std::size_t target : {1u, 17u, 500u, 2001u}) {
    SampleOptions options;
    options.target_count = target;
    options.exact_count = true;
    const SampleSet set = run(shape("cube", 12), options);
    EXPECT_EQ(set.points.size(), target);
    EXPECT_EQ(set.report.output_count, target);
  }
}

TEST(Sampler, SameSeedSameOutputOtherSeedOther) {
  const TriangleMesh mesh = shape("holed_box", 8);
  SampleOptions options;
  options.target_count = 500;
  options.seed = 42;
  const SampleSet first = run(mesh, options);
  const SampleSet again = run(mesh, options);
  ASSERT_EQ(first.points.size(), again.points.size());
  EXPECT_EQ(first.points.positions, again.points.positions);
  EXPECT_EQ(first.points.radii, again.points.radii);
  options.seed = 43;
  const SampleSet other = run(mesh, options);
  EXPECT_NE(first.points.positions, other.points.positions);
}

TEST(Sampler, CubeKeepsCornersAndEdges) {
  const TriangleMesh mesh = shape("cube", 10);
  SampleOptions options;
  options.target_count = 600;
  const SampleSet set = run(mesh, options);
  // Every corner of the cube is a sample, classed as a corner.
  int corners = 0;
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const Eigen::Vector3d p = set.points.positions[i];
    if ((p.cwiseAbs() - Eigen::Vector3d::Constant(0.5)).cwiseAbs().maxCoeff() < 1e-12) {
      EXPECT_EQ(set.points.classes[i], VertexClass::kCorner);
      ++corners;
    }
  }
  EXPECT_EQ(corners, 8);
  EXPECT_EQ(set.report.count_per_class[2], 8u);
  // Each of the 12 edges carries sharp samples strictly inside it.
  std::map<std::pair<int, int>, int> per_edge;  // (free axis, quadrant of the other two)
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const Eigen::Vector3d p = set.points.positions[i];
    int on_edge_axes = 0;
    int free_axis = -1;
    int code = 0;
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(std::abs(p[axis]) - 0.5) < 1e-12) {
        ++on_edge_axes;
        code = code * 2 + (p[axis] > 0);
      } else {
        free_axis = axis;
      }
    }
    if (on_edge_axes == 2) {
      EXPECT_EQ(set.points.classes[i], VertexClass::kSharp);
      ++per_edge[{free_axis, code}];
    }
  }
  EXPECT_EQ(per_edge.size(), 12u);
  for (const auto& [edge, count] : per_edge) EXPECT_GE(count, 1);
}

TEST(Sampler, NoFeaturesMeansNoClasses) {
  SampleOptions options;
  options.target_count = 300;
  options.use_features = false;
  const SampleSet set = run(shape("cube", 8), options);
  EXPECT_EQ(set.report.count_per_class[1] + set.report.count_per_class[2], 0u);
}

TEST(Sampler, ProgressIsMonotoneAndCancelStops) {
  const TriangleMesh mesh = shape("torus", 12);
  SampleOptions options;
  options.target_count = 500;
  double last = -1;
  bool monotone = true;
  options.progress = [&](const Progress& p) {
    monotone = monotone && p.fraction >= last && p.fraction <= 1.0;
    last = p.fraction;
    return true;
  };
  ASSERT_TRUE(sample(mesh, options).has_value());
  EXPECT_TRUE(monotone);
  EXPECT_DOUBLE_EQ(last, 1.0);

  int calls = 0;
  options.progress = [&](const Progress& p) { return ++calls < 3 || p.stage == Stage::kCheck; };
  auto cancelled = sample(mesh, options);
  ASSERT_FALSE(cancelled.has_value());
  EXPECT_EQ(cancelled.error().code, ErrorCode::kCancelled);
}

TEST(Sampler, RejectsBadOptionsNamingTheField) {
  const TriangleMesh mesh = shape("cube", 4);
  SampleOptions options;
  options.target_count = 0;
  auto result = sample(mesh, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(result.error().message.find("target_count"), std::string::npos);
  options.target_count = 10;
  options.alpha = 0;
  result = sample(mesh, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("alpha"), std::string::npos);
}

TEST(Sampler, TooManySamplesForTheBudgetIsAClearError) {
  SampleOptions options;
  options.target_count = 5000;
  options.domain.max_vertices = 1000;
  auto result = sample(shape("cube", 4), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
}

TEST(Sampler, InputAboveTheBudgetIsRefusedUpFront) {
  SampleOptions options;
  options.target_count = 10;
  options.domain.max_vertices = 50;  // the cube at resolution 8 has more vertices
  bool progressed_past_check = false;
  options.progress = [&](const Progress& progress) {
    progressed_past_check = progressed_past_check || progress.stage != Stage::kCheck;
    return true;
  };
  auto result = sample(shape("cube", 8), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(result.error().message.find("domain.max_vertices = 50"), std::string::npos);
  EXPECT_FALSE(progressed_past_check);
}

TEST(Sampler, EmptyMeshIsBadInput) {
  auto result = sample(TriangleMesh{}, SampleOptions{});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
}

}  // namespace
}  // namespace bluedart::core
