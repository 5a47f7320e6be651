// Properties of the remesh stage (issue 22): topology kept (components, Euler characteristic,
// boundaries, two-manifold), angles and Hausdorff distance within bounds derived from the
// spacing, creases and corners kept, thin parts kept apart, errors, counts and determinism.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/remesh/remesh.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

TriangleMesh shape(const char* name, int resolution = 16) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value()) << name;
  return *mesh;
}

// The mesh of a file; an empty one (and a failed test) when it does not read.
TriangleMesh read_mesh(const std::string& path) {
  auto loaded = io::read_mesh_file(path);
  EXPECT_TRUE(loaded.has_value()) << (loaded ? "" : loaded.error().message);
  return loaded ? std::move(loaded->mesh) : TriangleMesh{};
}

RemeshResult remeshed(const TriangleMesh& mesh, std::size_t count, unsigned threads = 1) {
  RemeshOptions options;
  options.sampling.target_count = count;
  options.sampling.threads = threads;
  auto result = remesh(mesh, options);
  EXPECT_TRUE(result.has_value()) << (result ? "" : result.error().message);
  return result ? std::move(*result) : RemeshResult{};
}

double angle_degrees(const Eigen::Vector3d& at, const Eigen::Vector3d& p,
                     const Eigen::Vector3d& q) {
  const Eigen::Vector3d u = p - at;
  const Eigen::Vector3d v = q - at;
  return std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / std::numbers::pi;
}

// Every angle of the output, recomputed here (not taken from the report).
std::vector<double> all_angles(const AttributedMesh& mesh) {
  std::vector<double> angles;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      angles.push_back(angle_degrees(mesh.vertices.positions[f[k]],
                                     mesh.vertices.positions[f[(k + 1) % 3]],
                                     mesh.vertices.positions[f[(k + 2) % 3]]));
    }
  }
  return angles;
}

// Edges of a mesh with how often each winding occurs, checked here independently of the
// report: every edge in exactly two faces with opposite windings (closed) or one (boundary).
struct EdgeCount {
  std::size_t interior = 0;
  std::size_t boundary = 0;
  std::size_t bad = 0;
};
EdgeCount count_edges(const std::vector<std::array<VertexIndex, 3>>& faces) {
  std::multiset<std::pair<VertexIndex, VertexIndex>> directed;
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) directed.insert({f[k], f[(k + 1) % 3]});
  }
  EdgeCount out;
  std::set<std::pair<VertexIndex, VertexIndex>> seen;
  for (const auto& [a, b] : directed) {
    const std::pair<VertexIndex, VertexIndex> key{std::min(a, b), std::max(a, b)};
    if (!seen.insert(key).second) continue;
    const std::size_t forward = directed.count({a, b});
    const std::size_t backward = directed.count({b, a});
    if (forward == 1 && backward == 1) {
      ++out.interior;
    } else if (forward + backward == 1) {
      ++out.boundary;
    } else {
      ++out.bad;
    }
  }
  return out;
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double median_radius(const PointSet& points) {
  std::vector<float> radii = points.radii;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  return radii[radii.size() / 2];
}

// The topology every closed or open test mesh must keep.
void expect_topology_kept(const RemeshResult& result) {
  const RemeshReport& report = result.report;
  EXPECT_TRUE(report.output_manifold);
  EXPECT_EQ(report.output_components, report.input_components);
  EXPECT_EQ(report.output_euler, report.input_euler);
  EXPECT_EQ(report.output_boundary_loops, report.input_boundary_loops);
  const EdgeCount edges = count_edges(result.mesh.faces);
  EXPECT_EQ(edges.bad, 0u);
  // Euler characteristic recomputed from the faces (every vertex used).
  const long long euler = static_cast<long long>(result.mesh.vertices.size()) -
                          static_cast<long long>(edges.interior + edges.boundary) +
                          static_cast<long long>(result.mesh.faces.size());
  EXPECT_EQ(euler, report.input_euler);
}

