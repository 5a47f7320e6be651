// The optional farthest-point relaxation (SampleOptions::relax_sweeps), judged in the
// reference metric of tests/support/reference_metric.h: it keeps the paper's guarantee (no two
// disks overlap), the count, the classes and the corners, and it spreads the samples (mean
// nearest-neighbour distance and rho up).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <gtest/gtest.h>

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "feature_coverage.h"
#include "reference_metric.h"

namespace bluedart::core {
namespace {

SampleSet run(const TriangleMesh& mesh, SampleOptions options) {
  auto set = sample(mesh, options);
  EXPECT_TRUE(set.has_value()) << (set ? "" : set.error().message);
  return set ? *set : SampleSet{};
}

// 1500 uniform samples (seed 1), then the same relaxed by 4 sweeps.
std::pair<SampleSet, SampleSet> uniform_then_relaxed(const TriangleMesh& mesh) {
  SampleOptions options;
  options.target_count = 1500;
  options.use_adaptive_radius = false;
  options.seed = 1;
  SampleSet plain = run(mesh, options);
  options.relax_sweeps = 4;
  return {std::move(plain), run(mesh, options)};
}

// Spacing (reference metric) and the issue-20 judge's figures of a set before and after.
struct Judged {
  testing::SpacingFigures before, after;
  testing::JudgeFigures judged_before, judged_after;
  void print(const char* name, std::size_t count) const {
    std::printf(
        "%s N=%zu: rho %.3f -> %.3f, worst pair %.3f -> %.3f, coverage %.2f -> %.2f, judge "
        "corners %zu/%zu -> %zu/%zu, creases %.4f -> %.4f\n",
        name, count, before.rho, after.rho, before.worst_pair, after.worst_pair, before.coverage,
        after.coverage, judged_before.corners_hit, judged_before.corners, judged_after.corners_hit,
        judged_after.corners, judged_before.crease_fraction(), judged_after.crease_fraction());
  }
  // What every relaxation keeps: no disk overlaps, coverage within 1.3, no crease length
  // uncovered that was covered.
  void expect_disks_and_creases_kept() const {
    EXPECT_EQ(after.overlap_fraction, 0.0);
    EXPECT_LE(after.coverage, 1.3);
    EXPECT_GE(judged_after.crease_fraction(), judged_before.crease_fraction());
  }
};
Judged judge_both(const TriangleMesh& mesh, const SampleSet& plain, const SampleSet& relaxed) {
  return {testing::spacing_figures(mesh, plain.points),
          testing::spacing_figures(mesh, relaxed.points),
          testing::judge_figures(mesh, plain.points), testing::judge_figures(mesh, relaxed.points)};
}

// uniform_then_relaxed and judge_both, the figures printed under `name`.
struct RelaxedAndJudged {
  SampleSet plain, relaxed;
  Judged judged;
};
RelaxedAndJudged relax_and_judge(const TriangleMesh& mesh, const char* name) {
  auto [plain, relaxed] = uniform_then_relaxed(mesh);
  EXPECT_EQ(relaxed.points.size(), plain.points.size());
  Judged judged = judge_both(mesh, plain, relaxed);
  judged.print(name, plain.points.size());
  return {std::move(plain), std::move(relaxed), judged};
}

TEST(Relaxation, SpreadsSamplesWithoutOverlapInTrueGeodesics) {
  const TriangleMesh mesh = *make_shape("torus", 24);
  SampleOptions options;
  options.target_count = 600;
  options.use_adaptive_radius = false;
  options.fill_gaps = false;  // every sample a vertex the relaxation may move
  const SampleSet plain = run(mesh, options);
  options.relax_sweeps = 4;
  const SampleSet relaxed = run(mesh, options);
  ASSERT_EQ(relaxed.points.size(), plain.points.size());
  EXPECT_GT(relaxed.report.relax_moves, plain.points.size() / 2);
  const auto before = testing::spacing_figures(mesh, plain.points);
  const auto after = testing::spacing_figures(mesh, relaxed.points);
  std::printf(
      "torus N=%zu: rho %.3f -> %.3f, mean NN %.3f -> %.3f, coverage %.3f -> %.3f, "
      "worst pair %.3f -> %.3f\n",
      plain.points.size(), before.rho, after.rho, before.mean_nn, after.mean_nn, before.coverage,
      after.coverage, before.worst_pair, after.worst_pair);
  EXPECT_GE(after.worst_pair, 0.97);
  EXPECT_EQ(after.overlap_fraction, 0.0);
  EXPECT_GT(after.mean_nn, before.mean_nn + 0.03);
  EXPECT_GE(after.rho, before.rho - 0.005);
  EXPECT_LE(after.coverage, 1.5);
}

// A plate thinner than the radius: the far side is close in space but not on the surface, so
// it must not steer the moves. Counting it (straight lines to every disk around) pushed the
// samples away from the other side instead of apart on their own, and rho fell (0.741 ->
// 0.693 on a judged thin part).
TEST(Relaxation, NeverLowersRhoOnAPlateThinnerThanTheRadius) {
  const TriangleMesh mesh = *make_shape("thin_plate", 16);  // 1 x 1 x 0.005
  SampleOptions options;
  options.target_count = 450;
  options.use_adaptive_radius = false;
  const SampleSet plain = run(mesh, options);
  ASSERT_GT(plain.report.min_radius, 2 * 0.005) << "the plate must be thinner than the radius";
  options.relax_sweeps = 4;
  const SampleSet relaxed = run(mesh, options);
  ASSERT_EQ(relaxed.points.size(), plain.points.size());
  EXPECT_GT(relaxed.report.relax_moves, 0u);
  const auto before = testing::spacing_figures(mesh, plain.points);
  const auto after = testing::spacing_figures(mesh, relaxed.points);
  std::printf("thin plate N=%zu: rho %.3f -> %.3f, mean NN %.3f -> %.3f, worst pair %.3f -> %.3f\n",
              plain.points.size(), before.rho, after.rho, before.mean_nn, after.mean_nn,
              before.worst_pair, after.worst_pair);
  // Before the fix: rho 0.765 -> 0.738 and mean NN 0.820 -> 0.802 here.
  EXPECT_GE(after.rho, before.rho - 0.005);
  EXPECT_GT(after.mean_nn, before.mean_nn + 0.03);
  EXPECT_EQ(after.overlap_fraction, 0.0);
}

double low_frequency_energy(const TriangleMesh& mesh, const PointSet& points) {
  const std::vector<PointSet> runs = {points};
  auto spectrum = analyze(mesh, runs);
  EXPECT_TRUE(spectrum.has_value()) << (spectrum ? "" : spectrum.error().message);
  return spectrum ? spectrum->average.stats.low_frequency_energy : 0.0;
}

// Issue 20's "rho >= 0.80 where the surface allows" on a shape with creases and corners
// (uniform radius, gap fill on, 1500 samples, 4 sweeps): the crease samples move along their
// creases and the gap fills and samples beside the creases move too, so the closest pairs,
// about 2 R apart after the throw (on the creases as well), open up. While crease and gap
// samples stayed put, rho stayed at the thrown 0.776 here. Every judge corner stays hit, the
// creases stay covered (issue 20's judge, tests/support/feature_coverage.h), no pair comes
// closer than the thrower keeps them, the low-frequency energy does not rise.
TEST(Relaxation, LiftsRhoOnACreasedShapeAndKeepsItsFeatures) {
  const TriangleMesh mesh = *make_shape("holed_box", 24);
  const auto [plain, relaxed] = uniform_then_relaxed(mesh);
  ASSERT_EQ(relaxed.points.size(), plain.points.size());
  EXPECT_EQ(relaxed.report.count_per_class, plain.report.count_per_class);
  const auto before = testing::spacing_figures(mesh, plain.points);
  const auto after = testing::spacing_figures(mesh, relaxed.points);
  const auto judged = testing::judge_figures(mesh, relaxed.points);
  const double lfe_before = low_frequency_energy(mesh, plain.points);
  const double lfe_after = low_frequency_energy(mesh, relaxed.points);
  std::printf(
      "holed_box N=%zu: rho %.3f -> %.3f, worst pair %.3f -> %.3f, coverage %.2f -> %.2f, "
      "LFE %.3f -> %.3f, judge corners %zu/%zu, creases %.4f\n",
      plain.points.size(), before.rho, after.rho, before.worst_pair, after.worst_pair,
      before.coverage, after.coverage, lfe_before, lfe_after, judged.corners_hit, judged.corners,
      judged.crease_fraction());
  EXPECT_GE(after.rho, 0.80);
  EXPECT_GE(after.worst_pair, 0.99);
  EXPECT_EQ(after.overlap_fraction, 0.0);
  EXPECT_LE(after.coverage, 1.3);
  EXPECT_LE(lfe_after, lfe_before);
  EXPECT_EQ(judged.corners_hit, judged.corners);
  EXPECT_GE(judged.crease_fraction(), 0.95);
}

// Issue 20 on a box with twelve creases and eight corners, where the tightest pairs after the
// throw sit across the creases and beside the corners: judged in straight lines, the
// relaxation saw those pairs closer than they are on the surface, so the samples beside a
// crease and on it balanced the wrong distances and rho stayed at 0.791 (base, this seed).
// The moves now weigh the distance over the fold; and no crease point the unrelaxed set covers
// is left uncovered (the judge's creases: covered before -> covered after, so the covered share
// does not fall).
TEST(Relaxation, OpensPairsAcrossCreasesAndKeepsCreasesCovered) {
  const TriangleMesh mesh = *make_shape("box12", 24);
  const Judged judged = relax_and_judge(mesh, "box12").judged;
  EXPECT_GE(judged.after.rho, 0.80);
  EXPECT_GE(judged.after.worst_pair, judged.before.worst_pair - 0.005);
  EXPECT_EQ(judged.judged_after.corners_hit, judged.judged_after.corners);
  judged.expect_disks_and_creases_kept();
}

// Issue 20 on a plate thinner than the radius, whose rim's creases M_sub follows with no
// edge of its own (the intrinsic flips cross the rim): while the crease samples stepped along
// M_sub's sides, those on the rim had no step, stayed where the throw left them and set rho
// (0.773 -> 0.776 here, every crease sample kept). They walk along the input's crease edges
// now: most of them move and the rim's pairs open.
TEST(Relaxation, MovesCreaseSamplesWhereNoSubdivisionEdgeFollowsTheCrease) {
  const TriangleMesh mesh = *make_shape("thin_plate", 24);
  const auto [plain, relaxed] = uniform_then_relaxed(mesh);
  ASSERT_EQ(relaxed.points.size(), plain.points.size());
  std::size_t sharp = 0, moved = 0;
  for (std::size_t i = 0; i < relaxed.points.size(); ++i) {
    if (plain.points.classes[i] != VertexClass::kSharp) continue;
    ++sharp;
    moved += relaxed.points.positions[i] != plain.points.positions[i] ? 1 : 0;
  }
  const auto [before, after, judged_before, judged_after] = judge_both(mesh, plain, relaxed);
  std::printf(
      "thin_plate N=%zu: crease samples moved %zu/%zu, rho %.3f -> %.3f, worst pair %.3f -> "
      "%.3f, judge creases %.4f -> %.4f\n",
      plain.points.size(), moved, sharp, before.rho, after.rho, before.worst_pair, after.worst_pair,
      judged_before.crease_fraction(), judged_after.crease_fraction());
  ASSERT_GT(sharp, 0u);
  EXPECT_GT(moved, sharp / 2);
  EXPECT_GE(after.rho, before.rho + 0.01);
  EXPECT_GE(after.worst_pair, 0.99);
  EXPECT_EQ(after.overlap_fraction, 0.0);
  EXPECT_LE(after.coverage, 1.3);
  EXPECT_GE(judged_after.crease_fraction(), judged_before.crease_fraction());
  EXPECT_EQ(judged_after.corners_hit, judged_before.corners_hit);
  EXPECT_LE(low_frequency_energy(mesh, relaxed.points), low_frequency_energy(mesh, plain.points));
}

// Issue 20 on a scanned box (noisy faces, creases on uneven triangles): the moves weighed the
// hinge distance to the fixed corners too, over the planes of the corner's face and the
// crease sample's own triangle, which on uneven faces do not meet at the corner: a third
// longer than the geodesic, so the crease samples slid up to the corners and every pair left
// under 0.8 d_max was a corner and its neighbour (rho 0.776 -> 0.786 here). The distance to a
// corner is the chord now (0.800, no pair under 0.8 d_max).
TEST(Relaxation, KeepsCreaseSamplesOffTheCornersOnAScan) {
  const TriangleMesh mesh = *make_shape("noisy_scan_box", 24);
  const auto [plain, relaxed, judged] = relax_and_judge(mesh, "noisy_scan_box");
  EXPECT_GE(judged.after.rho, 0.795);
  EXPECT_GE(judged.after.worst_pair, 1.0);
  EXPECT_EQ(judged.judged_after.corners_hit, judged.judged_before.corners_hit);
  judged.expect_disks_and_creases_kept();
  EXPECT_LE(low_frequency_energy(mesh, relaxed.points), low_frequency_energy(mesh, plain.points));
}

TEST(Relaxation, KeepsCornersAndClassesAndIsDeterministic) {
  const TriangleMesh mesh = *make_shape("cube", 10);
  SampleOptions options;
  options.target_count = 500;
  options.fill_gaps = false;  // every sample a vertex the relaxation may move
  const SampleSet plain = run(mesh, options);
  options.relax_sweeps = 3;
  const SampleSet relaxed = run(mesh, options);
  const SampleSet again = run(mesh, options);
  ASSERT_EQ(relaxed.points.size(), plain.points.size());
  EXPECT_EQ(relaxed.points.positions, again.points.positions);
  EXPECT_EQ(relaxed.report.count_per_class, plain.report.count_per_class);
  int moved = 0;
  for (std::size_t i = 0; i < relaxed.points.size(); ++i) {
    EXPECT_EQ(relaxed.points.classes[i], plain.points.classes[i]);
    const bool same = relaxed.points.positions[i] == plain.points.positions[i];
    if (plain.points.classes[i] == VertexClass::kCorner)
      EXPECT_TRUE(same) << "corner " << i << " moved";
    if (!same) ++moved;
    // Sharp samples stay on the cube's edges: two coordinates at +-0.5.
    if (relaxed.points.classes[i] == VertexClass::kSharp) {
      int on_faces = 0;
      for (int axis = 0; axis < 3; ++axis) {
        on_faces += std::abs(std::abs(relaxed.points.positions[i][axis]) - 0.5) < 1e-9 ? 1 : 0;
      }
      EXPECT_GE(on_faces, 2) << "sharp sample " << i << " left its edge";
    }
  }
  EXPECT_GT(moved, 0);
}

TEST(Relaxation, SweepsOutOfRangeAreNamed) {
  SampleOptions options;
  options.relax_sweeps = 21;
  auto result = sample(*make_shape("cube", 4), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(result.error().message.find("relax_sweeps"), std::string::npos);
}

TEST(Relaxation, CancelStopsIt) {
  SampleOptions options;
  options.target_count = 400;
  options.relax_sweeps = 5;
  bool relaxing = false;
  options.progress = [&](const Progress& p) {
    relaxing = relaxing || p.fraction > 0.86;
    return p.fraction <= 0.86;
  };
  auto result = sample(*make_shape("torus", 16), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kCancelled);
  EXPECT_TRUE(relaxing);
}

}  // namespace
}  // namespace bluedart::core
