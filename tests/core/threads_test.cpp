// SampleOptions::threads: the same seed gives the same bytes for any thread count (positions,
// normals, classes, radii, source faces, barycentrics and the report's counts), on shapes and
// modes that take the refinement's different paths (splits with and without the vertex budget,
// many flips, none, the paper's levels), and the option's range is checked. The input check
// (check_mesh) and the connectivity (build_topology) give the same meshes, reports, tables and
// first errors for any thread count on meshes of several chunks. The dart thrower's smooth
// phase, whose clearance searches wait and run together on every thread
// (sampling/deferred_lowering.h), keeps the serial samples and settled-vertex count, with
// flushes of many pending searches.

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/sampler.h"
#include "common/worker_pool.h"
#include "sampling/dart_thrower.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

struct ThreadsCase {
  const char* shape;
  int resolution;
  std::size_t count;
  void (*configure)(SampleOptions&);
};

void defaults(SampleOptions&) {}
void uniform(SampleOptions& o) { o.use_adaptive_radius = false; }
void exact_relaxed(SampleOptions& o) {
  o.exact_count = true;
  o.relax_sweeps = 2;
}
void levels(SampleOptions& o) { o.domain.kind = DomainKind::kSubdivisionLevels; }
void tight_budget(SampleOptions& o) { o.domain.max_vertices = 4000; }
void plain_edges(SampleOptions& o) {
  o.domain.unfolded_edges = false;
  o.use_features = false;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_output(const SampleSet& expected, const SampleSet& actual,
                        const std::string& what) {
  const PointSet& a = expected.points;
  const PointSet& b = actual.points;
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_TRUE(same_bytes(a.positions, b.positions)) << what << ": positions";
  EXPECT_TRUE(same_bytes(a.normals, b.normals)) << what << ": normals";
  EXPECT_TRUE(same_bytes(a.classes, b.classes)) << what << ": classes";
  EXPECT_TRUE(same_bytes(a.radii, b.radii)) << what << ": radii";
  EXPECT_TRUE(same_bytes(a.source_faces, b.source_faces)) << what << ": source faces";
  EXPECT_TRUE(same_bytes(a.barycentrics, b.barycentrics)) << what << ": barycentrics";
  const SampleReport& x = expected.report;
  const SampleReport& y = actual.report;
  EXPECT_EQ(x.passes, y.passes) << what;
  EXPECT_EQ(x.maximal_count, y.maximal_count) << what;
  EXPECT_EQ(std::memcmp(&x.radius_scale, &y.radius_scale, sizeof x.radius_scale), 0) << what;
  EXPECT_EQ(x.domain.vertex_count, y.domain.vertex_count) << what;
  EXPECT_EQ(x.domain.face_count, y.domain.face_count) << what;
  EXPECT_EQ(x.domain.splits, y.domain.splits) << what;
  EXPECT_EQ(x.domain.flips, y.domain.flips) << what;
  EXPECT_EQ(x.domain.budget_limited, y.domain.budget_limited) << what;
  EXPECT_EQ(x.gap_fills, y.gap_fills) << what;
  EXPECT_EQ(x.settled_vertices, y.settled_vertices) << what;
  EXPECT_EQ(x.relax_moves, y.relax_moves) << what;
}

TEST(Threads, SameBytesForAnyThreadCount) {
  const std::vector<ThreadsCase> cases = {
      {"sphere", 24, 600, defaults},
      {"bracket", 24, 800, defaults},     // CAD: creases, corners, fans
      {"strip_plane", 24, 500, uniform},  // slivers: many flips
      {"random_delaunay", 24, 400, exact_relaxed},
      // Finer than the sampling needs (no splits); 81k faces: several chunks of the input
      // check, the connectivity and the graph's assembly.
      {"noisy_scan_box", 96, 300, defaults},
      {"torus", 24, 700, levels},
      {"cad_cylinder", 24, 1500, tight_budget},  // the budget binds: longest edges first
      {"holed_box", 24, 500, plain_edges},
  };
  for (const ThreadsCase& c : cases) {
    auto mesh = make_shape(c.shape, c.resolution);
    ASSERT_TRUE(mesh.has_value()) << c.shape;
    for (const std::uint64_t seed : {1u, 7u}) {
      SampleOptions options;
      options.target_count = c.count;
      options.seed = seed;
      c.configure(options);
      options.threads = 1;
      auto reference = sample(*mesh, options);
      ASSERT_TRUE(reference.has_value()) << c.shape << ": " << reference.error().message;
      for (const unsigned threads : {2u, 3u, 8u, 0u}) {
        options.threads = threads;
        auto result = sample(*mesh, options);
        ASSERT_TRUE(result.has_value()) << c.shape << ": " << result.error().message;
        expect_same_output(*reference, *result,
                           std::string(c.shape) + " seed " + std::to_string(seed) + " threads " +
                               std::to_string(threads));
      }
    }
  }
}

// Vertices or faces per chunk of check_mesh's and build_topology's loops (core/src/mesh): the
// meshes below are several of them.
constexpr std::size_t kCheckChunk = 1 << 14;

// A grid of n x n vertices (2 (n-1)^2 faces) with, appended, what check_mesh repairs or
// counts: `copies` vertex copies used by copied faces (welded, then duplicate faces), faces
// with a repeated index, unused vertices, and one non-manifold edge (a third face).
struct DirtyGrid {
  TriangleMesh mesh;
  std::size_t grid_faces = 0;
  std::size_t duplicates = 0;
  std::size_t degenerate = 0;
  std::size_t unused = 0;
};
DirtyGrid dirty_grid(int n, int copies) {
  DirtyGrid grid;
  TriangleMesh& mesh = grid.mesh;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      mesh.positions.push_back({x * 0.01, y * 0.01, 0.002 * std::sin(0.3 * x + 0.2 * y)});
    }
  }
  auto at = [n](int x, int y) { return static_cast<VertexIndex>(y * n + x); };
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      mesh.faces.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
      mesh.faces.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
    }
  }
  grid.grid_faces = mesh.faces.size();
  for (int k = 0; k < copies; ++k) {
    // Face f again, reversed, on a copy of its first corner: welded, then a duplicate.
    const std::size_t f = (static_cast<std::size_t>(k) * 7919) % grid.grid_faces;
    const auto face = mesh.faces[f];
    mesh.positions.push_back(mesh.positions[face[0]]);
    const auto copy = static_cast<VertexIndex>(mesh.positions.size() - 1);
    mesh.faces.push_back({copy, face[2], face[1]});
    ++grid.duplicates;
    mesh.faces.push_back({face[1], face[1], face[2]});
    ++grid.degenerate;
    mesh.positions.push_back({5.0 + k, 0, 0});  // referenced by no face
    ++grid.unused;
  }
  // A third face on the first cell's diagonal, to a new apex.
  mesh.positions.push_back({0.005, 0.005, 0.5});
  mesh.faces.push_back({at(0, 0), at(1, 1), static_cast<VertexIndex>(mesh.positions.size() - 1)});
  return grid;
}

