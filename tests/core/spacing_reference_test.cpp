// The sampler's spacing judged in a reference metric finer than its own (tests/support/
// reference_metric.h: red-green refinement to d_max / 8 with flat two-ring shortcuts) on
// CAD- and scan-style tessellations and smooth shapes: the paper's guarantee (no two disks
// overlap, d(i, j) >= R_i + R_j, and the set is maximal) and the blue-noise figures (rho,
// coverage) that the README's targets name.
#include <cstdio>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "feature_coverage.h"
#include "reference_metric.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

struct Case {
  const char* shape;
  int resolution;
  std::size_t samples;
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.shape << "_" << c.samples; }

class ReferenceSpacing : public ::testing::TestWithParam<Case> {};

SampleSet sample_shape(const Case& c, bool adaptive, std::uint64_t seed) {
  auto mesh = make_shape(c.shape, c.resolution);
  EXPECT_TRUE(mesh.has_value());
  SampleOptions options;
  options.target_count = c.samples;
  options.use_adaptive_radius = adaptive;
  options.seed = seed;
  auto set = sample(*mesh, options);
  EXPECT_TRUE(set.has_value()) << (set ? "" : set.error().message);
  return set ? *set : SampleSet{};
}

// Uniform mode: the targets with their floors (rho >= 0.70, coverage <= 1.5 d_min),
// no overlap in the reference metric beyond its own error, count within 1%.
TEST_P(ReferenceSpacing, UniformIsBlueNoiseInTrueGeodesics) {
  const Case c = GetParam();
  const auto mesh = make_shape(c.shape, c.resolution);
  const SampleSet set = sample_shape(c, false, 3);
  ASSERT_GT(set.points.size(), 0u);
  EXPECT_LE(std::abs(static_cast<double>(set.points.size()) - c.samples), 0.01 * c.samples + 1);
  // One reference metric for the spacing and the features (tests/support/feature_coverage.h).
  const auto quality = testing::quality_figures(*mesh, set.points);
  const auto& figures = quality.spacing;
  std::printf(
      "%-16s N=%zu uniform: rho %.3f mean_nn %.3f coverage %.3f worst %.3f overlap %.4f"
      " (M_sub %zu, reference %zu nodes)\n",
      c.shape, set.points.size(), figures.rho, figures.mean_nn, figures.coverage,
      figures.worst_pair, figures.overlap_fraction, set.report.domain.vertex_count, figures.nodes);
  EXPECT_GE(figures.rho, 0.70);
  EXPECT_LE(figures.coverage, 1.5);
  EXPECT_GE(figures.worst_pair, 0.97);
  // Features: a corner-class sample on every input corner, and at least 95% of the crease
  // length within 2 R of a feature sample.
  const auto& features = quality.features;
  std::printf("%-16s features: corners %zu/%zu, crease %.4f of %.3f\n", c.shape,
              features.corners_hit, features.corners, features.crease_fraction(),
              features.crease_length);
  EXPECT_EQ(features.corners_hit, features.corners);
  EXPECT_GE(features.crease_fraction(), 0.95);
}

// Adaptive mode (eq. 4): every pair of disks kept apart by their own radii.
TEST_P(ReferenceSpacing, AdaptiveDisksDoNotOverlap) {
  const Case c = GetParam();
  const auto mesh = make_shape(c.shape, c.resolution);
  const SampleSet set = sample_shape(c, true, 5);
  ASSERT_GT(set.points.size(), 0u);
  const auto figures = testing::spacing_figures(*mesh, set.points);
  std::printf("%-16s N=%zu adaptive: worst pair %.3f overlap>10%% %.4f of %zu pairs\n", c.shape,
              set.points.size(), figures.worst_pair, figures.overlap_fraction,
              figures.neighbour_pairs);
  EXPECT_GE(figures.worst_pair, 0.93);
  EXPECT_LE(figures.overlap_fraction, 0.005);
}

// The feature measure itself, on points placed by hand on the 2 x 1 x 0.5 box of 12 triangles
// (12 creases, 14 units long; the face diagonals are no creases): corner samples cover 2 R of
// each crease from its ends, a sharp sample 2 R either side, smooth samples and samples farther
// than 2 R nothing, and a corner without a corner-class sample is not hit.
TEST(FeatureCoverage, BoxCornersAndCreasesByHand) {
  const auto mesh = make_shape("box12", 1);
  ASSERT_TRUE(mesh.has_value());
  PointSet points;
  auto add = [&](const Eigen::Vector3d& p, VertexClass c) {
    points.positions.push_back(p);
    points.classes.push_back(c);
    points.radii.push_back(0.1f);
  };
  for (const auto& p : mesh->positions) add(p, VertexClass::kCorner);
  add({0.0, -0.5, -0.25}, VertexClass::kSharp);  // middle of a 2-long crease
  add({0.0, 0.5, 0.25}, VertexClass::kSmooth);   // on a crease but smooth: ignored
  add({0.3, 0.0, 0.25}, VertexClass::kSharp);    // inside a face, 0.5 from every crease
  auto figures = testing::feature_figures(*mesh, points);
  EXPECT_EQ(figures.corners, 8u);
  EXPECT_EQ(figures.corners_hit, 8u);
  EXPECT_NEAR(figures.crease_length, 14.0, 1e-9);
  EXPECT_NEAR(figures.crease_covered, 12 * 2 * 0.2 + 2 * 0.2, 1e-4);
  points.classes[0] = VertexClass::kSharp;  // still covers its creases, but is no corner hit
  figures = testing::feature_figures(*mesh, points);
  EXPECT_EQ(figures.corners_hit, 7u);
  EXPECT_NEAR(figures.crease_covered, 12 * 2 * 0.2 + 2 * 0.2, 1e-4);
}

