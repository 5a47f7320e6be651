// Cells of the remesh labelling that are no disk (issue 22): a closed crease loop with a single
// sample on it makes that sample's cell an annulus on both sides of the loop, the dual closes
// the part inside into a piece of its own and the repairs cannot join it back. The detection
// (core/src/remesh/cell_repair.h) finds it, the added samples repair it; the remesh keeps the
// Duck's topology at 20000 vertices, where the sampler leaves an eye's crease loop so.
#include <algorithm>
#include <array>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"
#include "bluedart/core/features/classification.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/remesh/remesh.h"
#include "domain/longest_edge_bisection.h"
#include "remesh/cell_repair.h"
#include "remesh/dual.h"
#include "remesh/flips.h"
#include "remesh/labelling.h"
#include "remesh/measure.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

constexpr float kRadius = 0.06f;

// The input faces whose closure holds a point given by its record.
std::vector<FaceIndex> closure_faces(const TriangleMesh& mesh, const MeshTopology& topology,
                                     FaceIndex face, const Eigen::Vector3f& bary) {
  const auto& c = mesh.faces[face];
  const int nonzero = (bary[0] != 0.0f) + (bary[1] != 0.0f) + (bary[2] != 0.0f);
  if (nonzero == 3) return {face};
  if (nonzero == 2) {
    const int off = bary[0] == 0.0f ? 0 : bary[1] == 0.0f ? 1 : 2;
    return topology.faces_of_edge(mesh, c[(off + 1) % 3], c[(off + 2) % 3]);
  }
  const int at = bary[0] != 0.0f ? 0 : bary[1] != 0.0f ? 1 : 2;
  const auto around = topology.faces_of(c[at]);
  return {around.begin(), around.end()};
}

// Appends a sample record (normal +z) to `points`.
void append_point(PointSet& points, const Eigen::Vector3d& position, VertexClass kind, float radius,
                  FaceIndex face, const Eigen::Vector3f& bary) {
  points.positions.push_back(position);
  points.normals.push_back(Eigen::Vector3d::UnitZ());
  points.classes.push_back(kind);
  points.radii.push_back(radius);
  points.source_faces.push_back(face);
  points.barycentrics.push_back(bary);
}

// The labelling of `tessellation` (of `mesh`) by `points`, as the remesh seeds it.
detail::Labelling label_points(const TriangleMesh& mesh, const MeshTopology& topology,
                               const detail::CutTessellation& tessellation, const PointSet& points,
                               const std::vector<char>& on_feature,
                               const detail::Labelling* previous) {
  const detail::FineFaceLocator locator(tessellation);
  std::vector<detail::LabelSeed> seeds(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    seeds[i].position = points.positions[i];
    seeds[i].input_faces =
        closure_faces(mesh, topology, points.source_faces[i], points.barycentrics[i]);
  }
  return detail::label_vertices(tessellation, locator, seeds, on_feature, 1, previous);
}

struct Fixture {
  TriangleMesh mesh = *make_shape("cylinder", 8);
  MeshTopology topology = build_topology(mesh);
  std::vector<std::uint8_t> crease =
      classify_vertices(mesh, topology, ClassificationOptions{}).edge_is_crease;
  std::vector<FaceIndex> identity;
  detail::CutTessellation tessellation;
  PointSet points;
  std::vector<char> on_feature;

