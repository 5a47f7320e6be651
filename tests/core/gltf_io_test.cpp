// glTF reader: tiny assets built in code for every accessor, transform and bounds case, the
// Khronos sample models and their variants, the invalid assets, and crash sweeps.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "io/formats.h"
#include "io_test_support.h"
#include "test_data.h"

namespace bluedart::core::io {
namespace {

using detail::read_gltf;
using detail::read_gltf_points;
using Json = nlohmann::json;
using testing::data_uri;
using testing::make_glb;
using testing::put;

// A unit right triangle in z = 0: positions float32 (36 bytes), u16 indices 0 1 2 at 36.
struct Asset {
  Json document;
  std::string bin;

  std::string gltf() const {
    Json copy = document;
    copy["buffers"][0]["uri"] = data_uri(bin);
    return copy.dump();
  }
  std::string glb() const { return make_glb(document.dump(), bin); }
};

Asset triangle_asset() {
  Asset asset;
  put(asset.bin, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  put(asset.bin, std::vector<std::uint16_t>{0, 1, 2, 0});
  asset.document = Json::parse(R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
    "bufferViews": [
      {"buffer": 0, "byteOffset": 0, "byteLength": 36},
      {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
    "buffers": [{"byteLength": 44}]
  })");
  return asset;
}

void expect_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected) {
  EXPECT_LT((actual - expected).norm(), 1e-9)
      << actual.transpose() << " vs " << expected.transpose();
}

// Reads the bytes, expects an error of `code` whose message contains `phrase`.
void expect_error(const std::string& bytes, ErrorCode code, const std::string& phrase,
                  const ReadOptions& options = {}) {
  auto result = read_gltf(bytes, options);
  ASSERT_FALSE(result.has_value()) << "expected an error containing '" << phrase << "'";
  EXPECT_EQ(result.error().code, code) << result.error().message;
  EXPECT_NE(result.error().message.find(phrase), std::string::npos) << result.error().message;
}

TEST(GltfRead, TriangleFromGlbAndEmbeddedGltf) {
  const Asset asset = triangle_asset();
  for (const std::string& bytes : {asset.glb(), asset.gltf()}) {
    auto result = read_gltf(bytes, {});
    ASSERT_TRUE(result.has_value()) << result.error().message;
    ASSERT_EQ(result->mesh.faces.size(), 1u);
    ASSERT_EQ(result->mesh.positions.size(), 3u);
    expect_near(result->mesh.positions[1], {1, 0, 0});
    expect_near(result->mesh.positions[2], {0, 1, 0});
    EXPECT_EQ(result->report.instances, 1u);
  }
  EXPECT_EQ(read_gltf(asset.glb(), {})->report.format, Format::kGlb);
  EXPECT_EQ(read_gltf(asset.gltf(), {})->report.format, Format::kGltf);
}

TEST(GltfRead, TrsAndMatrixComposeDownTheHierarchy) {
  Asset asset = triangle_asset();
  // Root: translate (1,2,3) and scale 2; child: 90 degrees about z (quaternion x y z w);
  // grandchild: a column-major matrix translating by (0,0,5), holding the mesh.
  const double half = std::sqrt(0.5);
  asset.document["nodes"] = Json::parse(R"([
    {"translation": [1, 2, 3], "scale": [2, 2, 2], "children": [1]},
    {"rotation": [0, 0, 0, 1], "children": [2]},
    {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1], "mesh": 0}])");
  asset.document["nodes"][1]["rotation"] = {0.0, 0.0, half, half};
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const Eigen::Affine3d world = Eigen::Translation3d(1, 2, 3) * Eigen::Scaling(2.0) *
                                Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) *
                                Eigen::Translation3d(0, 0, 5);
  expect_near(result->mesh.positions[0], world * Eigen::Vector3d(0, 0, 0));
  expect_near(result->mesh.positions[1], world * Eigen::Vector3d(1, 0, 0));
  expect_near(result->mesh.positions[2], world * Eigen::Vector3d(0, 1, 0));
  expect_near(result->mesh.positions[1], {1, 4, 13});  // by hand: (1,0,0) -> (0,1,5) -> x2 + t
}

TEST(GltfRead, InstancedMeshIsPlacedOncePerNode) {
  Asset asset = triangle_asset();
  asset.document["scenes"][0]["nodes"] = {0, 1, 2};
  asset.document["nodes"] = Json::parse(R"([
    {"mesh": 0}, {"mesh": 0, "translation": [10, 0, 0]}, {"mesh": 0, "translation": [0, 10, 0]}])");
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->report.instances, 3u);
  ASSERT_EQ(result->mesh.faces.size(), 3u);
  ASSERT_EQ(result->mesh.positions.size(), 9u);
  expect_near(result->mesh.positions[4], {11, 0, 0});
  expect_near(result->mesh.positions[8], {0, 11, 0});
  for (const auto& face : result->mesh.faces) {
    const std::set<VertexIndex> distinct(face.begin(), face.end());
    EXPECT_EQ(distinct.size(), 3u);
  }
}

TEST(GltfRead, NoDefaultSceneTakesEveryRootNode) {
  Asset asset = triangle_asset();
  asset.document.erase("scene");
  asset.document["nodes"] = Json::parse(R"([{"children": [1]}, {"mesh": 0}, {"mesh": 0}])");
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->report.instances, 2u);  // node 1 via root 0, node 2 as a root
}

