#include "bluedart/proto/job.h"

#include <algorithm>
#include <charconv>

#include <nlohmann/json.hpp>

#include "json_reader.h"

namespace bluedart::proto {

std::string_view to_string(JobState state) {
  switch (state) {
    case JobState::kQueued: return "queued";
    case JobState::kRunning: return "running";
    case JobState::kSucceeded: return "succeeded";
    case JobState::kFailed: return "failed";
    case JobState::kCancelled: return "cancelled";
  }
  return "failed";
}

std::optional<JobState> job_state_from_string(std::string_view text) {
  for (const JobState state : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                               JobState::kFailed, JobState::kCancelled}) {
    if (text == to_string(state)) return state;
  }
  return std::nullopt;
}

bool is_terminal(JobState state) {
  return state == JobState::kSucceeded || state == JobState::kFailed ||
         state == JobState::kCancelled;
}

bool is_job_id(std::string_view id) {
  if (id.size() != 32) return false;
  for (const char c : id) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

namespace {

// An optional array of strings; a wrong type is an error naming the field.
std::vector<std::string> read_strings(detail::ObjectReader& reader, const nlohmann::json& json,
                                      std::string_view name) {
  std::vector<std::string> values;
  if (!json.is_object()) return values;
  const auto it = json.find(name);
  if (it == json.end()) return values;
  reader.mark_seen(name);
  if (!it->is_array()) {
    reader.fail(name, "expected an array of strings, got " + detail::describe(*it));
    return values;
  }
  for (const nlohmann::json& value : *it) {
    if (!value.is_string()) {
      reader.fail(name, "expected an array of strings, got an item " + detail::describe(value));
      return {};
    }
    values.push_back(value.get<std::string>());
  }
  return values;
}

nlohmann::json to_json(const MeshTopology& topology) {
  return {{"components", topology.components},
          {"euler", topology.euler},
          {"boundary_loops", topology.boundary_loops}};
}

Result<MeshTopology> mesh_topology_from_json(const nlohmann::json& json, std::string path) {
  detail::ObjectReader reader(json, std::move(path));
  MeshTopology topology;
  topology.components = reader.get_int("components", true, 0, INT64_MAX).value_or(0);
  topology.euler = reader.get_int("euler", true, INT64_MIN, INT64_MAX).value_or(0);
  topology.boundary_loops = reader.get_uint("boundary_loops", true).value_or(0);
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  return topology;
}

}  // namespace

nlohmann::json to_json(const MeshSummary& summary) {
  return nlohmann::json{
      {"vertices", summary.vertices},
      {"faces", summary.faces},
      {"angle_histogram", summary.angle_histogram},
      {"min_angle_degrees", summary.min_angle_degrees},
      {"max_angle_degrees", summary.max_angle_degrees},
      {"angles_below_30", summary.angles_below_30},
      {"angles_below_30_at_sharp_corners", summary.angles_below_30_at_sharp_corners},
      {"angles_below_30_away_from_sharp_corners", summary.angles_below_30_away_from_sharp_corners},
      {"hausdorff", summary.hausdorff},
      {"hausdorff_over_diagonal", summary.hausdorff_over_diagonal},
      {"repairs",
       {{"added_vertices", summary.added_vertices},
        {"dropped_triangles", summary.dropped_triangles},
        {"filled_holes", summary.filled_holes},
        {"snapped_vertices", summary.snapped_vertices},
        {"inserted_vertices", summary.inserted_vertices},
        {"joined_pieces", summary.joined_pieces},
        {"closed_bare_parts", summary.closed_bare_parts}}},
      {"flips", summary.flips},
      {"smoothing_moves", summary.smoothing_moves},
      {"angle_repair_moves", summary.angle_repair_moves},
      {"angle_repair_flips", summary.angle_repair_flips},
      {"angle_repair_collapses", summary.angle_repair_collapses},
      {"angle_repair_splits", summary.angle_repair_splits},
      {"count_rounds", summary.count_rounds},
      {"feature_edges", summary.feature_edges},
      {"manifold", summary.manifold},
      {"topology",
       {{"input", to_json(summary.input_topology)}, {"output", to_json(summary.output_topology)}}},
      {"connect_ms", summary.connect_ms},
      {"improve_ms", summary.improve_ms},
      {"measure_ms", summary.measure_ms},
      {"format", summary.format},
      {"bytes", summary.bytes},
  };
}

Result<MeshSummary> mesh_summary_from_json(const nlohmann::json& json, std::string_view path) {
  detail::ObjectReader reader(json, std::string(path));
  MeshSummary summary;
  summary.vertices = reader.get_uint("vertices", true).value_or(0);
  summary.faces = reader.get_uint("faces", true).value_or(0);
  if (json.is_object() && json.contains("angle_histogram")) {
    reader.mark_seen("angle_histogram");
    const nlohmann::json& bins = json["angle_histogram"];
    if (!bins.is_array() || bins.size() != summary.angle_histogram.size()) {
      reader.fail("angle_histogram",
                  "expected an array of 18 counts, got " + detail::describe(bins));
    } else {
      for (std::size_t i = 0; i < bins.size(); ++i) {
        if (!bins[i].is_number_unsigned()) {
          reader.fail("angle_histogram",
                      "expected non-negative integers, got " + detail::describe(bins[i]));
          break;
        }
        summary.angle_histogram[i] = bins[i].get<std::uint64_t>();
      }
    }
  } else {
    reader.fail("angle_histogram", "missing");
  }
  summary.min_angle_degrees = reader.get_number("min_angle_degrees", true, 0, 180).value_or(0);
  summary.max_angle_degrees = reader.get_number("max_angle_degrees", true, 0, 180).value_or(0);
  summary.angles_below_30 = reader.get_uint("angles_below_30", true).value_or(0);
  summary.angles_below_30_at_sharp_corners =
      reader.get_uint("angles_below_30_at_sharp_corners", true).value_or(0);
  // Optional: summaries stored by a node of an earlier version lack the fields added since.
  summary.angles_below_30_away_from_sharp_corners =
      reader.get_uint("angles_below_30_away_from_sharp_corners", false).value_or(0);
  summary.hausdorff = reader.get_number("hausdorff", true, 0).value_or(0);
  summary.hausdorff_over_diagonal =
      reader.get_number("hausdorff_over_diagonal", true, 0).value_or(0);
  if (const nlohmann::json* repairs = reader.get_object("repairs", true)) {
    detail::ObjectReader counts(*repairs, reader.field("repairs"));
    summary.added_vertices = counts.get_uint("added_vertices", true).value_or(0);
    summary.dropped_triangles = counts.get_uint("dropped_triangles", true).value_or(0);
    summary.filled_holes = counts.get_uint("filled_holes", true).value_or(0);
    summary.snapped_vertices = counts.get_uint("snapped_vertices", true).value_or(0);
    summary.inserted_vertices = counts.get_uint("inserted_vertices", true).value_or(0);
    summary.joined_pieces = counts.get_uint("joined_pieces", false).value_or(0);
    summary.closed_bare_parts = counts.get_uint("closed_bare_parts", false).value_or(0);
    if (auto done = counts.finish(); !done) return std::unexpected(done.error());
  }
  summary.flips = reader.get_uint("flips", true).value_or(0);
  summary.smoothing_moves = reader.get_uint("smoothing_moves", true).value_or(0);
  summary.angle_repair_moves = reader.get_uint("angle_repair_moves", false).value_or(0);
  summary.angle_repair_flips = reader.get_uint("angle_repair_flips", false).value_or(0);
  summary.angle_repair_collapses = reader.get_uint("angle_repair_collapses", false).value_or(0);
  summary.angle_repair_splits = reader.get_uint("angle_repair_splits", false).value_or(0);
  summary.count_rounds = reader.get_uint("count_rounds", false, 1).value_or(1);
  summary.feature_edges = reader.get_uint("feature_edges", true).value_or(0);
  summary.manifold = reader.get_bool("manifold", true).value_or(false);
  if (const nlohmann::json* topology = reader.get_object("topology", true)) {
    detail::ObjectReader sides(*topology, reader.field("topology"));
    const nlohmann::json* input = sides.get_object("input", true);
    const nlohmann::json* output = sides.get_object("output", true);
    if (auto done = sides.finish(); !done) return std::unexpected(done.error());
    auto read_input = mesh_topology_from_json(*input, reader.field("topology") + ".input");
    if (!read_input) return std::unexpected(read_input.error());
    auto read_output = mesh_topology_from_json(*output, reader.field("topology") + ".output");
    if (!read_output) return std::unexpected(read_output.error());
    summary.input_topology = *read_input;
    summary.output_topology = *read_output;
  }
  summary.connect_ms = reader.get_number("connect_ms", true, 0).value_or(0);
  summary.improve_ms = reader.get_number("improve_ms", true, 0).value_or(0);
  summary.measure_ms = reader.get_number("measure_ms", true, 0).value_or(0);
  summary.format = reader.get_string("format", true).value_or("");
  if (reader.ok()) {
    const auto format = output_format_from_string(summary.format);
    if (!format || !can_encode(OutputKind::kMesh, *format)) {
      reader.fail("format",
                  "expected \"glb\", \"ply\", \"obj\" or \"off\", got \"" + summary.format + "\"");
    }
  }
  summary.bytes = reader.get_uint("bytes", true).value_or(0);
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  return summary;
}

nlohmann::json to_json(const ResultSummary& summary) {
  return nlohmann::json{
      {"count", summary.count},
      {"requested", summary.requested},
      {"per_class",
       {{"smooth", summary.per_class[0]},
        {"sharp", summary.per_class[1]},
        {"corner", summary.per_class[2]}}},
      {"input_vertices", summary.input_vertices},
      {"input_faces", summary.input_faces},
      {"input_format", summary.input_format},
      {"surface_area", summary.surface_area},
      {"min_radius", summary.min_radius},
      {"radius_scale", summary.radius_scale},
      {"passes", summary.passes},
      {"subdivision_levels", summary.subdivision_levels},
      {"subdivision_budget_limited", summary.subdivision_budget_limited},
      {"sub_vertices", summary.sub_vertices},
      {"truncated", summary.truncated},
      {"rho", summary.rho ? nlohmann::json(*summary.rho) : nlohmann::json(nullptr)},
      {"has_spectrum", summary.has_spectrum},
      {"points_format", summary.points_format},
      {"points_bytes", summary.points_bytes},
      {"attributes", summary.attributes},
      {"texture_lookups", summary.texture_lookups},
      {"warnings", summary.warnings},
      {"output", std::string(to_string(summary.output))},
      {"mesh", summary.mesh ? to_json(*summary.mesh) : nlohmann::json(nullptr)},
  };
}

Result<ResultSummary> result_summary_from_json(const nlohmann::json& json, std::string_view path) {
  detail::ObjectReader reader(json, std::string(path));
  ResultSummary summary;
  summary.count = reader.get_uint("count", true).value_or(0);
  summary.requested = reader.get_uint("requested", true).value_or(0);
  if (const nlohmann::json* per_class = reader.get_object("per_class", true)) {
    detail::ObjectReader classes(*per_class, reader.field("per_class"));
    summary.per_class[0] = classes.get_uint("smooth", true).value_or(0);
    summary.per_class[1] = classes.get_uint("sharp", true).value_or(0);
    summary.per_class[2] = classes.get_uint("corner", true).value_or(0);
    if (auto done = classes.finish(); !done) return std::unexpected(done.error());
  }
  summary.input_vertices = reader.get_uint("input_vertices", true).value_or(0);
  summary.input_faces = reader.get_uint("input_faces", true).value_or(0);
  summary.input_format = reader.get_string("input_format", true).value_or("");
  summary.surface_area = reader.get_number("surface_area", true, 0).value_or(0);
  summary.min_radius = reader.get_number("min_radius", true, 0).value_or(0);
  summary.radius_scale = reader.get_number("radius_scale", true, 0).value_or(1);
  summary.passes = static_cast<int>(reader.get_int("passes", true, 0, 1'000'000).value_or(0));
  summary.subdivision_levels =
      static_cast<int>(reader.get_int("subdivision_levels", true, 0, 64).value_or(0));
  summary.subdivision_budget_limited =
      reader.get_bool("subdivision_budget_limited", true).value_or(false);
  summary.sub_vertices = reader.get_uint("sub_vertices", true).value_or(0);
  summary.truncated = reader.get_bool("truncated", true).value_or(false);
  if (json.is_object() && json.contains("rho") && json["rho"].is_null()) {
    reader.get_object("rho", false, true);  // marks the field as seen
  } else {
    summary.rho = reader.get_number("rho", false, 0);
  }
  summary.has_spectrum = reader.get_bool("has_spectrum", true).value_or(false);
  summary.points_format = reader.get_string("points_format", true).value_or("");
  if (reader.ok() && !point_format_from_string(summary.points_format)) {
    reader.fail("points_format", "expected \"glb\", \"ply\", \"drc\" or \"xyz\", got \"" +
                                     summary.points_format + "\"");
  }
  summary.points_bytes = reader.get_uint("points_bytes", true).value_or(0);
  // The attribute fields are absent from summaries stored before the attribute stage.
  summary.attributes = read_strings(reader, json, "attributes");
  for (const std::string& item : summary.attributes) {
    if (!reader.ok()) break;
    if (std::find(std::begin(kAttributeItems), std::end(kAttributeItems), item) ==
        std::end(kAttributeItems)) {
      reader.fail("attributes",
                  "expected items of face, uv, color, material, got \"" + item + "\"");
    }
  }
  summary.texture_lookups = reader.get_uint("texture_lookups", false).value_or(0);
  summary.warnings = read_strings(reader, json, "warnings");
  // Absent from summaries stored before output=mesh: points then.
  if (auto value = reader.get_string("output", false)) {
    if (const auto kind = output_kind_from_string(*value)) {
      summary.output = *kind;
    } else {
      reader.fail("output", "expected \"points\" or \"mesh\", got \"" + *value + "\"");
    }
  }
  const nlohmann::json* mesh = reader.get_object("mesh", false, true);
  if (reader.ok() && (mesh != nullptr) != (summary.output == OutputKind::kMesh)) {
    reader.fail("mesh", summary.output == OutputKind::kMesh
                            ? "required (an object) when output is \"mesh\""
                            : "must be null when output is \"points\"");
  }
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  if (mesh != nullptr) {
    auto parsed = mesh_summary_from_json(*mesh, reader.field("mesh"));
    if (!parsed) return std::unexpected(parsed.error());
    summary.mesh = std::move(*parsed);
  }
  return summary;
}

nlohmann::json to_json(const JobStatus& status) {
  const JobTimings& t = status.timings;
  return nlohmann::json{
      {"id", status.id},
      {"state", std::string(to_string(status.state))},
      {"stage", status.stage},
      {"progress", status.progress},
      {"options", to_json(status.options)},
      {"timings",
       {{"queued_ms", t.queued_ms},
        {"running_ms", t.running_ms},
        {"decode_ms", t.decode_ms},
        {"sample_ms", t.sample_ms},
        {"attributes_ms", t.attributes_ms},
        {"spectrum_ms", t.spectrum_ms},
        {"encode_ms", t.encode_ms}}},
      {"result", status.result ? to_json(*status.result) : nlohmann::json(nullptr)},
      {"error", status.error ? to_json(*status.error) : nlohmann::json(nullptr)},
  };
}

Result<JobStatus> job_status_from_json(const nlohmann::json& json) {
  detail::ObjectReader reader(json, "");
  JobStatus status;
  status.id = reader.get_string("id", true).value_or("");
  if (reader.ok() && !is_job_id(status.id)) {
    reader.fail("id", "expected 32 lower-case hex digits, got \"" + status.id + "\"");
  }
  const std::string state = reader.get_string("state", true).value_or("queued");
  if (reader.ok()) {
    if (const auto parsed = job_state_from_string(state)) {
      status.state = *parsed;
    } else {
      reader.fail("state", "expected queued, running, succeeded, failed or cancelled, got \"" +
                               state + "\"");
    }
  }
  status.stage = reader.get_string("stage", true).value_or("");
  status.progress = reader.get_number("progress", true, 0, 1).value_or(0);
  const nlohmann::json* options = reader.get_object("options", true);
  const nlohmann::json* timings = reader.get_object("timings", true);
  const nlohmann::json* result = reader.get_object("result", true, true);
  const nlohmann::json* error = reader.get_object("error", true, true);
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());

  auto parsed_options = sample_options_from_json(*options, "options");
  if (!parsed_options) return std::unexpected(parsed_options.error());
  status.options = *parsed_options;

  detail::ObjectReader times(*timings, "timings");
  status.timings.queued_ms = times.get_number("queued_ms", true, 0).value_or(0);
  status.timings.running_ms = times.get_number("running_ms", true, 0).value_or(0);
  status.timings.decode_ms = times.get_number("decode_ms", true, 0).value_or(0);
  status.timings.sample_ms = times.get_number("sample_ms", true, 0).value_or(0);
  status.timings.attributes_ms = times.get_number("attributes_ms", false, 0).value_or(0);
  status.timings.spectrum_ms = times.get_number("spectrum_ms", true, 0).value_or(0);
  status.timings.encode_ms = times.get_number("encode_ms", true, 0).value_or(0);
  if (auto done = times.finish(); !done) return std::unexpected(done.error());

  if (result != nullptr) {
    auto summary = result_summary_from_json(*result, "result");
    if (!summary) return std::unexpected(summary.error());
    status.result = std::move(*summary);
  }
  if (error != nullptr) {
    auto parsed_error = error_from_json(*error);
    if (!parsed_error) return std::unexpected(parsed_error.error());
    status.error = std::move(*parsed_error);
  }
  return status;
}

