#pragma once
/// \file sample(), the library's facade (paper section 3): it checks the mesh (mesh/), builds
/// the sampling domain M_sub (domain/) while the input's features are classified (features/),
/// transfers the features and the eq. 3-4 radius field to M_sub, and throws darts with count
/// control, the gap fill and the optional relaxation (sampling/).

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>

#include "bluedart/core/domain/refinement.h"
#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/error.h"
#include "bluedart/core/features/classification.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core {

/// The stages of sample(), in the order they first report to the progress callback; each
/// reports when it runs. kRefine builds M_sub (either domain kind) while the input's features
/// are found on a second thread; kClassify transfers them to M_sub and orders the candidates;
/// each dart-throwing pass reports kThrow, then kFill while its gap fill runs; kRelax runs once
/// after the passes. remesh() (remesh/remesh.h) reports kRemesh for its steps after sampling.
/// kDone is reported once, on success.
enum class Stage { kCheck, kRefine, kClassify, kThrow, kFill, kRelax, kRemesh, kDone };
/// Lower-case stage name ("check", "refine", "classify", "throw", "fill", "relax", "remesh",
/// "done").
std::string_view to_string(Stage stage);

/// Progress of a running sample call.
struct Progress {
  Stage stage = Stage::kCheck;
  double fraction = 0.0;  ///< overall progress, 0..1, never decreasing
  int pass = 0;           ///< dart-throwing pass (1-based) during kThrow and kFill, else 0
};

/// Called between steps and during dart throwing. Return false to cancel: sample() then
/// returns ErrorCode::kCancelled. May be called often; keep it cheap.
using ProgressCallback = std::function<bool(const Progress&)>;

/// Options of sample(). Every field has a working default.
struct SampleOptions {
  std::size_t target_count = 1000;   ///< N, wanted number of samples. Range [1, 10^7].
  std::uint64_t seed = 1;            ///< same seed, same output
  bool use_features = true;          ///< classify; false: every vertex is smooth
  bool use_adaptive_radius = true;   ///< eq. 4; false: R = R_min everywhere (uniform)
  bool exact_count = false;          ///< return exactly target_count samples
  double count_tolerance = 0.01;     ///< |n - N| <= tolerance * N (at least 1). Range [0, 0.5].
  int max_passes = 10;               ///< dart-throwing passes allowed for count control. [1, 64]
  double alpha = 0.65;               ///< eq. 3 coverage factor. Range (0, 1].
  double sharp_curvature_c = -8.0;   ///< eq. 4 C on sharp features. Range [-100, 0].
  double smooth_curvature_c = -6.0;  ///< eq. 4 C on smooth regions. Range [-100, 0].
  MeshCheckOptions check;
  /// The sampling domain M_sub: its kind, grid size, budget, dithering and unfolded edges
  /// (domain/sampling_domain.h). Its seed is combined (xor) with `seed`.
  DomainOptions domain;
  /// Candidates are also tested against the chord (straight-line) distance, a lower bound of
  /// the geodesic: a candidate is rejected when a kept sample that the graph finds within
  /// 1.5 (R(s) + R(c)) is closer than R(s) + R(c) in a straight line. Graph distances only
  /// overestimate geodesics; with this test no two disks overlap in the true geodesic metric
  /// either (wherever the graph is within 50% of it), at the price of slightly wider spacing
  /// across creases and on strongly curved parts.
  bool chord_test = true;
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
  /// Worker threads of the parallel stages (the input check and topology, the features beside
  /// the domain, the refinement's per-edge tests, face areas and graph; docs/performance.md).
  /// 0: every core the system reports. The output is the same bytes for any
  /// value. Range [0, 1024].
  unsigned threads = 0;
  /// Memory budget of the call, bytes: a job whose estimated peak (memory_estimate.h, on the
  /// mesh as passed) is above it is refused with kLimitExceeded before the check or any other
  /// work. 0: no budget (domain.max_vertices still bounds M_sub).
  std::size_t max_memory_bytes = 0;
  ProgressCallback progress;  ///< optional
};

/// Wall time of each stage, milliseconds (one field per Stage; kThrow and kFill summed over
/// the passes).
struct StageTimings {
  double check_ms = 0;
  double refine_ms = 0;    ///< M_sub, both kinds (the features are found meanwhile)
  double classify_ms = 0;  ///< waiting for the features, their transfer and the throw order
  double throw_ms = 0;     ///< dart throwing over M_sub's vertices, all passes
  double fill_ms = 0;      ///< the gap fill, all passes
  double relax_ms = 0;
  double total_ms = 0;
};

/// What sample() did, for reports and benchmarks.
struct SampleReport {
  MeshCheckReport check;
  double surface_area = 0;  ///< |M|
  DomainStats domain;       ///< how M_sub was built, its size
  /// The sampler's own figures from here on.
  std::array<std::size_t, 3> candidates_per_class{};  ///< M_sub candidates: smooth, sharp, corner
  std::size_t requested_count = 0;
  std::size_t output_count = 0;
  std::array<std::size_t, 3> count_per_class{};  ///< samples: smooth, sharp, corner
  std::size_t maximal_count = 0;                 ///< count of the maximal set the output came from
  int passes = 0;                                ///< dart-throwing passes run
  double min_radius = 0;                         ///< R_min of eq. 3 (mesh units)
  double radius_scale = 1;      ///< factor applied to the radius field by count control
  bool truncated = false;       ///< output is the first N of a larger maximal set
  std::size_t relax_moves = 0;  ///< samples moved by the relaxation sweeps
  std::size_t gap_fills = 0;    ///< output samples placed between vertices (fill_gaps)
  /// Vertices settled by dart throwing's graph searches, all passes; over domain.vertex_count,
  /// the throw's cost in full Dijkstra passes over M_sub.
  std::size_t settled_vertices = 0;
  StageTimings timings;
};

/// The samples and the report.
struct SampleSet {
  PointSet points;
  SampleReport report;
};

/// Samples `mesh` with blue noise (paper section 3). The mesh is checked first (check_mesh).
/// Same seed, same bytes. Errors: kInvalidArgument (an option, named), kBadInput (the mesh,
/// and why), kLimitExceeded (the vertex budget cannot give enough candidates, the estimated
/// peak memory is above max_memory_bytes, or count control found no pass with N samples),
/// kCancelled.
Result<SampleSet> sample(const TriangleMesh& mesh, const SampleOptions& options);

/// The refinement sample() applies with DomainKind::kRefined to a checked mesh of area
/// `surface_area` (refinement_options with eq. 3's R_min for target_count and the combined
/// seed). No progress callback.
RefinementOptions refinement_for(const SampleOptions& options, double surface_area);

/// Checks the options alone; sample() calls it first.
Result<void> validate(const SampleOptions& options);

}  // namespace bluedart::core