// Every input crease edge lies within `tolerance` of an output feature edge (checked at
// points along it), and every input corner is an output vertex on at least two feature edges.
// Where a crease ends inside a smooth region, the last crease sample may lie up to the
// conflict distance (two radii) short of the end: points within two radii of such an end may
// be two radii away. `corner_misses`: corners allowed on fewer than two feature edges.
void expect_creases_kept(const TriangleMesh& input, const RemeshResult& result, double tolerance,
                         std::size_t corner_misses = 0) {
  const MeshTopology topology = build_topology(input);
  const VertexFeatures features = classify_vertices(input, topology, ClassificationOptions{});
  std::vector<int> crease_degree(input.positions.size(), 0);
  for (std::size_t e = 0; e < topology.edges.size(); ++e) {
    if (!features.edge_is_crease[e]) continue;
    ++crease_degree[topology.edges[e][0]];
    ++crease_degree[topology.edges[e][1]];
  }
  const double radius = median_radius(result.mesh.vertices);
  auto near_an_end = [&](const Eigen::Vector3d& p) {
    for (VertexIndex v = 0; v < input.positions.size(); ++v) {
      if (crease_degree[v] == 1 && (input.positions[v] - p).norm() < 2 * radius) return true;
    }
    return false;
  };
  const auto& positions = result.mesh.vertices.positions;
  const auto& feature_edges = result.mesh.feature_edges;
  ASSERT_FALSE(feature_edges.empty());
  std::size_t crease_edges = 0;
  double worst = 0;
  Eigen::Vector3d worst_point = Eigen::Vector3d::Zero();
  for (std::size_t e = 0; e < topology.edges.size(); ++e) {
    if (!features.edge_is_crease[e]) continue;
    ++crease_edges;
    const Eigen::Vector3d& a = input.positions[topology.edges[e][0]];
    const Eigen::Vector3d& b = input.positions[topology.edges[e][1]];
    for (int i = 0; i <= 4; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (i / 4.0);
      double nearest = 1e300;
      for (const auto& [u, v] : feature_edges) {
        nearest = std::min(nearest, segment_distance(p, positions[u], positions[v]));
      }
      if (near_an_end(p)) {
        EXPECT_LE(nearest, 2 * radius) << "crease end near (" << p.transpose() << ")";
        continue;
      }
      if (nearest > worst) {
        worst = nearest;
        worst_point = p;
      }
    }
  }
  ASSERT_GT(crease_edges, 0u);
  EXPECT_LE(worst, tolerance) << "farthest crease point (" << worst_point.transpose() << ")";
  std::vector<int> feature_degree(positions.size(), 0);
  for (const auto& [u, v] : feature_edges) {
    ++feature_degree[u];
    ++feature_degree[v];
  }
  std::size_t corners = 0;
  std::size_t misses = 0;
  for (VertexIndex v = 0; v < input.positions.size(); ++v) {
    if (features.classes[v] != VertexClass::kCorner) continue;
    ++corners;
    std::size_t at = positions.size();
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if ((positions[i] - input.positions[v]).norm() < 1e-9) at = i;
    }
    ASSERT_LT(at, positions.size()) << "corner " << v << " is no output vertex";
    EXPECT_GE(feature_degree[at], 1) << "corner " << v;
    if (feature_degree[at] < 2) {
      ++misses;
      std::printf("corner %u (%.4g %.4g %.4g) is on %d feature edge(s)\n", v,
                  input.positions[v].x(), input.positions[v].y(), input.positions[v].z(),
                  feature_degree[at]);
    }
  }
  EXPECT_LE(misses, corner_misses);
  EXPECT_GT(corners, 0u);
}

// Input vertices whose own angle is below 30 degrees: the smallest angle between two of their
// crease or boundary edges (creases: the classification's plus every edge whose faces' normals
// differ by more than 60 degrees, as the remesh takes them), or their total face angle.
std::vector<char> small_angled_corners(const TriangleMesh& input) {
  const MeshTopology topology = build_topology(input);
  const VertexFeatures features = classify_vertices(input, topology, ClassificationOptions{});
  std::vector<std::vector<VertexIndex>> faces_of_edge(topology.edges.size());
  for (std::size_t f = 0; f < input.faces.size(); ++f) {
    faces_of_edge[topology.face_edge[3 * f]].push_back(static_cast<VertexIndex>(f));
    faces_of_edge[topology.face_edge[3 * f + 1]].push_back(static_cast<VertexIndex>(f));
    faces_of_edge[topology.face_edge[3 * f + 2]].push_back(static_cast<VertexIndex>(f));
  }
  auto normal = [&](VertexIndex f) {
    const auto& c = input.faces[f];
    return Eigen::Vector3d((input.positions[c[1]] - input.positions[c[0]])
                               .cross(input.positions[c[2]] - input.positions[c[0]])
                               .normalized());
  };
  std::vector<std::vector<VertexIndex>> feature_next(input.positions.size());
  for (std::size_t e = 0; e < topology.edges.size(); ++e) {
    const auto& around = faces_of_edge[e];
    bool feature = features.edge_is_crease[e] || around.size() == 1;
    if (around.size() == 2) {
      feature = feature || normal(around[0]).dot(normal(around[1])) <
                               std::cos(60.0 * std::numbers::pi / 180.0);
    }
    if (!feature) continue;
    feature_next[topology.edges[e][0]].push_back(topology.edges[e][1]);
    feature_next[topology.edges[e][1]].push_back(topology.edges[e][0]);
  }
  std::vector<double> total(input.positions.size(), 0.0);
  for (const auto& f : input.faces) {
    for (int k = 0; k < 3; ++k) {
      total[f[k]] += angle_degrees(input.positions[f[k]], input.positions[f[(k + 1) % 3]],
                                   input.positions[f[(k + 2) % 3]]);
    }
  }
  std::vector<char> out(input.positions.size(), 0);
  for (VertexIndex v = 0; v < input.positions.size(); ++v) {
    double smallest = total[v];
    const auto& next = feature_next[v];
    for (std::size_t i = 0; i < next.size(); ++i) {
      for (std::size_t j = i + 1; j < next.size(); ++j) {
        smallest = std::min(smallest, angle_degrees(input.positions[v], input.positions[next[i]],
                                                    input.positions[next[j]]));
      }
    }
    out[v] = smallest < 30.0;
  }
  return out;
}

