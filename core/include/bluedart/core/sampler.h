#pragma once
/// \file The feature-preserving discrete dart thrower (paper section 3): subdivision,
/// classification, radius field (eq. 3 and 4), dart throwing on M_sub, count control.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "bluedart/core/domain/refinement.h"
#include "bluedart/core/domain/subdivision.h"

namespace bluedart::core {

/// Pipeline stages, in order, as reported to the progress callback. kGraph is not reported
/// any more (the graph is built with the last subdivision level, inside kSubdivide); it stays
/// so that stage names on the wire keep their meaning.
enum class Stage { kCheck, kSubdivide, kClassify, kGraph, kThrow, kDone };
/// Lower-case stage name ("check", "subdivide", "classify", "graph", "throw", "done").
std::string_view to_string(Stage stage);

/// Progress of a running sample call.
struct Progress {
  Stage stage = Stage::kCheck;
  double fraction = 0.0;  ///< overall progress, 0..1, never decreasing
  int pass = 0;           ///< dart-throwing pass (1-based) during kThrow, else 0
};

/// Called between steps and during dart throwing. Return false to cancel: sample() then
/// returns ErrorCode::kCancelled. May be called often; keep it cheap.
using ProgressCallback = std::function<bool(const Progress&)>;

/// How M_sub, the set of candidate positions and its graph, is built.
enum class DomainKind {
  /// refine_domain: longest-edge bisection to an edge length set by R_min, then intrinsic
  /// Delaunay flips. Independent of the input's tessellation (fans, strips, slivers).
  kRefined,
  /// The paper's uniform midpoint levels (subdivide_to_graph): M_sub inherits the input's
  /// triangle shapes and sizes. Kept to compare against.
  kSubdivisionLevels,
};

/// Options of sample(). Every field has a working default.
struct SampleOptions {
  std::size_t target_count = 1000;  ///< N, wanted number of samples. Range [1, 10^7].
  std::uint64_t seed = 1;           ///< same seed, same output
  bool use_features = true;         ///< classify; false: every vertex is smooth
  bool use_adaptive_radius = true;  ///< eq. 4; false: R = R_min everywhere (uniform)
  bool exact_count = false;         ///< return exactly target_count samples
  double count_tolerance = 0.01;    ///< |n - N| <= tolerance * N (at least 1). Range [0, 0.5].
  int max_passes = 10;              ///< dart-throwing passes allowed for count control. [1, 64]
  double alpha = 0.65;              ///< eq. 3 coverage factor. Range (0, 1].
  double sharp_curvature_c = -8.0;  ///< eq. 4 C on sharp features. Range [-100, 0].
  double smooth_curvature_c = -6.0; ///< eq. 4 C on smooth regions. Range [-100, 0].
  MeshCheckOptions check;
  /// The sampling domain. kRefined uses subdivision.refined_radius_in_edges (no edge longer than
  /// R_min / it), subdivision.max_mean_face_area_fraction (no edge longer than that of an
  /// equilateral triangle of that area), max_vertices, dithered and dither_amount.
  DomainKind domain = DomainKind::kRefined;
  /// Candidates are also tested against the chord (straight-line) distance, a lower bound of
  /// the geodesic: a candidate is rejected when a kept sample that the graph finds within
  /// 1.5 (R(s) + R(c)) is closer than R(s) + R(c) in a straight line. Graph distances only
  /// overestimate geodesics; with this test no two disks overlap in the true geodesic metric
  /// either (wherever the graph is within 50% of it), at the price of slightly wider spacing
  /// across creases and on strongly curved parts.
  bool chord_test = true;
  /// Dithering of M_sub (on by default, +-10% of each split edge): on regular grids undithered
  /// Dijkstra distances take few distinct values, which aligns the pattern with the grid.
  /// Larger shifts bend the graph's paths (README, "How it works").
  SubdivisionOptions subdivision{.dithered = true, .dither_amount = 0.1};
  /// Geodesics on M_sub's graph with unfolded edges (the straight path between the opposite
  /// vertices of each interior edge's two triangles) besides its edges: distances come within
  /// a few percent of geodesics instead of up to ~40% over them along a grid's missing
  /// diagonals. About twice the graph edges (README, "Benchmark").
  bool unfolded_edges = true;
  /// Farthest-point relaxation sweeps after dart throwing (beyond the paper). Each sweep moves
  /// every sample but corners, within half its radius and along its own class (creases stay
  /// on creases), to where its nearest disk is farthest, never letting two disks overlap in
  /// the graph. Lifts the mean nearest-neighbour distance, and rho when the gap fill is off
  /// (README, "Relaxation"); costs about one throwing pass per sweep.
  /// 0: none. Range [0, 20].
  int relax_sweeps = 0;
  /// kRefined: after the candidates of each pass, fill the gaps between vertices. A maximal
  /// set over M_sub's vertices leaves gaps where no vertex is free but a point between them
  /// is; each face that could hold such a point gets a few trial points, and one whose chord
  /// to every kept sample is at least R(s) + R(p) (the chord bounds the geodesic from below)
  /// becomes a smooth sample. Denser packings at a given radius mean a larger radius at N:
  /// higher rho, smaller holes (README, "Spacing"). The relaxation leaves these samples
  /// where they are.
  bool fill_gaps = true;
  ClassificationOptions classification;
  ProgressCallback progress;        ///< optional
};

/// Wall time of each stage, milliseconds.
struct StageTimings {
  double check_ms = 0;
  double subdivide_ms = 0;
  double classify_ms = 0;
  double graph_ms = 0;      ///< 0: the graph is built with the last level (in subdivide_ms)
  double throw_ms = 0;       ///< dart throwing, count control and relaxation
  double total_ms = 0;
};

/// What sample() did, for reports and benchmarks.
struct SampleReport {
  MeshCheckReport check;
  double surface_area = 0;              ///< |M|
  DomainKind domain = DomainKind::kRefined;
  int subdivision_levels = 0;           ///< kSubdivisionLevels: levels applied
  bool subdivision_budget_limited = false;  ///< the vertex budget cut the refinement
  double domain_max_edge = 0;           ///< kRefined: longest edge after the splits (h reached)
  std::size_t domain_flips = 0;         ///< kRefined: intrinsic Delaunay flips
  std::size_t sub_vertices = 0;         ///< |V(M_sub)|
  std::size_t sub_faces = 0;            ///< |F(M_sub)|
  std::array<std::size_t, 3> sub_vertices_per_class{};  ///< M_sub vertices: smooth, sharp, corner
  std::size_t requested_count = 0;
  std::size_t output_count = 0;
  std::array<std::size_t, 3> count_per_class{};  ///< samples: smooth, sharp, corner
  std::size_t maximal_count = 0;        ///< count of the maximal set the output came from
  int passes = 0;                       ///< dart-throwing passes run
  double min_radius = 0;                ///< R_min of eq. 3 (mesh units)
  double radius_scale = 1;              ///< factor applied to the radius field by count control
  bool truncated = false;               ///< output is the first N of a larger maximal set
  std::size_t relax_moves = 0;          ///< samples moved by the relaxation sweeps
  std::size_t gap_fills = 0;            ///< output samples placed between vertices (fill_gaps)
  StageTimings timings;
};

/// The samples and the report.
struct SampleSet {
  PointSet points;
  SampleReport report;
};

/// Samples `mesh` with blue noise (paper section 3). The mesh is checked first (check_mesh).
/// Errors: kInvalidArgument (an option, named), kBadInput (the mesh, and why), kLimitExceeded
/// (the subdivision budget cannot give a usable grid), kCancelled.
Result<SampleSet> sample(const TriangleMesh& mesh, const SampleOptions& options);

/// The refinement sample() applies with DomainKind::kRefined to a checked mesh of area
/// `surface_area`: no edge longer than R_min / subdivision.refined_radius_in_edges (eq. 3's R_min
/// for target_count) nor than the edge of an equilateral triangle of the paper's mean face
/// area, within subdivision.max_vertices, dithered as subdivision says. No progress callback.
RefinementOptions refinement_for(const SampleOptions& options, double surface_area);

/// Checks the options alone; sample() calls it first.
Result<void> validate(const SampleOptions& options);

}  // namespace bluedart::core
