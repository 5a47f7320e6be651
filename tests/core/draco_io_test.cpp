// Raw Draco (.drc): meshes, point clouds, the point-cloud writer's round trip, crash sweeps.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "io/formats.h"
#include "io_test_support.h"
#include "test_data.h"

namespace bluedart::core::io {
namespace {

using detail::read_draco;
using detail::read_draco_points;
using detail::write_draco_points;

PointSet sample_points(std::size_t count, bool with_attributes) {
  PointSet points;
  std::mt19937 random(7);
  std::normal_distribution<double> gauss;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d direction =
        Eigen::Vector3d(gauss(random), gauss(random), gauss(random)).normalized();
    points.positions.push_back(3.0 * direction + Eigen::Vector3d(1, -2, 0.5));
    if (with_attributes) {
      points.normals.push_back(direction);
      points.classes.push_back(static_cast<VertexClass>(i % 3));
      points.radii.push_back(0.01f * static_cast<float>(1 + i % 7));
    }
  }
  return points;
}

TEST(DracoRead, PointCloudIsAnErrorForMeshesAndPointsForAnalysis) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/pc_color.drc");
  const std::string bytes = testing::file_bytes(path);
  auto mesh = read_draco(bytes, {});
  ASSERT_FALSE(mesh.has_value());
  EXPECT_EQ(mesh.error().code, ErrorCode::kBadInput);
  EXPECT_NE(mesh.error().message.find("point cloud has no faces"), std::string::npos)
      << mesh.error().message;
  auto points = read_draco_points(bytes, {});
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_EQ(points->size(), 7733u);
  EXPECT_TRUE(points->classes.empty());  // its generic attributes are colours, not ours
}

TEST(DracoRead, MeshesDecodeWithTheirCounts) {
  struct Case {
    const char* path;
    std::size_t vertices;
    std::size_t faces;
  };
  // Counts from Debian draco_decoder 1.5.5 (data README): independent of this reader.
  for (const Case& c :
       {Case{"meshes/bunny_gltf.drc", 34834, 69451}, Case{"meshes/car.drc", 1856, 1744},
        Case{"meshes/test_nm.obj.edgebreaker.0.9.1.drc", 99, 170},
        Case{"meshes/hand.drc", 1502, 3000}}) {
    const auto path = testing::shared_file(c.path);
    if (!path) continue;
    auto mesh = read_draco(testing::file_bytes(*path), {});
    ASSERT_TRUE(mesh.has_value()) << c.path << ": " << mesh.error().message;
    EXPECT_EQ(mesh->mesh.faces.size(), c.faces) << c.path;
    EXPECT_EQ(mesh->report.format, Format::kDraco);
    EXPECT_GE(mesh->mesh.positions.size(), c.vertices) << c.path;
    for (const auto& face : mesh->mesh.faces) {
      for (auto vertex : face) ASSERT_LT(vertex, mesh->mesh.positions.size());
    }
    auto points = read_draco_points(testing::file_bytes(*path), {});
    ASSERT_TRUE(points.has_value()) << c.path;
    EXPECT_EQ(points->size(), mesh->mesh.positions.size());
  }
}

TEST(DracoRead, LimitsAndJunk) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/hand.drc");
  const std::string bytes = testing::file_bytes(path);
  ReadOptions options;
  options.max_faces = 2999;
  auto result = read_draco(bytes, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(result.error().message.find("max_faces = 2999"), std::string::npos);
  options = {};
  options.max_vertices = 100;
  result = read_draco(bytes, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("max_vertices = 100"), std::string::npos);
  options = {};
  options.max_input_bytes = 10;
  EXPECT_EQ(read_draco(bytes, options).error().code, ErrorCode::kLimitExceeded);
  EXPECT_EQ(read_draco("not draco at all", {}).error().code, ErrorCode::kBadInput);
  EXPECT_EQ(read_draco_points("", {}).error().code, ErrorCode::kBadInput);
}

TEST(DracoWrite, PointCloudRoundTripsExactly) {
  for (const bool with_attributes : {false, true}) {
    const PointSet points = sample_points(500, with_attributes);
    auto bytes = write_draco_points(points);
    ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
    auto back = read_draco_points(*bytes, {});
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
    // A point cloud is not a mesh.
    EXPECT_EQ(read_draco(*bytes, {}).error().code, ErrorCode::kBadInput);
  }
}

TEST(DracoWrite, RejectsInconsistentPointSets) {
  PointSet points = sample_points(10, true);
  points.radii.pop_back();
  EXPECT_EQ(write_draco_points(points).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(write_draco_points(PointSet{}).error().code, ErrorCode::kInvalidArgument);
  points = sample_points(3, false);
  points.positions[1].x() = std::nan("");
  EXPECT_EQ(write_draco_points(points).error().code, ErrorCode::kInvalidArgument);
}

// In this process (isolate_decoder = false), so that the sanitizer build sees the decoder too.
ReadOptions in_process() {
  ReadOptions options;
  options.isolate_decoder = false;
  return options;
}

void sweep(const std::string& bytes) {
  const ReadOptions options = in_process();
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    const std::string_view prefix = std::string_view(bytes).substr(0, size);
    auto mesh = read_draco(prefix, options);
    if (mesh) {
      for (const auto& face : mesh->mesh.faces) {
        for (auto vertex : face) ASSERT_LT(vertex, mesh->mesh.positions.size());
      }
    }
    (void)read_draco_points(prefix, options);
  }
  std::mt19937 random(20240602);
  for (int trial = 0; trial < 400; ++trial) {
    std::string mutated = bytes;
    const int flips = 1 + static_cast<int>(random() % 4);
    for (int flip = 0; flip < flips; ++flip) {
      mutated[random() % mutated.size()] ^= static_cast<char>(1u << (random() % 8));
    }
    auto mesh = read_draco(mutated, options);
    if (mesh) {
      for (const auto& face : mesh->mesh.faces) {
        for (auto vertex : face) ASSERT_LT(vertex, mesh->mesh.positions.size());
      }
    }
    (void)read_draco_points(mutated, options);
  }
}

TEST(DracoSweep, TruncationsAndByteFlipsNeverCrash) {
  auto written = write_draco_points(sample_points(50, true));
  ASSERT_TRUE(written.has_value());
  sweep(*written);
  for (const char* name : {"meshes/halftunnel.drc", "meshes/test_nm.obj.sequential.1.1.0.drc"}) {
    if (const auto path = testing::shared_file(name)) sweep(testing::file_bytes(*path));
  }
}

}  // namespace
}  // namespace bluedart::core::io
