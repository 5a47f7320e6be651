#include "translate.h"

#include "bluedart/proto/utf8.h"
#include "bluedart/server/attribute_wire.h"

namespace bluedart::server::detail {

int http_status_for(core::ErrorCode code) {
  switch (code) {
    case core::ErrorCode::kInvalidArgument: return 400;
    case core::ErrorCode::kBadInput: return 422;
    case core::ErrorCode::kUnsupported: return 415;
    case core::ErrorCode::kLimitExceeded: return 422;
    case core::ErrorCode::kCancelled: return 409;
    case core::ErrorCode::kIoError: return 500;
    case core::ErrorCode::kInternal: return 500;
  }
  return 500;
}

proto::Error to_proto(const core::Error& error) {
  std::string_view code = proto::error_code::kInternal;
  switch (error.code) {
    case core::ErrorCode::kInvalidArgument: code = proto::error_code::kInvalidArgument; break;
    case core::ErrorCode::kBadInput: code = proto::error_code::kBadInput; break;
    case core::ErrorCode::kUnsupported: code = proto::error_code::kUnsupported; break;
    case core::ErrorCode::kLimitExceeded: code = proto::error_code::kLimitExceeded; break;
    case core::ErrorCode::kCancelled: code = proto::error_code::kCancelled; break;
    case core::ErrorCode::kIoError: code = proto::error_code::kInternal; break;
    case core::ErrorCode::kInternal: code = proto::error_code::kInternal; break;
  }
  return proto::Error{std::string(code), error.message};
}

core::SampleOptions to_core(const proto::SampleOptions& options, const JobResources& resources) {
  core::SampleOptions core_options;
  core_options.threads = resources.threads;
  core_options.max_memory_bytes = resources.memory_bytes;
  core_options.target_count = static_cast<std::size_t>(options.samples);
  core_options.seed = options.seed;
  core_options.use_features = options.features;
  core_options.use_adaptive_radius = options.adaptive;
  core_options.exact_count = options.exact;
  core_options.domain.unfolded_edges = options.unfolded;
  core_options.fill_gaps = options.fill;
  core_options.relax_sweeps = options.relax;
  return core_options;
}

core::RemeshOptions to_core_remesh(const proto::SampleOptions& options,
                                   const JobResources& resources) {
  core::RemeshOptions remesh;
  remesh.sampling = to_core(options, resources);
  remesh.flip_sweeps = options.flip_sweeps;
  remesh.smoothing_iterations = options.smoothing_iterations;
  remesh.measure_hausdorff = true;
  return remesh;
}

core::io::Format to_core(proto::OutputFormat format) {
  switch (format) {
    case proto::OutputFormat::kGlb: return core::io::Format::kGlb;
    case proto::OutputFormat::kPly: return core::io::Format::kPly;
    case proto::OutputFormat::kDraco: return core::io::Format::kDraco;
    case proto::OutputFormat::kXyz: return core::io::Format::kXyz;
    case proto::OutputFormat::kObj: return core::io::Format::kObj;
    case proto::OutputFormat::kOff: return core::io::Format::kOff;
  }
  return core::io::Format::kGlb;
}

proto::MeshSummary to_mesh_summary(const core::RemeshReport& report) {
  proto::MeshSummary mesh;
  mesh.vertices = report.vertex_count;
  mesh.faces = report.face_count;
  for (std::size_t i = 0; i < mesh.angle_histogram.size(); ++i) {
    mesh.angle_histogram[i] = report.angle_histogram[i];
  }
  mesh.min_angle_degrees = report.min_angle_degrees;
  mesh.max_angle_degrees = report.max_angle_degrees;
  mesh.angles_below_30 = report.angles_below_30;
  mesh.angles_below_30_at_sharp_corners = report.angles_below_30_at_sharp_corners;
  mesh.angles_below_30_away_from_sharp_corners = report.angles_below_30_away_from_sharp_corners;
  mesh.hausdorff = report.hausdorff;
  mesh.hausdorff_over_diagonal = report.hausdorff_over_diagonal;
  mesh.added_vertices = report.added_vertices;
  mesh.dropped_triangles = report.dropped_triangles;
  mesh.filled_holes = report.filled_holes;
  mesh.snapped_vertices = report.snapped_vertices;
  mesh.inserted_vertices = report.inserted_vertices;
  mesh.joined_pieces = report.joined_pieces;
  mesh.closed_bare_parts = report.closed_bare_parts;
  mesh.flips = report.flips;
  mesh.smoothing_moves = report.smoothing_moves;
  mesh.angle_repair_moves = report.angle_repair_moves;
  mesh.angle_repair_flips = report.angle_repair_flips;
  mesh.angle_repair_collapses = report.angle_repair_collapses;
  mesh.angle_repair_splits = report.angle_repair_splits;
  mesh.count_rounds = static_cast<std::uint64_t>(report.count_rounds);
  mesh.feature_edges = report.feature_edges;
  mesh.manifold = report.output_manifold;
  mesh.input_topology = {report.input_components, report.input_euler, report.input_boundary_loops};
  mesh.output_topology = {report.output_components, report.output_euler,
                          report.output_boundary_loops};
  mesh.connect_ms = report.connect_ms;
  mesh.improve_ms = report.improve_ms;
  mesh.measure_ms = report.measure_ms;
  return mesh;
}

proto::ResultSummary to_summary(const core::SampleReport& report, const core::PointSet& points,
                                const std::string& input_format,
                                const core::AttributeReport& attributes) {
  proto::ResultSummary summary;
  summary.count = points.size();
  summary.requested = report.requested_count;
  for (std::size_t i = 0; i < 3; ++i) summary.per_class[i] = report.count_per_class[i];
  summary.input_vertices = report.check.input_vertices;
  summary.input_faces = report.check.input_faces;
  summary.input_format = input_format;
  summary.surface_area = report.surface_area;
  summary.min_radius = report.min_radius;
  summary.radius_scale = report.radius_scale;
  summary.passes = report.passes;
  summary.subdivision_levels = report.domain.levels;
  summary.subdivision_budget_limited = report.domain.budget_limited;
  summary.sub_vertices = report.domain.vertex_count;
  summary.truncated = report.truncated;
  summary.attributes = attribute_names(attributes.written);
  summary.texture_lookups = attributes.texture_lookups;
  for (const std::string& warning : attributes.warnings) {
    if (summary.warnings.size() + 1 == kMaxSummaryWarnings &&
        attributes.warnings.size() > kMaxSummaryWarnings) {
      summary.warnings.push_back(
          std::to_string(attributes.warnings.size() - summary.warnings.size()) + " more warnings");
      break;
    }
    summary.warnings.push_back(proto::valid_utf8(warning));
  }
  return summary;
}

core::Result<core::AttributeRequest> to_core_attributes(std::string_view attributes) {
  auto request = core::parse_attribute_list(attributes);
  if (!request) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "field 'attributes': " + request.error().message);
  }
  return request;
}