TEST(GltfRead, MirroringTransformKeepsTheFaceOrientation) {
  Asset asset = triangle_asset();
  asset.document["nodes"][0]["scale"] = {-1.0, 1.0, 1.0};
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const auto& p = result->mesh.positions;
  const auto& f = result->mesh.faces[0];
  const Eigen::Vector3d normal = (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]);
  EXPECT_GT(normal.z(), 0.0);  // unmirrored normal is +z; glTF flips winding with det < 0
}

// A unit square as 4 vertices (0,0) (1,0) (0,1) (1,1), drawn in `mode` with `indices`.
Asset square_asset(int mode, const std::vector<std::uint16_t>& indices) {
  Asset asset;
  put(asset.bin, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  std::vector<std::uint16_t> padded = indices;
  if (padded.size() % 2) padded.push_back(0);
  put(asset.bin, padded);
  asset.document = triangle_asset().document;
  asset.document["accessors"][0]["count"] = 4;
  asset.document["bufferViews"][0]["byteLength"] = 48;
  asset.document["accessors"][1]["count"] = indices.size();
  asset.document["bufferViews"][1] = {
      {"buffer", 0}, {"byteOffset", 48}, {"byteLength", 2 * indices.size()}};
  asset.document["buffers"][0]["byteLength"] = asset.bin.size();
  asset.document["meshes"][0]["primitives"][0]["mode"] = mode;
  return asset;
}

void expect_consistent_unit_square(const LoadedMesh& loaded) {
  ASSERT_EQ(loaded.mesh.faces.size(), 2u);
  EXPECT_NEAR(testing::mesh_area(loaded.mesh), 1.0, 1e-12);
  for (const auto& f : loaded.mesh.faces) {
    const auto& p = loaded.mesh.positions;
    EXPECT_GT((p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]).z(), 0.0) << "winding flipped";
  }
}

TEST(GltfRead, TriangleStripAndFanAreConverted) {
  auto strip = read_gltf(square_asset(5, {0, 1, 2, 3}).glb(), {});
  ASSERT_TRUE(strip.has_value()) << strip.error().message;
  expect_consistent_unit_square(*strip);
  auto fan = read_gltf(square_asset(6, {0, 1, 3, 2}).glb(), {});
  ASSERT_TRUE(fan.has_value()) << fan.error().message;
  expect_consistent_unit_square(*fan);
}

TEST(GltfRead, PointsAndLinesPrimitivesAreSkippedAndCounted) {
  Asset asset = triangle_asset();
  auto& primitives = asset.document["meshes"][0]["primitives"];
  primitives.push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 0}});
  primitives.push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 1}, {"indices", 1}});
  primitives.push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 3}});
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->mesh.faces.size(), 1u);
  EXPECT_EQ(result->report.skipped_point_primitives, 1u);
  EXPECT_EQ(result->report.skipped_line_primitives, 2u);
  primitives.erase(0);
  expect_error(asset.glb(), ErrorCode::kBadInput, "no triangles");
}

TEST(GltfRead, IndexComponentTypesAndNoIndices) {
  Asset u8 = triangle_asset();
  u8.bin.resize(36);
  put(u8.bin, std::vector<std::uint8_t>{2, 1, 0, 0});
  u8.document["accessors"][1]["componentType"] = 5121;
  u8.document["bufferViews"][1]["byteLength"] = 3;
  u8.document["buffers"][0]["byteLength"] = u8.bin.size();
  auto result = read_gltf(u8.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->mesh.faces[0][0], 2u);

  Asset u32 = triangle_asset();
  u32.bin.resize(36);
  put(u32.bin, std::vector<std::uint32_t>{1, 2, 0});
  u32.document["accessors"][1]["componentType"] = 5125;
  u32.document["bufferViews"][1]["byteLength"] = 12;
  u32.document["buffers"][0]["byteLength"] = u32.bin.size();
  result = read_gltf(u32.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->mesh.faces[0][0], 1u);

  Asset none = triangle_asset();
  none.document["meshes"][0]["primitives"][0].erase("indices");
  result = read_gltf(none.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->mesh.faces[0], (std::array<VertexIndex, 3>{0, 1, 2}));

  Asset float_indices = triangle_asset();
  float_indices.document["accessors"][1]["componentType"] = 5126;
  expect_error(float_indices.glb(), ErrorCode::kBadInput, "componentType 5126");
}

TEST(GltfRead, SparseAccessorOverZerosAndOverData) {
  // Zeros (no bufferView) with vertices 1 and 2 substituted by sparse values.
  Asset asset = triangle_asset();
  asset.bin.clear();
  put(asset.bin, std::vector<std::uint16_t>{0, 1, 2, 0});  // indices, at 0
  put(asset.bin, std::vector<std::uint16_t>{2, 1});        // sparse indices, at 8
  put(asset.bin, std::vector<float>{0, 3, 0, 3, 0, 0});    // sparse values, at 12
  asset.document["bufferViews"] = Json::parse(R"([
    {"buffer": 0, "byteOffset": 12, "byteLength": 24},
    {"buffer": 0, "byteOffset": 0, "byteLength": 6},
    {"buffer": 0, "byteOffset": 8, "byteLength": 4}])");
  asset.document["accessors"][0].erase("bufferView");
  asset.document["accessors"][0]["sparse"] = Json::parse(R"({"count": 2,
    "indices": {"bufferView": 2, "componentType": 5123}, "values": {"bufferView": 0}})");
  asset.document["buffers"][0]["byteLength"] = asset.bin.size();
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[0], {0, 0, 0});
  expect_near(result->mesh.positions[1], {3, 0, 0});
  expect_near(result->mesh.positions[2], {0, 3, 0});
  EXPECT_NEAR(testing::mesh_area(result->mesh), 4.5, 1e-12);

  Asset bad_index = asset;
  bad_index.bin.replace(8, 2, std::string("\x07\x00", 2));  // sparse index 7 >= count 3
  expect_error(bad_index.glb(), ErrorCode::kBadInput, "index 7");
  Asset bad_count = asset;
  bad_count.document["accessors"][0]["sparse"]["count"] = 4;
  expect_error(bad_count.glb(), ErrorCode::kBadInput, "sparse: count 4");
}