// A throw domain on a sphere's M_sub with every kind of candidate: corners, a crease band
// around the equator (walked as a front, its gaps closed) and the smooth rest, shuffled per
// class; radius factors vary over [1, 2] when `adaptive`.
struct ThrowFixture {
  TriangleMesh mesh;
  SamplingDomain domain;
  std::vector<VertexClass> classes;
  std::vector<float> radius_factor;
  std::vector<std::uint32_t> order;
  double radius_unit = 0;
  std::size_t smooth_candidates = 0;
};

ThrowFixture make_throw_fixture(std::size_t target_count, bool adaptive) {
  ThrowFixture f;
  auto mesh = make_shape("sphere", 48);
  EXPECT_TRUE(mesh.has_value());
  f.mesh = std::move(*mesh);
  const double area = surface_area(f.mesh);
  f.radius_unit = std::sqrt(area / (3.0 * static_cast<double>(target_count)));
  auto domain = build_domain(f.mesh, build_topology(f.mesh), f.radius_unit, DomainOptions{});
  EXPECT_TRUE(domain.has_value());
  f.domain = std::move(*domain);
  const std::size_t n = f.domain.vertex_count();
  const double radius = std::sqrt(area / (4 * std::acos(-1.0)));
  std::vector<std::uint32_t> by_class[3];  // corner, sharp, smooth
  for (std::uint32_t v = 0; v < n; ++v) {
    const Eigen::Vector3d& p = f.domain.positions[v] / radius;
    VertexClass c = VertexClass::kSmooth;
    if (std::abs(p.z()) < 0.02) c = VertexClass::kSharp;
    if (p.x() > 0.97 || p.y() > 0.97) c = VertexClass::kCorner;
    f.classes.push_back(c);
    f.radius_factor.push_back(adaptive ? static_cast<float>(1.5 + 0.5 * std::sin(6 * p.x())) : 1);
    by_class[c == VertexClass::kCorner ? 0 : c == VertexClass::kSharp ? 1 : 2].push_back(v);
  }
  std::mt19937_64 random(19);
  for (auto& list : by_class) {
    for (std::size_t i = list.size(); i > 1; --i) std::swap(list[i - 1], list[random() % i]);
    f.order.insert(f.order.end(), list.begin(), list.end());
  }
  f.smooth_candidates = by_class[2].size();
  return f;
}

