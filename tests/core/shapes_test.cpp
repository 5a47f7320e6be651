#include "bluedart/core/mesh/shapes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <set>
#include <utility>

namespace bluedart::core {
namespace {

constexpr double kPi = std::numbers::pi;

// Volume enclosed by a closed mesh by the divergence theorem; positive when faces wind outward.
double signed_volume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const auto& f : mesh.faces) {
    volume += mesh.positions[f[0]].dot(mesh.positions[f[1]].cross(mesh.positions[f[2]])) / 6.0;
  }
  return volume;
}

// True when no directed edge appears twice (consistent winding on a manifold mesh).
bool is_consistently_oriented(const TriangleMesh& mesh) {
  std::set<std::pair<VertexIndex, VertexIndex>> directed;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      if (!directed.insert({f[k], f[(k + 1) % 3]}).second) return false;
    }
  }
  return true;
}

struct ClosedShape {
  const char* name;
  long euler_characteristic;
};

class ClosedShapes : public ::testing::TestWithParam<ClosedShape> {};

TEST_P(ClosedShapes, AreClosedManifoldWithTheExpectedGenus) {
  for (int resolution : {1, 2, 5, 16}) {
    const auto mesh = make_shape(GetParam().name, resolution);
    ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
    const auto checked = check_mesh(*mesh);
    ASSERT_TRUE(checked.has_value()) << checked.error().message;
    const MeshCheckReport& r = checked->report;
    SCOPED_TRACE(std::string(GetParam().name) + " resolution " + std::to_string(resolution));
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.non_manifold_edges, 0u);
    EXPECT_EQ(r.non_manifold_vertices, 0u);
    EXPECT_EQ(r.components, 1u);
    // The builder already shares vertices: nothing to weld, drop or remove.
    EXPECT_EQ(r.welded_vertices, 0u);
    EXPECT_EQ(r.unused_vertices, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    EXPECT_EQ(r.duplicate_faces, 0u);
    const long edges = static_cast<long>(3 * r.output_faces / 2);
    EXPECT_EQ(static_cast<long>(r.output_vertices) - edges + static_cast<long>(r.output_faces),
              GetParam().euler_characteristic);
    EXPECT_TRUE(is_consistently_oriented(*mesh));
    EXPECT_GT(signed_volume(*mesh), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, ClosedShapes,
                         ::testing::Values(ClosedShape{"cube", 2}, ClosedShape{"sphere", 2},
                                           ClosedShape{"cylinder", 2}, ClosedShape{"torus", 0},
                                           ClosedShape{"holed_box", 0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Shapes, CubeHasUnitSideAreaAndVolume) {
  const auto cube = make_shape("cube", 7);
  ASSERT_TRUE(cube.has_value());
  EXPECT_NEAR(surface_area(*cube), 6.0, 1e-12);
  EXPECT_NEAR(signed_volume(*cube), 1.0, 1e-12);
  EXPECT_EQ(cube->faces.size(), 6u * 2 * 7 * 7);
  const BoundingBox box = bounding_box(*cube);
  EXPECT_TRUE(box.min.isApprox(Eigen::Vector3d::Constant(-0.5)));
  EXPECT_TRUE(box.max.isApprox(Eigen::Vector3d::Constant(0.5)));
}

TEST(Shapes, HoledBoxMeasures) {
  const auto box_mesh = make_shape("holed_box", 3);
  ASSERT_TRUE(box_mesh.has_value());
  // Top + bottom 2 * (4 - 1), outer walls 4 * 2 * 1, hole walls 4 * 1 * 1.
  EXPECT_NEAR(surface_area(*box_mesh), 18.0, 1e-12);
  EXPECT_NEAR(signed_volume(*box_mesh), 3.0, 1e-12);
  const BoundingBox box = bounding_box(*box_mesh);
  EXPECT_TRUE(box.min.isApprox(Eigen::Vector3d(-1, -1, -0.5)));
  EXPECT_TRUE(box.max.isApprox(Eigen::Vector3d(1, 1, 0.5)));
  // Nothing is inside the hole.
  for (const auto& face : box_mesh->faces) {
    const Eigen::Vector3d centre = (box_mesh->positions[face[0]] + box_mesh->positions[face[1]] +
                                    box_mesh->positions[face[2]]) /
                                   3.0;
    EXPECT_FALSE(std::abs(centre.x()) < 0.5 - 1e-9 && std::abs(centre.y()) < 0.5 - 1e-9);
  }
}

// Vertices where faces of three different orientations meet (box corners).
std::size_t count_corners(const TriangleMesh& mesh) {
  std::vector<std::vector<Eigen::Vector3d>> normals(mesh.positions.size());
  for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3d n = face_normal(mesh, f);
    for (VertexIndex v : mesh.faces[f]) {
      bool is_new = true;
      for (const Eigen::Vector3d& m : normals[v]) is_new &= n.dot(m) < 0.999;
      if (is_new) normals[v].push_back(n);
    }
  }
  std::size_t corners = 0;
  for (const auto& distinct : normals) corners += distinct.size() >= 3;
  return corners;
}

TEST(Shapes, BoxesHaveTheirCorners) {
  for (int resolution : {1, 3}) {
    EXPECT_EQ(count_corners(*make_shape("cube", resolution)), 8u);
    EXPECT_EQ(count_corners(*make_shape("holed_box", resolution)), 16u);
  }
}

TEST(Shapes, SphereConvergesToTheUnitSphere) {
  double previous_error = 1e9;
  for (int resolution : {2, 4, 8, 16}) {
    const auto sphere = make_shape("sphere", resolution);
    ASSERT_TRUE(sphere.has_value());
    for (const Eigen::Vector3d& p : sphere->positions) EXPECT_NEAR(p.norm(), 1.0, 1e-12);
    EXPECT_EQ(sphere->faces.size(), 20u * resolution * resolution);
    const double area = surface_area(*sphere);
    EXPECT_LT(area, 4 * kPi);  // inscribed polyhedron
    const double error = 4 * kPi - area;
    EXPECT_LT(error, previous_error);
    previous_error = error;
  }
  EXPECT_LT(previous_error / (4 * kPi), 0.01);
}

TEST(Shapes, CylinderMatchesItsInscribedPrism) {
  const int resolution = 6;
  const auto cylinder = make_shape("cylinder", resolution);
  ASSERT_TRUE(cylinder.has_value());
  const int segments = 24;  // max(8, 4 * resolution)
  const double radius = 0.5;
  const double side = segments * 2 * radius * std::sin(kPi / segments) * 1.0;
  const double cap = 0.5 * segments * radius * radius * std::sin(2 * kPi / segments);
  EXPECT_NEAR(surface_area(*cylinder), side + 2 * cap, 1e-9);
  EXPECT_NEAR(signed_volume(*cylinder), cap * 1.0, 1e-9);
  EXPECT_NEAR(surface_area(*cylinder), 2 * kPi * radius + 2 * kPi * radius * radius, 0.05);
}

TEST(Shapes, TorusAreaAndVolumeApproachTheAnalyticValues) {
  const auto torus = make_shape("torus", 16);
  ASSERT_TRUE(torus.has_value());
  const double area = 4 * kPi * kPi * 1.0 * 0.35;
  const double volume = 2 * kPi * kPi * 1.0 * 0.35 * 0.35;
  EXPECT_NEAR(surface_area(*torus), area, 0.01 * area);
  EXPECT_NEAR(signed_volume(*torus), volume, 0.02 * volume);
}

TEST(Shapes, PlaneIsAnOpenUnitSquare) {
  const int resolution = 9;
  const auto plane = make_shape("plane", resolution);
  ASSERT_TRUE(plane.has_value());
  EXPECT_NEAR(surface_area(*plane), 1.0, 1e-12);
  const auto checked = check_mesh(*plane);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.boundary_edges, 4u * resolution);
  EXPECT_EQ(checked->report.components, 1u);
  EXPECT_EQ(checked->report.non_manifold_vertices, 0u);
  for (FaceIndex f = 0; f < plane->faces.size(); ++f) {
    EXPECT_GT(face_normal(*plane, f).z(), 0.999);
  }
}

TEST(Shapes, FaceCountGrowsQuadraticallyWithResolution) {
  for (const std::string name : {"cube", "cylinder", "torus", "holed_box", "sphere", "plane"}) {
    const auto coarse = make_shape(name, 8);
    const auto fine = make_shape(name, 16);
    ASSERT_TRUE(coarse.has_value() && fine.has_value()) << name;
    const double ratio = static_cast<double>(fine->faces.size()) / coarse->faces.size();
    EXPECT_GT(ratio, 3.0) << name;
    EXPECT_LT(ratio, 5.0) << name;
  }
}

// The CAD- and scan-style shapes: clean meshes of the stated area, as badly shaped as meant.
TEST(Shapes, CadStyleShapesAreCleanAndAsCoarseAsExported) {
  struct Expected {
    const char* name;
    double area;
    std::size_t max_faces;
  };
  const double cylinder_segments = 51;  // resolution 24
  const double polygon =
      0.5 * cylinder_segments * 0.49 * 0.49 * std::sin(2 * std::numbers::pi / cylinder_segments);
  const double side =
      cylinder_segments * 2 * 0.49 * std::sin(std::numbers::pi / cylinder_segments) * 2.75;
  for (const Expected& e :
       {Expected{"cad_cylinder", 2 * polygon + side, 4 * 51},
        Expected{"box12", 2 * (2 * 1 + 2 * 0.5 + 1 * 0.5), 12},
        Expected{"bracket", 2 * (2 * 0.25 + 1.25 * 0.25) + 0.6 * 2 * (2 + 1.5), 20},
        Expected{"strip_plane", 1.0, 60}, Expected{"random_delaunay", 1.0, 2 * 484}}) {
    const auto mesh = make_shape(e.name, 24);
    ASSERT_TRUE(mesh.has_value()) << e.name;
    const auto checked = check_mesh(*mesh);
    ASSERT_TRUE(checked.has_value()) << e.name;
    EXPECT_EQ(checked->report.degenerate_faces, 0u) << e.name;
    EXPECT_EQ(checked->report.non_manifold_edges, 0u) << e.name;
    EXPECT_EQ(checked->report.components, 1u) << e.name;
    EXPECT_NEAR(surface_area(*mesh), e.area, 1e-9 * e.area) << e.name;
    EXPECT_LE(mesh->faces.size(), e.max_faces) << e.name;
    // Long, thin triangles are the point of these shapes: the worst aspect ratio (longest
    // edge over height) is far from an equilateral's 1.15.
    double worst = 0;
    for (std::size_t f = 0; f < mesh->faces.size(); ++f) {
      double longest = 0;
      for (int k = 0; k < 3; ++k) {
        longest = std::max(longest, (mesh->positions[mesh->faces[f][k]] -
                                     mesh->positions[mesh->faces[f][(k + 1) % 3]])
                                        .norm());
      }
      worst =
          std::max(worst, longest * longest / (2 * face_area(*mesh, static_cast<FaceIndex>(f))));
    }
    EXPECT_GT(worst, 4.0) << e.name;
  }
}

TEST(Shapes, UnknownNameAndBadResolutionAreInvalidArguments) {
  const auto unknown = make_shape("dodecahedron");
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(unknown.error().message.find("dodecahedron"), std::string::npos);
  for (const std::string& name : shape_names()) {
    EXPECT_NE(unknown.error().message.find(name), std::string::npos) << name;
  }
  for (int resolution : {0, -3, 513}) {
    const auto bad = make_shape("cube", resolution);
    ASSERT_FALSE(bad.has_value());
    EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(bad.error().message.find(std::to_string(resolution)), std::string::npos);
  }
}

}  // namespace
}  // namespace bluedart::core