TEST(GltfRead, InterleavedBufferViewWithByteStride) {
  // Each vertex: position (12 bytes) then a normal (12 bytes) that must be skipped.
  Asset asset = triangle_asset();
  asset.bin.clear();
  put(asset.bin, std::vector<float>{0, 0, 0, 9, 9, 9, 1, 0, 0, 9, 9, 9, 0, 1, 0, 9, 9, 9});
  put(asset.bin, std::vector<std::uint16_t>{0, 1, 2, 0});
  asset.document["bufferViews"][0] = {{"buffer", 0}, {"byteLength", 72}, {"byteStride", 24}};
  asset.document["bufferViews"][1]["byteOffset"] = 72;
  asset.document["buffers"][0]["byteLength"] = asset.bin.size();
  auto result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[1], {1, 0, 0});
  expect_near(result->mesh.positions[2], {0, 1, 0});

  // Offsetting the accessor into the view reads the normals as positions: same span rule.
  asset.document["accessors"][0]["byteOffset"] = 12;
  result = read_gltf(asset.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[0], {9, 9, 9});
  asset.document["accessors"][0]["byteOffset"] = 16;  // last element would end at 76 > 72
  expect_error(asset.glb(), ErrorCode::kBadInput, "exceed bufferView 0 byteLength 72");
}

TEST(GltfRead, QuantizedPositions) {
  // KHR_mesh_quantization: normalized u16 and normalized i8 positions, and plain u8 integers.
  Asset u16 = triangle_asset();
  u16.bin.clear();
  put(u16.bin, std::vector<std::uint16_t>{0, 0, 0, 0, 65535, 0, 0, 0, 0, 65535, 0, 0});
  put(u16.bin, std::vector<std::uint16_t>{0, 1, 2, 0});
  u16.document["extensionsUsed"] = {"KHR_mesh_quantization"};
  u16.document["extensionsRequired"] = {"KHR_mesh_quantization"};
  u16.document["accessors"][0].update({{"componentType", 5123}, {"normalized", true}});
  u16.document["bufferViews"][0] = {{"buffer", 0}, {"byteLength", 24}, {"byteStride", 8}};
  u16.document["bufferViews"][1]["byteOffset"] = 24;
  u16.document["buffers"][0]["byteLength"] = u16.bin.size();
  auto result = read_gltf(u16.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[1], {1, 0, 0});
  expect_near(result->mesh.positions[2], {0, 1, 0});

  Asset i8 = u16;
  i8.bin.clear();
  put(i8.bin, std::vector<std::int8_t>{0, 0, 0, 0, -128, 0, 0, 0, 0, 127, 0, 0});
  put(i8.bin, std::vector<std::uint16_t>{0, 1, 2, 0});
  i8.document["accessors"][0]["componentType"] = 5120;
  i8.document["bufferViews"][0] = {{"buffer", 0}, {"byteLength", 12}, {"byteStride", 4}};
  i8.document["bufferViews"][1]["byteOffset"] = 12;
  i8.document["buffers"][0]["byteLength"] = i8.bin.size();
  result = read_gltf(i8.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[1], {-1, 0, 0});  // -128 clamps to -1
  expect_near(result->mesh.positions[2], {0, 1, 0});

  Asset plain = i8;
  plain.document["accessors"][0]["componentType"] = 5121;
  plain.document["accessors"][0]["normalized"] = false;
  result = read_gltf(plain.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[1], {128, 0, 0});
}