// The output's angles below 30 degrees in triangles with no vertex at a small-angled corner of
// the input (a vertex at the corner's position), recomputed here.
std::size_t angles_below_30_away_from_small_corners(const TriangleMesh& input,
                                                    const AttributedMesh& mesh) {
  const std::vector<char> small = small_angled_corners(input);
  std::vector<char> at_small(mesh.vertices.size(), 0);
  for (VertexIndex v = 0; v < input.positions.size(); ++v) {
    if (!small[v]) continue;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      if ((mesh.vertices.positions[i] - input.positions[v]).norm() < 1e-9) at_small[i] = 1;
    }
  }
  std::size_t below = 0;
  for (const auto& f : mesh.faces) {
    if (at_small[f[0]] || at_small[f[1]] || at_small[f[2]]) continue;
    for (int k = 0; k < 3; ++k) {
      const double a =
          angle_degrees(mesh.vertices.positions[f[k]], mesh.vertices.positions[f[(k + 1) % 3]],
                        mesh.vertices.positions[f[(k + 2) % 3]]);
      if (a < 30.0) {
        ++below;
        std::printf("angle %.2f at (%.4g %.4g %.4g)\n", a, mesh.vertices.positions[f[k]].x(),
                    mesh.vertices.positions[f[k]].y(), mesh.vertices.positions[f[k]].z());
      }
    }
  }
  return below;
}

TEST(Remesh, SphereIsAClosedManifoldWithGoodAngles) {
  const TriangleMesh sphere = shape("sphere");
  const RemeshResult result = remeshed(sphere, 1500);
  expect_topology_kept(result);
  EXPECT_EQ(result.report.input_euler, 2);
  const std::vector<double> angles = all_angles(result.mesh);
  ASSERT_FALSE(angles.empty());
  // Every angle in [30, 120] (the angle repair; before it 30.07 here, 29.0 at 20000).
  EXPECT_GE(*std::min_element(angles.begin(), angles.end()), 30.0);
  EXPECT_LE(*std::max_element(angles.begin(), angles.end()), 120.0);
  EXPECT_EQ(result.report.angles_below_30, 0u);
  EXPECT_NEAR(result.report.min_angle_degrees, *std::min_element(angles.begin(), angles.end()),
              1e-9);

  // Hausdorff: the vertices are on the sphere, so the flat triangles are at most their
  // sagitta 1 - sqrt(1 - rho^2) (rho: circumradius) away from it, in both directions.
  double max_circumradius = 0;
  for (const auto& f : result.mesh.faces) {
    const Eigen::Vector3d& a = result.mesh.vertices.positions[f[0]];
    const Eigen::Vector3d& b = result.mesh.vertices.positions[f[1]];
    const Eigen::Vector3d& c = result.mesh.vertices.positions[f[2]];
    const double area2 = (b - a).cross(c - a).norm();
    max_circumradius =
        std::max(max_circumradius, (a - b).norm() * (b - c).norm() * (c - a).norm() / (2 * area2));
  }
  // The input is itself a polyhedron inscribed in the unit sphere: add its own sagitta.
  const double input_sagitta = 1.0 - std::sqrt(1.0 - std::pow(0.5 * 0.07, 2));
  const double sagitta = 1.0 - std::sqrt(1.0 - max_circumradius * max_circumradius);
  EXPECT_GT(result.report.hausdorff, 0.0);
  EXPECT_LE(result.report.hausdorff, 1.05 * sagitta + input_sagitta + 1e-3);
}

TEST(Remesh, TorusKeepsItsGenus) {
  const RemeshResult result = remeshed(shape("torus"), 1500);
  expect_topology_kept(result);
  EXPECT_EQ(result.report.output_euler, 0);
  const std::vector<double> angles = all_angles(result.mesh);
  EXPECT_GE(*std::min_element(angles.begin(), angles.end()), 30.0);
  EXPECT_LE(*std::max_element(angles.begin(), angles.end()), 120.0);
  // The spacing bounds the distance: a flat triangle of circumradius rho over a surface whose
  // largest curvature is 1 / 0.35 (the tube) is at most its sagitta
  // 0.35 - sqrt(0.35^2 - rho^2) away; the input torus is itself faceted, by its own sagitta.
  double max_circumradius = 0;
  for (const auto& f : result.mesh.faces) {
    const Eigen::Vector3d& a = result.mesh.vertices.positions[f[0]];
    const Eigen::Vector3d& b = result.mesh.vertices.positions[f[1]];
    const Eigen::Vector3d& c = result.mesh.vertices.positions[f[2]];
    max_circumradius = std::max(max_circumradius, (a - b).norm() * (b - c).norm() * (c - a).norm() /
                                                      (2 * (b - a).cross(c - a).norm()));
  }
  const TriangleMesh input = shape("torus");
  double input_edge = 0;
  for (const auto& f : input.faces) {
    input_edge = std::max(input_edge, (input.positions[f[0]] - input.positions[f[1]]).norm());
  }
  const double tube = 0.35;
  const double sagitta = tube - std::sqrt(tube * tube - max_circumradius * max_circumradius);
  EXPECT_GT(result.report.hausdorff, 0.0);
  EXPECT_LE(result.report.hausdorff, sagitta + input_edge * input_edge / (8 * tube));
}

