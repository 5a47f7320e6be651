// Tensor-voting classes against what the geometry says: cube corners and edges, smooth
// shapes, and on CAD models the crease edges found by the dihedral angle.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

TriangleMesh checked_shape(const char* name, int resolution) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value());
  auto checked = check_mesh(*mesh);
  EXPECT_TRUE(checked.has_value());
  return checked->mesh;
}

TEST(Classification, CubeCornersEdgesAndFaces) {
  const TriangleMesh mesh = checked_shape("cube", 6);
  const VertexFeatures features = classify_vertices(mesh, {});
  int corners = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d p = mesh.positions[v];
    int extreme_axes = 0;
    for (int axis = 0; axis < 3; ++axis) extreme_axes += std::abs(std::abs(p[axis]) - 0.5) < 1e-12;
    const VertexClass expected = extreme_axes == 3   ? VertexClass::kCorner
                                 : extreme_axes == 2 ? VertexClass::kSharp
                                                     : VertexClass::kSmooth;
    EXPECT_EQ(features.classes[v], expected) << "vertex " << v;
    corners += features.classes[v] == VertexClass::kCorner;
    if (expected == VertexClass::kCorner) {
      EXPECT_NEAR(features.lambda3[v], 1.0 / 3.0, 1e-6);
    }
    if (expected == VertexClass::kSharp) {
      EXPECT_NEAR(features.lambda2[v], 0.5, 1e-6);  // 90-degree crease: (1 - cos 90) / 2
    }
  }
  EXPECT_EQ(corners, 8);
}

TEST(Classification, SmoothShapesHaveNoFeatures) {
  for (const char* name : {"sphere", "torus"}) {
    const TriangleMesh mesh = checked_shape(name, 16);
    const VertexFeatures features = classify_vertices(mesh, {});
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      EXPECT_EQ(features.classes[v], VertexClass::kSmooth) << name << " vertex " << v;
    }
  }
}

TEST(Classification, TwoFacesGiveTheDihedralFormula) {
  // l2 = (1 - |cos theta|) / 2 for two faces at dihedral angle theta.
  for (const double degrees : {10.0, 30.0, 60.0, 90.0, 135.0}) {
    const double theta = degrees * std::numbers::pi / 180;
    TriangleMesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -std::cos(theta), std::sin(theta)}};
    mesh.faces = {{0, 1, 2}, {1, 0, 3}};
    const Eigen::Vector3d lambda = normal_tensor_eigenvalues(mesh, {0, 1});
    // The tensor ignores normal signs: a fold past 90 degrees reads as its supplement.
    EXPECT_NEAR(lambda[1], (1 - std::abs(std::cos(theta))) / 2, 1e-9) << degrees;
    EXPECT_NEAR(lambda.sum(), 1.0, 1e-12);
  }
}

// Largest dihedral angle (degrees, between face normals) over the edges at each vertex.
std::vector<double> max_dihedral_per_vertex(const TriangleMesh& mesh) {
  std::map<std::pair<VertexIndex, VertexIndex>, std::vector<FaceIndex>> edge_faces;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      VertexIndex a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      edge_faces[{a, b}].push_back(static_cast<FaceIndex>(f));
    }
  }
  std::vector<double> result(mesh.positions.size(), 0);
  for (const auto& [edge, faces] : edge_faces) {
    if (faces.size() != 2) continue;
    const double cosine =
        std::clamp(face_normal(mesh, faces[0]).dot(face_normal(mesh, faces[1])), -1.0, 1.0);
    const double degrees = std::acos(std::abs(cosine)) * 180 / std::numbers::pi;
    result[edge.first] = std::max(result[edge.first], degrees);
    result[edge.second] = std::max(result[edge.second], degrees);
  }
  return result;
}

// On CAD parts the sharp class follows the dihedral-angle creases: vertices on a crease
// sharper than 45 degrees are sharp or corners, vertices whose edges all bend less than 8
// degrees are smooth. (A vertex's one-ring can mix several gentle bends, hence the margins.)
void expect_classes_follow_creases(const std::string& path) {
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  auto checked = check_mesh(loaded->mesh);
  ASSERT_TRUE(checked.has_value());
  const TriangleMesh& mesh = checked->mesh;
  const VertexFeatures features = classify_vertices(mesh, {});
  const std::vector<double> dihedral = max_dihedral_per_vertex(mesh);
  int creased = 0, creased_found = 0, flat = 0, flat_smooth = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (dihedral[v] >= 45) {
      ++creased;
      creased_found += features.classes[v] != VertexClass::kSmooth;
    } else if (dihedral[v] <= 8) {
      ++flat;
      flat_smooth += features.classes[v] == VertexClass::kSmooth;
    }
  }
  ASSERT_GT(creased, 20) << path;
  EXPECT_GE(creased_found, 0.95 * creased) << path;
  EXPECT_GE(flat_smooth, 0.97 * flat) << path;
}

TEST(Classification, FandiskFollowsCreases) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/fandisk.off");
  expect_classes_follow_creases(path);
}

TEST(Classification, BlockFollowsCreases) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/block.off");
  expect_classes_follow_creases(path);
}

TEST(Classification, CastingFollowsCreases) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/casting.off");
  expect_classes_follow_creases(path);
}

// The crease curves on the calling thread beside the tensors in chunks on the others: the
// same classes, curvatures and crease edges for any thread count, on meshes of several chunks.
TEST(Classification, SameFeaturesOnAnyThreadCount) {
  for (const auto& [name, resolution] : {std::pair{"cube", 64}, std::pair{"holed_box", 48}}) {
    const TriangleMesh mesh = checked_shape(name, resolution);
    ASSERT_GT(mesh.positions.size(), std::size_t{20000}) << name;
    const MeshTopology topology = build_topology(mesh);
    const VertexFeatures serial = classify_vertices(mesh, topology, {});
    ASSERT_GT(std::count(serial.classes.begin(), serial.classes.end(), VertexClass::kCorner), 0)
        << name;
    for (const unsigned threads : {2u, 3u}) {
      const VertexFeatures parallel = classify_vertices(mesh, topology, {}, threads);
      EXPECT_EQ(serial.classes, parallel.classes) << name << ", " << threads << " threads";
      EXPECT_EQ(serial.lambda2, parallel.lambda2) << name << ", " << threads << " threads";
      EXPECT_EQ(serial.lambda3, parallel.lambda3) << name << ", " << threads << " threads";
      EXPECT_EQ(serial.edge_is_crease, parallel.edge_is_crease)
          << name << ", " << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace bluedart::core
