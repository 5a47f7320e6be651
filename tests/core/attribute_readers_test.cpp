// What the readers carry besides triangles: OBJ `vt` and `v x y z r g b`, PLY colours and UVs
// (per vertex and per corner), glTF TEXCOORD_n / COLOR_0 / materials / origins per placed
// primitive, and the shared textured assets end to end through the attribute stage.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/sampler.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

std::string base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint8_t(bytes[i]) << 16) | (std::uint8_t(bytes[i + 1]) << 8) |
                            std::uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kDigits[(v >> (6 * k)) & 63]);
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t v = std::uint8_t(bytes[i]) << 16;
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t v = (std::uint8_t(bytes[i]) << 16) | (std::uint8_t(bytes[i + 1]) << 8);
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], kDigits[(v >> 6) & 63], '='};
  }
  return out;
}

template <class T>
void append(std::string& buffer, const std::vector<T>& values) {
  buffer.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

PointSet sample_with_attributes(const io::LoadedMesh& loaded, std::size_t count,
                                AttributeReport* report_out = nullptr) {
  SampleOptions options;
  options.target_count = count;
  auto set = sample(loaded.mesh, options);
  EXPECT_TRUE(set.has_value()) << (set ? "" : set.error().message);
  auto report = transfer_attributes(loaded.mesh, loaded.attributes, {}, set->points);
  EXPECT_TRUE(report.has_value()) << (report ? "" : report.error().message);
  if (report_out && report) *report_out = *report;
  return set->points;
}

TEST(ObjAttributes, TextureCoordinatesPerCornerAndVertexColours) {
  // Two triangles of a unit square; the second uses other vt entries for the shared corners
  // (a seam), and vertex 3 has no colour... no: every v line has a colour here.
  const std::string obj =
      "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
      "f 1/1 2/2 3/3\nf 1/5 3/5 4/4\n";
  auto loaded = io::read_mesh(obj);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const SurfaceAttributes& a = loaded->attributes;
  ASSERT_EQ(a.texcoords.size(), 1u);
  ASSERT_EQ(a.texcoords[0].corners.size(), 2u);
  // glTF's axis: v' = 1 - v.
  EXPECT_EQ(a.texcoords[0].at(loaded->mesh, 0, 2), Eigen::Vector2f(1.0f, 0.0f));
  EXPECT_EQ(a.texcoords[0].at(loaded->mesh, 1, 0), Eigen::Vector2f(0.5f, 0.5f));
  EXPECT_EQ(a.texcoords[0].at(loaded->mesh, 0, 0), Eigen::Vector2f(0.0f, 1.0f));
  ASSERT_EQ(a.colors.values.size(), 4u);
  EXPECT_EQ(a.colors.values[0], Eigen::Vector4f(1, 0, 0, 1));
  PointSet points = sample_with_attributes(*loaded, 200);
  ASSERT_EQ(points.texcoords.size(), points.size());
  ASSERT_EQ(points.colors.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points.positions[i];
    if (points.source_faces[i] == 0) {
      // Face 0 maps the square's corners straight: uv = (x, 1 - y).
      EXPECT_NEAR(points.texcoords[i].x(), p.x(), 1e-5);
      EXPECT_NEAR(points.texcoords[i].y(), 1 - p.y(), 1e-5);
    }
  }
  // The colour is the linear blend of the corners' display values decoded from sRGB.
  EXPECT_EQ(a.colors.values[3], Eigen::Vector4f(1, 1, 1, 1));
}

TEST(ObjAttributes, FacesWithoutVtHaveNoUv) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0.25 0.75\n"
      "f 1/1 2/1 3/1\nf 1 3 4\n";
  auto loaded = io::read_mesh(obj);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const auto& uvs = loaded->attributes.texcoords.at(0);
  EXPECT_FALSE(std::isnan(uvs.at(loaded->mesh, 0, 0).x()));
  EXPECT_TRUE(std::isnan(uvs.at(loaded->mesh, 1, 0).x()));
  EXPECT_TRUE(loaded->attributes.colors.empty());
  // A bad vt index costs that corner its UV, with a warning naming it; the geometry stands.
  auto bad = io::read_mesh(std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/7 3/1\n"));
  ASSERT_TRUE(bad.has_value()) << bad.error().message;
  ASSERT_EQ(bad->attributes.warnings.size(), 1u);
  EXPECT_NE(bad->attributes.warnings[0].find("2/7"), std::string::npos);
  EXPECT_TRUE(std::isnan(bad->attributes.texcoords.at(0).at(bad->mesh, 0, 1).x()));
}

TEST(PlyAttributes, ColoursAndUvsPerVertexAndPerCorner) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property float s\nproperty float t\nelement face 1\n"
      "property list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
      "0 0 0 255 0 0 0 0\n1 0 0 0 255 0 1 0\n1 1 0 0 0 255 1 1\n0 1 0 128 128 128 0 1\n"
      "4 0 1 2 3 8 0 0 0.5 0 0.5 0.5 0 0.5\n";
  auto loaded = io::read_mesh(ply);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const SurfaceAttributes& a = loaded->attributes;
  ASSERT_EQ(loaded->mesh.faces.size(), 2u);
  ASSERT_EQ(a.colors.values.size(), 4u);
  EXPECT_NEAR(a.colors.values[3][0], srgb_to_linear(128 / 255.0f), 1e-7f);
  // Vertex UVs win over the per-corner list when both are present.
  ASSERT_EQ(a.texcoords.size(), 1u);
  EXPECT_TRUE(a.texcoords[0].corners.empty());
  EXPECT_EQ(a.texcoords[0].values[2], Eigen::Vector2f(1.0f, 0.0f));  // (1, 1) -> v' = 0
  // Without vertex UVs the per-corner list is used, fan-triangulated with the polygon.
  const std::string corner_only =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "property list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
      "4 0 1 2 3 8 0 0 0.5 0 0.5 0.5 0 0.5\n";
  auto corners = io::read_mesh(corner_only);
  ASSERT_TRUE(corners.has_value()) << corners.error().message;
  const auto& uvs = corners->attributes.texcoords.at(0);
  ASSERT_EQ(uvs.corners.size(), 2u);
  EXPECT_EQ(uvs.at(corners->mesh, 1, 1), Eigen::Vector2f(0.5f, 0.5f));  // corner 2: (.5, .5)
  EXPECT_EQ(uvs.at(corners->mesh, 1, 2), Eigen::Vector2f(0.0f, 0.5f));  // corner 3: (0, .5)
}

