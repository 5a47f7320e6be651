// The per-point attributes of issue 21 (source face + barycentrics, texture coordinates,
// colour, material) through every point-set writer and back through read_points: exact round
// trips in .glb and .drc, face ids past float's 2^24 and up to 2^32 - 1 kept, the PLY body as
// its header declares it (decoded here, independently of the PLY reader), mismatched fields
// named, the glTF material limit, and the other encodings the glTF reader accepts.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <draco/compression/encode.h>
#include <draco/core/encoder_buffer.h>
#include <draco/metadata/geometry_metadata.h>
#include <draco/point_cloud/point_cloud_builder.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/io/mesh_io.h"
#include "io/formats.h"
#include "io_test_support.h"

namespace bluedart::core::io {
namespace {

using Json = nlohmann::json;

// Face ids at the edges of every encoding: uint16 halves, float's exact integers, uint32.
const std::vector<std::uint32_t> kEdgeFaces = {0,           1,
                                               65535,       65536,
                                               65537,       (1u << 24) - 1,
                                               1u << 24,    (1u << 24) + 1,
                                               0x7FFFFFFFu, 0x80000000u,
                                               0xFFFFFFFEu, 0xFFFFFFFFu};

// A point set with every field; the first points take the edge face ids, and materials cover
// none, 0 and the largest glTF index.
PointSet make_points(std::size_t count, std::uint32_t seed = 5) {
  PointSet points;
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<double> gauss;
  const std::vector<std::uint32_t> materials = {kNoMaterial, 0, 1, 7, 65534};
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d direction =
        Eigen::Vector3d(gauss(random), gauss(random), gauss(random)).normalized();
    points.positions.push_back(Eigen::Vector3d(1.0, 2.0, -3.0) + 0.7 * direction);
    points.normals.push_back(direction);
    points.classes.push_back(static_cast<VertexClass>(random() % 3));
    points.radii.push_back(0.01f + 0.001f * static_cast<float>(random() % 50));
    points.source_faces.push_back(i < kEdgeFaces.size() ? kEdgeFaces[i]
                                                        : static_cast<std::uint32_t>(random()));
    const float a = unit(random);
    const float b = (1.0f - a) * unit(random);
    points.barycentrics.emplace_back(a, b, 1.0f - a - b);
    points.texcoords.emplace_back(unit(random) * 3.0f - 1.0f, unit(random));  // repeats too
    points.colors.emplace_back(unit(random), unit(random), unit(random), unit(random));
    points.materials.push_back(materials[random() % materials.size()]);
  }
  return points;
}

void expect_same_attributes(const PointSet& back, const PointSet& points) {
  ASSERT_EQ(back.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(back.positions[i], points.positions[i].cast<float>().cast<double>()) << i;
  }
  EXPECT_EQ(back.classes, points.classes);
  EXPECT_EQ(back.radii, points.radii);
  EXPECT_EQ(back.source_faces, points.source_faces);
  EXPECT_EQ(back.barycentrics, points.barycentrics);  // bit-exact floats
  EXPECT_EQ(back.texcoords, points.texcoords);
  EXPECT_EQ(back.colors, points.colors);
  EXPECT_EQ(back.materials, points.materials);
}

TEST(PointAttributesIo, GlbAndDracoRoundTripEveryFieldExactly) {
  const PointSet points = make_points(2000);
  for (const Format format : {Format::kGlb, Format::kDraco}) {
    SCOPED_TRACE(std::string(to_string(format)));
    auto bytes = write_points(points, format);
    ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
    for (const bool isolate : {true, false}) {
      ReadOptions options;
      options.isolate_decoder = isolate;
      auto back = read_points(*bytes, options);
      ASSERT_TRUE(back.has_value()) << back.error().message;
      expect_same_attributes(*back, points);
    }
  }
}

TEST(PointAttributesIo, FaceIdsBeyondFloatPrecisionSurviveUpTo2To32Minus1) {
  PointSet points;
  for (const std::uint32_t face : kEdgeFaces) {
    points.positions.emplace_back(face % 7, face % 11, face % 13);
    points.source_faces.push_back(face);
    points.barycentrics.emplace_back(1.0f, 0.0f, 0.0f);
  }
  for (const Format format : {Format::kGlb, Format::kDraco}) {
    auto bytes = write_points(points, format);
    ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
    auto back = read_points(*bytes);
    ASSERT_TRUE(back.has_value()) << back.error().message;
    EXPECT_EQ(back->source_faces, kEdgeFaces) << to_string(format);
    // A float would not have kept them: the test data is a real test of losslessness.
    EXPECT_NE(static_cast<std::uint32_t>(static_cast<float>((1u << 24) + 1)), (1u << 24) + 1);
  }
}

// The face and its barycentrics go together: either alone writes what a set without both
// writes (a face alone is what the sampler's sets held before issue 21).
TEST(PointAttributesIo, EmptyFieldsAndAFaceOrBarycentricsAloneWriteTodaysBytes) {
  const PointSet full = make_points(300);
  PointSet plain = full;
  plain.source_faces.clear();
  plain.barycentrics.clear();
  plain.texcoords.clear();
  plain.colors.clear();
  plain.materials.clear();
  PointSet faces_only = plain;
  faces_only.source_faces = full.source_faces;
  PointSet barycentrics_only = plain;
  barycentrics_only.barycentrics = full.barycentrics;
  for (const Format format : {Format::kGlb, Format::kDraco, Format::kPly, Format::kXyz}) {
    SCOPED_TRACE(std::string(to_string(format)));
    auto expected = write_points(plain, format, {{"samples", "300"}});
    ASSERT_TRUE(expected.has_value());
    for (const PointSet* alone : {&faces_only, &barycentrics_only}) {
      auto got = write_points(*alone, format, {{"samples", "300"}});
      ASSERT_TRUE(got.has_value()) << got.error().message;
      EXPECT_EQ(*got, *expected);
    }
    auto back = read_points(*expected);
    ASSERT_TRUE(back.has_value()) << back.error().message;
    EXPECT_TRUE(back->source_faces.empty() && back->barycentrics.empty() &&
                back->texcoords.empty() && back->colors.empty() && back->materials.empty());
  }
}

TEST(PointAttributesIo, EachFieldAloneRoundTrips) {
  const PointSet full = make_points(50);
  for (int field = 0; field < 4; ++field) {
    PointSet points;
    points.positions = full.positions;
    if (field == 0) {
      points.source_faces = full.source_faces;
      points.barycentrics = full.barycentrics;
    }
    if (field == 1) points.texcoords = full.texcoords;
    if (field == 2) points.colors = full.colors;
    if (field == 3) points.materials = full.materials;
    for (const Format format : {Format::kGlb, Format::kDraco}) {
      auto bytes = write_points(points, format);
      ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
      auto back = read_points(*bytes);
      ASSERT_TRUE(back.has_value()) << back.error().message;
      SCOPED_TRACE(std::string(to_string(format)) + " field " + std::to_string(field));
      expect_same_attributes(*back, points);
      EXPECT_TRUE(back->normals.empty());
    }
  }
}

TEST(PointAttributesIo, MismatchedLengthsNameTheField) {
  const std::map<std::string, void (*)(PointSet&)> shorten = {
      {"source_faces", [](PointSet& p) { p.source_faces.pop_back(); }},
      {"barycentrics", [](PointSet& p) { p.barycentrics.pop_back(); }},
      {"texcoords", [](PointSet& p) { p.texcoords.pop_back(); }},
      {"colors", [](PointSet& p) { p.colors.push_back(Eigen::Vector4f::Zero()); }},
      {"materials", [](PointSet& p) { p.materials.pop_back(); }},
  };
  for (const auto& [field, change] : shorten) {
    PointSet points = make_points(20);
    change(points);
    for (const Format format : {Format::kGlb, Format::kDraco, Format::kPly, Format::kXyz}) {
      auto written = write_points(points, format);
      ASSERT_FALSE(written.has_value()) << field << " " << to_string(format);
      EXPECT_EQ(written.error().code, ErrorCode::kInvalidArgument);
      EXPECT_NE(written.error().message.find(field), std::string::npos) << written.error().message;
    }
    // The writers check on their own too (they are reached without the facade in core).
    for (const auto& direct :
         {detail::write_glb_points(points, {}), detail::write_draco_points(points),
          detail::write_ply_points(points, {})}) {
      ASSERT_FALSE(direct.has_value()) << field;
      EXPECT_EQ(direct.error().code, ErrorCode::kInvalidArgument);
      EXPECT_NE(direct.error().message.find("points." + field), std::string::npos)
          << direct.error().message;
    }
  }
}

TEST(PointAttributesIo, GlbMaterialIndexLimitIsAClearError) {
  PointSet points = make_points(10);
  points.materials[6] = 65535;  // the glTF "none" code cannot be a material
  auto written = write_points(points, Format::kGlb);
  ASSERT_FALSE(written.has_value());
  EXPECT_EQ(written.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(written.error().message.find("points.materials[6] is 65535"), std::string::npos)
      << written.error().message;
  EXPECT_NE(written.error().message.find("65534"), std::string::npos) << written.error().message;
  points.materials[6] = 1000000;
  EXPECT_EQ(write_points(points, Format::kGlb).error().code, ErrorCode::kLimitExceeded);
  // Draco and PLY hold any uint32 material.
  for (const Format format : {Format::kDraco, Format::kPly}) {
    EXPECT_TRUE(write_points(points, format).has_value()) << to_string(format);
  }
  auto draco = read_points(*write_points(points, Format::kDraco));
  ASSERT_TRUE(draco.has_value());
  EXPECT_EQ(draco->materials, points.materials);
}

TEST(PointAttributesIo, ColoursAreClampedAndMustBeFinite) {
  PointSet points = make_points(4);
  points.colors[0] = Eigen::Vector4f(-0.5f, 1.5f, 0.25f, 2.0f);
  for (const Format format : {Format::kGlb, Format::kDraco}) {
    auto back = read_points(*write_points(points, format));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->colors[0], Eigen::Vector4f(0.0f, 1.0f, 0.25f, 1.0f)) << to_string(format);
  }
  points.colors[2].y() = std::nanf("");
  for (const Format format : {Format::kGlb, Format::kDraco, Format::kPly}) {
    auto written = write_points(points, format);
    ASSERT_FALSE(written.has_value()) << to_string(format);
    EXPECT_NE(written.error().message.find("points.colors[2]"), std::string::npos)
        << written.error().message;
  }
}

TEST(PointAttributesIo, GlbExtrasDocumentTheEncodings) {
  auto glb = write_points(make_points(10), Format::kGlb, {{"samples", "10"}});
  ASSERT_TRUE(glb.has_value());
  std::uint32_t length = 0;
  std::memcpy(&length, glb->data() + 12, 4);
  const Json document = Json::parse(glb->substr(20, length));
  EXPECT_EQ(document["extras"]["samples"], 10);
  const Json& encodings = document["extras"]["bluedart_attributes"];
  for (const char* name :
       {"COLOR_0", "TEXCOORD_0", "_FACE", "_BARYCENTRIC", "_MATERIAL", "_CLASS", "_RADIUS"}) {
    EXPECT_TRUE(encodings.contains(name)) << name;
  }
  EXPECT_NE(encodings["_FACE"].get<std::string>().find("x + 65536 y"), std::string::npos);
  const Json& attributes = document["meshes"][0]["primitives"][0]["attributes"];
  const auto accessor = [&](const char* name) {
    return document["accessors"][attributes[name].get<int>()];
  };
  EXPECT_EQ(accessor("_FACE")["componentType"], 5123);
  EXPECT_EQ(accessor("_FACE")["type"], "VEC2");
  EXPECT_EQ(accessor("_MATERIAL")["componentType"], 5123);
  EXPECT_EQ(accessor("COLOR_0")["type"], "VEC4");
  EXPECT_EQ(accessor("COLOR_0")["componentType"], 5126);
  // The key is ours: a caller's metadata may not take it.
  auto clash = write_points(make_points(3), Format::kGlb, {{"bluedart_attributes", "1"}});
  ASSERT_FALSE(clash.has_value());
  EXPECT_EQ(clash.error().code, ErrorCode::kInvalidArgument);
}

// A GLB with one POINTS primitive whose attributes are given as (name, accessor JSON, bytes).
struct Attribute {
  std::string name;
  Json accessor;
  std::string bytes;
};

std::string points_glb(const std::vector<Attribute>& attributes) {
  Json document = {{"asset", {{"version", "2.0"}}},
                   {"scene", 0},
                   {"scenes", Json::array({{{"nodes", {0}}}})},
                   {"nodes", Json::array({{{"mesh", 0}}})}};
  std::string bin;
  Json views = Json::array();
  Json accessors = Json::array();
  Json primitive_attributes = Json::object();
  for (const Attribute& attribute : attributes) {
    while (bin.size() % 4) bin += '\0';
    views.push_back(
        {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", attribute.bytes.size()}});
    bin += attribute.bytes;
    Json accessor = attribute.accessor;
    accessor["bufferView"] = views.size() - 1;
    accessors.push_back(accessor);
    primitive_attributes[attribute.name] = accessors.size() - 1;
  }
  while (bin.size() % 4) bin += '\0';
  document["meshes"] = Json::array(
      {{{"primitives", Json::array({{{"attributes", primitive_attributes}, {"mode", 0}}})}}});
  document["accessors"] = accessors;
  document["bufferViews"] = views;
  document["buffers"] = Json::array({{{"byteLength", bin.size()}}});
  return testing::make_glb(document.dump(), bin);
}

template <class T>
std::string raw(const std::vector<T>& values) {
  std::string out;
  testing::put(out, values);
  return out;
}

Attribute two_positions() {
  return {"POSITION",
          {{"componentType", 5126},
           {"count", 2},
           {"type", "VEC3"},
           {"min", {0, 0, 0}},
           {"max", {1, 1, 1}}},
          raw(std::vector<float>{0, 0, 0, 1, 1, 1})};
}

TEST(PointAttributesIo, GltfReaderTakesNormalizedColoursAndTexcoordsAndScalarFaces) {
  const std::string glb =
      points_glb({two_positions(),
                  {"COLOR_0",
                   {{"componentType", 5121}, {"normalized", true}, {"count", 2}, {"type", "VEC3"}},
                   raw(std::vector<std::uint8_t>{255, 0, 51, 0, 0, 0, 102, 255})},
                  {"TEXCOORD_0",
                   {{"componentType", 5123}, {"normalized", true}, {"count", 2}, {"type", "VEC2"}},
                   raw(std::vector<std::uint16_t>{0, 65535, 32768, 13107})},
                  {"_FACE",
                   {{"componentType", 5125}, {"count", 2}, {"type", "SCALAR"}},
                   raw(std::vector<std::uint32_t>{4000000000u, 17})},
                  {"_MATERIAL",
                   {{"componentType", 5123}, {"count", 2}, {"type", "SCALAR"}},
                   raw(std::vector<std::uint16_t>{65535, 3})}});
  auto points = read_points(glb);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  ASSERT_EQ(points->colors.size(), 2u);
  // VEC3 colours get alpha 1; values are linear as stored (glTF's COLOR_0 is linear).
  EXPECT_EQ(points->colors[0], Eigen::Vector4f(1.0f, 0.0f, 0.2f, 1.0f));
  EXPECT_EQ(points->colors[1], Eigen::Vector4f(0.0f, 0.0f, 0.0f, 1.0f));
  ASSERT_EQ(points->texcoords.size(), 2u);
  EXPECT_EQ(points->texcoords[0], Eigen::Vector2f(0.0f, 1.0f));
  EXPECT_FLOAT_EQ(points->texcoords[1].x(), 32768.0f / 65535.0f);
  EXPECT_EQ(points->source_faces, (std::vector<std::uint32_t>{4000000000u, 17}));
  EXPECT_TRUE(points->barycentrics.empty());
  EXPECT_EQ(points->materials, (std::vector<std::uint32_t>{kNoMaterial, 3}));
}

TEST(PointAttributesIo, GltfReaderRejectsUnnormalizedColoursAndFractionalFaces) {
  const auto fails = [](const std::string& glb, const std::string& words) {
    auto points = read_points(glb);
    ASSERT_FALSE(points.has_value());
    EXPECT_EQ(points.error().code, ErrorCode::kBadInput);
    EXPECT_NE(points.error().message.find(words), std::string::npos) << points.error().message;
  };
  fails(points_glb({two_positions(),
                    {"COLOR_0",
                     {{"componentType", 5121}, {"count", 2}, {"type", "VEC4"}},
                     raw(std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 8})}}),
        "must be normalized");
  fails(points_glb({two_positions(),
                    {"_FACE",
                     {{"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                     raw(std::vector<float>{1.5f, 2.0f})}}),
        "not an unsigned 32-bit integer");
  fails(points_glb({two_positions(),
                    {"_BARYCENTRIC",
                     {{"componentType", 5126}, {"count", 1}, {"type", "VEC3"}},
                     raw(std::vector<float>{1, 0, 0})}}),
        "1 values for 2 points");
}

// A Draco point cloud as other tools make it: uint8 RGB colours (sRGB-encoded, as from a PLY),
// and face and material as one uint32 component each.
TEST(PointAttributesIo, DracoReaderTakesByteColoursAsSrgbAndSingleIntegerFaces) {
  draco::PointCloudBuilder builder;
  builder.Start(3);
  const int position =
      builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int color = builder.AddAttribute(draco::GeometryAttribute::COLOR, 3, draco::DT_UINT8);
  const int face = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT32);
  const int material = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT32);
  const std::uint8_t colors[3][3] = {{0, 128, 255}, {10, 20, 30}, {255, 255, 255}};
  const std::uint32_t faces[3] = {7, 70000, 1u << 20};
  for (std::uint32_t point = 0; point < 3; ++point) {
    const float at[3] = {static_cast<float>(point), 0.0f, 0.0f};
    builder.SetAttributeValueForPoint(position, draco::PointIndex(point), at);
    builder.SetAttributeValueForPoint(color, draco::PointIndex(point), colors[point]);
    builder.SetAttributeValueForPoint(face, draco::PointIndex(point), &faces[point]);
    builder.SetAttributeValueForPoint(material, draco::PointIndex(point), &faces[point]);
  }
  for (const auto& [id, name] : {std::pair{face, "face"}, std::pair{material, "material"}}) {
    auto metadata = std::make_unique<draco::AttributeMetadata>();
    metadata->AddEntryString("name", name);
    builder.AddAttributeMetadata(id, std::move(metadata));
  }
  auto cloud = builder.Finalize(false);
  ASSERT_NE(cloud, nullptr);
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(encoder.EncodePointCloudToBuffer(*cloud, &buffer).ok());
  auto points = read_points(std::string(buffer.data(), buffer.size()));
  ASSERT_TRUE(points.has_value()) << points.error().message;
  ASSERT_EQ(points->colors.size(), 3u);
  for (int point = 0; point < 3; ++point) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_FLOAT_EQ(points->colors[point][c], srgb_to_linear(colors[point][c] / 255.0f));
    }
    EXPECT_EQ(points->colors[point][3], 1.0f);
  }
  EXPECT_EQ(points->source_faces, (std::vector<std::uint32_t>{7, 70000, 1u << 20}));
  EXPECT_EQ(points->materials, points->source_faces);
  EXPECT_TRUE(points->barycentrics.empty());
}

// Every prefix of a file with every attribute, and every file with one byte changed in the
// binary part, gives a point set or an error value, never a crash (ASan builds check reads).
TEST(PointAttributesIo, TruncatedAndCorruptedFilesGiveErrorsNotCrashes) {
  const PointSet points = make_points(20);
  for (const Format format : {Format::kGlb, Format::kDraco}) {
    auto bytes = write_points(points, format);
    ASSERT_TRUE(bytes.has_value());
    const std::size_t step = format == Format::kDraco ? 11 : 3;  // Draco forks per read
    for (std::size_t length = 0; length < bytes->size(); length += step) {
      auto back = read_points(std::string_view(*bytes).substr(0, length));
      EXPECT_TRUE(!back.has_value() || back->size() <= points.size()) << length;
    }
    std::mt19937 random(11);
    for (int trial = 0; trial < 60; ++trial) {
      std::string corrupted = *bytes;
      const std::size_t at = corrupted.size() / 2 + random() % (corrupted.size() / 2);
      corrupted[at] = static_cast<char>(random());
      auto back = read_points(corrupted);
      if (back.has_value()) {
        // Whatever reads back keeps the fields' lengths consistent.
        for (const std::size_t size :
             {back->source_faces.size(), back->barycentrics.size(), back->texcoords.size(),
              back->colors.size(), back->materials.size()}) {
          EXPECT_TRUE(size == 0 || size == back->size());
        }
      }
    }
  }
}

// The PLY body decoded from its own header: every property in order, little-endian.
struct PlyVertices {
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> values;
};

PlyVertices decode_ply(const std::string& bytes) {
  PlyVertices out;
  const std::size_t end = bytes.find("end_header\n");
  std::istringstream header(bytes.substr(0, end));
  std::string line;
  std::size_t count = 0;
  std::vector<std::string> types;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "element") words >> word >> count;
    if (word == "property") {
      std::string type;
      std::string name;
      words >> type >> name;
      types.push_back(type);
      out.names.push_back(name);
    }
  }
  std::size_t at = end + 11;
  for (std::size_t vertex = 0; vertex < count; ++vertex) {
    for (std::size_t p = 0; p < types.size(); ++p) {
      double value = 0;
      if (types[p] == "float") {
        float v;
        std::memcpy(&v, bytes.data() + at, 4);
        value = v;
        at += 4;
      } else if (types[p] == "uint") {
        std::uint32_t v;
        std::memcpy(&v, bytes.data() + at, 4);
        value = v;
        at += 4;
      } else if (types[p] == "uchar") {
        value = static_cast<std::uint8_t>(bytes[at]);
        at += 1;
      } else {
        ADD_FAILURE() << "unexpected PLY type " << types[p];
      }
      out.values[out.names[p]].push_back(value);
    }
  }
  EXPECT_EQ(at, bytes.size());
  return out;
}

TEST(PointAttributesIo, PlyWritesEveryFieldAsItsHeaderSays) {
  const PointSet points = make_points(500);
  auto ply = write_points(points, Format::kPly, {{"samples", "500"}});
  ASSERT_TRUE(ply.has_value()) << ply.error().message;
  const PlyVertices vertices = decode_ply(*ply);
  EXPECT_EQ(vertices.names,
            (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "class", "radius", "red",
                                      "green", "blue", "alpha", "texture_u", "texture_v", "face",
                                      "bary0", "bary1", "bary2", "material"}));
  const auto at = [&](const char* name, std::size_t i) { return vertices.values.at(name)[i]; };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector4f& color = points.colors[i];
    const char* channels[] = {"red", "green", "blue"};
    for (int c = 0; c < 3; ++c) {
      // The stored byte is the sRGB encoding, within half a step of the exact value.
      EXPECT_NEAR(at(channels[c], i), 255.0 * linear_to_srgb(color[c]), 0.5 + 1e-3) << i;
    }
    EXPECT_NEAR(at("alpha", i), 255.0 * color[3], 0.5 + 1e-3) << i;
    EXPECT_EQ(at("texture_u", i), points.texcoords[i].x());
    EXPECT_EQ(at("texture_v", i), 1.0f - points.texcoords[i].y());  // PLY's origin: bottom left
    EXPECT_EQ(at("face", i), points.source_faces[i]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(at(("bary" + std::to_string(k)).c_str(), i), points.barycentrics[i][k]);
    }
    EXPECT_EQ(at("material", i), points.materials[i]);
  }
}