TEST(Remesh, TubeThinnerThanTheSpacingKeepsItsGenus) {
  // The torus with its tube's radius 0.35 shrunk to 0.03: about three samples around the tube
  // (spacing about 0.06), so rings of three cells meet on both sides of it. The dual then
  // holds pillows and vertices of two fans, which the repairs used to drop, cutting the ring
  // into closed pieces (2 components at 300 vertices); samples added where those cells meet
  // keep it one ring. (At 300 vertices the fine tessellation of 1.5 R on smooth parts gives
  // no pinch to repair with seeds 1 and 2; at 280 every seed of 1-3 needs and gets samples.)
  TriangleMesh tube = shape("torus", 12);
  for (Eigen::Vector3d& p : tube.positions) {
    const Eigen::Vector3d centre = Eigen::Vector3d(p.x(), p.y(), 0).normalized();
    p = centre + (p - centre) * (0.03 / 0.35);
  }
  const RemeshResult result = remeshed(tube, 280);
  expect_topology_kept(result);
  EXPECT_GT(result.report.added_vertices, 0u);
}

TEST(Remesh, CowKeepsItsTail) {
  // The cow's tail is thinner than the spacing at 2000 vertices: the dual closed it off as a
  // piece of its own (2 components, Euler characteristic 4) before the pinches were repaired.
  BLUEDART_REQUIRE_SHARED(path, "meshes/cow.off");
  expect_topology_kept(remeshed(read_mesh(path), 2000));
}

TEST(Remesh, OpenPlaneKeepsItsBoundary) {
  const RemeshResult result = remeshed(shape("plane", 24), 800);
  expect_topology_kept(result);
  EXPECT_EQ(result.report.output_boundary_loops, 1u);
}

TEST(Remesh, BoundariesMakeNoFlatTriangles) {
  // A smooth sample a hair inside a boundary, between two boundary samples, made a triangle of
  // 1 degree there (plane at 1k, strip_plane at 2k) until such samples moved onto the boundary.
  // Measured now: 21.2 and 23.5 degrees.
  for (const auto& [name, count] : {std::pair{"plane", 1000}, std::pair{"strip_plane", 2000}}) {
    const RemeshResult result = remeshed(shape(name), count);
    expect_topology_kept(result);
    EXPECT_GE(result.report.min_angle_degrees, 15.0) << name;
  }
}

TEST(Remesh, PlaneWithHolesKeepsEveryHole) {
  // The unit plane with two round holes cut out: three boundary loops.
  TriangleMesh plane = shape("plane", 40);
  std::vector<std::array<VertexIndex, 3>> kept;
  for (const auto& f : plane.faces) {
    const Eigen::Vector3d centre =
        (plane.positions[f[0]] + plane.positions[f[1]] + plane.positions[f[2]]) / 3.0;
    const Eigen::Vector3d low = plane.positions[0].cwiseMin(plane.positions.back());
    (void)low;
    const BoundingBox box = bounding_box(plane);
    const Eigen::Vector3d unit =
        (centre - box.min)
            .cwiseQuotient((box.max - box.min).cwiseMax(Eigen::Vector3d::Constant(1e-12)));
    const bool in_first = std::hypot(unit.x() - 0.3, unit.y() - 0.3) < 0.12;
    const bool in_second = std::hypot(unit.x() - 0.68, unit.y() - 0.62) < 0.15;
    if (!in_first && !in_second) kept.push_back(f);
  }
  ASSERT_LT(kept.size(), plane.faces.size());
  plane.faces = kept;
  const RemeshResult result = remeshed(plane, 1000);
  EXPECT_EQ(result.report.input_boundary_loops, 3u);
  expect_topology_kept(result);
}

// The unit plane with 64 holes of one grid cell (1/60 wide, far narrower than the spacing at
// 500 vertices, about 0.045): no hole can carry the three samples of a boundary loop of the
// dual, and a sample added elsewhere in the cell holding one does not bring it back, so the
// cells that hold them get no samples (before: one per such cell and round, the count then
// corrected by drawing the samples again).
TEST(Remesh, HolesSmallerThanTheSpacingAddNoSamples) {
  const int grid = 60;
  TriangleMesh plane = shape("plane", grid);
  std::vector<std::array<VertexIndex, 3>> kept;
  std::size_t holes = 0;
  for (const auto& f : plane.faces) {
    const Eigen::Vector3d centre =
        (plane.positions[f[0]] + plane.positions[f[1]] + plane.positions[f[2]]) / 3.0;
    const int i = static_cast<int>(std::floor((centre.x() + 0.5) * grid));
    const int j = static_cast<int>(std::floor((centre.y() + 0.5) * grid));
    const bool hole = i % 7 == 3 && j % 7 == 3 && i < 56 && j < 56;
    if (!hole) kept.push_back(f);
    holes += hole;
  }
  ASSERT_EQ(holes, 2u * 64u);  // two faces per hole
  plane.faces = kept;
  RemeshOptions options;
  options.sampling.target_count = 500;
  options.sampling.threads = 1;
  options.measure_hausdorff = false;
  auto result = remesh(plane, options);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const RemeshReport& report = result->report;
  EXPECT_EQ(report.input_boundary_loops, 65u);
  EXPECT_LT(report.added_vertices, 8u);
  EXPECT_EQ(report.count_rounds, 1);
  EXPECT_LE(std::abs(static_cast<long long>(report.vertex_count) - 500), 5);
  EXPECT_TRUE(report.output_manifold);
  EXPECT_EQ(report.output_components, 1);
}

