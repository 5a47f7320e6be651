#pragma once
/// \file The options of a sampling job as they travel on the wire: query parameters of
/// `POST /v1/jobs` and the `options` object of a job status. A job's result is a point set
/// (`output=points`) or a triangle mesh whose vertices are the samples (`output=mesh`, the
/// remesh stage). Parsing is strict: out-of-range
/// values, wrong types, unknown and repeated parameters are rejected with a message naming the
/// parameter (error code `invalid_argument`, HTTP 400).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::proto {

/// What a job returns: the samples as a point set, or a triangle mesh whose vertices are the
/// samples (core::remesh).
enum class OutputKind {
  kPoints,  ///< "points", the default
  kMesh,    ///< "mesh"
};

/// Wire name: "points", "mesh".
std::string_view to_string(OutputKind kind);
/// Parses a wire name; nullopt for anything else.
std::optional<OutputKind> output_kind_from_string(std::string_view text);

/// Encodings of a job's result. Point sets: glb, ply, drc, xyz. Meshes: glb, ply, obj, off.
enum class OutputFormat {
  kGlb,    ///< glTF-Binary: one POINTS or TRIANGLES primitive ("glb", the default)
  kPly,    ///< binary little-endian PLY ("ply")
  kDraco,  ///< raw Draco point cloud ("drc", points only)
  kXyz,    ///< text `x y z nx ny nz` per line ("xyz", points only)
  kObj,    ///< Wavefront OBJ text ("obj", meshes only)
  kOff,    ///< OFF text ("off", meshes only)
};
/// The name the point-set formats had before meshes; the same type.
using PointFormat = OutputFormat;

/// Wire name: "glb", "ply", "drc", "xyz", "obj", "off".
std::string_view to_string(OutputFormat format);
/// Parses any wire name of OutputFormat; nullopt for anything else.
std::optional<OutputFormat> output_format_from_string(std::string_view text);
/// Parses the name of a point-set format (glb, ply, drc, xyz); nullopt for anything else,
/// mesh-only names included.
std::optional<OutputFormat> point_format_from_string(std::string_view text);
/// True when `kind` can be encoded as `format` (points: glb ply drc xyz; meshes: glb ply obj
/// off).
bool can_encode(OutputKind kind, OutputFormat format);
/// Media type of the encoded bytes ("model/gltf-binary", "application/x-ply",
/// "application/x-draco", "text/plain", "model/obj", "application/x-off").
std::string_view media_type(OutputFormat format);

/// Hard wire ranges (a server may set lower limits, answered with 422 and the limit).
inline constexpr std::uint64_t kMaxSamples = 10'000'000;  ///< upper bound of `samples`
inline constexpr int kMaxRuns = 64;                       ///< upper bound of `runs`
inline constexpr int kMaxRelaxSweeps = 20;                ///< upper bound of `relax`
inline constexpr int kMaxFlipSweeps = 100;                ///< upper bound of `flip_sweeps`
inline constexpr int kMaxSmoothingIterations = 50;        ///< of `smoothing_iterations`

/// Items of an `attributes` list, in canonical order: source face and barycentrics, TEXCOORD_0,
/// base colour, material index (core attributes/attribute_transfer.h, AttributeSelection).
inline constexpr std::string_view kAttributeItems[] = {"face", "uv", "color", "material"};

/// Reads an `attributes` list (the grammar of the CLI's `--attributes`): "auto", "none", "all",
/// or a comma-separated subset of kAttributeItems, each at most once. Returns the canonical
/// text: "auto", "none", or the items in kAttributeItems order ("all" is all four). Errors
/// (invalid_argument) say what is wrong and name the bad item, without a parameter prefix
/// (the callers add "parameter 'attributes': " or the JSON field path).
Result<std::string> canonical_attribute_list(std::string_view list);
/// The items of a canonical list other than "auto" ("none" has none), for reports.
std::vector<std::string> attribute_items(std::string_view canonical);

/// Options of one sampling job. Every field has a working default.
struct SampleOptions {
  std::uint64_t samples = 1000;  ///< wanted number of points N. Range [1, kMaxSamples].
  std::uint64_t seed = 1;        ///< same seed, same output. Any 64-bit value.
  bool features = true;          ///< preserve sharp features (classification on)
  bool adaptive = true;          ///< curvature-adaptive radius (paper eq. 4); false: uniform
  bool exact = false;            ///< return exactly `samples` points
  bool unfolded = true;          ///< geodesics with unfolded edges (core unfolded_edges)
  bool fill = true;              ///< fill the gaps between M_sub's vertices (core fill_gaps)
  int relax = 0;                 ///< relaxation sweeps (core relax_sweeps). [0, kMaxRelaxSweeps]
  bool spectrum = false;         ///< also run the spectral analysis (GET .../spectrum)
  int runs = 8;                  ///< spectrum runs averaged (paper: 8). Range [1, kMaxRuns].
  /// Default encoding of the result (GET .../points, or GET .../mesh with output=mesh).
  OutputFormat format = OutputFormat::kGlb;
  /// Per-sample attributes written beyond position, normal, class and radius, as the
  /// canonical text of canonical_attribute_list: "auto" (what the input has), "none", or
  /// items of face, uv, color, material in that order.
  std::string attributes = "auto";
  /// The result: the samples, or the remesh of the input with the samples as its vertices
  /// (`samples` is then the vertex count asked for).
  OutputKind output = OutputKind::kPoints;
  /// With output=mesh: Delaunay flip sweeps (core RemeshOptions::flip_sweeps). [0,
  /// kMaxFlipSweeps]
  int flip_sweeps = 20;
  /// With output=mesh: tangential smoothing iterations (core RemeshOptions::
  /// smoothing_iterations). [0, kMaxSmoothingIterations]
  int smoothing_iterations = 0;

  friend bool operator==(const SampleOptions&, const SampleOptions&) = default;
};

/// Query parameters as an HTTP library delivers them (a key may repeat).
using QueryParams = std::multimap<std::string, std::string>;

/// Names of the accepted query parameters, in documentation order.
const std::vector<std::string_view>& sample_option_names();

/// Parses `POST /v1/jobs` query parameters. Booleans are `true|false|1|0`; integers decimal.
/// Errors (invalid_argument) name the parameter and the bad value; unknown and repeated
/// parameters are errors too.
Result<SampleOptions> parse_sample_options(const QueryParams& query);
/// The options as query parameters (every field, in documentation order, but `attributes`,
/// `output`, `flip_sweeps` and `smoothing_iterations` when they have their defaults: servers
/// older than them refuse the parameters), for clients.
std::vector<std::pair<std::string, std::string>> to_query(const SampleOptions& options);
/// The same, percent-encoded into one "a=1&b=2" string.
std::string to_query_string(const SampleOptions& options);

/// JSON object with every field; `format` as its wire name.
nlohmann::json to_json(const SampleOptions& options);
/// Reads the JSON object; absent fields keep their defaults; wrong types, ranges and unknown
/// fields are errors naming the field (prefixed by `path`, e.g. "options.samples").
Result<SampleOptions> sample_options_from_json(const nlohmann::json& json,
                                               std::string_view path = "");

/// Range checks of every field (what both parsers apply).
Result<void> validate(const SampleOptions& options);

/// Whether `format` suits `output` (can_encode). Errors: kUnsupported naming the parameter
/// 'format' and both values ("'xyz' is a point-set format; output=mesh is written as glb,
/// ply, obj or off"); the server answers it with 422.
Result<void> check_output_format(const SampleOptions& options);

}  // namespace bluedart::proto