  Fixture() {
    identity.resize(mesh.faces.size());
    std::iota(identity.begin(), identity.end(), FaceIndex{0});
    detail::TessellationOptions options;
    options.max_edge_length = 0.03;
    tessellation = detail::build_cut_tessellation(mesh, topology, crease, options);
    // Samples: the centroid of every third face not touching the top rim, every second
    // vertex of the bottom rim, and one vertex of the top rim (z = 0.5) alone on its loop.
    auto add = [&](FaceIndex face, Eigen::Vector3f bary, bool feature) {
      const auto& c = mesh.faces[face];
      append_point(points,
                   bary[0] * mesh.positions[c[0]] + bary[1] * mesh.positions[c[1]] +
                       bary[2] * mesh.positions[c[2]],
                   feature ? VertexClass::kSharp : VertexClass::kSmooth, kRadius, face, bary);
      on_feature.push_back(feature);
    };
    bool top_taken = false;
    std::vector<char> bottom_taken(mesh.positions.size(), 0);
    int bottom_count = 0;
    for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
      const auto& c = mesh.faces[f];
      bool touches_top = false;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& p = mesh.positions[c[k]];
        const bool rim = std::abs(std::hypot(p.x(), p.y()) - 0.5) < 1e-9;
        if (rim && p.z() > 0.49) {
          touches_top = true;
          if (!top_taken) {
            top_taken = true;
            Eigen::Vector3f bary = Eigen::Vector3f::Zero();
            bary[k] = 1.0f;
            add(f, bary, true);
          }
        }
        if (rim && p.z() < -0.49 && !bottom_taken[c[k]]) {
          bottom_taken[c[k]] = 1;
          if (bottom_count++ % 2 == 0) {
            Eigen::Vector3f bary = Eigen::Vector3f::Zero();
            bary[k] = 1.0f;
            add(f, bary, true);
          }
        }
      }
      if (!touches_top && f % 3 == 0) add(f, Eigen::Vector3f::Constant(1.0f / 3.0f), false);
    }
  }

  detail::Labelling label(const detail::Labelling* previous = nullptr) const {
    return label_points(mesh, topology, tessellation, points, feature(), previous);
  }

  // Which samples lie on a feature: the fixture's, and the added ones (on the rim).
  std::vector<char> feature() const {
    std::vector<char> out = on_feature;
    out.resize(points.size(), 1);
    return out;
  }

  // The cell check of the remesh, with its settings there (3 radii, the median radius).
  detail::CellDefects defects(const detail::Labelling& labelling) const {
    return detail::find_cell_defects(tessellation, labelling, points.positions, points.radii,
                                     feature(), 3.0, kRadius);
  }

  // Smooth samples at the centroids of the faces first, first + step, ... that the fixture
  // left bare (those not a multiple of 3).
  void add_smooth_centroids(FaceIndex first, FaceIndex step) {
    for (FaceIndex f = first; f < mesh.faces.size(); f += step) {
      if (f % 3 == 0) continue;
      const auto& c = mesh.faces[f];
      points.positions.push_back(
          (mesh.positions[c[0]] + mesh.positions[c[1]] + mesh.positions[c[2]]) / 3.0);
      points.normals.push_back(Eigen::Vector3d::UnitZ());
      points.classes.push_back(VertexClass::kSmooth);
      points.radii.push_back(kRadius);
      points.source_faces.push_back(f);
      points.barycentrics.push_back(Eigen::Vector3f::Constant(1.0f / 3.0f));
      on_feature.push_back(0);
    }
  }

  // The dual and its repairs as the remesh stage runs them, measured.
  detail::TopologyMeasure connect(const detail::Labelling& labelling) const {
    const detail::CutPairs pairs = detail::cut_pairs(tessellation, labelling);
    std::size_t dropped = 0;
    std::vector<detail::Triangle> triangles =
        detail::select_manifold(detail::dual_triangles(tessellation, labelling), dropped);
    detail::drop_extra_fans(triangles, points.size());
    detail::fill_holes(triangles, points.positions, pairs, 64);
    detail::drop_boundary_caps(triangles, pairs);
    std::vector<float> within(points.size(), 2 * kRadius);
    detail::insert_unused_vertices(triangles, points.positions, within, {});
    TriangleMesh out;
    out.positions = points.positions;
    out.faces.assign(triangles.begin(), triangles.end());
    return detail::measure_topology(out);
  }
};

TEST(RemeshCells, TheCylinderRimsAreCreases) {
  const Fixture fixture;
  std::size_t creases = 0;
  for (const auto c : fixture.crease) creases += c;
  EXPECT_EQ(creases, 2u * 32u);  // two rims of 32 segments
}

TEST(RemeshCells, ALoneSampleOnACreaseLoopIsFoundAndRepaired) {
  Fixture fixture;
  const detail::Labelling before = fixture.label();
  // The reproducer: unrepaired, the dual is not the cylinder's sphere.
  const detail::TopologyMeasure broken = fixture.connect(before);
  EXPECT_FALSE(broken.manifold && broken.components == 1 && broken.euler == 2)
      << "components " << broken.components << ", Euler characteristic " << broken.euler;

  const detail::CellDefects defects = fixture.defects(before);
  EXPECT_GE(defects.non_disk_cells, 1u);  // the lone rim sample's annuli
  EXPECT_GE(defects.stretched_features, 1u);
  ASSERT_EQ(defects.at.size(), defects.owner.size());
  const std::size_t count = fixture.points.size();
  const std::size_t added = detail::add_samples(fixture.tessellation, defects, fixture.mesh,
                                                fixture.topology, fixture.identity, fixture.points);
  EXPECT_EQ(added, defects.at.size());
  ASSERT_EQ(fixture.points.size(), count + added);
  // The added samples lie on the top rim, exactly on an input edge (or vertex), kSharp, at the owner's
  // radius, their record naming their position.
  for (std::size_t i = count; i < fixture.points.size(); ++i) {
    const Eigen::Vector3d& p = fixture.points.positions[i];
    EXPECT_NEAR(p.z(), 0.5, 1e-12);
    EXPECT_NEAR(std::hypot(p.x(), p.y()), 0.5, 0.01);
    EXPECT_EQ(fixture.points.classes[i], VertexClass::kSharp);
    EXPECT_EQ(fixture.points.radii[i], kRadius);
    const Eigen::Vector3f& b = fixture.points.barycentrics[i];
    EXPECT_GE((b[0] == 0.0f) + (b[1] == 0.0f) + (b[2] == 0.0f), 1) << i;  // an edge or vertex
    const auto& c = fixture.mesh.faces[fixture.points.source_faces[i]];
    const Eigen::Vector3d q = b[0] * fixture.mesh.positions[c[0]] +
                              b[1] * fixture.mesh.positions[c[1]] +
                              b[2] * fixture.mesh.positions[c[2]];
    EXPECT_LT((q - p).norm(), 1e-12);
    EXPECT_NEAR(fixture.points.normals[i].norm(), 1.0, 1e-9);
  }
  // Labelled again, every cell is a disk and the dual is the sphere.
  const detail::Labelling after = fixture.label();
  const detail::CellDefects left = fixture.defects(after);
  EXPECT_EQ(left.non_disk_cells, 0u);
  EXPECT_EQ(left.stretched_features, 0u);
  const detail::TopologyMeasure repaired = fixture.connect(after);
  EXPECT_TRUE(repaired.manifold);
  EXPECT_EQ(repaired.components, 1);
  EXPECT_EQ(repaired.euler, 2);
}

