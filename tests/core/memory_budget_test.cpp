// The memory budget of sample() (issue 19): the estimate (memory_estimate.h) and the refusal
// before any domain work when it is above SampleOptions::max_memory_bytes. The estimate's
// accuracy against measured peaks is a benchmark's (bluedart_bench's "estimate / peak").

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/remesh/remesh.h"
#include "bluedart/core/sampler.h"

namespace bluedart::core {
namespace {

TriangleMesh shape(const char* name, int resolution = 16) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value()) << name;
  return mesh ? *mesh : TriangleMesh{};
}

TEST(MemoryBudget, TinyBudgetIsRefusedBeforeAnyStageButTheCheckStarts) {
  SampleOptions options;
  options.target_count = 2000;
  options.max_memory_bytes = std::size_t{1} << 20;
  std::vector<Progress> seen;
  options.progress = [&](const Progress& progress) {
    seen.push_back(progress);
    return true;
  };
  auto result = sample(shape("holed_box"), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  const std::string& message = result.error().message;
  EXPECT_NE(message.find("max_memory_bytes"), std::string::npos) << message;
  EXPECT_NE(message.find("1.0 MiB"), std::string::npos) << message;
  EXPECT_NE(message.find("(1048576 bytes)"), std::string::npos) << message;
  EXPECT_NE(message.find("the job needs about"), std::string::npos) << message;
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].stage, Stage::kCheck);
  EXPECT_EQ(seen[0].fraction, 0.0);
}