// The dart thrower's pool: every chunk of every job runs once, on a worker below the job's
// limit, whether or not the pool's threads wake up in time; jobs follow each other at once.
TEST(Threads, WorkerPoolRunsEachChunkOnce) {
  for (const unsigned threads : {1u, 2u, 3u, 8u}) {
    detail::WorkerPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (std::size_t job = 0; job < 300; ++job) {
      const std::size_t count = (job * 37) % 1000;
      const std::size_t max_workers = 1 + job % 4;
      std::vector<int> hits(count, 0);
      std::vector<std::size_t> worker_of(count, 0);
      pool.run(
          count, 1 + job % 7,
          [&](std::size_t worker, std::size_t, std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k < end; ++k) {
              ++hits[k];
              worker_of[k] = worker;
            }
          },
          max_workers);
      for (std::size_t k = 0; k < count; ++k) {
        ASSERT_EQ(hits[k], 1) << "threads " << threads << " job " << job << " element " << k;
        ASSERT_LT(worker_of[k], std::min<std::size_t>(threads, max_workers));
      }
    }
  }
}

// The deferred searches' rules (deferred_lowering.h) rest on this: no edge of M_sub's graph,
// unfolded edges and the refinement's flipped edges included, is shorter than the straight
// line between its ends (beyond float rounding), so no graph path is either.
TEST(Threads, GraphEdgesAreNoShorterThanChords) {
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  for (const char* shape : {"sphere", "bracket", "strip_plane", "noisy_scan_box", "torus"}) {
    auto mesh = make_shape(shape, 24);
    ASSERT_TRUE(mesh.has_value()) << shape;
    meshes.emplace_back(shape, std::move(*mesh));
  }
  for (const char* relative : {"meshes/fandisk.off", "meshes/bun_zipper.ply"}) {
    const auto path = testing::shared_file(relative);
    if (!path) continue;
    auto loaded = io::read_mesh_file(*path);
    ASSERT_TRUE(loaded.has_value()) << relative;
    auto checked = check_mesh(loaded->mesh);
    ASSERT_TRUE(checked.has_value()) << relative;
    meshes.emplace_back(relative, std::move(checked->mesh));
  }
  for (const auto& [shape, mesh] : meshes) {
    for (const DomainKind kind : {DomainKind::kRefined, DomainKind::kSubdivisionLevels}) {
      DomainOptions options;
      options.kind = kind;
      const double radius = std::sqrt(surface_area(mesh) / 3000.0);
      auto domain = build_domain(mesh, build_topology(mesh), radius, options);
      ASSERT_TRUE(domain.has_value()) << shape;
      const SurfaceGraph& graph = domain->graph;
      std::size_t shorter = 0;
      for (std::uint32_t v = 0; v + 1 < graph.offsets.size(); ++v) {
        for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
          const double chord =
              (domain->positions[graph.neighbors[e]] - domain->positions[v]).norm();
          if (graph.lengths[e] < (1 - 1e-5) * chord) ++shorter;
        }
      }
      EXPECT_EQ(shorter, 0u) << shape << (kind == DomainKind::kRefined ? " refined" : " levels");
    }
  }
}