TEST(GltfRead, EveryUncheckedBoundIsChecked) {
  {
    Asset asset = triangle_asset();
    asset.document["bufferViews"][0]["buffer"] = 5;
    expect_error(asset.glb(), ErrorCode::kBadInput, "buffer 5 does not exist");
  }
  {
    Asset asset = triangle_asset();
    asset.document["bufferViews"][1]["byteLength"] = 9;  // 36 + 9 > 44
    expect_error(asset.glb(), ErrorCode::kBadInput, "exceeds buffer 0 of 44 bytes");
  }
  {
    Asset asset = triangle_asset();
    asset.document["bufferViews"][0]["byteOffset"] = std::uint64_t{1} << 63;  // sum overflows
    asset.document["bufferViews"][0]["byteLength"] = std::uint64_t{1} << 63;
    expect_error(asset.glb(), ErrorCode::kBadInput, "exceeds buffer 0");
  }
  {
    Asset asset = triangle_asset();
    asset.document["accessors"][0]["count"] = 4;  // 48 bytes in a 36-byte view
    expect_error(asset.glb(), ErrorCode::kBadInput, "exceed bufferView 0 byteLength 36");
  }
  {
    Asset asset = triangle_asset();
    asset.document["bufferViews"][0]["byteStride"] = 16;  // 2 * 16 + 12 = 44 > 36
    expect_error(asset.glb(), ErrorCode::kBadInput, "stride 16");
  }
  {
    // count x stride overflows 64 bits even with the vertex limit lifted.
    Asset asset = triangle_asset();
    asset.document["accessors"][0]["count"] = std::uint64_t{1} << 61;
    asset.document["bufferViews"][0]["byteStride"] = 252;
    ReadOptions unlimited;
    unlimited.max_vertices = std::numeric_limits<std::size_t>::max();
    auto result = read_gltf(asset.glb(), unlimited);
    ASSERT_FALSE(result.has_value());
    EXPECT_NE(result.error().code, ErrorCode::kInternal) << result.error().message;
  }
  {
    Asset asset = triangle_asset();
    asset.bin.replace(36, 2, std::string("\x03\x00", 2));  // index 3 with 3 vertices
    expect_error(asset.glb(), ErrorCode::kBadInput, "index 3 at 0 >= vertex count 3");
  }
  {
    Asset asset = triangle_asset();
    asset.document["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
    expect_error(asset.glb(), ErrorCode::kBadInput, "accessor 7 does not exist");
  }
  {
    Asset asset = triangle_asset();
    asset.document["accessors"][0]["bufferView"] = 9;
    expect_error(asset.glb(), ErrorCode::kBadInput, "bufferView 9 does not exist");
  }
  {
    Asset asset = triangle_asset();
    asset.document["nodes"][0]["mesh"] = 3;
    expect_error(asset.glb(), ErrorCode::kBadInput, "mesh 3 does not exist");
  }
  {
    Asset asset = triangle_asset();
    asset.document["scenes"][0]["nodes"] = {4};
    expect_error(asset.glb(), ErrorCode::kBadInput, "node 4 does not exist");
  }
  {
    Asset asset = triangle_asset();
    asset.document["accessors"][0]["type"] = "VEC2";
    expect_error(asset.glb(), ErrorCode::kBadInput, "expected 3");
  }
  {
    Asset asset = triangle_asset();
    asset.document["nodes"][0]["translation"] = {1.0, 2.0};
    expect_error(asset.glb(), ErrorCode::kBadInput, "translation needs 3");
  }
  {
    Asset asset = triangle_asset();
    asset.bin.replace(12, 4, std::string("\x00\x00\xc0\x7f", 4));  // NaN
    expect_error(asset.glb(), ErrorCode::kBadInput, "element 1 is not finite");
  }
}

TEST(GltfRead, ImagesAreNeitherOpenedNorDecoded) {
  Asset asset = triangle_asset();
  // An image in a buffer view far outside its buffer, one naming a local file, one embedded.
  asset.document["bufferViews"].push_back(
      {{"buffer", 0}, {"byteOffset", std::uint64_t{1} << 40}, {"byteLength", 100}});
  asset.document["images"] = Json::parse(R"([
    {"bufferView": 2, "mimeType": "image/png"}, {"uri": "/etc/passwd"},
    {"uri": "data:image/png;base64,iVBORw0KGgo="}])");
  asset.document["textures"] = Json::parse(R"([{"source": 0}, {"source": 1}])");
  for (const std::string& bytes : {asset.glb(), asset.gltf()}) {
    auto result = read_gltf(bytes, {});
    ASSERT_TRUE(result.has_value()) << result.error().message;
    EXPECT_EQ(result->mesh.faces.size(), 1u);
  }
}

TEST(GltfRead, GlbContainerIsCheckedBeforeParsing) {
  const std::string glb = triangle_asset().glb();
  // The BIN chunk claims 8 more bytes than exist: tinygltf 2.7 would read past the end.
  std::string overlong = glb;
  const std::uint32_t json_length = *reinterpret_cast<const std::uint32_t*>(glb.data() + 12);
  const std::size_t bin_header = 20 + json_length;
  const std::uint32_t bin_length = 44 + 8;
  overlong.replace(bin_header, 4, std::string(reinterpret_cast<const char*>(&bin_length), 4));
  expect_error(overlong, ErrorCode::kBadInput, "runs past length");

  std::string version = glb;
  version[4] = 1;
  expect_error(version, ErrorCode::kUnsupported, "GLB version 1");
  expect_error(glb.substr(0, glb.size() - 1), ErrorCode::kBadInput, "truncated");
  expect_error(glb.substr(0, 19), ErrorCode::kBadInput, "shorter than its 20-byte header");
  auto trailing = read_gltf(glb + std::string(7, '\xff'), {});  // bytes after `length` ignored
  EXPECT_TRUE(trailing.has_value()) << trailing.error().message;
}

TEST(GltfRead, HierarchyMustBeATree) {
  Asset cycle = triangle_asset();
  cycle.document["nodes"] = Json::parse(R"([{"children": [1]}, {"children": [0], "mesh": 0}])");
  expect_error(cycle.glb(), ErrorCode::kBadInput, "reached twice");
  // 40 levels of a node listing its child twice would make 2^40 instances.
  Asset doubling = triangle_asset();
  Json nodes = Json::array();
  for (int level = 0; level < 40; ++level) nodes.push_back({{"children", {level + 1, level + 1}}});
  nodes.push_back({{"mesh", 0}});
  doubling.document["nodes"] = nodes;
  expect_error(doubling.glb(), ErrorCode::kBadInput, "reached twice");
  // A long chain is fine (no recursion).
  Asset chain = triangle_asset();
  nodes = Json::array();
  for (int level = 0; level < 20000; ++level) nodes.push_back({{"children", {level + 1}}});
  nodes.push_back({{"mesh", 0}, {"translation", {0, 0, 1}}});
  chain.document["nodes"] = nodes;
  auto result = read_gltf(chain.glb(), {});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_near(result->mesh.positions[0], {0, 0, 1});
}

