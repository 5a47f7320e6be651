#include "bluedart/core/mesh/mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "bluedart/core/mesh/shapes.h"

namespace bluedart::core {
namespace {

TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return mesh;
}

long euler_characteristic(const CheckedMesh& checked) {
  const auto& r = checked.report;
  // Every interior edge has two faces, a boundary edge one: 3F = 2E_interior + E_boundary.
  const long edges = static_cast<long>((3 * r.output_faces + r.boundary_edges) / 2);
  return static_cast<long>(r.output_vertices) - edges + static_cast<long>(r.output_faces);
}

TEST(MeshMeasures, TriangleAreaNormalAndBox) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {5, 5, 5}};
  mesh.faces = {{0, 1, 2}};
  EXPECT_DOUBLE_EQ(face_area(mesh, 0), 3.0);
  EXPECT_DOUBLE_EQ(surface_area(mesh), 3.0);
  EXPECT_TRUE(face_normal(mesh, 0).isApprox(Eigen::Vector3d(0, 0, 1)));
  mesh.faces = {{0, 2, 1}};
  EXPECT_TRUE(face_normal(mesh, 0).isApprox(Eigen::Vector3d(0, 0, -1)));
  const BoundingBox box = bounding_box(mesh);  // includes the unreferenced vertex 3
  EXPECT_TRUE(box.min.isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(box.max.isApprox(Eigen::Vector3d(5, 5, 5)));
  EXPECT_DOUBLE_EQ(box.diagonal(), std::sqrt(75.0));
}

TEST(MeshMeasures, ZeroAreaFaceHasZeroNormalAndEmptyBoxZeroDiagonal) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  mesh.faces = {{0, 1, 2}};
  EXPECT_EQ(face_normal(mesh, 0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(face_area(mesh, 0), 0.0, 1e-15);
  EXPECT_EQ(bounding_box(TriangleMesh{}).diagonal(), 0.0);
}

TEST(CheckMesh, ClosedTetrahedronIsClean) {
  const auto checked = check_mesh(tetrahedron());
  ASSERT_TRUE(checked.has_value()) << checked.error().message;
  const auto& r = checked->report;
  EXPECT_EQ(r.input_vertices, 4u);
  EXPECT_EQ(r.input_faces, 4u);
  EXPECT_EQ(r.output_vertices, 4u);
  EXPECT_EQ(r.output_faces, 4u);
  EXPECT_EQ(r.welded_vertices + r.unused_vertices + r.degenerate_faces + r.duplicate_faces, 0u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.non_manifold_vertices, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(euler_characteristic(*checked), 2);
}

TEST(CheckMesh, EmptyInputIsBadInput) {
  const auto no_faces = check_mesh(TriangleMesh{{{0, 0, 0}}, {}});
  ASSERT_FALSE(no_faces.has_value());
  EXPECT_EQ(no_faces.error().code, ErrorCode::kBadInput);
  EXPECT_NE(no_faces.error().message.find("empty"), std::string::npos);
  const auto nothing = check_mesh(TriangleMesh{});
  ASSERT_FALSE(nothing.has_value());
  EXPECT_EQ(nothing.error().code, ErrorCode::kBadInput);
}

TEST(CheckMesh, NonFiniteCoordinateNamesVertexAndValue) {
  TriangleMesh mesh = tetrahedron();
  mesh.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  auto checked = check_mesh(mesh);
  ASSERT_FALSE(checked.has_value());
  EXPECT_EQ(checked.error().code, ErrorCode::kBadInput);
  EXPECT_NE(checked.error().message.find("vertex 2"), std::string::npos) << checked.error().message;
  EXPECT_NE(checked.error().message.find("nan"), std::string::npos) << checked.error().message;

  mesh = tetrahedron();
  mesh.positions[3].z() = -std::numeric_limits<double>::infinity();
  checked = check_mesh(mesh);
  ASSERT_FALSE(checked.has_value());
  EXPECT_NE(checked.error().message.find("vertex 3"), std::string::npos) << checked.error().message;
  EXPECT_NE(checked.error().message.find("inf"), std::string::npos) << checked.error().message;
}

TEST(CheckMesh, OutOfRangeIndexNamesFaceAndIndex) {
  TriangleMesh mesh = tetrahedron();
  mesh.faces[1][2] = 7;
  const auto checked = check_mesh(mesh);
  ASSERT_FALSE(checked.has_value());
  EXPECT_EQ(checked.error().code, ErrorCode::kBadInput);
  EXPECT_NE(checked.error().message.find("face 1"), std::string::npos) << checked.error().message;
  EXPECT_NE(checked.error().message.find("7"), std::string::npos) << checked.error().message;
}

TEST(CheckMesh, InvalidOptionsAreRejected) {
  MeshCheckOptions options;
  options.weld_tolerance = -1.0;
  auto checked = check_mesh(tetrahedron(), options);
  ASSERT_FALSE(checked.has_value());
  EXPECT_EQ(checked.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(checked.error().message.find("weld_tolerance"), std::string::npos);
  options = {};
  options.min_face_area = std::numeric_limits<double>::quiet_NaN();
  checked = check_mesh(tetrahedron(), options);
  ASSERT_FALSE(checked.has_value());
  EXPECT_NE(checked.error().message.find("min_face_area"), std::string::npos);
}

TEST(CheckMesh, IdenticalPositionsAreWelded) {
  // Two triangles of a square, each with its own copy of the shared diagonal.
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}, {3, 4, 5}};
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value()) << checked.error().message;
  EXPECT_EQ(checked->report.welded_vertices, 2u);
  EXPECT_EQ(checked->report.output_vertices, 4u);
  EXPECT_EQ(checked->report.boundary_edges, 4u);
  EXPECT_EQ(checked->report.components, 1u);
  EXPECT_NEAR(surface_area(checked->mesh), 1.0, 1e-12);
}

