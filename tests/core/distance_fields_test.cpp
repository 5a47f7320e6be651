// The distance fields of the chord and far-side tests (core/src/sampling/distance_fields.h):
// a field decides only where it is clear of the bound, beyond its reach it says no, and with
// no budget it holds none. On a torus with few samples (disks spanning much of the surface,
// kept samples across the hole close in a straight line only), a throw with fields gives the
// samples, fills and radii of a throw without, for one thread and several (with the same
// settled-vertex count), and its chord and far-side searches settle a few passes over M_sub,
// where without fields they settle many; the whole sample() of 10 points, too.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/sampler.h"
#include "sampling/dart_thrower.h"
#include "sampling/distance_fields.h"

namespace bluedart::core::detail {
namespace {

// A path of `count` vertices, edges of length 1 both ways.
SurfaceGraph path_graph(std::uint32_t count) {
  SurfaceGraph graph;
  graph.offsets.push_back(0);
  for (std::uint32_t v = 0; v < count; ++v) {
    if (v > 0) {
      graph.neighbors.push_back(v - 1);
      graph.lengths.push_back(1.0f);
    }
    if (v + 1 < count) {
      graph.neighbors.push_back(v + 1);
      graph.lengths.push_back(1.0f);
    }
    graph.offsets.push_back(static_cast<std::uint32_t>(graph.neighbors.size()));
  }
  return graph;
}

TEST(DistanceFields, DecidesOnlyClearOfTheBound) {
  const SurfaceGraph graph = path_graph(100);
  DistanceFields fields(100, 1 << 20);
  ASSERT_GT(fields.capacity(), 2u);
  fields.reset(30.0f);
  const std::vector<std::pair<std::uint32_t, float>> targets = {{10, 1.0f}};
  std::vector<std::uint32_t> built;
  const auto record = [&](std::uint32_t v) { built.push_back(v); };
  EXPECT_EQ(fields.build_missing(graph, std::span(targets), record), 41u);  // vertices 0..40
  EXPECT_EQ(fields.build_missing(graph, std::span(targets), record), 0u);   // has it
  EXPECT_EQ(built, std::vector<std::uint32_t>{10});
  ASSERT_TRUE(fields.has(10));
  using Verdict = DistanceFields::Verdict;
  const auto at = [](std::uint32_t vertex, float distance) {
    return std::vector<SearchSource>{{vertex, distance}};
  };
  EXPECT_EQ(fields.decide(10, 21.0f, at(30, 0)), Verdict::kWithin);
  EXPECT_EQ(fields.decide(10, 19.0f, at(30, 0)), Verdict::kBeyond);
  EXPECT_EQ(fields.decide(10, 20.0f, at(30, 0)), Verdict::kUnknown);     // at the bound
  EXPECT_EQ(fields.decide(10, 20.1f, at(30, 0)), Verdict::kUnknown);     // within the margin
  EXPECT_EQ(fields.decide(10, 19.4f, at(28, 1.5f)), Verdict::kUnknown);  // 18 + 1.5
  EXPECT_EQ(fields.decide(10, 25.0f, at(60, 0)), Verdict::kBeyond);      // beyond the reach
  EXPECT_EQ(fields.decide(10, 35.0f, at(60, 0)), Verdict::kUnknown);     // the reach is short
  // The nearest source decides a yes, every source a no.
  EXPECT_EQ(fields.decide(10, 10.0f, std::vector<SearchSource>{{60, 0}, {12, 0}}),
            Verdict::kWithin);
  EXPECT_EQ(fields.decide(10, 10.0f, std::vector<SearchSource>{{60, 0}, {25, 0}}),
            Verdict::kBeyond);
  EXPECT_EQ(fields.decide(11, 10.0f, at(12, 0)), Verdict::kUnknown);  // no field
  fields.reset(30.0f);
  EXPECT_FALSE(fields.has(10));
  EXPECT_EQ(DistanceFields(100, 0).capacity(), 0u);
  EXPECT_FALSE(DistanceFields(100, 0).expensive_search(1000000));
}

// A torus's M_sub at the radius of about `target_count` samples, with per vertex one radius
// factor (or factors over [1, 2] when `adaptive`) and the throw order (shuffled); every vertex
// is smooth.
struct TorusThrow {
  TriangleMesh mesh;
  SamplingDomain domain;
  double radius_unit = 0;
  std::vector<float> radius_factor;
  std::vector<std::uint32_t> order;
};

TorusThrow torus_throw(std::size_t target_count, bool adaptive) {
  TorusThrow t;
  auto mesh = make_shape("torus", 24);
  EXPECT_TRUE(mesh.has_value());
  t.mesh = std::move(*mesh);
  t.radius_unit = std::sqrt(surface_area(t.mesh) / (3.0 * static_cast<double>(target_count)));
  DomainOptions options;
  options.max_mean_face_area_fraction = 1e-4;  // about 16k vertices: the searches stay short
  auto domain = build_domain(t.mesh, build_topology(t.mesh), t.radius_unit, options);
  EXPECT_TRUE(domain.has_value());
  t.domain = std::move(*domain);
  for (std::uint32_t v = 0; v < t.domain.vertex_count(); ++v) {
    const double x = t.domain.positions[v].x();
    t.radius_factor.push_back(adaptive ? static_cast<float>(1.5 + 0.5 * std::sin(3 * x)) : 1);
    t.order.push_back(v);
  }
  std::mt19937_64 random(5);
  for (std::size_t i = t.order.size(); i > 1; --i) {
    std::swap(t.order[i - 1], t.order[random() % i]);
  }
  return t;
}

ThrowResult throw_torus(const TorusThrow& t, unsigned threads, std::size_t field_bytes,
                        double scale) {
  const std::vector<VertexClass> classes(t.domain.vertex_count(), VertexClass::kSmooth);
  const ThrowDomain domain{t.mesh, t.domain, classes, t.radius_factor, t.order,
                           false,  0.0f,     threads, field_bytes};
  DartThrower thrower(domain, /*chord_test=*/true, /*fill_gaps=*/true, 3);
  auto result = thrower.run(scale * t.radius_unit, {});
  EXPECT_TRUE(result.has_value());
  return std::move(*result);
}

void expect_same_samples(const ThrowResult& expected, const ThrowResult& actual,
                         const std::string& what) {
  EXPECT_EQ(actual.samples, expected.samples) << what;
  ASSERT_EQ(actual.fills.size(), expected.fills.size()) << what;
  for (std::size_t k = 0; k < actual.fills.size(); ++k) {
    EXPECT_EQ(actual.fills[k].position, expected.fills[k].position) << what;
  }
  EXPECT_EQ(actual.capped_radii, expected.capped_radii) << what;
}

TEST(DistanceFields, FewSamplesOnATorusSameThrowFewerSettled) {
  for (const bool adaptive : {false, true}) {
    const TorusThrow t = torus_throw(10, adaptive);
    const auto vertices = static_cast<double>(t.domain.vertex_count());
    ASSERT_GT(vertices, 5000);
    const double scale = adaptive ? 0.6 : 1.0;
    const std::string what = adaptive ? "adaptive" : "uniform";
    const ThrowResult without = throw_torus(t, 1, 0, scale);
    const ThrowResult with = throw_torus(t, 1, DistanceFields::kDefaultBytes, scale);
    ASSERT_GT(with.size(), 3u) << what;
    expect_same_samples(without, with, what);
    // A few passes over M_sub; without the fields, the adaptive throw's far-side searches
    // alone settle dozens (the uniform one, at its larger radius, keeps no fill).
    EXPECT_LT(static_cast<double>(with.settled_vertices + with.far_side_vertices), 8 * vertices)
        << what;
    if (adaptive) {
      EXPECT_GT(static_cast<double>(without.far_side_vertices), 20 * vertices);
      // The per-face answers (gap_fill.cpp; about 80 passes): each trial point's own search
      // settled 271.
      EXPECT_LT(static_cast<double>(without.far_side_vertices), 150 * vertices);
    }
    for (const unsigned threads : {2u, 3u, 8u}) {
      const ThrowResult parallel = throw_torus(t, threads, DistanceFields::kDefaultBytes, scale);
      expect_same_samples(with, parallel, what + " threads " + std::to_string(threads));
      EXPECT_EQ(parallel.settled_vertices, with.settled_vertices) << what << " " << threads;
      EXPECT_EQ(parallel.far_side_vertices, with.far_side_vertices) << what << " " << threads;
    }
  }
}

// sample() of 10 points on a built-in shape: the passes over M_sub its searches settle per
// count-control pass.
double ten_samples_passes_per_pass(const char* name, bool adaptive) {
  auto mesh = make_shape(name, 24);
  EXPECT_TRUE(mesh.has_value()) << name;
  if (!mesh) return 0;
  SampleOptions options;
  options.target_count = 10;
  options.use_adaptive_radius = adaptive;
  const auto set = sample(*mesh, options);
  EXPECT_TRUE(set.has_value()) << name << ": " << set.error().message;
  if (!set) return 0;
  EXPECT_EQ(set->points.size(), 10u) << name;
  const SampleReport& report = set->report;
  return static_cast<double>(report.settled_vertices) /
         (static_cast<double>(report.passes) * static_cast<double>(report.domain.vertex_count));
}

// The whole sample() of 10 points on the CLI's default torus and cube (corners, creases and
// their gap closing): its passes' searches settle a few passes over M_sub each.
TEST(DistanceFields, TenSamplesSettleFewPassesEach) {
  for (const char* name : {"torus", "cube"}) {
    EXPECT_LT(ten_samples_passes_per_pass(name, true), 8.0) << name;
  }
}

// The same in uniform mode, where the crease gaps left by 10 disks that span much of the
// surface try moving samples (dart_thrower.cpp, move_to_gap): each attempt's searches used to
// settle up to a pass over M_sub, for hundreds of gaps (cube: 82 passes over M_sub per pass,
// thin_plate: 408). The moves' verdicts, their skip and the samples' distance fields bring
// that to 8 and 40.
TEST(DistanceFields, TenUniformSamplesSettleFewPassesEach) {
  for (const char* name : {"cube", "thin_plate"}) {
    EXPECT_LT(ten_samples_passes_per_pass(name, false), 60.0) << name;
  }
}

}  // namespace
}  // namespace bluedart::core::detail