TEST(GltfRead, RequiredExtensionsWeDoNotDecodeAreUnsupported) {
  Asset asset = triangle_asset();
  asset.document["extensionsUsed"] = {"EXT_meshopt_compression"};
  asset.document["extensionsRequired"] = {"EXT_meshopt_compression"};
  expect_error(asset.glb(), ErrorCode::kUnsupported, "EXT_meshopt_compression");
  asset.document["extensionsUsed"] = {"KHR_materials_unlit"};
  asset.document["extensionsRequired"] = {"KHR_materials_unlit"};  // no effect on geometry
  EXPECT_TRUE(read_gltf(asset.glb(), {}).has_value());
  asset.document["extensionsRequired"] = {"EXT_mesh_gpu_instancing"};
  expect_error(asset.glb(), ErrorCode::kUnsupported, "EXT_mesh_gpu_instancing");
}

TEST(GltfRead, LimitsAreEnforcedAndNamed) {
  Asset asset = triangle_asset();
  ReadOptions small;
  small.max_input_bytes = 100;
  expect_error(asset.glb(), ErrorCode::kLimitExceeded, "max_input_bytes = 100", small);
  ReadOptions few_vertices;
  few_vertices.max_vertices = 2;
  expect_error(asset.glb(), ErrorCode::kLimitExceeded, "max_vertices = 2", few_vertices);
  asset.document["scenes"][0]["nodes"] = {0, 1};
  asset.document["nodes"].push_back({{"mesh", 0}});
  ReadOptions one_face;
  one_face.max_faces = 1;
  expect_error(asset.glb(), ErrorCode::kLimitExceeded, "max_faces = 1", one_face);
  Asset deep = triangle_asset();
  std::string nested = std::string(100000, '[') + std::string(100000, ']');
  std::string json = deep.document.dump();
  json.insert(json.size() - 1, ",\"extras\":" + nested);
  expect_error(make_glb(json, deep.bin), ErrorCode::kLimitExceeded, "nesting");
}

class GltfUris : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::temp_directory_path() /
            ("bluedart_gltf_uri_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_ / "asset" / "sub");
    asset_ = triangle_asset();
    write(root_ / "asset" / "tri.bin", asset_.bin);
    write(root_ / "asset" / "sub" / "tri.bin", asset_.bin);
    write(root_ / "outside.bin", asset_.bin);
  }
  void TearDown() override { std::filesystem::remove_all(root_); }

  static void write(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
  }
  std::string with_uri(const std::string& uri) const {
    Json document = asset_.document;
    document["buffers"][0]["uri"] = uri;
    return document.dump();
  }
  ReadOptions in_asset() const {
    ReadOptions options;
    options.base_directory = (root_ / "asset").string();
    return options;
  }

  std::filesystem::path root_;
  Asset asset_;
};

TEST_F(GltfUris, SiblingFilesOnlyUnderTheBaseDirectory) {
  EXPECT_TRUE(read_gltf(with_uri("tri.bin"), in_asset()).has_value());
  EXPECT_TRUE(read_gltf(with_uri("sub/tri.bin"), in_asset()).has_value());
  EXPECT_TRUE(read_gltf(with_uri("./tri.bin"), in_asset()).has_value());
  expect_error(with_uri("tri.bin"), ErrorCode::kBadInput, "only embedded data URIs");
}

TEST_F(GltfUris, EscapesAreRefused) {
  const std::string outside = (root_ / "outside.bin").string();
  for (const std::string& uri :
       {std::string("../outside.bin"), std::string("sub/../../outside.bin"),
        std::string("%2e%2e/outside.bin"), outside, "file://" + outside,
        std::string("http://127.0.0.1:1/x.bin"), std::string("sub\\..\\..\\outside.bin")}) {
    auto result = read_gltf(with_uri(uri), in_asset());
    ASSERT_FALSE(result.has_value()) << uri;
    EXPECT_NE(result.error().message.find("refused"), std::string::npos)
        << uri << ": " << result.error().message;
  }
  std::filesystem::create_symlink(root_ / "outside.bin", root_ / "asset" / "link.bin");
  auto result = read_gltf(with_uri("link.bin"), in_asset());
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("outside the base directory"), std::string::npos)
      << result.error().message;
  ReadOptions budget = in_asset();
  budget.max_input_bytes = with_uri("tri.bin").size() + 10;  // the 44-byte .bin does not fit
  EXPECT_FALSE(read_gltf(with_uri("tri.bin"), budget).has_value());
}

// ---------------------------------------------------------------------------------------------
// Khronos sample models.

struct Surface {
  double area = 0;
  Eigen::AlignedBox3d box;
  std::size_t faces = 0;
};

Surface read_surface(const std::string& path) {
  ReadOptions options;
  options.base_directory = testing::folder_of(path);
  auto result = read_gltf(testing::file_bytes(path), options);
  EXPECT_TRUE(result.has_value()) << path << ": " << result.error().message;
  if (!result) return {};
  return {testing::mesh_area(result->mesh), testing::used_box(result->mesh),
          result->mesh.faces.size()};
}

void expect_same_surface(const Surface& actual, const Surface& plain, bool is_draco,
                         const std::string& what) {
  const double diagonal = plain.box.diagonal().norm();
  // Draco: 11-bit positions, at most half a step of extent / 2047 per axis.
  const double box_tolerance = is_draco ? diagonal / 2047.0 : diagonal * 1e-9;
  const double area_tolerance = is_draco ? 0.01 : 1e-9;
  EXPECT_LT((actual.box.min() - plain.box.min()).cwiseAbs().maxCoeff(), box_tolerance) << what;
  EXPECT_LT((actual.box.max() - plain.box.max()).cwiseAbs().maxCoeff(), box_tolerance) << what;
  EXPECT_NEAR(actual.area / plain.area, 1.0, area_tolerance) << what;
}