Result<JobStatus> parse_job_status(std::string_view body) {
  const nlohmann::json json = nlohmann::json::parse(body, nullptr, false);
  if (json.is_discarded()) {
    return make_error(error_code::kInvalidArgument, "job status is not valid JSON");
  }
  return job_status_from_json(json);
}

std::optional<std::chrono::milliseconds> parse_wait(std::string_view text) {
  unsigned long long value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc()) return std::nullopt;
  const std::string_view unit(end, static_cast<std::size_t>(text.data() + text.size() - end));
  unsigned long long factor = 0;
  if (unit == "ms")
    factor = 1;
  else if (unit == "s" || unit.empty())
    factor = 1000;
  else
    return std::nullopt;
  if (value > static_cast<unsigned long long>(kMaxWait.count()) / factor) return std::nullopt;
  return std::chrono::milliseconds(value * factor);
}

nlohmann::json to_json(const JobList& list) {
  nlohmann::json jobs = nlohmann::json::array();
  for (const JobStatus& status : list.jobs) jobs.push_back(to_json(status));
  return {{"jobs", std::move(jobs)},
          {"next", list.next ? nlohmann::json(*list.next) : nlohmann::json(nullptr)}};
}

Result<JobList> parse_job_list(std::string_view body) {
  const nlohmann::json json = nlohmann::json::parse(body, nullptr, false);
  if (!json.is_object())
    return make_error(error_code::kInvalidArgument, "job list is not a JSON object");
  for (const auto& [name, value] : json.items()) {
    if (name != "jobs" && name != "next") {
      return make_error(error_code::kInvalidArgument, "job list: unknown field '" + name + "'");
    }
  }
  if (!json.contains("jobs") || !json["jobs"].is_array()) {
    return make_error(error_code::kInvalidArgument, "job list: field 'jobs' must be an array");
  }
  JobList list;
  for (std::size_t i = 0; i < json["jobs"].size(); ++i) {
    auto status = job_status_from_json(json["jobs"][i]);
    if (!status) {
      return make_error(error_code::kInvalidArgument,
                        "job list: jobs[" + std::to_string(i) + "]: " + status.error().message);
    }
    list.jobs.push_back(std::move(*status));
  }
  if (!json.contains("next") || !(json["next"].is_null() || json["next"].is_string())) {
    return make_error(error_code::kInvalidArgument,
                      "job list: field 'next' must be a string or null");
  }
  if (json["next"].is_string()) list.next = json["next"].get<std::string>();
  return list;
}

}  // namespace bluedart::proto