core::io::Metadata to_metadata(const proto::SampleOptions& options,
                               const proto::ResultSummary& summary) {
  const auto flag = [](bool value) { return std::string(value ? "true" : "false"); };
  core::io::Metadata metadata = {
      {"generator", "\"bluedart\""},
      {"samples", std::to_string(options.samples)},
      {"seed", std::to_string(options.seed)},
      {"features", flag(options.features)},
      {"adaptive", flag(options.adaptive)},
      {"exact", flag(options.exact)},
      {"unfolded", flag(options.unfolded)},
      {"fill", flag(options.fill)},
      {"relax", std::to_string(options.relax)},
      {"count", std::to_string(summary.count)},
      {"min_radius", std::to_string(summary.min_radius)},
      {"surface_area", std::to_string(summary.surface_area)},
  };
  if (summary.output == proto::OutputKind::kMesh && summary.mesh) {
    metadata.insert({
        {"output", "\"mesh\""},
        {"flip_sweeps", std::to_string(options.flip_sweeps)},
        {"smoothing_iterations", std::to_string(options.smoothing_iterations)},
        {"vertices", std::to_string(summary.mesh->vertices)},
        {"faces", std::to_string(summary.mesh->faces)},
        {"min_angle_degrees", std::to_string(summary.mesh->min_angle_degrees)},
        {"hausdorff", std::to_string(summary.mesh->hausdorff)},
    });
  }
  return metadata;
}

std::string stage_name(core::Stage stage) {
  for (const StageName& entry : kStageNames) {
    if (entry.stage == stage) return std::string(entry.wire);
  }
  return "running";
}

}  // namespace bluedart::server::detail