TEST(GltfSamples, EveryVariantGivesTheSameSurface) {
  const std::filesystem::path root = testing::shared_data_root() / "gltf";
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << "shared data absent";
  std::size_t compared = 0;
  for (const auto& model : std::filesystem::directory_iterator(root)) {
    const std::string name = model.path().filename().string();
    const auto plain_path = model.path() / "glTF" / (name + ".gltf");
    if (!std::filesystem::exists(plain_path)) continue;  // Invalid/, SphereTwoMaterials/
    const Surface plain = read_surface(plain_path.string());
    ASSERT_GT(plain.faces, 0u) << name;
    for (const auto& variant : std::filesystem::directory_iterator(model.path())) {
      const std::string variant_name = variant.path().filename().string();
      if (variant_name == "glTF") continue;
      for (const auto& file : std::filesystem::directory_iterator(variant.path())) {
        const auto extension = file.path().extension();
        if (extension != ".gltf" && extension != ".glb") continue;
        const bool is_draco = variant_name.find("Draco") != std::string::npos;
        expect_same_surface(read_surface(file.path().string()), plain, is_draco,
                            file.path().string());
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 25u);
}

TEST(GltfSamples, PaperMeshesAgreeWithTheirOff) {
  const std::filesystem::path root = testing::shared_data_root() / "meshes";
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << "shared data absent";
  std::size_t compared = 0;
  for (const std::string name : {"fandisk", "casting", "block", "sharp_sphere", "hand", "fertility",
                                 "bunny", "eight", "socket", "mask"}) {
    const auto off_path = root / (name + ".off");
    if (!std::filesystem::exists(off_path)) continue;
    auto off = detail::read_off(testing::file_bytes(off_path.string()), {});
    ASSERT_TRUE(off.has_value()) << name << ": " << off.error().message;
    const Surface plain{testing::mesh_area(off->mesh), testing::used_box(off->mesh),
                        off->mesh.faces.size()};
    // The .glb went through MeshLab's OBJ (6 decimals) and float32: equal up to that rounding.
    const Surface glb = read_surface((root / (name + ".glb")).string());
    const double rounding = 1e-6 + 2.0 * std::numeric_limits<float>::epsilon() *
                                       std::max(plain.box.min().cwiseAbs().maxCoeff(),
                                                plain.box.max().cwiseAbs().maxCoeff());
    EXPECT_EQ(glb.faces, plain.faces) << name;
    EXPECT_LT((glb.box.min() - plain.box.min()).cwiseAbs().maxCoeff(), rounding) << name;
    EXPECT_LT((glb.box.max() - plain.box.max()).cwiseAbs().maxCoeff(), rounding) << name;
    EXPECT_NEAR(glb.area / plain.area, 1.0, 1e-4) << name;
    const Surface draco_glb = read_surface((root / (name + ".draco.glb")).string());
    expect_same_surface(draco_glb, plain, true, name + ".draco.glb");
    EXPECT_EQ(draco_glb.faces, plain.faces) << name;
    auto drc = detail::read_draco(testing::file_bytes((root / (name + ".drc")).string()), {});
    ASSERT_TRUE(drc.has_value()) << name << ": " << drc.error().message;
    expect_same_surface(
        {testing::mesh_area(drc->mesh), testing::used_box(drc->mesh), drc->mesh.faces.size()},
        plain, true, name + ".drc");
    EXPECT_EQ(drc->mesh.faces.size(), plain.faces) << name;
    ++compared;
  }
  EXPECT_GE(compared, 5u);
}

TEST(GltfSamples, CesiumMilkTruckPlacesItsWheelsByNodeTransforms) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf");
  ReadOptions options;
  options.base_directory = testing::folder_of(path);
  auto truck = read_gltf(testing::file_bytes(path), options);
  ASSERT_TRUE(truck.has_value()) << truck.error().message;

  // Expected positions computed here from the file: node 0 (truck body, mesh 0) holds
  // node 3 -> node 4 and node 1 -> node 2 (the wheels, mesh 1), each a matrix then a rotation.
  const Json document = Json::parse(testing::file_bytes(path));
  const std::string bin = testing::file_bytes(options.base_directory + "/" +
                                              document["buffers"][0]["uri"].get<std::string>());
  const auto positions_of = [&](int mesh) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& primitive : document["meshes"][mesh]["primitives"]) {
      const Json& accessor = document["accessors"][primitive["attributes"]["POSITION"].get<int>()];
      const Json& view = document["bufferViews"][accessor["bufferView"].get<int>()];
      const std::size_t stride = view.value("byteStride", 12);
      const std::size_t start = view.value("byteOffset", 0) + accessor.value("byteOffset", 0);
      for (std::size_t i = 0; i < accessor["count"].get<std::size_t>(); ++i) {
        float xyz[3];
        std::memcpy(xyz, bin.data() + start + i * stride, 12);
        out.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
    }
    return out;
  };
  const auto node_matrix = [&](int node) {
    const Json& n = document["nodes"][node];
    Eigen::Affine3d transform = Eigen::Affine3d::Identity();
    if (n.contains("matrix")) {
      std::vector<double> m = n["matrix"].get<std::vector<double>>();
      transform.matrix() = Eigen::Map<Eigen::Matrix4d>(m.data());
    }
    if (n.contains("rotation")) {
      const auto q = n["rotation"].get<std::vector<double>>();
      transform.rotate(Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized());
    }
    return transform;
  };
  std::vector<Eigen::Vector3d> expected = positions_of(0);
  const std::vector<Eigen::Vector3d> wheel = positions_of(1);
  for (const auto& [holder, wheel_node] : {std::pair{3, 4}, std::pair{1, 2}}) {
    const Eigen::Affine3d world = node_matrix(0) * node_matrix(holder) * node_matrix(wheel_node);
    for (const auto& p : wheel) expected.push_back(world * p);
  }
  ASSERT_EQ(truck->mesh.positions.size(), expected.size());
  double worst = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    worst = std::max(worst, (truck->mesh.positions[i] - expected[i]).norm());
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(truck->report.instances, 3u);
  EXPECT_EQ(truck->mesh.faces.size(), 2088u + 2 * 768u);  // index counts / 3 per placement
}