TEST(CheckMesh, NearPositionsWeldOnlyWithTolerance) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1e-9, 0, 0}, {1, 1, 1e-9}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}, {3, 4, 5}};
  const auto exact = check_mesh(mesh);
  ASSERT_TRUE(exact.has_value());
  EXPECT_EQ(exact->report.welded_vertices, 0u);
  EXPECT_EQ(exact->report.components, 2u);
  MeshCheckOptions options;
  options.weld_tolerance = 1e-6;
  const auto welded = check_mesh(mesh, options);
  ASSERT_TRUE(welded.has_value());
  EXPECT_EQ(welded->report.welded_vertices, 2u);
  EXPECT_EQ(welded->report.components, 1u);
  EXPECT_EQ(welded->report.boundary_edges, 4u);
}

TEST(CheckMesh, TinyToleranceWeldsIdenticalPositionsOnly) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 1e-12}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}, {3, 4, 5}};
  MeshCheckOptions options;
  options.weld_tolerance = 1e-300;
  const auto checked = check_mesh(mesh, options);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.welded_vertices, 1u);
}

TEST(CheckMesh, DegenerateFacesAreDroppedAndCounted) {
  TriangleMesh mesh = tetrahedron();
  mesh.positions.push_back({0.5, 0.5, 0.0});  // vertex 4, on the edge 1-2
  mesh.faces.push_back({0, 0, 1});            // repeated index
  mesh.faces.push_back({1, 4, 2});            // collinear: zero area
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value()) << checked.error().message;
  EXPECT_EQ(checked->report.degenerate_faces, 2u);
  EXPECT_EQ(checked->report.output_faces, 4u);
  EXPECT_EQ(checked->report.unused_vertices, 1u);  // vertex 4 only served the dropped face
  EXPECT_EQ(checked->report.output_vertices, 4u);
  EXPECT_EQ(checked->report.boundary_edges, 0u);
}

TEST(CheckMesh, AllFacesDegenerateIsBadInput) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  mesh.faces = {{0, 1, 2}};
  const auto checked = check_mesh(mesh);
  ASSERT_FALSE(checked.has_value());
  EXPECT_EQ(checked.error().code, ErrorCode::kBadInput);
  EXPECT_NE(checked.error().message.find("no non-degenerate faces"), std::string::npos);
}