// Labels updated from the labelling before samples were added (around the new samples and the
// locked crease vertices, then checked vertex by vertex) are those labelled from scratch, with
// added crease samples (which move the locked vertices' labels) and added smooth ones (whose
// cells take over vertices at the same distance as before, the ties a plain update misses).
TEST(RemeshCells, UpdatedLabelsAreThoseLabelledFromScratch) {
  Fixture fixture;
  const detail::Labelling before = fixture.label();
  EXPECT_FALSE(before.is_update);
  const detail::CellDefects defects = fixture.defects(before);
  ASSERT_GT(detail::add_samples(fixture.tessellation, defects, fixture.mesh, fixture.topology,
                                fixture.identity, fixture.points),
            0u);
  fixture.on_feature.resize(fixture.points.size(), 1);
  auto expect_same = [&](const detail::Labelling& previous) {
    const detail::Labelling updated = fixture.label(&previous);
    const detail::Labelling scratch = fixture.label();
    EXPECT_TRUE(updated.is_update);
    EXPECT_EQ(updated.label, scratch.label);
    EXPECT_EQ(updated.distance, scratch.distance);
    EXPECT_EQ(updated.seed_faces, scratch.seed_faces);
    std::size_t moved = 0;
    for (std::size_t v = 0; v < scratch.label.size(); ++v)
      moved += scratch.label[v] != previous.label[v];
    EXPECT_GT(moved, 0u);
    return scratch;
  };
  const detail::Labelling with_rim = expect_same(before);
  fixture.add_smooth_centroids(1, 5);
  expect_same(with_rim);
}

// The finder kept over the repair rounds judges again only the cells around the changed labels:
// each round it finds what find_cell_defects finds from scratch (the lone rim sample's annuli
// and stretched rim first, then after the added rim samples and smooth samples elsewhere).
TEST(RemeshCells, TheFinderKeptOverRoundsFindsWhatAFreshOneFinds) {
  Fixture fixture;
  detail::CellDefectFinder finder(fixture.tessellation);
  auto expect_same = [&](const detail::Labelling& labelling) {
    const detail::CellDefects kept = finder.find(
        labelling, fixture.points.positions, fixture.points.radii, fixture.feature(), 3.0, kRadius);
    const detail::CellDefects fresh = fixture.defects(labelling);
    EXPECT_EQ(kept.at, fresh.at);
    EXPECT_EQ(kept.owner, fresh.owner);
    EXPECT_EQ(kept.non_disk_cells, fresh.non_disk_cells);
    EXPECT_EQ(kept.stretched_features, fresh.stretched_features);
    EXPECT_EQ(kept.few_neighbour_cells, fresh.few_neighbour_cells);
    return kept;
  };
  const detail::Labelling before = fixture.label();
  const detail::CellDefects first = expect_same(before);
  EXPECT_GE(first.non_disk_cells, 1u);
  ASSERT_GT(detail::add_samples(fixture.tessellation, first, fixture.mesh, fixture.topology,
                                fixture.identity, fixture.points),
            0u);
  fixture.on_feature.resize(fixture.points.size(), 1);
  const detail::Labelling with_rim = fixture.label(&before);
  expect_same(with_rim);
  fixture.add_smooth_centroids(2, 7);
  expect_same(fixture.label(&with_rim));
}

// A square plate [-1, 1]^2 of 20 x 20 grid cells with a hole of 2 x 2 cells at
// [0.2, 0.4] x [-0.1, 0.1], samples on the outer boundary every 0.4 and a few inside, and one
// sample s of a small radius (0.1: the hole's rim, 0.8 long, is more than the 6 radii a capped
// hole may have) just left of the hole, alone there: its cell wraps the hole (an annulus) and
// reaches farther to the left, where no sample is, than behind the hole.
struct HoledPlate {
  TriangleMesh mesh;
  MeshTopology topology;
  detail::CutTessellation tessellation;
  PointSet points;
  std::vector<char> on_feature;
  std::vector<FaceIndex> identity;
  static constexpr int kCells = 20;
  static constexpr double kStep = 2.0 / kCells;