// A glTF with two primitives of one mesh placed by two nodes: primitive 0 has TEXCOORD_0 and
// COLOR_0 and material 1; primitive 1 has neither and material 0.
std::string two_primitive_gltf() {
  std::string buffer;
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::vector<float> uvs = {0, 0, 1, 0, 1, 1, 0, 1};
  const std::vector<float> colours = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 1};
  const std::vector<std::uint16_t> indices = {0, 1, 2, 0, 2, 3};
  const std::vector<float> beside = {2, 0, 0, 3, 0, 0, 3, 1, 0, 2, 1, 0};  // primitive 1
  append(buffer, positions);                                               // 0, 48 bytes
  append(buffer, uvs);                                                     // 48, 32
  append(buffer, colours);                                                 // 80, 64
  append(buffer, indices);                                                 // 144, 12
  append(buffer, beside);                                                  // 156, 48
  const std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
 "nodes":[{"mesh":0},{"mesh":0,"translation":[0,0,5]}],
 "meshes":[{"primitives":[
   {"attributes":{"POSITION":0,"TEXCOORD_0":1,"COLOR_0":2},"indices":3,"material":1},
   {"attributes":{"POSITION":4},"indices":3,"material":0}]}],
 "materials":[{"name":"plain"},{"name":"tinted","pbrMetallicRoughness":{"baseColorFactor":[0.5,1,1,1]}}],
 "accessors":[
   {"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
   {"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
   {"bufferView":2,"componentType":5126,"count":4,"type":"VEC4"},
   {"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"},
   {"bufferView":4,"componentType":5126,"count":4,"type":"VEC3","min":[2,0,0],"max":[3,1,0]}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
   {"buffer":0,"byteOffset":80,"byteLength":64},{"buffer":0,"byteOffset":144,"byteLength":12},
   {"buffer":0,"byteOffset":156,"byteLength":48}],
 "buffers":[{"byteLength":204,"uri":"data:application/octet-stream;base64,)" +
                           base64(buffer) + R"("}]})";
  return json;
}

