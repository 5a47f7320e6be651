// Golden outputs: the bytes of what the pipeline returns, pinned as hashes, for several shapes,
// seeds and modes of sample(), for the analysis, for the point-set writers and for the mesh
// readers. A restructuring that claims to change nothing must leave every hash as it is; a
// change of output on purpose updates the table in the same commit, and says why.
//
// To print the current hashes (for a deliberate update): BLUEDART_GOLDEN_PRINT=1 golden_output_test

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

/// FNV-1a, 64 bits, over the exact bytes (IEEE bit patterns for floating point values).
class Hasher {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      state_ ^= p[i];
      state_ *= 0x100000001b3ull;
    }
  }
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  void vec3(const Eigen::Vector3d& v) {
    value(v.x());
    value(v.y());
    value(v.z());
  }
  std::string hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(state_));
    return text;
  }

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};

std::string hash_points(const PointSet& points) {
  Hasher h;
  h.value(points.size());
  for (const auto& p : points.positions) h.vec3(p);
  for (const auto& n : points.normals) h.vec3(n);
  for (auto c : points.classes) h.value(c);
  for (float r : points.radii) h.value(r);
  for (auto f : points.source_faces) h.value(f);
  return h.hex();
}

std::string hash_sample(const SampleSet& set) {
  Hasher h;
  h.bytes(hash_points(set.points).data(), 16);
  const SampleReport& r = set.report;
  h.value(r.output_count);
  h.value(r.maximal_count);
  h.value(r.passes);
  h.value(r.min_radius);
  h.value(r.radius_scale);
  h.value(r.domain.vertex_count);
  h.value(r.domain.face_count);
  h.value(r.domain.levels);
  h.value(r.domain.flips);
  h.value(r.gap_fills);
  h.value(r.relax_moves);
  for (auto c : r.count_per_class) h.value(c);
  for (auto c : r.candidates_per_class) h.value(c);
  return h.hex();
}

std::string hash_run(const RunSpectrum& run) {
  Hasher h;
  for (double v : run.power) h.value(v);
  for (double v : run.raps) h.value(v);
  for (double v : run.anisotropy_db) h.value(v);
  const SpectrumStats& s = run.stats;
  h.value(s.point_count);
  h.value(s.min_distance);
  h.value(s.rho);
  h.value(s.mean_nn_distance);
  h.value(s.low_frequency_energy);
  h.value(s.peak_frequency);
  h.value(s.coverage_ratio);
  h.value(s.isolated_points);
  return h.hex();
}

std::string hash_mesh(const TriangleMesh& mesh) {
  Hasher h;
  h.value(mesh.positions.size());
  for (const auto& p : mesh.positions) h.vec3(p);
  for (const auto& f : mesh.faces) h.bytes(f.data(), sizeof f);
  return h.hex();
}

bool print_mode() {
  const char* value = std::getenv("BLUEDART_GOLDEN_PRINT");
  return value != nullptr && *value != '\0' && std::string_view(value) != "0";
}

void expect_golden(std::string_view name, const std::string& actual, std::string_view expected) {
  if (print_mode()) std::printf("GOLDEN %-40s %s\n", std::string(name).c_str(), actual.c_str());
  EXPECT_EQ(actual, expected) << name << ": the output changed";
}

TriangleMesh shape(std::string_view name, int resolution = 24) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value()) << name;
  return mesh ? *mesh : TriangleMesh{};
}

struct SampleCase {
  const char* name;
  const char* shape;
  std::size_t count;
  std::uint64_t seed;
  void (*configure)(SampleOptions&);
  const char* expected;
};

void defaults(SampleOptions&) {}
void uniform(SampleOptions& o) { o.use_adaptive_radius = false; }
void exact(SampleOptions& o) { o.exact_count = true; }
void levels(SampleOptions& o) { o.domain.kind = DomainKind::kSubdivisionLevels; }
void relaxed(SampleOptions& o) { o.relax_sweeps = 2; }
void no_fill(SampleOptions& o) { o.fill_gaps = false; }
void plain(SampleOptions& o) {
  o.domain.unfolded_edges = false;
  o.chord_test = false;
}
void no_features(SampleOptions& o) {
  o.use_features = false;
  o.domain.dithered = false;
}
void uniform_relaxed_exact(SampleOptions& o) {
  o.use_adaptive_radius = false;
  o.relax_sweeps = 1;
  o.exact_count = true;
}

const SampleCase kSampleCases[] = {
    {"holed_box/default/s1", "holed_box", 1500, 1, defaults, "53500ae9a10041f1"},
    {"holed_box/default/s7", "holed_box", 1500, 7, defaults, "1cb89f8d2ff91ff0"},
    {"holed_box/uniform/s2", "holed_box", 1500, 2, uniform, "f43de6149fd696b9"},
    {"torus/default/s3", "torus", 2000, 3, defaults, "f5f1eb09e63e3bda"},
    {"torus/exact/s4", "torus", 1000, 4, exact, "e327aa3967a42452"},
    {"cad_cylinder/uniform/s5", "cad_cylinder", 1200, 5, uniform, "93bb83f80f883bb1"},
    {"bracket/default/s6", "bracket", 1200, 6, defaults, "e052ce3c3b907fa4"},
    {"random_delaunay/uniform/s1", "random_delaunay", 1500, 1, uniform, "06279968a624f5cb"},
    {"sphere/levels/s2", "sphere", 1000, 2, levels, "0c6ee197867cc6d1"},
    {"cube/levels/s3", "cube", 800, 3, levels, "a87f4eba1b0b9e85"},
    {"holed_box/relax2/s3", "holed_box", 1000, 3, relaxed, "42d23a1d23b4d89e"},
    {"box12/no_fill/s4", "box12", 1000, 4, no_fill, "120e919765b7687c"},
    {"strip_plane/plain/s5", "strip_plane", 1000, 5, plain, "73446b9bd4c1701f"},
    {"cylinder/no_features/s6", "cylinder", 900, 6, no_features, "4e75e19c110727b7"},
    {"plane/uniform_relaxed_exact/s7", "plane", 700, 7, uniform_relaxed_exact, "8f862a87e5b01a72"},
};