  HoledPlate() {
    for (int j = 0; j <= kCells; ++j) {
      for (int i = 0; i <= kCells; ++i)
        mesh.positions.push_back({-1 + i * kStep, -1 + j * kStep, 0});
    }
    auto at = [](int i, int j) { return static_cast<VertexIndex>(j * (kCells + 1) + i); };
    for (int j = 0; j < kCells; ++j) {
      for (int i = 0; i < kCells; ++i) {
        if ((i == 12 || i == 13) && (j == 9 || j == 10)) continue;  // the hole
        mesh.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        mesh.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
    topology = build_topology(mesh);
    identity.resize(mesh.faces.size());
    std::iota(identity.begin(), identity.end(), FaceIndex{0});
    detail::TessellationOptions options;
    options.max_edge_length = 0.03;
    tessellation = detail::build_cut_tessellation(mesh, topology, {}, options);
    add({0.15, 0.0}, 0.1f);  // s
    for (const double y : {-0.6, 0.6}) {
      for (const double x : {-0.6, -0.2, 0.2, 0.6}) add({x, y}, 0.2f);
    }
    add({-0.9, 0.0}, 0.2f);
    for (int k = 0; k < 20; ++k) {  // the outer boundary, every 0.4 from (-1, -1)
      const double t = 0.4 * k;
      const Eigen::Vector2d p = t < 2   ? Eigen::Vector2d(-1 + t, -1)
                                : t < 4 ? Eigen::Vector2d(1, -1 + (t - 2))
                                : t < 6 ? Eigen::Vector2d(1 - (t - 4), 1)
                                        : Eigen::Vector2d(-1, 1 - (t - 6));
      add(p, 0.2f);
    }
  }

  // A sample at p, in the first face holding it (at its corner when p is one; on the outer
  // boundary then a feature sample).
  void add(const Eigen::Vector2d& p, float radius) {
    const Eigen::Vector3d q(p.x(), p.y(), 0);
    for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
      const auto& c = mesh.faces[f];
      const Eigen::Vector3d& a = mesh.positions[c[0]];
      const Eigen::Vector3d& b = mesh.positions[c[1]];
      const Eigen::Vector3d& d = mesh.positions[c[2]];
      const double area = (b - a).cross(d - a).z();
      Eigen::Vector3f bary((b - q).cross(d - q).z() / area, (d - q).cross(a - q).z() / area,
                           (a - q).cross(b - q).z() / area);
      if (bary.minCoeff() < -1e-9f) continue;
      bool is_vertex = false;
      for (int k = 0; k < 3; ++k) {
        if ((mesh.positions[c[k]] - q).norm() < 1e-9) {
          bary = Eigen::Vector3f::Zero();
          bary[k] = 1.0f;
          is_vertex = true;
        }
      }
      const bool is_rim = is_vertex && std::max(std::abs(p.x()), std::abs(p.y())) > 1 - 1e-9;
      append_point(points, q, is_rim ? VertexClass::kSharp : VertexClass::kSmooth, radius, f, bary);
      on_feature.push_back(is_rim);
      return;
    }
    ADD_FAILURE() << "no face holds " << p.transpose();
  }

  detail::Labelling label(const detail::Labelling* previous = nullptr) const {
    return label_points(mesh, topology, tessellation, points, feature(), previous);
  }

  // The added samples lie on the hole's rim or inside: on a feature when kSharp.
  std::vector<char> feature() const {
    std::vector<char> out = on_feature;
    for (std::size_t i = out.size(); i < points.size(); ++i) {
      out.push_back(points.classes[i] == VertexClass::kSharp);
    }
    return out;
  }
};

// The annulus's first sample goes to its farthest vertex, on the far left, and the cell still
// wraps the hole after it; its next one then goes on its inner border, behind the hole on the
// rim, where the cell's two fronts around the hole meet, and splits the loop (the rim sample's
// own 1-D cell, the whole rim, takes one more): no cell is an annulus after three rounds.
// (Before, each round took the farthest vertex again, here behind the hole but off the rim;
// on 2CylinderEngine at 2000 that left 420-520 such pieces in each of the four rounds, 70-75%
// of the cells that got a sample still no disk after it.)
TEST(RemeshCells, AnAnnulusTheFarthestSampleLeftGetsOneBehindWhatItEncloses) {
  HoledPlate plate;
  detail::CellDefectFinder finder(plate.tessellation);
  detail::Labelling labelling = plate.label();
  std::vector<Eigen::Vector3d> wanted;
  detail::CellDefects defects;
  int rounds = 0;
  for (;; ++rounds) {
    defects = finder.find(labelling, plate.points.positions, plate.points.radii, plate.feature(),
                          3.0, 0.2);
    EXPECT_EQ(defects.stretched_features, 0u);
    if (defects.at.empty() || rounds == 4) break;
    for (const VertexIndex v : defects.at) wanted.push_back(plate.tessellation.mesh.positions[v]);
    ASSERT_GT(detail::add_samples(plate.tessellation, defects, plate.mesh, plate.topology,
                                  plate.identity, plate.points),
              0u);
    const detail::Labelling before = labelling;
    labelling = plate.label(&before);
  }
  EXPECT_LE(rounds, 3);
  EXPECT_EQ(defects.non_disk_cells, 0u);
  ASSERT_GE(wanted.size(), 2u);
  EXPECT_LT(wanted[0].x(), 0.0) << wanted[0].transpose();          // the far left
  EXPECT_NEAR(wanted[1].x(), 0.4, 1e-9) << wanted[1].transpose();  // the rim behind the hole
  EXPECT_LE(std::abs(wanted[1].y()), 0.1 + 1e-9) << wanted[1].transpose();
}

TEST(RemeshCells, WellSampledCylinderHasNoDefects) {
  // Every sixth vertex of the top rim added as a sample: no cell is stretched or an annulus.
  Fixture fixture;
  int seen = 0;
  for (FaceIndex f = 0; f < fixture.mesh.faces.size(); ++f) {
    const auto& c = fixture.mesh.faces[f];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = fixture.mesh.positions[c[k]];
      if (p.z() < 0.49 || std::abs(std::hypot(p.x(), p.y()) - 0.5) > 1e-9) continue;
      if (std::any_of(fixture.points.positions.begin(), fixture.points.positions.end(),
                      [&](const Eigen::Vector3d& q) { return (q - p).norm() < 1e-12; }))
        continue;
      if (seen++ % 2 != 0) continue;
      fixture.points.positions.push_back(p);
      fixture.points.normals.push_back(Eigen::Vector3d::UnitZ());
      fixture.points.classes.push_back(VertexClass::kSharp);
      fixture.points.radii.push_back(kRadius);
      fixture.points.source_faces.push_back(f);
      Eigen::Vector3f bary = Eigen::Vector3f::Zero();
      bary[k] = 1.0f;
      fixture.points.barycentrics.push_back(bary);
      fixture.on_feature.push_back(1);
    }
  }
  const detail::Labelling labelling = fixture.label();
  const detail::CellDefects defects = fixture.defects(labelling);
  EXPECT_EQ(defects.non_disk_cells, 0u);
  EXPECT_EQ(defects.stretched_features, 0u);
  EXPECT_TRUE(defects.at.empty());
}