TEST(Remesh, ThinPlateKeepsBothSheets) {
  // A 1 x 1 x 0.01 box: its thickness is far below the sampling radius.
  TriangleMesh plate = shape("cube", 8);
  for (Eigen::Vector3d& p : plate.positions) p.z() *= 0.01;
  const RemeshResult result = remeshed(plate, 600);
  ASSERT_GT(median_radius(result.mesh.vertices), 0.01);
  expect_topology_kept(result);
  const PointSet& v = result.mesh.vertices;
  std::size_t joining = 0;
  for (const auto& f : result.mesh.faces) {
    bool top = false;
    bool bottom = false;
    for (const VertexIndex i : f) {
      if (v.classes[i] != VertexClass::kSmooth) continue;  // side band: creases at both ends
      top = top || v.positions[i].z() > 0.004;
      bottom = bottom || v.positions[i].z() < -0.004;
    }
    joining += top && bottom;
  }
  EXPECT_EQ(joining, 0u);
}

TEST(Remesh, CubeKeepsEveryCreaseAndCorner) {
  const TriangleMesh cube = shape("cube");
  const RemeshResult result = remeshed(cube, 1000);
  expect_topology_kept(result);
  expect_creases_kept(cube, result, 1e-6);
  // The cube's corners are 90 degrees: every angle at least 30.
  const std::vector<double> angles = all_angles(result.mesh);
  EXPECT_GE(*std::min_element(angles.begin(), angles.end()), 30.0);
  EXPECT_EQ(result.report.angles_below_30, 0u);
}

TEST(Remesh, FandiskKeepsEveryCreaseAndCorner) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/fandisk.off");
  const TriangleMesh fandisk = read_mesh(path);
  const RemeshResult result = remeshed(fandisk, 2000);
  expect_topology_kept(result);
  // Curved creases are followed by chords between crease samples up to about four radii
  // apart: their sagitta stays within half a radius (measured: 0.33 of the median radius).
  // One corner (2.79, 15.47, -1.16) has a crease whose first M_sub vertices are smooth (a weak
  // crease edge beside it): a smooth sample takes its place and the corner has one feature
  // edge (known, issue 22's note).
  expect_creases_kept(fandisk, result, 0.5 * median_radius(result.mesh.vertices), 1);
}

TEST(Remesh, FandiskAnglesAreGoodAwayFromSmallAngledCorners) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/fandisk.off");
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  // One radius, as the benchmark runs it (adaptive radii: 125 such angles left; 219 before).
  RemeshOptions options;
  options.sampling.target_count = 2000;
  options.sampling.threads = 1;
  options.sampling.use_adaptive_radius = false;
  auto result = remesh(loaded->mesh, options);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_topology_kept(*result);
  // Almost every angle at least 30 degrees away from the corners whose own angle is smaller:
  // seeds 1-6 leave 0-10 such angles of about 12000 (0-0.08%) after the angle repair, so the
  // bound is 0.1% of the angles, not none.
  const std::size_t away = angles_below_30_away_from_small_corners(loaded->mesh, result->mesh);
  EXPECT_LE(static_cast<double>(away),
            0.001 * 3.0 * static_cast<double>(result->mesh.faces.size()));
  EXPECT_EQ(result->report.angles_below_30_away_from_sharp_corners, away);
  EXPECT_GT(result->report.angle_repair_moves + result->report.angle_repair_flips, 0u);
}

// With adaptive radii (the default), the share of angles below 30 degrees away from small-angled
// corners on CAD shapes, whose crease samples had radii about two thirds of the flat parts'
// beside them (sharp C -8; now crease_curvature_c): fandisk 1.04% -> 0.41%, casting
// 1.73% -> 0.26% at 2000 (seed 1).
TEST(Remesh, AdaptiveRadiiAnglesAreMostlyGoodOnCadShapes) {
  for (const char* name : {"meshes/fandisk.off", "meshes/casting.off"}) {
    SCOPED_TRACE(name);
    BLUEDART_REQUIRE_SHARED(path, name);
    auto loaded = io::read_mesh_file(path);
    ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
    RemeshOptions options;
    options.sampling.target_count = 2000;
    options.sampling.threads = 1;
    options.measure_hausdorff = false;
    ASSERT_TRUE(options.sampling.use_adaptive_radius);
    auto result = remesh(loaded->mesh, options);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    expect_topology_kept(*result);
    const std::size_t away = angles_below_30_away_from_small_corners(loaded->mesh, result->mesh);
    EXPECT_EQ(result->report.angles_below_30_away_from_sharp_corners, away);
    EXPECT_LT(static_cast<double>(away),
              0.006 * 3.0 * static_cast<double>(result->mesh.faces.size()));
  }
}

// Every vertex's sample record names a point of the caller's mesh at the vertex's position.
void expect_records_match(const TriangleMesh& input, const AttributedMesh& mesh) {
  const double diagonal = bounding_box(input).diagonal();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& face = input.faces[mesh.vertices.source_faces[i]];
    const Eigen::Vector3f& b = mesh.vertices.barycentrics[i];
    const Eigen::Vector3d at = b[0] * input.positions[face[0]] + b[1] * input.positions[face[1]] +
                               b[2] * input.positions[face[2]];
    ASSERT_LE((at - mesh.vertices.positions[i]).norm(), 1e-5 * diagonal) << "vertex " << i;
    ASSERT_NEAR(mesh.vertices.normals[i].norm(), 1.0, 1e-6) << "vertex " << i;
  }
}