TEST(GltfAttributes, PrimitivesKeepTheirOwnValuesMaterialsAndOrigins) {
  auto loaded = io::read_mesh(two_primitive_gltf());
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const SurfaceAttributes& a = loaded->attributes;
  // Two nodes x two primitives x 2 triangles, in node then primitive order.
  ASSERT_EQ(loaded->mesh.faces.size(), 8u);
  ASSERT_EQ(a.origins.size(), 4u);
  EXPECT_EQ(a.origins[1].first, 2u);
  EXPECT_EQ(a.origins[1].primitive, 1u);
  EXPECT_EQ(a.origins[2].node, 1u);
  EXPECT_EQ(a.origins[3].first, 6u);
  ASSERT_EQ(a.face_material.size(), 8u);
  EXPECT_EQ(a.face_material[0], 1u);
  EXPECT_EQ(a.face_material[2], 0u);
  ASSERT_EQ(a.materials.size(), 2u);
  EXPECT_EQ(a.materials[1].name, "tinted");
  EXPECT_EQ(a.materials[1].base_color_factor, Eigen::Vector4f(0.5f, 1, 1, 1));
  ASSERT_EQ(a.texcoords.size(), 1u);
  ASSERT_EQ(a.texcoords[0].values.size(), loaded->mesh.positions.size());
  EXPECT_FALSE(std::isnan(a.texcoords[0].at(loaded->mesh, 0, 0).x()));
  EXPECT_TRUE(std::isnan(a.texcoords[0].at(loaded->mesh, 2, 0).x()));  // primitive 1: none

  AttributeReport report;
  PointSet points = sample_with_attributes(*loaded, 300, &report);
  ASSERT_EQ(points.colors.size(), points.size());
  EXPECT_TRUE(report.written.material && report.written.texcoord && report.written.color);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::uint32_t f = points.source_faces[i];
    const Eigen::Vector4f& c = points.colors[i];
    EXPECT_EQ(points.materials[i], a.face_material[f]);
    if (a.face_material[f] == 0) {
      EXPECT_EQ(c, Eigen::Vector4f::Ones());  // untinted, no vertex colour there
    } else {
      // factor x COLOR_0 blend: red channel halved.
      Eigen::Vector4f expected = Eigen::Vector4f::Zero();
      const Eigen::Vector3f& b = points.barycentrics[i];
      for (int k = 0; k < 3; ++k) expected += b[k] * a.colors.at(loaded->mesh, f, k);
      expected[0] *= 0.5f;
      EXPECT_LT((c - expected).cwiseAbs().maxCoeff(), 1e-6f);
    }
  }
  // The uv warning: samples on primitive 1 have none.
  bool warned = false;
  for (const auto& w : report.warnings) warned |= w.find("TEXCOORD_0") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(GltfAttributes, ReadAttributesOffGivesTrianglesOnly) {
  io::ReadOptions options;
  options.read_attributes = false;
  auto loaded = io::read_mesh(two_primitive_gltf(), options);
  ASSERT_TRUE(loaded.has_value());
  EXPECT_TRUE(loaded->attributes.texcoords.empty());
  EXPECT_TRUE(loaded->attributes.colors.empty());
  EXPECT_TRUE(loaded->attributes.materials.empty());
}

// Per-material sample counts against per-material area, and colour that varies.
void expect_textured_asset(const std::string& path, std::size_t count) {
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_TRUE(loaded->attributes.warnings.empty())
      << path << ": " << loaded->attributes.warnings.front();
  AttributeReport report;
  SampleOptions options;
  options.target_count = count;
  options.use_adaptive_radius = false;  // uniform: counts follow area
  auto set = sample(loaded->mesh, options);
  ASSERT_TRUE(set.has_value()) << set.error().message;
  auto transferred = transfer_attributes(loaded->mesh, loaded->attributes, {}, set->points);
  ASSERT_TRUE(transferred.has_value()) << transferred.error().message;
  const PointSet& points = set->points;
  ASSERT_EQ(points.colors.size(), points.size());
  EXPECT_GT(transferred->texture_lookups, points.size() / 2) << path;
  // Colour varies: the spread of the red channel over the samples.
  double mean = 0, square = 0;
  for (const auto& c : points.colors) {
    mean += c[0];
    square += c[0] * c[0];
  }
  mean /= points.size();
  const double spread = std::sqrt(std::max(0.0, square / points.size() - mean * mean));
  EXPECT_GT(spread, 0.02) << path;
  // Per material: the share of samples is the share of area within 5% (of the total).
  std::map<std::uint32_t, double> area;
  double total = 0;
  for (std::size_t f = 0; f < loaded->mesh.faces.size(); ++f) {
    const double face = face_area(loaded->mesh, static_cast<FaceIndex>(f));
    area[loaded->attributes.face_material.empty() ? kNoMaterial
                                                  : loaded->attributes.face_material[f]] += face;
    total += face;
  }
  std::map<std::uint32_t, double> share;
  for (const std::uint32_t m : points.materials) share[m] += 1.0 / points.size();
  for (const auto& [m, a] : area) {
    EXPECT_NEAR(share[m], a / total, 0.05) << path << " material " << m;
  }
}

TEST(SharedAssets, AvocadoTexturedGltf) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/Avocado/glTF/Avocado.gltf");
  expect_textured_asset(path, 3000);
}

TEST(SharedAssets, MilkTruckFourPrimitivesOneTexture) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb");
  expect_textured_asset(path, 4000);
}

TEST(SharedAssets, DracoMilkTruckCarriesTexcoords) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/CesiumMilkTruck/glTF-Draco/CesiumMilkTruck.gltf");
  expect_textured_asset(path, 4000);
}

}  // namespace
}  // namespace bluedart::core
