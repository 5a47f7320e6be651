#pragma once
/// \file A sampling job as the API reports it: its state, stage and progress, timings, the
/// summary of a finished result, or its error (`GET /v1/jobs/{id}`, also the body of the
/// `202 Accepted` answer to `POST /v1/jobs` and of `DELETE /v1/jobs/{id}`).

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "bluedart/proto/error.h"
#include "bluedart/proto/options.h"

namespace bluedart::proto {

/// Life cycle: queued -> running -> succeeded | failed | cancelled (queued -> cancelled too).
enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

/// Wire name: "queued", "running", "succeeded", "failed", "cancelled".
std::string_view to_string(JobState state);
/// Parses a wire name; nullopt for anything else.
std::optional<JobState> job_state_from_string(std::string_view text);
/// True for succeeded, failed and cancelled (the state will not change again).
bool is_terminal(JobState state);

/// Wall times of a job, milliseconds. Zero while the phase has not happened.
struct JobTimings {
  double queued_ms = 0;      ///< from acceptance to the start of the run (so far, while queued)
  double running_ms = 0;     ///< from the start of the run to its end (so far, while running)
  double decode_ms = 0;      ///< reading the mesh bytes (done before the job is queued)
  double sample_ms = 0;      ///< sample() (check, subdivide, classify, graph, throw), or
                             ///< the whole remesh() call with output=mesh
  double attributes_ms = 0;  ///< the attribute stage (UVs, colours, materials)
  double spectrum_ms = 0;    ///< spectral analysis, 0 when not asked
  double encode_ms = 0;      ///< encoding the point set

  friend bool operator==(const JobTimings&, const JobTimings&) = default;
};

/// Topology of one surface: connected components, Euler characteristic V - E + F, boundary
/// loops.
struct MeshTopology {
  std::int64_t components = 0;
  std::int64_t euler = 0;
  std::uint64_t boundary_loops = 0;

  friend bool operator==(const MeshTopology&, const MeshTopology&) = default;
};

/// The mesh of an output=mesh job and its remesh report (core RemeshReport, as figures).
struct MeshSummary {
  std::uint64_t vertices = 0;  ///< of the output mesh
  std::uint64_t faces = 0;     ///< triangles of the output mesh
  /// Interior angles in 10-degree bins: [0,10), [10,20), ..., [170,180].
  std::array<std::uint64_t, 18> angle_histogram{};
  double min_angle_degrees = 0;
  double max_angle_degrees = 0;
  std::uint64_t angles_below_30 = 0;
  /// Of those, angles at an input corner whose own angle is below 30 degrees.
  std::uint64_t angles_below_30_at_sharp_corners = 0;
  /// Angles below 30 degrees in triangles with no vertex at such a corner.
  std::uint64_t angles_below_30_away_from_sharp_corners = 0;
  double hausdorff = 0;                      ///< symmetric, mesh units
  double hausdorff_over_diagonal = 0;        ///< over the input's bounding-box diagonal
  std::uint64_t added_vertices = 0;          ///< repairs: vertices added where a cell was no disk
  std::uint64_t dropped_triangles = 0;       ///< repairs: duplicates, overlaps, non-manifold fans
  std::uint64_t filled_holes = 0;            ///< repairs: holes of the dual retriangulated
  std::uint64_t snapped_vertices = 0;        ///< repairs: samples moved onto a crease or boundary
  std::uint64_t inserted_vertices = 0;       ///< repairs: vertices no dual triangle kept, inserted
  std::uint64_t joined_pieces = 0;           ///< repairs: split pieces of one input part joined
  std::uint64_t closed_bare_parts = 0;       ///< repairs: parts given a tetrahedron or triangle
  std::uint64_t flips = 0;                   ///< Delaunay flips applied
  std::uint64_t smoothing_moves = 0;         ///< vertex moves of the smoothing, all iterations
  std::uint64_t angle_repair_moves = 0;      ///< vertex moves of the angle repair
  std::uint64_t angle_repair_flips = 0;      ///< edge flips of the angle repair
  std::uint64_t angle_repair_collapses = 0;  ///< edge collapses of the angle repair (paired)
  std::uint64_t angle_repair_splits = 0;     ///< edge splits of the angle repair (one per collapse)
  /// Remesh rounds run: 1, or more when the repairs took the count out of its tolerance.
  std::uint64_t count_rounds = 1;
  std::uint64_t feature_edges = 0;  ///< edges on creases, corners or boundaries
  bool manifold = false;            ///< the output is a two-manifold
  MeshTopology input_topology;
  MeshTopology output_topology;
  double connect_ms = 0;    ///< labelling, dual, repairs (inside timings.sample_ms)
  double improve_ms = 0;    ///< flips and smoothing (inside timings.sample_ms)
  double measure_ms = 0;    ///< the Hausdorff measurement (inside timings.sample_ms)
  std::string format;       ///< default encoding of GET .../mesh
  std::uint64_t bytes = 0;  ///< size of that encoding