TEST(Remesh, SmoothingKeepsVerticesOnTheSurfaceAndCreasesOnCreases) {
  const TriangleMesh cube = shape("cube");
  RemeshOptions options;
  options.sampling.target_count = 1500;
  options.sampling.threads = 1;
  options.angle_repair_rounds = 0;  // the smoothing's own effect
  auto plain = remesh(cube, options);
  options.smoothing_iterations = 3;
  auto smoothed = remesh(cube, options);
  ASSERT_TRUE(plain.has_value() && smoothed.has_value());
  EXPECT_GT(smoothed->report.smoothing_moves, 0u);
  expect_topology_kept(*smoothed);
  expect_creases_kept(cube, *smoothed, 1e-6);
  expect_records_match(cube, smoothed->mesh);
  const PointSet& v = smoothed->mesh.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    // On the cube: the largest coordinate is 0.5; crease vertices have two such coordinates.
    const Eigen::Vector3d a = v.positions[i].cwiseAbs();
    EXPECT_NEAR(a.maxCoeff(), 0.5, 1e-9) << "vertex " << i;
    const int on_faces = (std::abs(a.x() - 0.5) < 1e-9) + (std::abs(a.y() - 0.5) < 1e-9) +
                         (std::abs(a.z() - 0.5) < 1e-9);
    if (plain->mesh.vertices.classes[i] != VertexClass::kSmooth) {
      EXPECT_GE(on_faces, 2) << "crease vertex " << i << " left its crease";
    }
    if (v.classes[i] == VertexClass::kCorner) {
      EXPECT_EQ(v.positions[i], plain->mesh.vertices.positions[i]) << "corner " << i << " moved";
    }
  }
  // Measured at 2k: angles below 30 degrees 0.44% -> 0.14% with 3 iterations.
  EXPECT_LT(smoothed->report.angles_below_30, plain->report.angles_below_30);
}

TEST(Remesh, SampleRecordsNameTheVertexPositions) {
  const TriangleMesh mesh = shape("holed_box");
  const RemeshResult result = remeshed(mesh, 800);
  expect_records_match(mesh, result.mesh);
  EXPECT_GT(result.report.snapped_vertices + result.report.feature_edges, 0u);
}

TEST(Remesh, OptionsOutOfRangeNameTheirField) {
  const TriangleMesh cube = shape("cube", 4);
  RemeshOptions options;
  options.flip_sweeps = -1;
  auto result = remesh(cube, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(result.error().message.find("flip_sweeps"), std::string::npos);
  options = {};
  options.smoothing_iterations = 51;
  result = remesh(cube, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("smoothing_iterations"), std::string::npos);
  options = {};
  options.angle_repair_rounds = 101;
  result = remesh(cube, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("angle_repair_rounds"), std::string::npos);
  for (const double c : {0.5, -101.0, std::numeric_limits<double>::quiet_NaN()}) {
    options = {};
    options.crease_curvature_c = c;
    result = remesh(cube, options);
    ASSERT_FALSE(result.has_value());
    EXPECT_NE(result.error().message.find("crease_curvature_c"), std::string::npos);
  }
  options = {};
  options.sampling.target_count = 0;
  result = remesh(cube, options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("target_count"), std::string::npos);
  EXPECT_TRUE(validate(RemeshOptions{}).has_value());
}

TEST(Remesh, BadMeshIsBadInput) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}};
  mesh.faces = {{0, 1, 2}};
  auto result = remesh(mesh, RemeshOptions{});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
  mesh.positions[2] = {0, 1, 0};
  mesh.faces = {{0, 1, 1}};  // nothing but a degenerate face
  result = remesh(mesh, RemeshOptions{});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
}

TEST(Remesh, ExactCountGivesNVertices) {
  RemeshOptions options;
  options.sampling.target_count = 700;
  options.sampling.exact_count = true;
  options.sampling.threads = 1;
  auto result = remesh(shape("torus"), options);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->report.vertex_count, 700u);
  EXPECT_GT(result->report.hausdorff, 0.0);
  options.measure_hausdorff = false;
  auto unmeasured = remesh(shape("torus"), options);
  ASSERT_TRUE(unmeasured.has_value());
  EXPECT_EQ(unmeasured->report.hausdorff, 0.0);
  EXPECT_EQ(unmeasured->mesh.faces, result->mesh.faces);
  EXPECT_EQ(result->mesh.vertices.size(), result->report.vertex_count);
  EXPECT_EQ(result->mesh.vertices.normals.size(), result->mesh.vertices.size());
}

// A unit sphere with `count` spheres of radius 0.03 beside it, `per_row` to a row 0.2 apart:
// pieces too small for more than one sample's disk.
TriangleMesh sphere_with_small_spheres(int count, int per_row) {
  TriangleMesh mesh = shape("sphere", 12);
  const TriangleMesh small = shape("sphere", 8);
  const double rows = std::ceil(static_cast<double>(count) / per_row);
  for (int k = 0; k < count; ++k) {
    const auto first = static_cast<VertexIndex>(mesh.positions.size());
    const Eigen::Vector3d at(1.6 + 0.2 * (k % per_row), 0.2 * (k / per_row) - 0.1 * (rows - 1),
                             0.0);
    for (const Eigen::Vector3d& p : small.positions) mesh.positions.push_back(at + 0.03 * p);
    for (const auto& f : small.faces) {
      mesh.faces.push_back({f[0] + first, f[1] + first, f[2] + first});
    }
  }
  return mesh;
}

