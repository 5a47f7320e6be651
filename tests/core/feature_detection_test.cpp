// The classification against the issue-20 judge's corner definition (a vertex where three or
// more edges with dihedral angle above 60 degrees meet; tests/support/feature_coverage.h):
// every such corner is classed kCorner on the built-in CAD shapes (the coarse stepped block
// with slivers at its junctions included) and on the paper's CAD models; organic models and
// noisy scans gain few corners beyond those; and in the default mode every judge corner gets
// a sample within 0.25 d_max.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "feature_coverage.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

struct CornerCount {
  std::size_t judge = 0;         // judge corners
  std::size_t judge_found = 0;   // of them, classed kCorner
  std::size_t classed = 0;       // kCorner vertices in all
  std::size_t tensor_found = 0;  // judge corners that the tensor alone (l3 >= 0.08) sees
};

// With `expect_all`, each judge corner not classed kCorner fails the test.
CornerCount count_corners(const TriangleMesh& mesh, const char* name, bool expect_all = true) {
  const VertexFeatures features = classify_vertices(mesh, {});
  CornerCount count;
  for (const VertexClass c : features.classes) count.classed += c == VertexClass::kCorner;
  for (const std::uint32_t v : testing::judge_corners(mesh)) {
    ++count.judge;
    count.judge_found += features.classes[v] == VertexClass::kCorner;
    count.tensor_found += features.lambda3[v] >= ClassificationOptions{}.corner_threshold;
    if (!expect_all) continue;
    EXPECT_EQ(features.classes[v], VertexClass::kCorner)
        << name << " judge corner " << v << " at " << mesh.positions[v].transpose();
  }
  std::printf(
      "%-16s %6zu vertices: judge corners %zu, classed kCorner %zu of them (tensor alone "
      "%zu); kCorner in all %zu\n",
      name, mesh.positions.size(), count.judge, count.judge_found, count.tensor_found,
      count.classed);
  return count;
}

TriangleMesh checked(const TriangleMesh& mesh) {
  auto result = check_mesh(mesh);
  EXPECT_TRUE(result.has_value());
  return result ? result->mesh : TriangleMesh{};
}

TriangleMesh checked_shape(const char* name, int resolution) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value());
  return checked(*mesh);
}

TriangleMesh checked_file(const std::string& path) {
  auto loaded = io::read_mesh_file(path);
  EXPECT_TRUE(loaded.has_value()) << (loaded ? "" : loaded.error().message);
  return loaded ? checked(loaded->mesh) : TriangleMesh{};
}

// Every judge corner of the CAD-style shapes is a corner, and no corner is invented: every
// corner is a vertex where three creases of at least the sharp threshold's 36.9 degrees meet
// (the stepped block's profile vertices where the two side faces meet at less than 60
// degrees are such corners: three planes meet there, but the judge sees two creases).
TEST(FeatureDetection, BuiltInCadShapesKeepEveryJudgeCorner) {
  struct Shape {
    const char* name;
    int resolution;
  };
  for (const Shape shape : {Shape{"cube", 6}, Shape{"holed_box", 8}, Shape{"cad_cylinder", 24},
                            Shape{"box12", 1}, Shape{"bracket", 1}, Shape{"stepped_block", 16},
                            Shape{"stepped_block", 40}, Shape{"cylinder", 16}}) {
    const TriangleMesh mesh = checked_shape(shape.name, shape.resolution);
    const CornerCount count = count_corners(mesh, shape.name);
    EXPECT_EQ(count.judge_found, count.judge) << shape.name;
    const auto weak_corners = testing::judge_corners(mesh, 36.8);
    const VertexFeatures features = classify_vertices(mesh, {});
    std::vector<bool> allowed(mesh.positions.size(), false);
    for (const std::uint32_t v : weak_corners) allowed[v] = true;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      if (features.classes[v] == VertexClass::kCorner)
        EXPECT_TRUE(allowed[v]) << shape.name << " " << v;
    }
  }
}

// The coarse stepped block is the case the tensor alone gets wrong: where the profile's face
// has a small angle at a junction its normal weighs little, so the junction reads as a crease.
TEST(FeatureDetection, SteppedBlockJunctionsNeedTheCreaseCurves) {
  const TriangleMesh mesh = checked_shape("stepped_block", 40);
  const CornerCount count = count_corners(mesh, "stepped_block");
  EXPECT_GE(count.judge, 40u);
  EXPECT_LT(count.tensor_found, count.judge);
  EXPECT_EQ(count.judge_found, count.judge);
}

// A noisy scan of a box with holes: its corners (the judge's: a hole or the noise can take one
// away) are corners, and the noise makes few others (positional noise of 0.15 cell tilts faces
// by up to about 20 degrees).
TEST(FeatureDetection, NoisyScanHasNoFalseCorners) {
  const TriangleMesh mesh = checked_shape("noisy_scan_box", 16);
  const CornerCount count = count_corners(mesh, "noisy_scan_box");
  EXPECT_GE(count.judge, 6u);
  EXPECT_EQ(count.judge_found, count.judge);
  EXPECT_LE(count.classed, 8u + 2u);
}

