// Properties of the dart thrower: samples on the surface, patch spacing checked by an
// independent Dijkstra, counts, determinism, maximality, features kept.
#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/mesh.h"
#include "bluedart/core/sampler.h"
#include "bluedart/core/shapes.h"
#include "bluedart/core/subdivision.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

TriangleMesh shape(const char* name, int resolution = 12) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value()) << name;
  return *mesh;
}

// Distance from p to triangle abc (Ericson's closest-point regions, written out).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double distance_to_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const auto& f : mesh.faces) {
    best = std::min(best, point_triangle_distance(p, mesh.positions[f[0]], mesh.positions[f[1]],
                                                  mesh.positions[f[2]]));
  }
  return best;
}

// The test's own graph and Dijkstra (std::priority_queue, adjacency lists), independent of
// core's SurfaceGraph/DijkstraSearch.
struct TestGraph {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::vector<std::pair<int, double>>> adjacent;
  double max_edge = 0;

  explicit TestGraph(const TriangleMesh& mesh) : positions(mesh.positions) {
    adjacent.resize(positions.size());
    std::set<std::pair<int, int>> seen;
    for (const auto& f : mesh.faces) {
      for (int k = 0; k < 3; ++k) {
        int a = static_cast<int>(f[k]), b = static_cast<int>(f[(k + 1) % 3]);
        if (a > b) std::swap(a, b);
        if (!seen.insert({a, b}).second) continue;
        const double length = (positions[a] - positions[b]).norm();
        max_edge = std::max(max_edge, length);
        adjacent[a].push_back({b, length});
        adjacent[b].push_back({a, length});
      }
    }
  }

  std::vector<double> distances(int source, double limit) const {
    std::vector<double> dist(positions.size(), INFINITY);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[source] = 0;
    queue.push({0, source});
    while (!queue.empty()) {
      auto [d, v] = queue.top();
      queue.pop();
      if (d > dist[v]) continue;
      for (auto [w, length] : adjacent[v]) {
        const double candidate = d + length;
        if (candidate <= limit && candidate < dist[w]) {
          dist[w] = candidate;
          queue.push({candidate, w});
        }
      }
    }
    return dist;
  }
};

// M_sub as the sampler built it (same levels; not dithered), and the index of each sample in it.
struct SampledGraph {
  TestGraph graph;
  std::vector<int> sample_vertex;
};

SampledGraph locate_samples(const TriangleMesh& input, const SampleSet& set) {
  auto checked = check_mesh(input);
  EXPECT_TRUE(checked.has_value());
  const SubdividedMesh sub = subdivide(checked->mesh, set.report.subdivision_levels, {});
  SampledGraph result{TestGraph(sub.mesh), {}};
  std::map<std::array<double, 3>, int> by_position;
  for (std::size_t v = 0; v < sub.mesh.positions.size(); ++v) {
    const auto& p = sub.mesh.positions[v];
    by_position[{p.x(), p.y(), p.z()}] = static_cast<int>(v);
  }
  for (const auto& p : set.points.positions) {
    auto it = by_position.find({p.x(), p.y(), p.z()});
    EXPECT_NE(it, by_position.end()) << "sample is not a vertex of M_sub";
    result.sample_vertex.push_back(it == by_position.end() ? 0 : it->second);
  }
  return result;
}

SampleSet run(const TriangleMesh& mesh, SampleOptions options) {
  auto result = sample(mesh, options);
  EXPECT_TRUE(result.has_value()) << (result ? "" : result.error().message);
  return result ? *result : SampleSet{};
}

TEST(Sampler, SamplesLieOnTheInputSurface) {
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
  }
}

// Patches are disjoint on M_sub, so two samples are at least R(a) + R(b) - h apart along the
// graph (h = longest M_sub edge: the two patches can end on the two ends of one edge).
void expect_patch_spacing(const TriangleMesh& mesh, const SampleSet& set) {
  const SampledGraph located = locate_samples(mesh, set);
  float max_radius = 0;
  for (float r : set.points.radii) max_radius = std::max(max_radius, r);
  const double h = located.graph.max_edge;
  int violations = 0;
  for (std::size_t a = 0; a < set.points.size(); ++a) {
    const auto dist = located.graph.distances(located.sample_vertex[a],
                                              set.points.radii[a] + max_radius + h);
    for (std::size_t b = 0; b < set.points.size(); ++b) {
      if (a == b) continue;
      const double required = set.points.radii[a] + set.points.radii[b] - h;
      if (dist[located.sample_vertex[b]] <= required * (1 - 1e-6)) ++violations;
    }
  }
  EXPECT_EQ(violations, 0);
}

TEST(Sampler, PatchesNeverOverlapUniform) {
  SampleOptions options;
  options.target_count = 400;
  options.use_adaptive_radius = false;
  const TriangleMesh mesh = shape("torus", 12);
  expect_patch_spacing(mesh, run(mesh, options));
}

TEST(Sampler, PatchesNeverOverlapAdaptiveWithFeatures) {
  SampleOptions options;
  options.target_count = 400;
  for (const char* name : {"holed_box", "cylinder"}) {
    const TriangleMesh mesh = shape(name, 8);
    expect_patch_spacing(mesh, run(mesh, options));
  }
}

TEST(Sampler, ResultIsMaximalOnTheGrid) {
  // No vertex of M_sub could take one more sample: the ball of its radius around every vertex
  // meets some patch.
  SampleOptions options;
  options.target_count = 300;
  options.use_adaptive_radius = false;
  options.count_tolerance = 0.05;
  const TriangleMesh mesh = shape("sphere", 8);
  const SampleSet set = run(mesh, options);
  ASSERT_FALSE(set.report.truncated);
  const SampledGraph located = locate_samples(mesh, set);
  const std::size_t n = located.graph.positions.size();
  std::vector<bool> covered(n, false);
  for (std::size_t s = 0; s < set.points.size(); ++s) {
    const auto dist = located.graph.distances(located.sample_vertex[s], set.points.radii[s]);
    for (std::size_t v = 0; v < n; ++v) covered[v] = covered[v] || std::isfinite(dist[v]);
  }
  const double radius = set.points.radii[0];  // uniform
  int free_balls = 0;
  for (std::size_t v = 0; v < n; v += 7) {
    const auto dist = located.graph.distances(static_cast<int>(v), radius);
    bool meets = false;
    for (std::size_t w = 0; w < n && !meets; ++w) meets = std::isfinite(dist[w]) && covered[w];
    if (!meets) ++free_balls;
  }
  EXPECT_EQ(free_balls, 0);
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
  options.subdivision.max_vertices = 1000;
  auto result = sample(shape("cube", 4), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
}

TEST(Sampler, EmptyMeshIsBadInput) {
  auto result = sample(TriangleMesh{}, SampleOptions{});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
}

}  // namespace
}  // namespace bluedart::core