TEST(CheckMesh, DuplicateFacesAreDroppedWhateverTheWinding) {
  TriangleMesh mesh = tetrahedron();
  mesh.faces.push_back({1, 0, 2});  // face 0 reversed
  mesh.faces.push_back({3, 0, 1});  // face 1 rotated
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.duplicate_faces, 2u);
  EXPECT_EQ(checked->report.output_faces, 4u);
  EXPECT_EQ(checked->report.non_manifold_edges, 0u);
  // The first copy stays, with its winding.
  EXPECT_EQ(checked->mesh.faces[0], (std::array<VertexIndex, 3>{0, 2, 1}));
}

// Duplicates spread over many chunks of vertices, on one thread and several: the copies go,
// and every count is that of the mesh without them.
TEST(CheckMesh, ScatteredDuplicatesLeaveTheCountsOfTheCleanMesh) {
  auto shape = make_shape("holed_box", 48);
  ASSERT_TRUE(shape.has_value());
  ASSERT_GT(shape->positions.size(), 40000u);  // more than two chunks of vertices
  const auto clean = check_mesh(*shape);
  ASSERT_TRUE(clean.has_value());
  TriangleMesh mesh = *shape;
  std::size_t copies = 0;
  for (std::size_t f = 0; f < shape->faces.size(); f += 7) {
    const auto& face = shape->faces[f];
    mesh.faces.push_back(f % 2 ? std::array<VertexIndex, 3>{face[1], face[2], face[0]}
                               : std::array<VertexIndex, 3>{face[2], face[1], face[0]});
    ++copies;
  }
  for (const unsigned threads : {1u, 3u}) {
    MeshCheckOptions options;
    options.threads = threads;
    const auto checked = check_mesh(mesh, options);
    ASSERT_TRUE(checked.has_value());
    EXPECT_EQ(checked->report.duplicate_faces, copies);
    EXPECT_EQ(checked->report.boundary_edges, clean->report.boundary_edges);
    EXPECT_EQ(checked->report.non_manifold_edges, clean->report.non_manifold_edges);
    EXPECT_EQ(checked->report.non_manifold_vertices, clean->report.non_manifold_vertices);
    EXPECT_EQ(checked->report.components, clean->report.components);
    EXPECT_EQ(checked->mesh.faces, clean->mesh.faces);
  }
}

TEST(CheckMesh, ManyCopiesOfOneTriangleCollapseToOne) {
  TriangleMesh mesh;
  const std::size_t copies = 20000;
  for (std::size_t i = 0; i < copies; ++i) {
    const VertexIndex base = static_cast<VertexIndex>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    mesh.faces.push_back(i % 2 ? std::array<VertexIndex, 3>{base, base + 1, base + 2}
                               : std::array<VertexIndex, 3>{base + 2, base + 1, base});
  }
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.welded_vertices, 3 * copies - 3);
  EXPECT_EQ(checked->report.duplicate_faces, copies - 1);
  EXPECT_EQ(checked->report.output_faces, 1u);
  EXPECT_EQ(checked->report.boundary_edges, 3u);
}

TEST(CheckMesh, UnusedVerticesAreRemovedAndFacesRemapped) {
  TriangleMesh mesh;
  mesh.positions = {{9, 9, 9}, {0, 0, 0}, {8, 8, 8}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{1, 3, 4}};
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.unused_vertices, 2u);
  ASSERT_EQ(checked->mesh.positions.size(), 3u);
  const auto& face = checked->mesh.faces[0];
  EXPECT_EQ(checked->mesh.positions[face[0]], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(checked->mesh.positions[face[1]], Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(checked->mesh.positions[face[2]], Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(checked->report.boundary_edges, 3u);
}

TEST(CheckMesh, EdgeWithThreeFacesIsNonManifold) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}};
  mesh.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.non_manifold_edges, 1u);
  EXPECT_EQ(checked->report.boundary_edges, 6u);
  EXPECT_EQ(checked->report.non_manifold_vertices, 0u);  // one fan through the shared edge
  EXPECT_EQ(checked->report.components, 1u);
}