// remesh() of `mesh` at `count` vertices, exactly or within 1%, without the Hausdorff measure.
Result<RemeshResult> remesh_counted(const TriangleMesh& mesh, std::size_t count, bool exact,
                                    unsigned threads = 1) {
  RemeshOptions options;
  options.sampling.target_count = count;
  options.sampling.exact_count = exact;
  options.sampling.threads = threads;
  options.measure_hausdorff = false;
  return remesh(mesh, options);
}

// The count is `count` (exact) or within 1% of it.
void expect_count(const RemeshReport& report, std::size_t count, bool exact) {
  const auto off = static_cast<long long>(report.vertex_count) - static_cast<long long>(count);
  EXPECT_LE(std::abs(off), exact ? 0 : static_cast<long long>(count / 100)) << report.vertex_count;
}

// A sphere with 24 small spheres beside it, each too small for more than one sample's disk: the
// repairs give every small one the vertices of a closed mesh, on top of the samples. The count
// stays within its tolerance (exact with exact_count) because the samples are drawn again with
// the excess taken off, and every piece is kept.
TEST(Remesh, RepairsOnManySmallPiecesKeepTheCount) {
  const TriangleMesh mesh = sphere_with_small_spheres(24, 6);
  for (const bool exact : {false, true}) {
    auto result = remesh_counted(mesh, 400, exact);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    const RemeshReport& report = result->report;
    SCOPED_TRACE(exact ? "exact" : "within 1%");
    EXPECT_GT(report.added_vertices, 24u);
    EXPECT_GT(report.count_rounds, 1);
    EXPECT_LT(report.sampling.requested_count, 400u);
    expect_count(report, 400, exact);
    EXPECT_EQ(result->mesh.vertices.size(), report.vertex_count);
    EXPECT_EQ(report.output_components, 25);
    EXPECT_EQ(report.output_components, report.input_components);
    EXPECT_EQ(report.output_euler, report.input_euler);
  }
}

// A sphere with 48 small spheres beside it at 300 vertices: the small ones' repairs add more
// than N/2 on top of the first round's samples, so the samples are drawn again with fewer (the
// first round's vertices per sample as the slope) and short rounds fill their gaps; every piece
// is kept and the count lands within 1% (exact with exact_count). Below the floor (4 vertices
// per closed piece) the target is refused, naming it.
TEST(Remesh, AssemblyOfManySmallPiecesMeetsTheCount) {
  const TriangleMesh mesh = sphere_with_small_spheres(48, 8);
  for (const bool exact : {false, true}) {
    auto result = remesh_counted(mesh, 300, exact);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    const RemeshReport& report = result->report;
    SCOPED_TRACE(exact ? "exact" : "within 1%");
    EXPECT_GT(report.added_vertices, 150u);
    EXPECT_EQ(report.vertex_floor, 49u * 4u);
    expect_count(report, 300, exact);
    EXPECT_EQ(report.output_components, report.input_components);
    EXPECT_EQ(report.output_euler, report.input_euler);
    if (exact) {
      // The fill and the rounds are the same bytes on two threads.
      auto two = remesh_counted(mesh, 300, exact, 2);
      ASSERT_TRUE(two.has_value());
      EXPECT_EQ(two->mesh.faces, result->mesh.faces);
      EXPECT_EQ(two->mesh.vertices.positions, result->mesh.vertices.positions);
    }
  }
  auto refused = remesh_counted(mesh, 150, false);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(refused.error().message.find("target_count"), std::string::npos);
  EXPECT_NE(refused.error().message.find("196"), std::string::npos);
}

// A unit sphere with `count` open square plates of side `side` lying on it along its equator,
// 0.005 above its surface: an assembly's small parts touching a large one (separate components,
// no shared vertex).
TriangleMesh sphere_with_plates_on_it(int count, double side) {
  TriangleMesh mesh = shape("sphere", 12);
  const TriangleMesh plate = shape("plane", 4);
  for (int k = 0; k < count; ++k) {
    const auto first = static_cast<VertexIndex>(mesh.positions.size());
    const double angle = 2.0 * std::numbers::pi * k / count;
    const Eigen::Vector3d normal(std::cos(angle), std::sin(angle), 0.0);
    const Eigen::Vector3d across(-std::sin(angle), std::cos(angle), 0.0);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    for (const Eigen::Vector3d& p : plate.positions) {
      mesh.positions.push_back(1.005 * normal + side * (p.x() * across + p.y() * up));
    }
    for (const auto& f : plate.faces) {
      mesh.faces.push_back({f[0] + first, f[1] + first, f[2] + first});
    }
  }
  return mesh;
}

// Plates on a sphere, each too small for a triangle of the dual (one or two samples, their
// cells disks): their samples are brought up to 3 and make a triangle of their own instead of
// going into the sphere's triangles nearby, so every part stays a component (main before
// issue22-rmparts: 2 and 4 components of 13 at the two sizes).
TEST(Remesh, SmallPartsTouchingALargeOneStayComponents) {
  for (const double side : {0.05, 0.1}) {
    SCOPED_TRACE(side);
    const TriangleMesh mesh = sphere_with_plates_on_it(12, side);
    auto result = remesh_counted(mesh, 400, false);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    const RemeshReport& report = result->report;
    EXPECT_EQ(report.input_components, 13);
    EXPECT_EQ(report.output_components, report.input_components);
    EXPECT_TRUE(report.output_manifold);
    expect_count(report, 400, false);
  }
}