TEST(GltfSamples, TwoCylinderEngineInstancesTheSceneTriangleCount) {
  BLUEDART_REQUIRE_SHARED(plain, "gltf/2CylinderEngine/glTF/2CylinderEngine.gltf");
  BLUEDART_REQUIRE_SHARED(binary, "gltf/2CylinderEngine/glTF-Binary/2CylinderEngine.glb");
  BLUEDART_REQUIRE_SHARED(draco, "gltf/2CylinderEngine/glTF-Draco/2CylinderEngine.gltf");
  for (const std::string& path : {plain, binary}) {
    ReadOptions options;
    options.base_directory = testing::folder_of(path);
    auto engine = read_gltf(testing::file_bytes(path), options);
    ASSERT_TRUE(engine.has_value()) << engine.error().message;
    EXPECT_EQ(engine->mesh.faces.size(), 121496u) << path;  // data README: scene, not mesh list
    EXPECT_EQ(engine->report.instances, 67u) << path;
  }
  ReadOptions options;
  options.base_directory = testing::folder_of(draco);
  auto engine = read_gltf(testing::file_bytes(draco), options);
  ASSERT_TRUE(engine.has_value()) << engine.error().message;
  EXPECT_EQ(engine->mesh.faces.size(), 110336u);  // Draco dropped index-degenerate triangles
}

TEST(GltfSamples, AccessorCases) {
  BLUEDART_REQUIRE_SHARED(sparse, "gltf/SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf");
  ReadOptions options;
  options.base_directory = testing::folder_of(sparse);
  auto grid = read_gltf(testing::file_bytes(sparse), options);
  ASSERT_TRUE(grid.has_value()) << grid.error().message;
  EXPECT_EQ(grid->mesh.positions.size(), 14u);
  EXPECT_EQ(grid->mesh.faces.size(), 12u);
  // The dense data is a 7 x 2 grid with y in {0, 1}; the sparse entries move vertices 8, 10
  // and 12 to y = 2, 3, 4 (the accessor's max, read here from the file).
  const Json document = Json::parse(testing::file_bytes(sparse));
  EXPECT_EQ(grid->mesh.positions[10], Eigen::Vector3d(3, 3, 0));
  EXPECT_EQ(grid->mesh.positions[9], Eigen::Vector3d(2, 1, 0));
  EXPECT_DOUBLE_EQ(testing::used_box(grid->mesh).max().y(),
                   document["accessors"][1]["max"][1].get<double>());

  BLUEDART_REQUIRE_SHARED(box, "gltf/Box/glTF/Box.gltf");
  BLUEDART_REQUIRE_SHARED(interleaved, "gltf/BoxInterleaved/glTF/BoxInterleaved.gltf");
  for (const std::string& path : {box, interleaved}) {
    const Surface cube = read_surface(path);
    EXPECT_NEAR(cube.area, 6.0, 1e-6) << path;  // the unit cube
    EXPECT_EQ(cube.faces, 12u);
  }
  BLUEDART_REQUIRE_SHARED(unindexed,
                          "gltf/TriangleWithoutIndices/glTF/TriangleWithoutIndices.gltf");
  const Surface triangle = read_surface(unindexed);
  EXPECT_EQ(triangle.faces, 1u);
  EXPECT_NEAR(triangle.area, 0.5, 1e-9);
}