// A noisy sphere with holes (noise of 0.2 edge lengths, every 37th face deleted): no corners.
TEST(FeatureDetection, NoisySphereWithHolesHasNoCorners) {
  TriangleMesh mesh = checked_shape("sphere", 12);
  std::uint64_t state = 12345;
  auto draw = [&]() {  // a fixed LCG: the same mesh on every platform
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53 * 2 - 1;
  };
  double mean_edge = 0;
  for (const auto& f : mesh.faces)
    mean_edge += (mesh.positions[f[0]] - mesh.positions[f[1]]).norm();
  mean_edge /= static_cast<double>(mesh.faces.size());
  for (auto& p : mesh.positions) p += 0.2 * mean_edge * Eigen::Vector3d(draw(), draw(), draw());
  std::vector<std::array<VertexIndex, 3>> kept;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (f % 37 != 5) kept.push_back(mesh.faces[f]);
  }
  mesh.faces = kept;
  mesh = checked(mesh);
  const VertexFeatures features = classify_vertices(mesh, {});
  std::size_t corners = 0;
  for (const VertexClass c : features.classes) corners += c == VertexClass::kCorner;
  std::printf("noisy sphere: %zu vertices, %zu corners, judge corners %zu\n", mesh.positions.size(),
              corners, testing::judge_corners(mesh).size());
  EXPECT_LE(corners, 2u);
}

// The paper's CAD models: every judge corner classed kCorner.
class SharedCad : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedCad, KeepsEveryJudgeCorner) {
  BLUEDART_REQUIRE_SHARED(path, std::string("meshes/") + GetParam());
  const TriangleMesh mesh = checked_file(path);
  const CornerCount count = count_corners(mesh, GetParam());
  EXPECT_EQ(count.judge_found, count.judge);
}

INSTANTIATE_TEST_SUITE_P(Models, SharedCad,
                         ::testing::Values("fandisk.off", "block.off", "casting.off",
                                           "rocker_arm.off", "sharp_sphere.off", "socket.off"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

// Organic models and scans: few corners (at most 0.5% of the vertices, plus 10); a judge corner
// there can be a noise spike, which the pruning drops on purpose.
class SharedOrganic : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedOrganic, GainsNoSpuriousCorners) {
  BLUEDART_REQUIRE_SHARED(path, std::string("meshes/") + GetParam());
  const TriangleMesh mesh = checked_file(path);
  const CornerCount count = count_corners(mesh, GetParam(), false);
  EXPECT_LE(count.classed, mesh.positions.size() / 200 + 10);
}

INSTANTIATE_TEST_SUITE_P(Models, SharedOrganic,
                         ::testing::Values("bunny.off", "bun_zipper.ply", "fertility.off",
                                           "hand.off", "camelhead.off", "spot.obj",
                                           "armadillo.obj"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace bluedart::core

namespace bluedart::core {
namespace {

// Default mode (adaptive radius): every judge corner gets a sample within 0.25 d_max, in the
// reference metric (tests/support/feature_coverage.h judge_figures).
struct SampledCase {
  const char* name;
  int resolution;
  std::size_t samples;
};

void expect_corners_hit(const TriangleMesh& mesh, const char* name, std::size_t samples) {
  SampleOptions options;
  options.target_count = samples;
  options.seed = 7;
  const auto set = sample(mesh, options);
  ASSERT_TRUE(set.has_value()) << set.error().message;
  const auto figures = testing::judge_figures(mesh, set->points);
  std::printf(
      "%-16s N=%zu default: judge corners hit %zu/%zu (worst %.2f d_max), creases "
      "covered %.4f\n",
      name, set->points.size(), figures.corners_hit, figures.corners, figures.worst_corner,
      figures.crease_fraction());
  EXPECT_EQ(figures.corners_hit, figures.corners) << name;
}

TEST(FeatureSampling, DefaultModeHitsEveryJudgeCornerOnBuiltInShapes) {
  for (const SampledCase c :
       {SampledCase{"stepped_block", 40, 1500}, SampledCase{"holed_box", 24, 1500},
        SampledCase{"stepped_block", 16, 1000}}) {
    auto mesh = make_shape(c.name, c.resolution);
    ASSERT_TRUE(mesh.has_value());
    expect_corners_hit(*mesh, c.name, c.samples);
  }
}

// Uniform mode: the crease samples are walked along their creases (throw_order.h), so the
// crease length within 0.5 d_max of a sample is 95-99% (88-91% when they came in random
// order, whose 1-D gaps reach twice the conflict distance).
TEST(FeatureSampling, UniformModeCoversTheCreases) {
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  for (const char* name : {"box12", "bracket"}) meshes.emplace_back(name, *make_shape(name, 24));
  if (const auto path = testing::shared_file("meshes/fandisk.off")) {
    auto loaded = io::read_mesh_file(*path);
    ASSERT_TRUE(loaded.has_value());
    meshes.emplace_back("fandisk", loaded->mesh);
  }
  for (const auto& [name, mesh] : meshes) {
    SampleOptions options;
    options.target_count = 1500;
    options.use_adaptive_radius = false;
    const auto set = sample(mesh, options);
    ASSERT_TRUE(set.has_value()) << set.error().message;
    const auto figures = testing::judge_figures(mesh, set->points);
    std::printf("%-10s N=%zu uniform: creases covered %.4f\n", name.c_str(), set->points.size(),
                figures.crease_fraction());
    EXPECT_GE(figures.crease_fraction(), 0.94) << name;
  }
}

TEST(FeatureSampling, DefaultModeHitsEveryJudgeCornerOnBlock) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/block.off");
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value());
  expect_corners_hit(loaded->mesh, "block", 2000);
}

}  // namespace
}  // namespace bluedart::core