TEST(Threads, DartThrowerDeferredSearchesKeepTheSerialThrow) {
  for (const bool adaptive : {false, true}) {
    ThrowFixture f = make_throw_fixture(16000, adaptive);
    const auto throw_with = [&](unsigned threads) {
      const detail::ThrowDomain domain{f.mesh,
                                       f.domain,
                                       f.classes,
                                       f.radius_factor,
                                       f.order,
                                       /*use_corner_radius_cap=*/adaptive,
                                       static_cast<float>(f.radius_unit),
                                       threads};
      detail::DartThrower thrower(domain, /*chord_test=*/true, /*fill_gaps=*/true, 5);
      // Two passes: the second starts from the first's state (reset on every run).
      auto first = thrower.run(0.8 * f.radius_unit, {});
      auto second = thrower.run(f.radius_unit, {});
      EXPECT_TRUE(first.has_value() && second.has_value());
      return std::make_pair(std::move(*first), std::move(*second));
    };
    const auto reference = throw_with(1);
    // Cancelled in the smooth phase (past the feature candidates), then run again: the same
    // samples as an uncancelled throw.
    {
      const detail::ThrowDomain domain{f.mesh,
                                       f.domain,
                                       f.classes,
                                       f.radius_factor,
                                       f.order,
                                       adaptive,
                                       static_cast<float>(f.radius_unit),
                                       2};
      detail::DartThrower thrower(domain, true, true, 5);
      const double smooth_start =
          1.0 - static_cast<double>(f.smooth_candidates) / static_cast<double>(f.order.size());
      bool reached = false;
      detail::PassProgress cancel{[&](double fraction) {
                                    reached = reached || fraction > smooth_start;
                                    return !(fraction > smooth_start + 0.2);
                                  },
                                  {}};
      EXPECT_FALSE(thrower.run(f.radius_unit, cancel).has_value());
      EXPECT_TRUE(reached);
      auto again = thrower.run(f.radius_unit, {});
      ASSERT_TRUE(again.has_value());
      EXPECT_EQ(again->samples, reference.second.samples);
    }
    EXPECT_EQ(reference.second.deferred.searches, 0u);  // one thread: no search waits
    ASSERT_GT(reference.second.size(), 3000u);
    for (const unsigned threads : {2u, 3u, 8u}) {
      const auto result = throw_with(threads);
      const std::string what =
          std::string(adaptive ? "adaptive" : "uniform") + " threads " + std::to_string(threads);
      for (const auto* pass : {&result.first, &result.second}) {
        const detail::ThrowResult& expected =
            pass == &result.first ? reference.first : reference.second;
        EXPECT_EQ(pass->samples, expected.samples) << what;
        EXPECT_EQ(pass->capped_radii, expected.capped_radii) << what;
        ASSERT_EQ(pass->fills.size(), expected.fills.size()) << what;
        for (std::size_t k = 0; k < pass->fills.size(); ++k) {
          EXPECT_EQ(pass->fills[k].position, expected.fills[k].position) << what;
        }
        EXPECT_EQ(pass->settled_vertices, expected.settled_vertices) << what;
        // The path under test ran: the smooth samples waited, in flushes of many searches.
        const detail::DeferredStats& stats = pass->deferred;
        EXPECT_GT(stats.searches, pass->size() / 2) << what;
        EXPECT_GT(stats.parallel_searches, stats.searches * 9 / 10) << what;
        EXPECT_GE(stats.largest_flush, 32u) << what;
        EXPECT_GE(stats.searches, 8 * stats.flushes) << what;
        // Most chord tests ran ahead, on every thread; some ran again.
        EXPECT_GT(pass->chord_tests_ahead, 4 * pass->chord_tests_again) << what;
        EXPECT_GT(pass->chord_tests_again, 0u) << what;
      }
    }
  }
}