// The longest edge of each fine face of a bisection, and the input face holding it.
double longest_fine_edge(const SubdividedMesh& fine, FaceIndex f) {
  const auto& c = fine.mesh.faces[f];
  double longest = 0;
  for (int k = 0; k < 3; ++k) {
    longest =
        std::max(longest, (fine.mesh.positions[c[k]] - fine.mesh.positions[c[(k + 1) % 3]]).norm());
  }
  return longest;
}

TEST(RemeshTessellation, PerFaceTargetsGradeTheBisection) {
  // The plane's left half (x < 0) asks for edges of 0.02, its right half for 0.08: every fine face
  // keeps to its input face's target, the right half has far fewer faces than at 0.02
  // everywhere, and one target for every face is the global bisection, byte for byte.
  const TriangleMesh plane = *make_shape("plane", 8);
  detail::BisectionOptions fine_everywhere;
  fine_everywhere.max_edge_length = 0.02;
  const SubdividedMesh uniform = detail::bisect_longest_edges(plane, fine_everywhere);

  detail::BisectionOptions graded;
  graded.max_edge_length = 0.02;  // not read: the per-face targets stand in for it
  graded.face_max_edge_length.resize(plane.faces.size());
  auto is_left = [&](FaceIndex f) {
    const auto& c = plane.faces[f];
    return (plane.positions[c[0]] + plane.positions[c[1]] + plane.positions[c[2]]).x() < 0;
  };
  for (FaceIndex f = 0; f < plane.faces.size(); ++f) {
    graded.face_max_edge_length[f] = is_left(f) ? 0.02 : 0.08;
  }
  const SubdividedMesh fine = detail::bisect_longest_edges(plane, graded);
  ASSERT_EQ(fine.parent_face.size(), fine.mesh.faces.size());
  EXPECT_FALSE(fine.budget_limited);
  std::size_t left_faces = 0;
  std::size_t right_faces = 0;
  std::size_t uniform_right_faces = 0;
  for (FaceIndex f = 0; f < fine.mesh.faces.size(); ++f) {
    const FaceIndex parent = fine.parent_face[f];
    EXPECT_LE(longest_fine_edge(fine, f), graded.face_max_edge_length[parent] * (1 + 1e-9));
    ++(is_left(parent) ? left_faces : right_faces);
  }
  for (FaceIndex f = 0; f < uniform.mesh.faces.size(); ++f) {
    uniform_right_faces += is_left(uniform.parent_face[f]) ? 0 : 1;
  }
  EXPECT_GT(left_faces, 4 * right_faces);
  EXPECT_GT(uniform_right_faces, 4 * right_faces);

  detail::BisectionOptions same_everywhere;
  same_everywhere.face_max_edge_length.assign(plane.faces.size(), 0.02);
  const SubdividedMesh same = detail::bisect_longest_edges(plane, same_everywhere);
  EXPECT_EQ(same.mesh.positions, uniform.mesh.positions);
  EXPECT_EQ(same.mesh.faces, uniform.mesh.faces);
  EXPECT_EQ(same.parent_face, uniform.parent_face);

  // Under a budget the cuts go by length over target: the coarse half stops coarser.
  graded.max_vertices = left_faces / 4;
  const SubdividedMesh limited = detail::bisect_longest_edges(plane, graded);
  EXPECT_TRUE(limited.budget_limited);
  EXPECT_LE(limited.mesh.positions.size(), graded.max_vertices);
  double left_longest = 0;
  double right_longest = 0;
  for (FaceIndex f = 0; f < limited.mesh.faces.size(); ++f) {
    double& longest = is_left(limited.parent_face[f]) ? left_longest : right_longest;
    longest = std::max(longest, longest_fine_edge(limited, f));
  }
  EXPECT_GT(right_longest, 2 * left_longest);
}