class GoldenSample : public ::testing::TestWithParam<SampleCase> {};

TEST_P(GoldenSample, OutputBytesAreUnchanged) {
  const SampleCase& c = GetParam();
  SampleOptions options;
  options.target_count = c.count;
  options.seed = c.seed;
  c.configure(options);
  const auto set = sample(shape(c.shape), options);
  ASSERT_TRUE(set.has_value()) << set.error().message;
  expect_golden(c.name, hash_sample(*set), c.expected);
}

std::string case_name(const ::testing::TestParamInfo<SampleCase>& info) {
  std::string name = info.param.name;
  for (char& ch : name) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Cases, GoldenSample, ::testing::ValuesIn(kSampleCases), case_name);

PointSet sampled(std::string_view name, std::size_t count, std::uint64_t seed) {
  SampleOptions options;
  options.target_count = count;
  options.seed = seed;
  options.use_adaptive_radius = false;
  auto set = sample(shape(name), options);
  EXPECT_TRUE(set.has_value());
  return set ? set->points : PointSet{};
}

TEST(GoldenAnalysis, SpectrumIsUnchanged) {
  const TriangleMesh torus = shape("torus");
  const std::vector<PointSet> runs = {sampled("torus", 800, 11), sampled("torus", 800, 12)};
  SpectrumOptions options;
  const auto bisected = analyze(torus, runs, options);
  ASSERT_TRUE(bisected.has_value()) << bisected.error().message;
  expect_golden("analysis/torus/bisected/run0", hash_run(bisected->runs[0]), "205f514fca723295");
  expect_golden("analysis/torus/bisected/average", hash_run(bisected->average), "dcaa36aabfe013a6");

  options.domain = SpectrumDomain::kSubdivisionLevels;
  options.use_unfolded_edges = false;
  const TriangleMesh box = shape("holed_box");
  const std::vector<PointSet> box_runs = {sampled("holed_box", 600, 13)};
  const auto levels = analyze(box, box_runs, options);
  ASSERT_TRUE(levels.has_value()) << levels.error().message;
  expect_golden("analysis/holed_box/levels_plain", hash_run(levels->average), "14b906115ffe8e85");
}

TEST(GoldenAnalysis, DistancesAreUnchanged) {
  const TriangleMesh mesh = shape("cad_cylinder");
  const PointSet points = sampled("cad_cylinder", 300, 14);
  const auto pairs = measure_distances(mesh, points, 0.5);
  ASSERT_TRUE(pairs.has_value()) << pairs.error().message;
  Hasher h;
  for (const auto& p : *pairs) {
    h.value(p.first);
    h.value(p.second);
    h.value(p.distance);
  }
  expect_golden("analysis/cad_cylinder/distances", h.hex(), "d7b9431d243637f7");
}

TEST(GoldenWriters, EncodedBytesAreUnchanged) {
  SampleOptions options;
  options.target_count = 500;
  options.seed = 9;
  const auto set = sample(shape("holed_box"), options);
  ASSERT_TRUE(set.has_value());
  const io::Metadata metadata = {{"samples", "500"}, {"seed", "9"}};
  // The bytes of a set without issue 21's attributes, as `attributes: none` writes them:
  // sample() now records barycentrics, which the writers write together with the face.
  PointSet points = set->points;
  points.barycentrics.clear();
  const std::pair<io::Format, const char*> formats[] = {
      {io::Format::kPly, "writer/ply"},
      {io::Format::kGlb, "writer/glb"},
      {io::Format::kDraco, "writer/drc"},
      {io::Format::kXyz, "writer/xyz"},
  };
  const char* expected[] = {"9bb336eba19e044c", "4a29a0b69c353b31", "e99276a360fcc9eb",
                            "36458cf87621b362"};
  for (std::size_t i = 0; i < std::size(formats); ++i) {
    const auto bytes = io::write_points(points, formats[i].first, metadata);
    ASSERT_TRUE(bytes.has_value()) << formats[i].second;
    Hasher h;
    h.bytes(bytes->data(), bytes->size());
    expect_golden(formats[i].second, h.hex(), expected[i]);
  }
}

TEST(GoldenReaders, SharedMeshesReadTheSame) {
  BLUEDART_REQUIRE_SHARED(fandisk, "meshes/fandisk.off");
  const std::pair<const char*, const char*> files[] = {
      {"meshes/fandisk.off", "982abd22c9598356"},
      {"meshes/bun_zipper.ply", "b07b1d700c43484d"},
      {"meshes/block.glb", "d2a387755325a577"},
      {"meshes/block.drc", "a3ebc6d7b2cc7024"},
      {"meshes/bunny.draco.glb", "a0aa1878c40cbb46"},
      {"meshes/deg_faces.obj", "e1a04545b9fe868b"},
      {"gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf", "d3cf45064db91933"},
      {"gltf/2CylinderEngine/glTF-Binary/2CylinderEngine.glb", "368e3a6090bc14d6"},
  };
  for (const auto& [relative, expected] : files) {
    const auto path = testing::shared_file(relative);
    if (!path) continue;
    const auto loaded = io::read_mesh_file(*path);
    ASSERT_TRUE(loaded.has_value()) << relative << ": " << loaded.error().message;
    expect_golden(std::string("reader/") + relative, hash_mesh(loaded->mesh), expected);
  }
}

}  // namespace
}  // namespace bluedart::core