TEST(GltfSamples, InvalidAssetsGiveClearErrors) {
  struct Case {
    const char* path;
    const char* phrase;  // nullptr: documented to load
  };
  const Case cases[] = {
      {"gltf/Invalid/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "not finite"},
      {"gltf/Invalid/IncorrectVertexArrays/Cube.gltf", "not a multiple of 3"},
      {"gltf/Invalid/IndexOutOfRange/IndexOutOfRange.gltf", ">= vertex count"},
      {"gltf/Invalid/IndexOutOfRange/AllIndicesOutOfRange.gltf", ">= vertex count"},
      {"gltf/Invalid/MissingBin/BoxTextured.gltf", "not found in the base directory"},
      {"gltf/Invalid/RecursiveNodes/RecursiveNodes.gltf", "reached twice"},
      {"gltf/Invalid/TestNoRootNode/NoScene.gltf", "scene 0 does not exist"},
      {"gltf/Invalid/TestNoRootNode/SceneWithoutNodes.gltf", "no triangles"},
      // Wrong normals do not matter to the surface: documented to load.
      {"gltf/Invalid/BoxBadNormals-glTF-Binary/BoxBadNormals.glb", nullptr},
  };
  for (const Case& c : cases) {
    const auto path = testing::shared_file(c.path);
    if (!path) continue;
    ReadOptions options;
    options.base_directory = testing::folder_of(*path);
    auto result = read_gltf(testing::file_bytes(*path), options);
    if (c.phrase == nullptr) {
      EXPECT_TRUE(result.has_value()) << c.path << ": " << result.error().message;
      continue;
    }
    ASSERT_FALSE(result.has_value()) << c.path;
    EXPECT_EQ(result.error().code, ErrorCode::kBadInput) << c.path;
    EXPECT_NE(result.error().message.find(c.phrase), std::string::npos)
        << c.path << ": " << result.error().message;
  }
}

TEST(GltfSamples, SphereTwoMaterialsMeshAndPointCloud) {
  BLUEDART_REQUIRE_SHARED(
      path, "gltf/SphereTwoMaterials/glTF/sphere_two_materials_mesh_and_point_cloud.gltf");
  ReadOptions options;
  options.base_directory = testing::folder_of(path);
  const std::string bytes = testing::file_bytes(path);
  auto mesh = read_gltf(bytes, options);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
  EXPECT_EQ(mesh->report.skipped_point_primitives, 1u);
  EXPECT_GT(mesh->mesh.faces.size(), 0u);
  auto points = read_gltf_points(bytes, options);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  const Json document = Json::parse(bytes);
  std::size_t expected = 0;
  for (const auto& primitive : document["meshes"][0]["primitives"]) {
    if (primitive.value("mode", 4) == 0) {
      expected = document["accessors"][primitive["attributes"]["POSITION"].get<int>()]["count"];
    }
  }
  EXPECT_EQ(points->size(), expected);
  EXPECT_GT(expected, 0u);
}

// ---------------------------------------------------------------------------------------------
// Crash sweeps: every prefix and seeded byte flips; any result is fine, a crash is not.

void sweep(const std::string& bytes, const ReadOptions& options) {
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    auto result = read_gltf(std::string_view(bytes).substr(0, size), options);
    if (result) EXPECT_GT(result->mesh.faces.size(), 0u);
    (void)read_gltf_points(std::string_view(bytes).substr(0, size), options);
  }
  std::mt19937 random(20240601);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string mutated = bytes;
    const int flips = 1 + static_cast<int>(random() % 4);
    for (int flip = 0; flip < flips; ++flip) {
      mutated[random() % mutated.size()] ^= static_cast<char>(1u << (random() % 8));
    }
    auto result = read_gltf(mutated, options);
    if (result) {
      for (const auto& face : result->mesh.faces) {
        for (auto vertex : face) ASSERT_LT(vertex, result->mesh.positions.size());
      }
    }
  }
}

TEST(GltfSweep, TruncationsAndByteFlipsNeverCrash) {
  sweep(triangle_asset().glb(), {});
  sweep(triangle_asset().gltf(), {});
  if (const auto box = testing::shared_file("gltf/Box/glTF-Draco-Binary-google/Box_Draco.glb")) {
    // In this process, so that the sanitizer build sees the Draco decoder's reads too.
    ReadOptions in_process;
    in_process.isolate_decoder = false;
    sweep(testing::file_bytes(*box), in_process);
  }
  if (const auto box = testing::shared_file("gltf/BoxInterleaved/glTF-Binary/BoxInterleaved.glb")) {
    sweep(testing::file_bytes(*box), {});
  }
}

}  // namespace
}  // namespace bluedart::core::io

namespace bluedart::core::io {
namespace {

TEST(GltfFacade, SniffsDispatchesAndOpensOnlySiblingFiles) {
  const Asset asset = triangle_asset();
  auto glb = read_mesh(asset.glb());
  ASSERT_TRUE(glb.has_value()) << glb.error().message;
  EXPECT_EQ(glb->report.format, Format::kGlb);
  auto gltf = read_mesh(asset.gltf());
  ASSERT_TRUE(gltf.has_value()) << gltf.error().message;
  EXPECT_EQ(gltf->report.format, Format::kGltf);

  BLUEDART_REQUIRE_SHARED(box, "gltf/Box/glTF/Box.gltf");
  auto from_file = read_mesh_file(box);  // Box0.bin beside it may be opened
  ASSERT_TRUE(from_file.has_value()) << from_file.error().message;
  EXPECT_EQ(from_file->mesh.faces.size(), 12u);
  auto from_bytes = read_mesh(testing::file_bytes(box));  // bytes alone: no file access
  ASSERT_FALSE(from_bytes.has_value());
  EXPECT_NE(from_bytes.error().message.find("refused"), std::string::npos)
      << from_bytes.error().message;
}

TEST(GltfFacade, DracoPointCloudAndPointSetFormats) {
  BLUEDART_REQUIRE_SHARED(cloud, "meshes/pc_color.drc");
  auto mesh = read_mesh_file(cloud);
  ASSERT_FALSE(mesh.has_value());
  EXPECT_NE(mesh.error().message.find("no faces"), std::string::npos) << mesh.error().message;
  auto points = read_points_file(cloud);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_EQ(points->size(), 7733u);
  for (const Format format : {Format::kGlb, Format::kDraco}) {
    auto written = write_points(*points, format, {{"source", "\"pc_color\""}});
    ASSERT_TRUE(written.has_value()) << written.error().message;
    auto back = read_points(*written);
    ASSERT_TRUE(back.has_value()) << back.error().message;
    ASSERT_EQ(back->size(), points->size());
    EXPECT_EQ(back->positions[100], points->positions[100].cast<float>().cast<double>());
  }
}

}  // namespace
}  // namespace bluedart::core::io
