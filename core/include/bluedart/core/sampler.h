#pragma once
/// \file The feature-preserving discrete dart thrower (paper section 3): subdivision,
/// classification, radius field (eq. 3 and 4), dart throwing on M_sub, count control.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>

#include "bluedart/core/classification.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh.h"
#include "bluedart/core/point_set.h"
#include "bluedart/core/subdivision.h"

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
  /// M_sub is dithered by default: on regular grids (CAD tessellations, subdivided meshes)
  /// undithered Dijkstra distances take few distinct values, which aligns the pattern with the
  /// grid and makes the count a step function of the radius. By +-10% of each edge: the shifts
  /// compound over the levels and bend the graph's paths, so larger ones make graph distances
  /// overestimate geodesics unevenly (at +-25% some pairs of 2000 uniform samples on a plane
  /// sat at 0.34 d_max, against 0.52-0.58 now); smaller ones bring the grid's anisotropy back.
  SubdivisionOptions subdivision{.dithered = true, .dither_amount = 0.1};
  /// Geodesics on M_sub with unfolded edges (build_unfolded_graph) instead of the paper's
  /// plain edge graph, whose distances overestimate geodesics by up to ~40% across the missing
  /// diagonals of a regular grid. Patches come closer to geodesic discs. Measured on 2000
  /// uniform samples (bench/unfolded_edges.sh): rho 0.635 -> 0.752 on a torus, 0.517 -> 0.710
  /// on BLOCK, 0.400 -> 0.641 on BUNNY, low-frequency energy the same or lower; 1.5-2.3x the
  /// time and 1.2-1.4x the peak memory (M_sub's faces are built, and the graph has about twice
  /// the edges; at level 0 about 327 B per vertex). Off by default to keep the speed and
  /// memory figures.
  bool unfolded_edges = false;
  ClassificationOptions classification;
  ProgressCallback progress;        ///< optional
};

/// Wall time of each stage, milliseconds.
struct StageTimings {
  double check_ms = 0;
  double subdivide_ms = 0;
  double classify_ms = 0;
  double graph_ms = 0;      ///< 0: the graph is built with the last level (in subdivide_ms)
  double throw_ms = 0;
  double total_ms = 0;
};

/// What sample() did, for reports and benchmarks.
struct SampleReport {
  MeshCheckReport check;
  double surface_area = 0;              ///< |M|
  int subdivision_levels = 0;
  bool subdivision_budget_limited = false;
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

/// Checks the options alone; sample() calls it first.
Result<void> validate(const SampleOptions& options);

}  // namespace bluedart::core