  friend bool operator==(const MeshSummary&, const MeshSummary&) = default;
};

/// What a succeeded job produced (counts, radius, quality figures).
struct ResultSummary {
  std::uint64_t count = 0;                   ///< points produced
  std::uint64_t requested = 0;               ///< N asked
  std::array<std::uint64_t, 3> per_class{};  ///< points per class: smooth, sharp, corner
  std::uint64_t input_vertices = 0;          ///< of the decoded mesh
  std::uint64_t input_faces = 0;             ///< of the decoded mesh
  std::string input_format;                  ///< sniffed format ("glb", "obj", ...)
  double surface_area = 0;                   ///< |M| in mesh units squared
  double min_radius = 0;                     ///< R_min of eq. 3, mesh units
  double radius_scale = 1;                   ///< factor count control applied to the radius
  int passes = 0;                            ///< dart-throwing passes
  int subdivision_levels = 0;                ///< midpoint subdivisions applied
  bool subdivision_budget_limited = false;   ///< the vertex budget capped the subdivision
  std::uint64_t sub_vertices = 0;            ///< vertices of M_sub
  bool truncated = false;                    ///< first N of a larger maximal set (exact mode)
  std::optional<double> rho;                 ///< relative radius d_min/d_max (with spectrum)
  bool has_spectrum = false;                 ///< GET .../spectrum is available
  std::string points_format;                 ///< default encoding of GET .../points
  std::uint64_t points_bytes = 0;            ///< size of that encoding
  /// Per-sample attributes the points carry beyond position, normal, class and radius, in
  /// kAttributeItems order (what `attributes` asked, or under "auto" what the input had).
  std::vector<std::string> attributes;
  std::uint64_t texture_lookups = 0;  ///< samples whose colour read a texture
  /// Fallbacks taken while reading the input or transferring its attributes (an image that
  /// did not decode, a primitive without UVs), each naming what it concerns.
  std::vector<std::string> warnings;
  /// What the job returned. With kMesh, `count` and `per_class` are the mesh's vertices, the
  /// points (GET .../points, encoded when asked: points_bytes 0) are those vertices, and
  /// `mesh` has the remesh report.
  OutputKind output = OutputKind::kPoints;
  std::optional<MeshSummary> mesh;  ///< with output=mesh

  friend bool operator==(const ResultSummary&, const ResultSummary&) = default;
};

/// The status document of one job.
struct JobStatus {
  std::string id;  ///< 32 lower-case hex digits
  JobState state = JobState::kQueued;
  std::string stage = "queued";  ///< queued, decode, check, refine, classify, throw, fill,
                                 ///< relax, remesh, attributes, spectrum, encode, done
  double progress = 0;           ///< 0..1, never decreasing
  SampleOptions options;         ///< as accepted
  JobTimings timings;
  std::optional<ResultSummary> result;  ///< when succeeded
  std::optional<Error> error;           ///< when failed or cancelled

  friend bool operator==(const JobStatus&, const JobStatus&) = default;
};

/// JSON of a status; absent optionals are written as null.
nlohmann::json to_json(const JobStatus& status);
/// Reads a status document strictly (unknown fields, wrong types and ranges are errors naming
/// the field path, e.g. "result.count").
Result<JobStatus> job_status_from_json(const nlohmann::json& json);
/// Parses a status body text.
Result<JobStatus> parse_job_status(std::string_view body);

nlohmann::json to_json(const ResultSummary& summary);
Result<ResultSummary> result_summary_from_json(const nlohmann::json& json, std::string_view path);
nlohmann::json to_json(const MeshSummary& summary);
Result<MeshSummary> mesh_summary_from_json(const nlohmann::json& json, std::string_view path);

/// One page of GET /v1/jobs: the caller's jobs, newest first, and the cursor of the next page.
struct JobList {
  std::vector<JobStatus> jobs;
  std::optional<std::string> next;  ///< opaque cursor for `?cursor=`; nullopt on the last page

  friend bool operator==(const JobList&, const JobList&) = default;
};

/// `{"jobs": [status, ...], "next": cursor or null}`.
nlohmann::json to_json(const JobList& list);
/// Parses a listing body text strictly (each status as job_status_from_json, paths "jobs[3].state").
Result<JobList> parse_job_list(std::string_view body);

/// Longest long poll of `GET /v1/jobs/{id}?wait=`.
inline constexpr std::chrono::milliseconds kMaxWait{30'000};
/// The `?wait=` syntax: a non-negative integer with a unit, `ms` or `s` ("500ms", "10s"), or
/// a bare integer of seconds ("10"); at most kMaxWait. nullopt when malformed or longer.
std::optional<std::chrono::milliseconds> parse_wait(std::string_view text);

/// True when `id` has the shape of a job id (32 lower-case hex digits).
bool is_job_id(std::string_view id);

}  // namespace bluedart::proto
