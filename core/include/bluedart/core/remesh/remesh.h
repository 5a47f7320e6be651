#pragma once
/// \file The remesh stage (beyond the paper, its "future work"): the samples of sample() become
/// the vertices of a triangle mesh whose connectivity is the restricted (geodesic) Delaunay
/// triangulation of the samples on the surface: the dual of the samples' geodesic Voronoi
/// labelling of a fine tessellation, cut along creases and boundaries so that cells do not
/// cross them, repaired where a cell is not a disk, then improved by edge flips and an
/// optional smoothing that keeps vertices on the surface and crease vertices on creases.
/// Algorithm and its guarantees: docs/remeshing.md.

#include <array>
#include <cstddef>
#include <cstdint>

#include "bluedart/core/error.h"
#include "bluedart/core/mesh/attributed_mesh.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/sampler.h"

namespace bluedart::core {

/// Options of remesh(). Every field has a working default.
struct RemeshOptions {
  /// The sampling that makes the vertices: target_count is the vertex count N asked for,
  /// within count_tolerance (exact_count: exactly N). Repairs may add vertices on top of the
  /// samples; when that takes the count above the tolerance, the samples are drawn again with
  /// a lowered target (at most 6 rounds in all, the closest kept), and where a round falls
  /// short, samples are added in the set's largest gaps up to N. An input whose repairs need
  /// more vertices than N at any target (many pieces too small for a disk) keeps the round
  /// closest to N. Also use_adaptive_radius, use_features, seed, threads,
  /// progress (its fractions cover the whole remesh call; Stage::kDone is reported last).
  SampleOptions sampling;
  /// Delaunay edge flips (3-D angles opposite each edge), never across a crease, corner or
  /// boundary edge and never one that folds the surface. Sweeps until none flips or this many
  /// have run; 0: none. Range [0, 100].
  int flip_sweeps = 20;
  /// Tangential smoothing iterations (each vertex towards the area-weighted centroid of its
  /// ring, projected back onto the input; crease vertices move along their crease only,
  /// corners and boundary corners stay). 0: none. Range [0, 50].
  int smoothing_iterations = 0;
  /// Rounds of the last improvement: where a triangle keeps an angle below 30 degrees and has
  /// no vertex at an input corner whose own angle is below 30, its vertices are moved over the
  /// input (crease vertices along their crease, corners never) and its edges flipped, each
  /// only when that raises the smallest angle around it. 0: none. Range [0, 100].
  int angle_repair_rounds = 10;
  /// Eq. 4's C on sharp features for the remesh's samples (with adaptive radii): replaces
  /// sampling.sharp_curvature_c. The sampler's -8 makes crease radii about two thirds of the
  /// flat parts' beside them, and the triangles across that step keep angles of 25-29 degrees
  /// that no move or flip removes; nearer 0, crease samples space like their neighbours
  /// (0: as flat parts; measured trade-off: docs/remeshing.md). Range [-100, 0].
  double crease_curvature_c = -3.0;
  /// Measure the symmetric Hausdorff distance to the input for the report (dense sampling of
  /// both surfaces, closest points); false skips it (the report's fields stay 0).
  bool measure_hausdorff = true;
};

/// What remesh() did and what the result is like.
struct RemeshReport {
  SampleReport sampling;         ///< the sample() run that made the vertices
  std::size_t vertex_count = 0;  ///< of the output
  std::size_t face_count = 0;    ///< of the output
  /// Interior angles of the output's triangles in 10-degree bins: [0,10), [10,20), ..., [170,180].
  std::array<std::size_t, 18> angle_histogram{};
  double min_angle_degrees = 0;
  double max_angle_degrees = 0;
  /// Angles below 30 degrees, and those of them at a vertex that is an input corner whose own
  /// angle there (between its crease or boundary edges) is below 30 degrees.
  std::size_t angles_below_30 = 0;
  std::size_t angles_below_30_at_sharp_corners = 0;
  /// Angles below 30 degrees in triangles with no vertex at such a corner (the target:
  /// none).
  std::size_t angles_below_30_away_from_sharp_corners = 0;
  /// Symmetric Hausdorff distance to the input (mesh units) and over the input's
  /// bounding-box diagonal; 0 when not measured.
  double hausdorff = 0;
  double hausdorff_over_diagonal = 0;
  /// Repairs, each counted: samples added where a cell was not a disk or a crease or boundary
  /// was left without samples (docs/remeshing.md), triangles dropped (duplicates, overlaps,
  /// non-manifold fans), holes of the dual filled by retriangulation.
  std::size_t added_vertices = 0;
  std::size_t dropped_triangles = 0;
  std::size_t filled_holes = 0;
  /// Smooth samples moved onto a crease or boundary they lay next to (docs/remeshing.md).
  std::size_t snapped_vertices = 0;
  /// Vertices no dual triangle kept (a cell too small for the labelling, or its triangles
  /// dropped), inserted into the nearest triangle or edge.
  std::size_t inserted_vertices = 0;
  /// Joins made where the repairs had split one input component into several pieces (two
  /// triangles across their nearest boundary edges, or a tube between their nearest
  /// triangles), so that each input component stays one output component.
  std::size_t joined_pieces = 0;
  /// Input components whose samples gave no dual triangle and that got a tetrahedron of four
  /// of them (a triangle of three where the component is open) of their own.
  std::size_t closed_bare_parts = 0;
  /// Samples added in the largest gaps of the set (the cells' farthest points) when the
  /// samples and the repairs' vertices fell short of N by more than the tolerance (with
  /// exact_count: by any).
  std::size_t count_fill_vertices = 0;
  /// Remesh rounds run: 1, or more when the repairs took the count above its tolerance
  /// (sampling.requested_count is then the lowered target of the kept round).
  int count_rounds = 1;
  /// The fewest vertices that keep every input component (4 per closed one, 3 per open one);
  /// remesh() refuses a target_count below it.
  std::size_t vertex_floor = 0;
  std::size_t flips = 0;                   ///< Delaunay flips applied
  std::size_t smoothing_moves = 0;         ///< vertex moves made by the smoothing, all iterations
  std::size_t angle_repair_moves = 0;      ///< vertex moves made by the angle repair
  std::size_t angle_repair_flips = 0;      ///< edge flips made by the angle repair
  std::size_t angle_repair_collapses = 0;  ///< edge collapses of the angle repair (each paired)
  std::size_t angle_repair_splits = 0;     ///< edge splits of the angle repair (one per collapse)
  /// Topology of the input (after check_mesh) and of the output: every edge in at most two
  /// triangles with consistent orientation, and each vertex's faces one fan.
  bool output_manifold = false;
  int input_components = 0;
  int output_components = 0;
  long long input_euler = 0;  ///< V - E + F
  long long output_euler = 0;
  std::size_t input_boundary_loops = 0;
  std::size_t output_boundary_loops = 0;
  std::size_t feature_edges = 0;  ///< output edges on creases, corners or boundaries
  double sample_ms = 0;           ///< sample() inside remesh
  double connect_ms = 0;          ///< labelling, dual, repairs
  double improve_ms = 0;          ///< flips and smoothing
  double measure_ms = 0;          ///< the Hausdorff measurement
  double total_ms = 0;
};

/// The mesh and the report.
struct RemeshResult {
  /// Vertices with the samples' fields (normal, class, radius, source face and barycentrics
  /// on the input's faces, in the input's numbering, as sample() gives them; moved vertices
  /// get their new location). transfer_attributes() then adds UVs, colours and materials as
  /// for point sets.
  AttributedMesh mesh;
  RemeshReport report;
};

/// Remeshes `mesh` (checked first, as sample() does) with about options.sampling.target_count
/// vertices. Same seed, same bytes, whatever the thread count. Errors: as sample()
/// (kInvalidArgument naming the option, kBadInput, kLimitExceeded, kCancelled), and
/// kInvalidArgument naming target_count when it is below RemeshReport::vertex_floor.
Result<RemeshResult> remesh(const TriangleMesh& mesh, const RemeshOptions& options);

/// Checks the options alone; remesh() calls it first. Errors: kInvalidArgument naming the
/// field ("flip_sweeps", "smoothing_iterations", "angle_repair_rounds", "crease_curvature_c", or
/// a sampling field).
Result<void> validate(const RemeshOptions& options);

}  // namespace bluedart::core