TEST(Threads, CheckMeshSameForAnyThreadCount) {
  const DirtyGrid grid = dirty_grid(150, 400);
  ASSERT_GT(grid.mesh.positions.size(), kCheckChunk);  // several chunks of vertices
  ASSERT_GT(grid.mesh.faces.size(), 2 * kCheckChunk);  // and of faces
  MeshCheckOptions options;
  options.threads = 1;
  auto reference = check_mesh(grid.mesh, options);
  ASSERT_TRUE(reference.has_value()) << reference.error().message;
  const MeshCheckReport& report = reference->report;
  EXPECT_EQ(report.duplicate_faces, grid.duplicates);
  EXPECT_EQ(report.degenerate_faces, grid.degenerate);
  EXPECT_EQ(report.welded_vertices, grid.duplicates);
  EXPECT_EQ(report.unused_vertices, grid.unused);
  EXPECT_EQ(report.non_manifold_edges, 1u);
  EXPECT_EQ(report.output_faces, grid.grid_faces + 1);
  for (const unsigned threads : {2u, 3u, 0u}) {
    options.threads = threads;
    auto result = check_mesh(grid.mesh, options);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    const std::string what = "threads " + std::to_string(threads);
    EXPECT_TRUE(same_bytes(reference->mesh.positions, result->mesh.positions)) << what;
    EXPECT_TRUE(same_bytes(reference->mesh.faces, result->mesh.faces)) << what;
    EXPECT_TRUE(same_bytes(reference->input_face, result->input_face)) << what;
    const MeshCheckReport& other = result->report;
    EXPECT_EQ(std::memcmp(&report, &other, sizeof report), 0) << what;
  }
}

// The vertex-face table check_mesh hands over (keep_vertex_faces) is build_vertex_faces of
// the cleaned mesh, for any thread count; none is handed over when duplicate faces were
// dropped (their removal renumbers the faces) or when it was not asked for.
TEST(Threads, CheckMeshKeepsTheVertexFaceTableOfTheCleanedMesh) {
  const DirtyGrid clean = dirty_grid(150, 0);  // welds nothing, one non-manifold edge
  ASSERT_GT(clean.mesh.faces.size(), 2 * kCheckChunk);
  const DirtyGrid dirty = dirty_grid(150, 400);
  for (const unsigned threads : {1u, 2u, 3u, 0u}) {
    const std::string what = "threads " + std::to_string(threads);
    MeshCheckOptions options;
    options.threads = threads;
    options.keep_vertex_faces = true;
    auto checked = check_mesh(clean.mesh, options);
    ASSERT_TRUE(checked.has_value()) << checked.error().message;
    const VertexFaceTable expected = build_vertex_faces(checked->mesh);
    ASSERT_FALSE(checked->vertex_faces.offsets.empty()) << what;
    EXPECT_TRUE(same_bytes(expected.offsets, checked->vertex_faces.offsets)) << what;
    EXPECT_TRUE(same_bytes(expected.faces, checked->vertex_faces.faces)) << what;
    // The topology built on it is the one built from scratch.
    const MeshTopology given =
        build_topology(checked->mesh, threads == 0 ? 2 : threads, checked->vertex_faces);
    const MeshTopology built = build_topology(checked->mesh, 1);
    EXPECT_TRUE(same_bytes(built.vertex_faces.faces, given.vertex_faces.faces)) << what;
    EXPECT_TRUE(same_bytes(built.edges, given.edges)) << what;
    EXPECT_TRUE(same_bytes(built.face_edge, given.face_edge)) << what;

    auto with_duplicates = check_mesh(dirty.mesh, options);
    ASSERT_TRUE(with_duplicates.has_value()) << with_duplicates.error().message;
    ASSERT_GT(with_duplicates->report.duplicate_faces, 0u);
    EXPECT_TRUE(with_duplicates->vertex_faces.offsets.empty()) << what;
    EXPECT_TRUE(with_duplicates->vertex_faces.faces.empty()) << what;

    options.keep_vertex_faces = false;
    auto not_asked = check_mesh(clean.mesh, options);
    ASSERT_TRUE(not_asked.has_value()) << not_asked.error().message;
    EXPECT_TRUE(not_asked->vertex_faces.offsets.empty()) << what;
    EXPECT_TRUE(same_bytes(checked->mesh.faces, not_asked->mesh.faces)) << what;
  }
}

