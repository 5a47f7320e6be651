// SampleOptions::threads: the same seed gives the same bytes for any thread count (positions,
// normals, classes, radii, source faces, barycentrics and the report's counts), on shapes and
// modes that take the refinement's different paths (splits with and without the vertex budget,
// many flips, none, the paper's levels), and the option's range is checked.

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"

namespace bluedart::core {
namespace {

struct ThreadsCase {
  const char* shape;
  int resolution;
  std::size_t count;
  void (*configure)(SampleOptions&);
};

void defaults(SampleOptions&) {}
void uniform(SampleOptions& o) { o.use_adaptive_radius = false; }
void exact_relaxed(SampleOptions& o) {
  o.exact_count = true;
  o.relax_sweeps = 2;
}
void levels(SampleOptions& o) { o.domain.kind = DomainKind::kSubdivisionLevels; }
void tight_budget(SampleOptions& o) { o.domain.max_vertices = 4000; }
void plain_edges(SampleOptions& o) {
  o.domain.unfolded_edges = false;
  o.use_features = false;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_output(const SampleSet& expected, const SampleSet& actual,
                        const std::string& what) {
  const PointSet& a = expected.points;
  const PointSet& b = actual.points;
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_TRUE(same_bytes(a.positions, b.positions)) << what << ": positions";
  EXPECT_TRUE(same_bytes(a.normals, b.normals)) << what << ": normals";
  EXPECT_TRUE(same_bytes(a.classes, b.classes)) << what << ": classes";
  EXPECT_TRUE(same_bytes(a.radii, b.radii)) << what << ": radii";
  EXPECT_TRUE(same_bytes(a.source_faces, b.source_faces)) << what << ": source faces";
  EXPECT_TRUE(same_bytes(a.barycentrics, b.barycentrics)) << what << ": barycentrics";
  const SampleReport& x = expected.report;
  const SampleReport& y = actual.report;
  EXPECT_EQ(x.passes, y.passes) << what;
  EXPECT_EQ(x.maximal_count, y.maximal_count) << what;
  EXPECT_EQ(std::memcmp(&x.radius_scale, &y.radius_scale, sizeof x.radius_scale), 0) << what;
  EXPECT_EQ(x.domain.vertex_count, y.domain.vertex_count) << what;
  EXPECT_EQ(x.domain.face_count, y.domain.face_count) << what;
  EXPECT_EQ(x.domain.splits, y.domain.splits) << what;
  EXPECT_EQ(x.domain.flips, y.domain.flips) << what;
  EXPECT_EQ(x.domain.budget_limited, y.domain.budget_limited) << what;
  EXPECT_EQ(x.gap_fills, y.gap_fills) << what;
  EXPECT_EQ(x.settled_vertices, y.settled_vertices) << what;
  EXPECT_EQ(x.relax_moves, y.relax_moves) << what;
}

TEST(Threads, SameBytesForAnyThreadCount) {
  const std::vector<ThreadsCase> cases = {
      {"sphere", 24, 600, defaults},
      {"bracket", 24, 800, defaults},     // CAD: creases, corners, fans
      {"strip_plane", 24, 500, uniform},  // slivers: many flips
      {"random_delaunay", 24, 400, exact_relaxed},
      {"noisy_scan_box", 96, 300, defaults},  // finer than the sampling needs: no splits
      {"torus", 24, 700, levels},
      {"cad_cylinder", 24, 1500, tight_budget},  // the budget binds: longest edges first
      {"holed_box", 24, 500, plain_edges},
  };
  for (const ThreadsCase& c : cases) {
    auto mesh = make_shape(c.shape, c.resolution);
    ASSERT_TRUE(mesh.has_value()) << c.shape;
    for (const std::uint64_t seed : {1u, 7u}) {
      SampleOptions options;
      options.target_count = c.count;
      options.seed = seed;
      c.configure(options);
      options.threads = 1;
      auto reference = sample(*mesh, options);
      ASSERT_TRUE(reference.has_value()) << c.shape << ": " << reference.error().message;
      for (const unsigned threads : {2u, 3u, 8u, 0u}) {
        options.threads = threads;
        auto result = sample(*mesh, options);
        ASSERT_TRUE(result.has_value()) << c.shape << ": " << result.error().message;
        expect_same_output(*reference, *result,
                           std::string(c.shape) + " seed " + std::to_string(seed) + " threads " +
                               std::to_string(threads));
      }
    }
  }
}

TEST(Threads, RangeIsChecked) {
  SampleOptions options;
  options.threads = 1025;
  auto valid = validate(options);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(valid.error().message.find("threads"), std::string::npos);
  options.threads = 1024;
  EXPECT_TRUE(validate(options).has_value());
  options.threads = 0;
  EXPECT_TRUE(validate(options).has_value());
}

}  // namespace
}  // namespace bluedart::core