// With adaptive radii, fandisk's crease samples beside larger smooth ones left needles whose
// short edge is a crease edge (and caps over a crease edge) that no move or flip fixes: 48
// angles below 30 away from its small-angled corners at 2000 (0.40%, seed 1) before the paired
// collapses and splits. A crease vertex collapsed along its crease and a vertex inserted on a
// long edge nearby (or the other way round) keep the count, exact with exact_count, the
// topology and every crease.
TEST(Remesh, NeedlesBesideCreasesGoByCollapsesAndSplits) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/fandisk.off");
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  for (const bool exact : {false, true}) {
    SCOPED_TRACE(exact ? "exact" : "within 1%");
    RemeshOptions options;
    options.sampling.target_count = 2000;
    options.sampling.exact_count = exact;
    options.sampling.threads = 1;
    options.measure_hausdorff = false;
    auto result = remesh(loaded->mesh, options);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    expect_topology_kept(*result);
    expect_creases_kept(loaded->mesh, *result, 0.5 * median_radius(result->mesh.vertices), 1);
    expect_count(result->report, 2000, exact);
    EXPECT_GT(result->report.angle_repair_collapses, 0u);
    EXPECT_EQ(result->report.angle_repair_collapses, result->report.angle_repair_splits);
    expect_records_match(loaded->mesh, result->mesh);
    const std::size_t away = angles_below_30_away_from_small_corners(loaded->mesh, result->mesh);
    EXPECT_EQ(result->report.angles_below_30_away_from_sharp_corners, away);
    EXPECT_LE(static_cast<double>(away),
              0.001 * 3.0 * static_cast<double>(result->mesh.faces.size()));
  }
}

// At 20000 the moves and flips left 3 angles of 29.9 degrees on the torus (the CLI's builtin,
// resolution 24); a collapse-split pair takes them to 30 or more, the count unchanged.
TEST(Remesh, TorusAt20000HasEveryAngleInRange) {
  auto result = remesh_counted(shape("torus", 24), 20000, false);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  expect_topology_kept(*result);
  expect_count(result->report, 20000, false);
  EXPECT_EQ(result->report.angles_below_30, 0u);
  const std::vector<double> angles = all_angles(result->mesh);
  EXPECT_GE(*std::min_element(angles.begin(), angles.end()), 30.0);
  EXPECT_EQ(result->report.angle_repair_collapses, result->report.angle_repair_splits);
}

// Assemblies whose large parts the dual's repairs split (a fan dropped at a pinched vertex,
// its side closed by the hole fill): the pieces are joined again, so each input part is one
// output component and the output stays two-manifold (main before issue22-rmsplit: broken.off
// 85 components of 84, the binary CesiumMilkTruck 14 of 13).
TEST(Remesh, SplitPartsOfAnAssemblyAreJoinedAgain) {
  for (const char* name :
       {"meshes/broken.off", "gltf/CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb"}) {
    SCOPED_TRACE(name);
    BLUEDART_REQUIRE_SHARED(path, name);
    auto result = remesh_counted(read_mesh(path), 2000, false);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    const RemeshReport& report = result->report;
    EXPECT_EQ(report.output_components, report.input_components);
    EXPECT_GT(report.joined_pieces, 0u);  // the split this test is about happened
    EXPECT_TRUE(report.output_manifold);
    expect_count(report, 2000, false);
  }
}

TEST(Remesh, SameBytesWhateverTheThreadCount) {
  const TriangleMesh mesh = shape("holed_box");
  const RemeshResult one = remeshed(mesh, 800, 1);
  const RemeshResult two = remeshed(mesh, 800, 2);
  EXPECT_EQ(one.mesh.faces, two.mesh.faces);
  EXPECT_EQ(one.mesh.vertices.positions, two.mesh.vertices.positions);
  EXPECT_EQ(one.mesh.feature_edges, two.mesh.feature_edges);
  EXPECT_EQ(one.report.hausdorff, two.report.hausdorff);
  EXPECT_FALSE(one.mesh.faces.empty());
}

TEST(Remesh, ProgressCoversTheWholeCallAndCancels) {
  RemeshOptions options;
  options.sampling.target_count = 300;
  std::vector<Progress> seen;
  options.sampling.progress = [&](const Progress& p) {
    seen.push_back(p);
    return true;
  };
  ASSERT_TRUE(remesh(shape("sphere", 8), options).has_value());
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().stage, Stage::kDone);
  EXPECT_EQ(std::count_if(seen.begin(), seen.end(),
                          [](const Progress& p) { return p.stage == Stage::kDone; }),
            1);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].fraction, seen[i - 1].fraction);
  // Fractions past the sampling's share: the stages after it report too.
  EXPECT_GT(seen[seen.size() - 2].fraction, 0.5);
  int calls = 0;
  options.sampling.progress = [&](const Progress& p) { return ++calls < 3 || p.fraction < 0.6; };
  auto cancelled = remesh(shape("sphere", 8), options);
  ASSERT_FALSE(cancelled.has_value());
  EXPECT_EQ(cancelled.error().code, ErrorCode::kCancelled);
}

}  // namespace
}  // namespace bluedart::core