TEST(Threads, CheckMeshNamesTheFirstBadElementForAnyThreadCount) {
  DirtyGrid grid = dirty_grid(150, 0);
  TriangleMesh& mesh = grid.mesh;
  ASSERT_GT(mesh.positions.size(), 19000u);
  // Two bad coordinates in later chunks, the second one's chunk smaller in index.
  mesh.positions[21000].y() = std::numeric_limits<double>::infinity();
  mesh.positions[19000].z() = std::numeric_limits<double>::quiet_NaN();
  // Two dangling indices in later chunks of faces.
  TriangleMesh dangling = dirty_grid(150, 0).mesh;
  dangling.faces[40001][2] = 999999;
  dangling.faces[35002][1] = 888888;
  for (const unsigned threads : {1u, 2u, 3u}) {
    MeshCheckOptions options;
    options.threads = threads;
    auto checked = check_mesh(mesh, options);
    ASSERT_FALSE(checked.has_value());
    EXPECT_EQ(checked.error().code, ErrorCode::kBadInput);
    EXPECT_NE(checked.error().message.find("vertex 19000 coordinate z"), std::string::npos)
        << checked.error().message;
    auto bad_index = check_mesh(dangling, options);
    ASSERT_FALSE(bad_index.has_value());
    EXPECT_NE(bad_index.error().message.find("face 35002 index 888888"), std::string::npos)
        << bad_index.error().message;
  }
  MeshCheckOptions too_many;
  too_many.threads = 1025;
  auto refused = check_mesh(dirty_grid(4, 0).mesh, too_many);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(refused.error().message.find("threads 1025"), std::string::npos);
}

TEST(Threads, TopologySameForAnyThreadCount) {
  auto checked = check_mesh(dirty_grid(150, 400).mesh);
  ASSERT_TRUE(checked.has_value());
  const TriangleMesh& mesh = checked->mesh;
  ASSERT_GT(mesh.faces.size(), 2 * kCheckChunk);
  const MeshTopology reference = build_topology(mesh, 1);
  // The contract itself: rows in increasing face order, edges sorted and unique, each face
  // side's edge joining its corners.
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const auto row = reference.faces_of(static_cast<VertexIndex>(v));
    for (std::size_t i = 1; i < row.size(); ++i) ASSERT_LT(row[i - 1], row[i]);
  }
  for (std::size_t e = 1; e < reference.edges.size(); ++e) {
    ASSERT_LT(reference.edges[e - 1], reference.edges[e]);
  }
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto& edge = reference.edges[reference.face_edge[f * 3 + k]];
      const VertexIndex a = mesh.faces[f][k];
      const VertexIndex b = mesh.faces[f][(k + 1) % 3];
      ASSERT_EQ(edge[0], std::min(a, b));
      ASSERT_EQ(edge[1], std::max(a, b));
    }
  }
  for (const unsigned threads : {2u, 3u}) {
    const MeshTopology topology = build_topology(mesh, threads);
    const std::string what = "threads " + std::to_string(threads);
    EXPECT_TRUE(same_bytes(reference.vertex_faces.offsets, topology.vertex_faces.offsets)) << what;
    EXPECT_TRUE(same_bytes(reference.vertex_faces.faces, topology.vertex_faces.faces)) << what;
    EXPECT_TRUE(same_bytes(reference.edges, topology.edges)) << what;
    EXPECT_TRUE(same_bytes(reference.face_edge, topology.face_edge)) << what;
  }
}

TEST(Threads, RangeIsChecked) {
  SampleOptions options;
  options.threads = 1025;
  auto valid = validate(options);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(valid.error().message.find("threads"), std::string::npos);
  options.threads = 1024;
  EXPECT_TRUE(validate(options).has_value());
  options.threads = 0;
  EXPECT_TRUE(validate(options).has_value());
}

}  // namespace
}  // namespace bluedart::core