TEST(RemeshTessellation, EachFaceTakesTheSmallestValueReachingIt) {
  // Two samples on the plane ([-0.5, 0.5]^2): one of value 0.05 reaching 0.1 at (-0.25, 0), one
  // of value 0.1 reaching 0.2 at (0.25, 0). Faces within reach of a sample take the smaller
  // value reaching them, faces beyond both the fallback.
  const TriangleMesh plane = *make_shape("plane", 16);
  const MeshTopology topology = build_topology(plane);
  const std::vector<Eigen::Vector3d> positions{{-0.25, 0, 0}, {0.25, 0, 0}};
  const std::vector<double> value{0.05, 0.1};
  const std::vector<double> reach{0.1, 0.2};
  std::vector<FaceIndex> start(2);
  for (int i = 0; i < 2; ++i) {
    double best = 1e9;
    for (FaceIndex f = 0; f < plane.faces.size(); ++f) {
      const double d =
          (detail::closest_point_on_face(plane, f, positions[i]) - positions[i]).norm();
      if (d < best) {
        best = d;
        start[i] = f;
      }
    }
  }
  const std::vector<double> smallest =
      detail::smallest_value_per_face(plane, topology, positions, reach, value, start, 1.0);
  ASSERT_EQ(smallest.size(), plane.faces.size());
  std::size_t reached = 0;
  for (FaceIndex f = 0; f < plane.faces.size(); ++f) {
    double expected = 1.0;
    for (int i = 1; i >= 0; --i) {
      const double d =
          (detail::closest_point_on_face(plane, f, positions[i]) - positions[i]).norm();
      if (d <= reach[i]) expected = std::min(expected, value[i]);
    }
    EXPECT_DOUBLE_EQ(smallest[f], expected) << f;
    reached += expected < 1.0;
  }
  EXPECT_GT(reached, 10u);
  EXPECT_LT(reached, plane.faces.size());
}

TEST(RemeshCells, PillowsAreDroppedBothTriangles) {
  // A tetrahedron (0..3) and a pillow on 4, 5, 6: the pillow goes, the tetrahedron stays.
  std::vector<detail::Triangle> triangles{{0, 1, 2}, {4, 5, 6}, {0, 3, 1},
                                          {1, 3, 2}, {6, 5, 4}, {2, 3, 0}};
  EXPECT_EQ(detail::drop_pillows(triangles), 2u);
  const std::vector<detail::Triangle> tetrahedron{{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}};
  EXPECT_EQ(triangles, tetrahedron);
  EXPECT_EQ(detail::drop_pillows(triangles), 0u);
}

TEST(RemeshCells, PillowsAreTheTriplesOfTwoTriangles) {
  // Two pillows (on 4, 5, 6 and 7, 8, 9, listed in either order) beside a tetrahedron.
  const std::vector<detail::Triangle> triangles{{0, 1, 2}, {9, 7, 8}, {4, 5, 6}, {0, 3, 1},
                                                {1, 3, 2}, {6, 5, 4}, {2, 3, 0}, {7, 9, 8}};
  const std::vector<detail::Triangle> expected{{4, 5, 6}, {7, 8, 9}};
  EXPECT_EQ(detail::pillows(triangles), expected);
  const std::vector<detail::Triangle> tetrahedron{{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}};
  EXPECT_TRUE(detail::pillows(tetrahedron).empty());
}

// The topology of `triangles` over `positions`, and that each triangle lies in one `piece`.
detail::TopologyMeasure measure_in_pieces(const std::vector<Eigen::Vector3d>& positions,
                                          const std::vector<detail::Triangle>& triangles,
                                          const std::vector<std::uint32_t>& piece) {
  for (const auto& t : triangles) {
    EXPECT_EQ(piece[t[0]], piece[t[1]]);
    EXPECT_EQ(piece[t[1]], piece[t[2]]);
  }
  TriangleMesh mesh;
  mesh.positions = positions;
  mesh.faces = triangles;
  return detail::measure_topology(mesh);
}

