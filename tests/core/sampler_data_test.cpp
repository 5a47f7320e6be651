// The sampler on the paper's models and the deliberately broken inputs of ../shared/data.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/sampler.h"
#include "reference_metric.h"
#include "sampling_checks.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

class PaperModel : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperModel, OnSurfaceSpacedCountedAndSeeded) {
  BLUEDART_REQUIRE_SHARED(path, std::string("meshes/") + GetParam());
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const TriangleMesh& mesh = loaded->mesh;

  SampleOptions options;
  options.target_count = 1000;
  options.seed = 7;
  auto result = sample(mesh, options);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const SampleSet& set = *result;
  EXPECT_LE(std::abs(static_cast<double>(set.points.size()) - 1000.0), 10.0);

  const double tolerance = 1e-6 * bounding_box(mesh).diagonal();
  for (std::size_t i = 0; i < set.points.size(); i += 5) {
    const auto& f = mesh.faces[set.points.source_faces[i]];
    EXPECT_LT(testing::point_triangle_distance(set.points.positions[i], mesh.positions[f[0]],
                                               mesh.positions[f[1]], mesh.positions[f[2]]),
              tolerance);
  }
  // Disks apart by their own radii in a reference metric finer than the sampler's.
  const auto figures = testing::spacing_figures(mesh, set.points);
  EXPECT_GE(figures.worst_pair, 0.93);
  EXPECT_LE(figures.overlap_fraction, 0.005);
  std::printf("%s: worst pair %.3f, overlap %.4f, rho %.3f, coverage %.2f\n", GetParam(),
              figures.worst_pair, figures.overlap_fraction, figures.rho, figures.coverage);

  // Same seed: same points. Exact count: exactly N.
  auto again = sample(mesh, options);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->points.positions, set.points.positions);
  options.exact_count = true;
  options.target_count = 777;
  auto exact = sample(mesh, options);
  ASSERT_TRUE(exact.has_value());
  EXPECT_EQ(exact->points.size(), 777u);
}

INSTANTIATE_TEST_SUITE_P(Shared, PaperModel,
                         ::testing::Values("fandisk.off", "casting.off", "block.off", "mask.off",
                                           "eight.off", "bunny.off", "sharp_sphere.off",
                                           "fertility.off"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

// Broken inputs: a clear error, or a documented result (docs/input_meshes.md), never a crash.
struct BrokenCase {
  const char* file;
  bool samples;  // true: sampling succeeds; false: a kBadInput error
};

class BrokenInput : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenInput, ClearErrorOrDocumentedResult) {
  BLUEDART_REQUIRE_SHARED(path, std::string("meshes/") + GetParam().file);
  auto loaded = io::read_mesh_file(path);
  SampleOptions options;
  options.target_count = 100;
  if (!loaded) {
    EXPECT_FALSE(GetParam().samples) << loaded.error().message;
    EXPECT_FALSE(loaded.error().message.empty());
    return;
  }
  auto result = sample(loaded->mesh, options);
  if (GetParam().samples) {
    ASSERT_TRUE(result.has_value()) << result.error().message;
    EXPECT_LE(std::abs(static_cast<double>(result->points.size()) - 100.0), 1.0);
    for (std::size_t i = 0; i < result->points.size(); ++i) {
      EXPECT_LT(testing::distance_to_mesh(loaded->mesh, result->points.positions[i]),
                1e-6 * bounding_box(loaded->mesh).diagonal());
    }
  } else {
    ASSERT_FALSE(result.has_value());
    EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
    EXPECT_FALSE(result.error().message.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shared, BrokenInput,
    ::testing::Values(BrokenCase{"broken.off", true}, BrokenCase{"deg_faces.obj", true},
                      BrokenCase{"degenerate_mesh.obj", false},
                      BrokenCase{"non_manifold_wrap.obj", true}, BrokenCase{"test_nm.obj", true},
                      BrokenCase{"hourglass_ico.obj", true}, BrokenCase{"moebius.obj", true},
                      BrokenCase{"fan3.obj", true}, BrokenCase{"triple_vierbein.obj", true}),
    [](const auto& info) {
      std::string name = info.param.file;
      for (char& c : name) {
        if (c == '.') c = '_';
      }
      return name;
    });

}  // namespace
}  // namespace bluedart::core