// The issue-20 judge (tests/support/feature_coverage.h judge_figures: a crease point covered
// when a sample lies within 0.5 d_max of it in the reference metric): uniform mode covers
// 95% of the crease length, the default mode 97% and every judge corner, on a plate thinner
// than the radius (its two rims 0.005 apart, each one's samples blocking the other's: the
// crease front of dart_thrower.h keeps both rims' samples in one 1-D sequence), a stepped
// block (many crease junctions; in the default mode the crease radius cap), the cow in
// quads (short isolated folds, closed by the crease gap samples) and the CAD rocker arm in
// uniform mode (short creases around close corners, where the chord test blocked every vertex
// of the widest gaps and the disks cannot shrink: 90.8% before the uniform gap samples' graph
// bound and the moves of dart_thrower.h), also after 4 relaxation sweeps (93.7% while the
// relaxation moved crease samples). With `min_rho`, issue 20's uniform spacing target as
// well, rho >= 0.77 at 1500 samples: on the thin plate (0.746 before the gap fill's far-side
// rule of gap_fill.h: the other side, close in space only, blocked every fill point) and on
// casting (0.762 with 7 trial points per fill face), no pair closer than the thrower keeps
// them and coverage <= 1.3.
struct JudgeCase {
  const char* shape;  // built-in shape (resolution 24) or a file under the shared meshes
  bool adaptive;
  double min_crease_fraction;
  int relax_sweeps = 0;
  double min_rho = 0;  // > 0: also rho, worst pair and coverage in the reference metric
};

void PrintTo(const JudgeCase& c, std::ostream* out) {
  *out << c.shape << (c.adaptive ? "_default" : "_uniform");
  if (c.relax_sweeps > 0) *out << "_relax" << c.relax_sweeps;
}

// A built-in shape (resolution 24) or a file under the shared meshes; nullopt when absent.
std::optional<TriangleMesh> judge_mesh(const char* shape) {
  if (auto built = make_shape(shape, 24)) return *built;
  const auto path = testing::shared_file(std::string("meshes/") + shape);
  if (!path) return std::nullopt;
  auto loaded = io::read_mesh_file(*path);
  EXPECT_TRUE(loaded.has_value()) << loaded.error().message;
  if (!loaded) return std::nullopt;
  return loaded->mesh;
}

class JudgeCreases : public ::testing::TestWithParam<JudgeCase> {};

TEST_P(JudgeCreases, CreasesCoveredWithinHalfDmax) {
  const JudgeCase c = GetParam();
  const std::optional<TriangleMesh> mesh = judge_mesh(c.shape);
  if (!mesh) GTEST_SKIP() << c.shape << " not in the shared data";
  SampleOptions options;
  options.target_count = 1500;
  options.use_adaptive_radius = c.adaptive;
  options.seed = 1;
  options.relax_sweeps = c.relax_sweeps;
  const auto set = sample(*mesh, options);
  ASSERT_TRUE(set.has_value()) << set.error().message;
  const auto figures = testing::judge_figures(*mesh, set->points);
  std::printf("%-24s N=%zu %s: judge corners %zu/%zu, creases covered %.4f\n", c.shape,
              set->points.size(), c.adaptive ? "default" : "uniform", figures.corners_hit,
              figures.corners, figures.crease_fraction());
  EXPECT_GE(figures.crease_fraction(), c.min_crease_fraction);
  if (c.adaptive) EXPECT_EQ(figures.corners_hit, figures.corners);
  if (c.min_rho > 0) {
    const auto spacing = testing::spacing_figures(*mesh, set->points);
    std::printf("%-24s rho %.3f worst pair %.3f coverage %.2f (%zu gap fills)\n", c.shape,
                spacing.rho, spacing.worst_pair, spacing.coverage, set->report.gap_fills);
    EXPECT_GE(spacing.rho, c.min_rho);
    EXPECT_GE(spacing.worst_pair, 0.99);
    EXPECT_LE(spacing.coverage, 1.3);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, JudgeCreases,
                         ::testing::Values(JudgeCase{"thin_plate", false, 0.95, 0, 0.77},
                                           JudgeCase{"thin_plate", true, 0.97},
                                           JudgeCase{"stepped_block", false, 0.95},
                                           JudgeCase{"stepped_block", true, 0.97},
                                           JudgeCase{"spot_quadrangulated.obj", false, 0.95},
                                           JudgeCase{"rocker_arm.off", false, 0.95},
                                           JudgeCase{"rocker_arm.off", false, 0.95, 4},
                                           JudgeCase{"casting.off", false, 0.95, 0, 0.77}),
                         [](const ::testing::TestParamInfo<JudgeCase>& info) {
                           std::string name = info.param.shape;
                           name = name.substr(0, name.find('.'));
                           name += info.param.adaptive ? "_default" : "_uniform";
                           if (info.param.relax_sweeps > 0) {
                             name += "_relax" + std::to_string(info.param.relax_sweeps);
                           }
                           return name;
                         });

INSTANTIATE_TEST_SUITE_P(Shapes, ReferenceSpacing,
                         ::testing::Values(Case{"cad_cylinder", 24, 1000}, Case{"box12", 1, 1000},
                                           Case{"bracket", 1, 1000}, Case{"strip_plane", 24, 1500},
                                           Case{"random_delaunay", 24, 1000},
                                           Case{"torus", 24, 1000}, Case{"holed_box", 24, 1000}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.shape);
                         });

}  // namespace
}  // namespace bluedart::core