// Piece 0: two tetrahedra (closed pieces of one input component, as the dropped fans at a
// pinched vertex leave them) and an open triangle; piece 1: two triangles side by side (open
// pieces); piece 2: a tetrahedron alone. Each piece becomes one component, closed pieces by a
// tube (a connected sum: two spheres give a sphere), open ones by a bridge across their
// nearest boundary edges (two disks give a disk), and the mesh stays a consistently wound
// two-manifold; piece 2 is left as it was.
TEST(RemeshCells, PiecesSplitFromOneComponentAreJoined) {
  std::vector<Eigen::Vector3d> positions;
  std::vector<detail::Triangle> triangles;
  auto tetrahedron = [&](const Eigen::Vector3d& at) {
    const auto first = static_cast<VertexIndex>(positions.size());
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                     Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)}) {
      positions.push_back(at + p);
    }
    const auto [i, j, k, l] = std::array{first, first + 1, first + 2, first + 3};
    for (const detail::Triangle& t :
         std::vector<detail::Triangle>{{i, k, j}, {i, j, l}, {i, l, k}, {j, k, l}}) {
      triangles.push_back(t);
    }
  };
  auto triangle = [&](const Eigen::Vector3d& at) {
    const auto first = static_cast<VertexIndex>(positions.size());
    positions.push_back(at);
    positions.push_back(at + Eigen::Vector3d(1, 0, 0));
    positions.push_back(at + Eigen::Vector3d(0, 1, 0));
    triangles.push_back({first, first + 1, first + 2});
  };
  tetrahedron({0, 0, 0});
  tetrahedron({3, 0, 0});
  triangle({0, 5, 0});
  triangle({10, 0, 0});
  triangle({11.5, 0, 0});
  tetrahedron({20, 0, 0});
  std::vector<std::uint32_t> piece(positions.size(), 0);
  std::fill(piece.begin() + 11, piece.begin() + 17, 1u);
  std::fill(piece.begin() + 17, piece.end(), 2u);
  const std::vector<detail::Triangle> untouched(triangles.end() - 4, triangles.end());

  EXPECT_EQ(detail::join_split_pieces(triangles, positions, piece), 3u);
  const detail::TopologyMeasure measure = measure_in_pieces(positions, triangles, piece);
  EXPECT_TRUE(measure.manifold);
  EXPECT_EQ(measure.components, 3);
  // Piece 0: a sphere joined to a sphere and to a disk (a disk), piece 1 a disk, piece 2 a
  // sphere; piece 0 and 1 each one boundary loop.
  EXPECT_EQ(measure.euler, 1 + 1 + 2);
  EXPECT_EQ(measure.boundary_loops, 2);
  for (const detail::Triangle& t : untouched) {
    EXPECT_NE(std::find(triangles.begin(), triangles.end(), t), triangles.end());
  }
  // Joined pieces are left alone.
  const std::vector<detail::Triangle> joined = triangles;
  EXPECT_EQ(detail::join_split_pieces(triangles, positions, piece), 0u);
  EXPECT_EQ(triangles, joined);
}