TEST(CheckMesh, TwoTetrahedraSharingAVertexArePinched) {
  TriangleMesh mesh = tetrahedron();
  // A second tetrahedron with vertex 0 as its apex, mirrored below.
  mesh.positions.push_back({-1, 0, 0});  // 4
  mesh.positions.push_back({0, -1, 0});  // 5
  mesh.positions.push_back({0, 0, -1});  // 6
  mesh.faces.push_back({0, 4, 5});
  mesh.faces.push_back({0, 6, 4});
  mesh.faces.push_back({0, 5, 6});
  mesh.faces.push_back({4, 6, 5});
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.non_manifold_vertices, 1u);
  EXPECT_EQ(checked->report.non_manifold_edges, 0u);
  EXPECT_EQ(checked->report.boundary_edges, 0u);
  EXPECT_EQ(checked->report.components, 1u);
}

TEST(CheckMesh, SeparateTrianglesAreTwoComponentsWithBoundary) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
  mesh.faces = {{0, 1, 2}, {3, 4, 5}};
  const auto checked = check_mesh(mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.components, 2u);
  EXPECT_EQ(checked->report.boundary_edges, 6u);
  EXPECT_EQ(checked->report.non_manifold_vertices, 0u);
}

TEST(CheckMesh, TriangleSoupOfASphereWeldsBackClosed) {
  const auto sphere = make_shape("sphere", 12);
  ASSERT_TRUE(sphere.has_value());
  TriangleMesh soup;
  std::mt19937 random(7);
  for (const auto& face : sphere->faces) {
    const VertexIndex base = static_cast<VertexIndex>(soup.positions.size());
    for (VertexIndex v : face) soup.positions.push_back(sphere->positions[v]);
    soup.faces.push_back({base, base + 1, base + 2});
  }
  std::vector<std::size_t> order(soup.faces.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), random);
  TriangleMesh shuffled;
  shuffled.positions = soup.positions;
  for (std::size_t i : order) shuffled.faces.push_back(soup.faces[i]);

  const auto checked = check_mesh(shuffled);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.output_vertices, sphere->positions.size());
  EXPECT_EQ(checked->report.welded_vertices, soup.positions.size() - sphere->positions.size());
  EXPECT_EQ(checked->report.boundary_edges, 0u);
  EXPECT_EQ(checked->report.non_manifold_edges, 0u);
  EXPECT_EQ(checked->report.non_manifold_vertices, 0u);
  EXPECT_EQ(checked->report.components, 1u);
  EXPECT_EQ(euler_characteristic(*checked), 2);
  EXPECT_NEAR(surface_area(checked->mesh), surface_area(*sphere), 1e-9);
}

TEST(CheckMesh, JitteredSoupWeldsBackWithATolerance) {
  const auto sphere = make_shape("sphere", 10);
  ASSERT_TRUE(sphere.has_value());
  TriangleMesh soup;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> jitter(-1e-9, 1e-9);
  for (const auto& face : sphere->faces) {
    const VertexIndex base = static_cast<VertexIndex>(soup.positions.size());
    for (VertexIndex v : face) {
      soup.positions.push_back(sphere->positions[v] +
                               Eigen::Vector3d(jitter(random), jitter(random), jitter(random)));
    }
    soup.faces.push_back({base, base + 1, base + 2});
  }
  EXPECT_EQ(check_mesh(soup)->report.welded_vertices, 0u);  // nothing is bit-identical
  MeshCheckOptions options;
  options.weld_tolerance = 1e-6;  // 2e-6 absolute on this diagonal; vertices are ~0.1 apart
  const auto checked = check_mesh(soup, options);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.output_vertices, sphere->positions.size());
  EXPECT_EQ(checked->report.boundary_edges, 0u);
  EXPECT_EQ(checked->report.non_manifold_edges, 0u);
  EXPECT_EQ(checked->report.components, 1u);
}

}  // namespace
}  // namespace bluedart::core