// Reads the PLY back through read_points: colours within a byte in sRGB, the rest exact.
TEST(PointAttributesIo, PlyRoundTripThroughTheReader) {
  const PointSet points = make_points(300);
  auto ply = write_points(points, Format::kPly);
  ASSERT_TRUE(ply.has_value());
  auto back = read_points(*ply);
  ASSERT_TRUE(back.has_value()) << back.error().message;
  ASSERT_EQ(back->colors.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(linear_to_srgb(back->colors[i][c]), linear_to_srgb(points.colors[i][c]),
                  1.0 / 255.0 + 1e-6)
          << i;
    }
    EXPECT_NEAR(back->colors[i][3], points.colors[i][3], 1.0 / 255.0 + 1e-6) << i;
  }
  // 1 - (1 - v) in float: within an ulp of 1.
  ASSERT_EQ(back->texcoords.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(back->texcoords[i].x(), points.texcoords[i].x());
    EXPECT_NEAR(back->texcoords[i].y(), points.texcoords[i].y(), 1.2e-7f);
  }
  EXPECT_EQ(back->source_faces, points.source_faces);
  EXPECT_EQ(back->barycentrics, points.barycentrics);
  EXPECT_EQ(back->materials, points.materials);
}

TEST(PointAttributesIo, SrgbTransferIsTheStandardCurveAndInvertible) {
  EXPECT_EQ(linear_to_srgb(0.0f), 0.0f);
  EXPECT_NEAR(linear_to_srgb(1.0f), 1.0f, 1e-6);
  EXPECT_NEAR(linear_to_srgb(0.5f), 0.735357f, 1e-5);          // 1.055 * 0.5^(1/2.4) - 0.055
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.214041f, 1e-5);          // ((0.5 + 0.055) / 1.055)^2.4
  EXPECT_NEAR(linear_to_srgb(0.002f), 12.92f * 0.002f, 1e-7);  // the linear segment
  for (int step = 0; step <= 255; ++step) {
    const float encoded = static_cast<float>(step) / 255.0f;
    // Every byte survives decode then encode.
    EXPECT_EQ(std::lround(255.0f * linear_to_srgb(srgb_to_linear(encoded))), step);
  }
  float previous = -1.0f;
  for (int step = 0; step <= 1000; ++step) {
    const float value = linear_to_srgb(static_cast<float>(step) / 1000.0f);
    EXPECT_GT(value, previous);
    previous = value;
  }
}

TEST(PointAttributesIo, BytesPerPointWithEveryAttribute) {
  const std::size_t count = 10000;
  const PointSet points = make_points(count);
  PointSet before = points;  // what a set held before issue 21 (its face is not written)
  before.barycentrics.clear();
  before.texcoords.clear();
  before.colors.clear();
  before.materials.clear();
  for (const Format format : {Format::kGlb, Format::kDraco, Format::kPly, Format::kXyz}) {
    auto bytes = write_points(points, format);
    auto bytes_before = write_points(before, format);
    ASSERT_TRUE(bytes.has_value() && bytes_before.has_value());
    std::printf(
        "%s: %.1f bytes per point with every attribute, %.1f without issue 21's (%zu "
        "points)\n",
        std::string(to_string(format)).c_str(),
        static_cast<double>(bytes->size()) / static_cast<double>(count),
        static_cast<double>(bytes_before->size()) / static_cast<double>(count), count);
  }
}

}  // namespace
}  // namespace bluedart::core::io