TEST(RemeshCells, BarePiecesGetATetrahedronOrATriangleOfTheirOwn) {
  // Piece 0 has a triangle already; piece 1 (closed) five vertices on a small sphere, piece 2
  // (open) four on a plate facing +z, piece 3 (closed) two: too few.
  const std::vector<Eigen::Vector3d> positions{
      {0, 0, 0},   {1, 0, 0},  {0, 1, 0},  {5, 0, 1},  {5, 0, -1},     {6, 0, 0},  {4, 0, 0},
      {5, 1, 0.1}, {10, 0, 0}, {11, 0, 0}, {10, 1, 0}, {10.5, 0.5, 0}, {20, 0, 0}, {21, 0, 0}};
  std::vector<Eigen::Vector3d> normals(positions.size(), Eigen::Vector3d::UnitZ());
  const std::vector<std::uint32_t> piece{0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3};
  const std::vector<char> is_open{1, 0, 1, 0};
  std::vector<detail::Triangle> triangles{{0, 1, 2}};
  EXPECT_EQ(detail::close_bare_pieces(triangles, positions, normals, piece, is_open), 2u);
  ASSERT_EQ(triangles.size(), 1u + 4u + 1u);
  // The tetrahedron's faces point outwards, the plate's triangle along its normals.
  const Eigen::Vector3d centre(5.25, 0.25, 0.025);  // inside (5 0 +-1, 6 0 0, 5 1 0.1)
  for (const auto& t : triangles) {
    const Eigen::Vector3d n =
        (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    if (piece[t[0]] == 1) EXPECT_GT(n.dot(positions[t[0]] - centre), 0.0);
    if (piece[t[0]] == 2) EXPECT_GT(n.z(), 0.0);
  }
  // The pieces' other vertices go into their own piece's triangles, never into another's.
  std::vector<float> within(positions.size(), 10.0f);
  EXPECT_EQ(detail::insert_unused_vertices(triangles, positions, within, piece), 2u);
  const detail::TopologyMeasure measure = measure_in_pieces(positions, triangles, piece);
  EXPECT_TRUE(measure.manifold);
  // Pieces 0 and 2 (disks), 1 (a sphere), the two vertices of 3 alone.
  EXPECT_EQ(measure.components, 5);
  EXPECT_EQ(measure.euler, 1 + 2 + 1 + 2);
}

TEST(RemeshCells, EachDualTriangleKnowsItsFarthestFineCorner) {
  const Fixture fixture;
  const detail::Labelling labelling = fixture.label();
  const std::vector<detail::SupportedTriangle> dual =
      detail::dual_triangles(fixture.tessellation, labelling);
  ASSERT_FALSE(dual.empty());
  // Against a scan of the fine faces: the corner of largest distance, ties to the lower index,
  // over the faces of that triple and winding.
  for (const detail::SupportedTriangle& t : dual) {
    VertexIndex best = detail::kNoLabel;
    std::uint32_t faces = 0;
    for (const auto& f : fixture.tessellation.mesh.faces) {
      std::array<std::uint32_t, 3> labels{labelling.label[f[0]], labelling.label[f[1]],
                                          labelling.label[f[2]]};
      const int first = std::min_element(labels.begin(), labels.end()) - labels.begin();
      std::rotate(labels.begin(), labels.begin() + first, labels.end());
      if (labels != t.corners) continue;
      ++faces;
      for (const VertexIndex v : f) {
        if (best == detail::kNoLabel || labelling.distance[v] > labelling.distance[best] ||
            (labelling.distance[v] == labelling.distance[best] && v < best))
          best = v;
      }
    }
    EXPECT_EQ(t.support, faces);
    EXPECT_EQ(t.farthest, best);
  }
}

TEST(RemeshFlips, ANeedleAlongACreaseIsFlippedAwayWhateverTheCreaseNormals) {
  // a, c, b on a line (a crease; c between), d beside it: the needle (a, b, c) and its
  // neighbour (b, a, d) become (a, d, c) and (d, b, c). The crease samples' normals come from
  // the far side of the crease (they face away from both triangles) and must not veto it.
  const std::vector<Eigen::Vector3d> positions{{0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {1, -1, 0}};
  const Eigen::Vector3d far_side = Eigen::Vector3d(0, 0.6, -0.8);
  std::vector<Eigen::Vector3d> normals{far_side, far_side, far_side, {0, 0, 1}};
  std::vector<detail::Triangle> triangles{{0, 1, 2}, {1, 0, 3}};
  EXPECT_EQ(detail::delaunay_flips(triangles, positions, normals, {}, 5), 1u);
  const std::vector<detail::Triangle> flipped{{0, 3, 2}, {3, 1, 2}};
  EXPECT_EQ(triangles, flipped);

  // A fixed edge stays.
  triangles = {{0, 1, 2}, {1, 0, 3}};
  EXPECT_EQ(detail::delaunay_flips(triangles, positions, normals, {{0, 1}}, 5), 0u);
}

TEST(RemeshCells, AddedSamplesAreTheSameBytesWhateverTheThreadCount) {
  // thin_plate at 1000: its crease runs closer than a radius apart leave stretches of a crease
  // without samples, which the repair fills.
  std::vector<RemeshResult> results;
  for (const unsigned threads : {1u, 2u, 3u}) {
    RemeshOptions options;
    options.sampling.target_count = 1000;
    options.sampling.threads = threads;
    options.measure_hausdorff = false;
    auto result = remesh(*make_shape("thin_plate", 24), options);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    results.push_back(std::move(*result));
  }
  const RemeshReport& report = results[0].report;
  EXPECT_GT(report.added_vertices, 0u);
  EXPECT_EQ(report.vertex_count, results[0].mesh.vertices.size());
  EXPECT_EQ(report.output_components, report.input_components);
  EXPECT_EQ(report.output_euler, report.input_euler);
  for (std::size_t i = 1; i < results.size(); ++i) {
    EXPECT_EQ(results[i].report.added_vertices, report.added_vertices);
    EXPECT_EQ(results[i].mesh.faces, results[0].mesh.faces);
    EXPECT_EQ(results[i].mesh.vertices.positions, results[0].mesh.vertices.positions);
    EXPECT_EQ(results[i].mesh.vertices.barycentrics, results[0].mesh.vertices.barycentrics);
    EXPECT_EQ(results[i].mesh.vertices.source_faces, results[0].mesh.vertices.source_faces);
  }
}

TEST(RemeshCells, DuckAt20000KeepsItsTopology) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/Duck/glTF-Binary/Duck.glb");
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  RemeshOptions options;
  options.sampling.target_count = 20000;
  options.sampling.use_adaptive_radius = false;  // --uniform
  options.sampling.seed = 1;
  options.sampling.threads = 2;
  options.measure_hausdorff = false;
  auto result = remesh(loaded->mesh, options);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const RemeshReport& report = result->report;
  EXPECT_TRUE(report.output_manifold);
  EXPECT_EQ(report.output_components, report.input_components);
  EXPECT_EQ(report.output_euler, report.input_euler);
  EXPECT_GT(report.added_vertices, 0u);  // the eyes' crease loops
}

}  // namespace
}  // namespace bluedart::core
