// Point-set .glb writer: exact round trip through read_gltf_points, the JSON it writes (exact
// float32 min/max, generator, extras, aligned views), and that the Khronos validator accepts
// every variant with no error and no warning.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "bluedart/core/attributes/surface_attributes.h"
#include "gltf_validator.h"
#include "io/formats.h"
#include "io_test_support.h"

namespace bluedart::core::io {
namespace {

using detail::read_gltf;
using detail::read_gltf_points;
using detail::write_glb_points;
using Json = nlohmann::json;

struct Parts {
  bool normals = false;
  bool classes = false;
  bool radii = false;
  bool attributes = false;  ///< issue 21's: face + barycentrics, texcoords, colours, materials
};

PointSet make_points(std::size_t count, Parts parts, std::uint32_t seed = 3) {
  PointSet points;
  std::mt19937 random(seed);
  std::normal_distribution<double> gauss;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d direction =
        Eigen::Vector3d(gauss(random), gauss(random), gauss(random)).normalized();
    points.positions.push_back(Eigen::Vector3d(0.3, -1.7, 12.0) + 2.5 * direction);
    if (parts.normals) points.normals.push_back(direction);
    if (parts.classes) points.classes.push_back(static_cast<VertexClass>(random() % 3));
    if (parts.radii) points.radii.push_back(0.05f + 0.01f * static_cast<float>(random() % 10));
    if (parts.attributes) {
      std::uniform_real_distribution<float> unit(0.0f, 1.0f);
      // Face ids across the whole uint32 range, the largest ones first.
      points.source_faces.push_back(i < 2 ? 0xFFFFFFFFu - static_cast<std::uint32_t>(i)
                                          : static_cast<std::uint32_t>(random()));
      const float a = unit(random);
      const float b = (1.0f - a) * unit(random);
      points.barycentrics.emplace_back(a, b, 1.0f - a - b);
      points.texcoords.emplace_back(unit(random), unit(random));
      points.colors.emplace_back(unit(random), unit(random), unit(random), unit(random));
      points.materials.push_back(i % 5 == 0 ? kNoMaterial : static_cast<std::uint32_t>(i % 3));
    }
  }
  return points;
}

Json glb_json(const std::string& glb) {
  std::uint32_t length = 0;
  std::memcpy(&length, glb.data() + 12, 4);
  return Json::parse(glb.substr(20, length));
}

TEST(GlbPointsWrite, RoundTripsExactlyAtFloatPrecision) {
  for (const Parts parts : {Parts{}, Parts{true, true, true}, Parts{true, false, false},
                            Parts{false, true, false}, Parts{false, false, true},
                            Parts{false, false, false, true}, Parts{true, true, true, true}}) {
    const PointSet points = make_points(777, parts);
    auto glb = write_glb_points(points, {});
    ASSERT_TRUE(glb.has_value()) << glb.error().message;
    auto back = read_gltf_points(*glb, {});
    ASSERT_TRUE(back.has_value()) << back.error().message;
    ASSERT_EQ(back->size(), points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      ASSERT_EQ(back->positions[i], points.positions[i].cast<float>().cast<double>()) << i;
    }
    ASSERT_EQ(back->normals.size(), points.normals.size());
    for (std::size_t i = 0; i < points.normals.size(); ++i) {
      EXPECT_LT((back->normals[i] - points.normals[i]).norm(), 1e-6);
    }
    EXPECT_EQ(back->classes, points.classes);
    EXPECT_EQ(back->radii, points.radii);
    EXPECT_EQ(back->source_faces, points.source_faces);
    EXPECT_EQ(back->barycentrics, points.barycentrics);
    EXPECT_EQ(back->texcoords, points.texcoords);
    EXPECT_EQ(back->colors, points.colors);
    EXPECT_EQ(back->materials, points.materials);
  }
}

TEST(GlbPointsWrite, JsonHasExactBoundsGeneratorExtrasAndAlignedViews) {
  const PointSet points = make_points(100, {true, true, true});
  auto glb = write_glb_points(
      points, {{"samples", "100"}, {"seed", "\"abc\""}, {"quality", "{\"rho\": 0.75}"}});
  ASSERT_TRUE(glb.has_value()) << glb.error().message;
  ASSERT_EQ(glb->size() % 4, 0u);
  const Json document = glb_json(*glb);
  EXPECT_EQ(document["asset"]["version"], "2.0");
  EXPECT_EQ(document["asset"]["generator"].get<std::string>().rfind("bluedart ", 0), 0u);
  EXPECT_EQ(document["extras"]["samples"], 100);
  EXPECT_EQ(document["extras"]["seed"], "abc");
  EXPECT_EQ(document["extras"]["quality"]["rho"], 0.75);
  const Json& primitive = document["meshes"][0]["primitives"][0];
  EXPECT_EQ(primitive["mode"], 0);
  const Json& position = document["accessors"][primitive["attributes"]["POSITION"].get<int>()];
  for (int axis = 0; axis < 3; ++axis) {
    float low = std::numeric_limits<float>::max();
    float high = -low;
    for (const auto& p : points.positions) {
      low = std::min(low, static_cast<float>(p[axis]));
      high = std::max(high, static_cast<float>(p[axis]));
    }
    EXPECT_EQ(static_cast<float>(position["min"][axis].get<double>()), low);
    EXPECT_EQ(position["min"][axis].get<double>(), static_cast<double>(low));
    EXPECT_EQ(position["max"][axis].get<double>(), static_cast<double>(high));
  }
  const Json& classes = document["accessors"][primitive["attributes"]["_CLASS"].get<int>()];
  EXPECT_EQ(classes["componentType"], 5121);
  EXPECT_EQ(classes["type"], "SCALAR");
  for (const auto& view : document["bufferViews"]) {
    EXPECT_EQ(view["byteOffset"].get<int>() % 4, 0);
    EXPECT_EQ(view.value("byteStride", 4) % 4, 0);
  }
  EXPECT_EQ(document["bufferViews"][classes["bufferView"].get<int>()]["byteStride"], 4);
}

TEST(GlbPointsWrite, PointsFileIsNotAMesh) {
  auto glb = write_glb_points(make_points(10, {}), {});
  ASSERT_TRUE(glb.has_value());
  auto mesh = read_gltf(*glb, {});
  ASSERT_FALSE(mesh.has_value());
  EXPECT_NE(mesh.error().message.find("1 POINTS"), std::string::npos) << mesh.error().message;
}

TEST(GlbPointsWrite, RejectsWhatCannotBeWritten) {
  EXPECT_EQ(write_glb_points(PointSet{}, {}).error().code, ErrorCode::kInvalidArgument);
  PointSet points = make_points(5, {true, true, true});
  points.classes.pop_back();
  EXPECT_EQ(write_glb_points(points, {}).error().code, ErrorCode::kInvalidArgument);
  points = make_points(5, {true, false, false});
  points.normals[2].setZero();
  EXPECT_NE(write_glb_points(points, {}).error().message.find("normals[2]"), std::string::npos);
  points = make_points(5, {false, true, false});
  points.classes[1] = static_cast<VertexClass>(7);
  EXPECT_NE(write_glb_points(points, {}).error().message.find("classes[1]"), std::string::npos);
  points = make_points(5, {});
  points.positions[4].y() = 1e300;  // not finite as float32
  EXPECT_NE(write_glb_points(points, {}).error().message.find("positions[4]"), std::string::npos);
  auto bad_metadata = write_glb_points(make_points(5, {}), {{"note", "not json"}});
  ASSERT_FALSE(bad_metadata.has_value());
  EXPECT_NE(bad_metadata.error().message.find("'note'"), std::string::npos);
}

// The Khronos validator over the files we write (tests/support/gltf_validator.h).
TEST(GlbPointsWrite, KhronosValidatorReportsNoErrorsAndNoWarnings) {
  BLUEDART_REQUIRE_GLTF_VALIDATOR();
  struct Case {
    const char* name;
    std::size_t count;
    Parts parts;
  };
  const std::vector<Case> cases = {Case{"one_point", 1, {}},
                                   Case{"one_point_all", 1, {true, true, true}},
                                   Case{"normals", 1000, {true, false, false}},
                                   Case{"classes", 1001, {false, true, false}},
                                   Case{"radii", 1002, {false, false, true}},
                                   Case{"all_10k", 10000, {true, true, true}},
                                   Case{"attributes_only", 999, {false, false, false, true}},
                                   Case{"one_point_every_attribute", 1, {true, true, true, true}},
                                   Case{"every_attribute_10k", 10000, {true, true, true, true}}};
  std::vector<std::pair<std::string, std::string>> files;
  for (const Case& c : cases) {
    auto glb =
        write_glb_points(make_points(c.count, c.parts), {{"samples", std::to_string(c.count)},
                                                         {"seed", "42"},
                                                         {"mode", "\"adaptive\""},
                                                         {"rho", "0.7512"}});
    ASSERT_TRUE(glb.has_value()) << glb.error().message;
    files.emplace_back(c.name, std::move(*glb));
  }
  const testing::GlbValidation validation = testing::validate_glb_bytes(files);
  EXPECT_TRUE(validation.is_clean) << validation.output;
  std::printf("%s", validation.output.c_str());
}

}  // namespace
}  // namespace bluedart::core::io