TEST(MemoryBudget, TheLimitIsTheEstimateItself) {
  const TriangleMesh mesh = shape("torus");
  SampleOptions options;
  options.target_count = 3000;
  options.threads = 1;  // more: FeaturesMoveBeforeTheDomainWhenOnlyThatFits
  const MemoryEstimate estimate = estimate_sample_memory(mesh, options);
  ASSERT_GT(estimate.peak_bytes, 0u);
  options.max_memory_bytes = estimate.peak_bytes;
  EXPECT_TRUE(sample(mesh, options).has_value());
  options.max_memory_bytes = estimate.peak_bytes - 1;
  auto refused = sample(mesh, options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(refused.error().message.find(format_bytes(estimate.peak_bytes)), std::string::npos)
      << refused.error().message;
}

TEST(MemoryBudget, GenerousBudgetChangesNoByte) {
  for (const char* name : {"cube", "holed_box", "cad_cylinder", "random_delaunay"}) {
    const TriangleMesh mesh = shape(name);
    SampleOptions options;
    options.target_count = 700;
    options.seed = 5;
    auto free = sample(mesh, options);
    options.max_memory_bytes = std::size_t{1} << 40;
    auto budgeted = sample(mesh, options);
    ASSERT_TRUE(free.has_value() && budgeted.has_value()) << name;
    EXPECT_EQ(free->points.positions, budgeted->points.positions) << name;
    EXPECT_EQ(free->points.normals, budgeted->points.normals) << name;
    EXPECT_EQ(free->points.classes, budgeted->points.classes) << name;
    EXPECT_EQ(free->points.radii, budgeted->points.radii) << name;
  }
}

// The features' schedule test's job (on holed_box at 24): 1500 samples, seed 3, one thread.
SampleOptions one_thread_job() {
  SampleOptions options;
  options.target_count = 1500;
  options.seed = 3;
  options.threads = 1;
  return options;
}

// A two-thread job whose budget holds it only with the input's features computed before the
// domain (on both threads; not beside it, where their tables overlap the domain's) runs so,
// with the bytes of one thread, instead of being refused. The budget is the one-thread
// estimate.
TEST(MemoryBudget, FeaturesMoveBeforeTheDomainWhenOnlyThatFits) {
  const TriangleMesh mesh = shape("holed_box", 24);
  SampleOptions options = one_thread_job();
  const MemoryEstimate one_thread = estimate_sample_memory(mesh, options);
  EXPECT_FALSE(one_thread.features_beside_domain);
  auto serial = sample(mesh, options);
  options.threads = 2;
  const MemoryEstimate beside = estimate_sample_memory(mesh, options);
  EXPECT_TRUE(beside.features_beside_domain);
  ASSERT_GT(beside.peak_bytes, one_thread.peak_bytes);
  options.max_memory_bytes = one_thread.peak_bytes;
  const MemoryEstimate budgeted = estimate_sample_memory(mesh, options);
  EXPECT_FALSE(budgeted.features_beside_domain);
  EXPECT_EQ(budgeted.peak_bytes, one_thread.peak_bytes);
  auto two_threads = sample(mesh, options);
  ASSERT_TRUE(serial.has_value());
  ASSERT_TRUE(two_threads.has_value()) << two_threads.error().message;
  EXPECT_EQ(serial->points.positions, two_threads->points.positions);
  EXPECT_EQ(serial->points.classes, two_threads->points.classes);
  EXPECT_EQ(serial->points.radii, two_threads->points.radii);
  options.max_memory_bytes = one_thread.peak_bytes - 1;  // below both: refused
  auto refused = sample(mesh, options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kLimitExceeded);
}

TEST(MemoryBudget, RemeshIsRefusedByItsOwnEstimate) {
  RemeshOptions options;
  options.sampling.target_count = 500;
  options.sampling.max_memory_bytes = 4096;
  auto result = remesh(shape("cube"), options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(result.error().message.find("max_memory_bytes"), std::string::npos)
      << result.error().message;
  // A budget the sampling alone fits in but the whole remesh does not is refused too, and
  // before any progress beyond the start.
  const TriangleMesh mesh = shape("cube");
  options.sampling.target_count = 3000;  // enough vertices for the stages after sampling to count
  const std::size_t sampling = estimate_sample_memory(mesh, options.sampling).peak_bytes;
  const std::size_t whole = estimate_remesh_memory(mesh, options).peak_bytes;
  ASSERT_LT(sampling, whole);
  options.sampling.max_memory_bytes = (sampling + whole) / 2;
  int reports = 0;
  options.sampling.progress = [&](const Progress&) {
    ++reports;
    return true;
  };
  auto between = remesh(mesh, options);
  ASSERT_FALSE(between.has_value());
  EXPECT_EQ(between.error().code, ErrorCode::kLimitExceeded);
  EXPECT_EQ(reports, 0);
  options.sampling.max_memory_bytes = whole;
  EXPECT_TRUE(remesh(mesh, options).has_value());
}

TEST(MemoryEstimate, DomainGrowsWithTheCountAndStaysWithinTheBudget) {
  const TriangleMesh mesh = shape("sphere");
  SampleOptions options;
  std::size_t previous = 0;
  for (const std::size_t count : {100u, 1000u, 10000u, 100000u}) {
    options.target_count = count;
    const MemoryEstimate estimate = estimate_sample_memory(mesh, options);
    EXPECT_GE(estimate.domain_vertices, mesh.positions.size()) << count;
    EXPECT_GE(estimate.domain_vertices, previous) << count;
    EXPECT_GT(estimate.max_edge_length, 0) << count;
    EXPECT_GE(estimate.peak_bytes,
              estimate_peak_bytes(mesh.positions.size(), mesh.faces.size(), 0, options));
    previous = estimate.domain_vertices;
  }
  options.domain.max_vertices = 5000;
  EXPECT_LE(estimate_sample_memory(mesh, options).domain_vertices, 5000u);
}

TEST(MemoryEstimate, PredictsTheDomainItIsMadeOf) {
  // The measured domain is within a factor of two of the prediction (the benchmark's
  // figures are closer; this guards the model's shape, not its constants).
  for (const char* name : {"sphere", "holed_box", "cad_cylinder", "strip_plane"}) {
    const TriangleMesh mesh = shape(name, 24);
    SampleOptions options;
    options.target_count = 4000;
    const MemoryEstimate estimate = estimate_sample_memory(mesh, options);
    auto result = sample(mesh, options);
    ASSERT_TRUE(result.has_value()) << name;
    const double measured = static_cast<double>(result->report.domain.vertex_count);
    EXPECT_GT(static_cast<double>(estimate.domain_vertices), 0.5 * measured) << name;
    EXPECT_LT(static_cast<double>(estimate.domain_vertices), 2.0 * measured) << name;
  }
}

TEST(MemoryEstimate, LevelsAndThreadsAndFeatures) {
  const TriangleMesh mesh = shape("torus");
  SampleOptions options;
  options.target_count = 2000;
  options.threads = 1;
  const std::size_t one_thread = estimate_sample_memory(mesh, options).peak_bytes;
  options.threads = 2;
  const std::size_t two_threads = estimate_sample_memory(mesh, options).peak_bytes;
  EXPECT_GT(two_threads, one_thread);  // the features beside the domain
  options.use_features = false;
  EXPECT_EQ(estimate_sample_memory(mesh, options).peak_bytes, one_thread);
  options.domain.kind = DomainKind::kSubdivisionLevels;
  const MemoryEstimate levels = estimate_sample_memory(mesh, options);
  auto result = sample(mesh, options);
  ASSERT_TRUE(result.has_value());
  EXPECT_GE(levels.domain_vertices, result->report.domain.vertex_count);
}

TEST(MemoryEstimate, RemeshNeedsAtLeastItsSamplingAndGrowsWithTheVertexCount) {
  const TriangleMesh mesh = shape("holed_box");
  RemeshOptions options;
  std::size_t previous = 0;
  for (const std::size_t count : {500u, 5000u, 50000u}) {
    options.sampling.target_count = count;
    const std::size_t remesh_bytes = estimate_remesh_memory(mesh, options).peak_bytes;
    EXPECT_GE(remesh_bytes, estimate_sample_memory(mesh, options.sampling).peak_bytes) << count;
    EXPECT_GT(remesh_bytes, previous) << count;
    previous = remesh_bytes;
  }
}

TEST(MemoryEstimate, BrokenMeshesGiveAnEstimateNotACrash) {
  TriangleMesh broken;
  broken.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  broken.faces = {{0, 1, 2}, {0, 1, 7}};  // an index past the vertices
  SampleOptions options;
  const MemoryEstimate estimate = estimate_sample_memory(broken, options);
  EXPECT_GE(estimate.domain_vertices, 3u);
  EXPECT_GT(estimate.peak_bytes, 0u);
  options.domain.kind = DomainKind::kSubdivisionLevels;
  EXPECT_GT(estimate_sample_memory(broken, options).peak_bytes, 0u);
  EXPECT_GT(estimate_sample_memory(TriangleMesh{}, options).peak_bytes, 0u);
}

TEST(MemoryEstimate, FormatsBytesInBinaryUnits) {
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(std::size_t{3} << 19), "1.5 MiB");
  EXPECT_EQ(format_bytes(std::size_t{2} << 30), "2.0 GiB");
}

}  // namespace
}  // namespace bluedart::core
