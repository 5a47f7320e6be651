#include "report_json.h"

#include "bluedart/proto/utf8.h"
#include "bluedart/server/attribute_wire.h"

namespace bluedart::cli {

nlohmann::json report_to_json(const core::SampleReport& report) {
  using nlohmann::json;
  const auto per_class = [](const std::array<std::size_t, 3>& counts) {
    return json{{"smooth", counts[0]}, {"sharp", counts[1]}, {"corner", counts[2]}};
  };
  const core::MeshCheckReport& check = report.check;
  return json{
      {"requested_count", report.requested_count},
      {"output_count", report.output_count},
      {"count_per_class", per_class(report.count_per_class)},
      {"maximal_count", report.maximal_count},
      {"truncated", report.truncated},
      {"relax_moves", report.relax_moves},
      {"gap_fills", report.gap_fills},
      {"passes", report.passes},
      {"surface_area", report.surface_area},
      {"min_radius", report.min_radius},
      {"radius_scale", report.radius_scale},
      {"subdivision",
       {{"domain", report.domain.kind == core::DomainKind::kRefined ? "refined" : "levels"},
        {"levels", report.domain.levels},
        {"max_edge", report.domain.max_edge_length},
        {"flips", report.domain.flips},
        {"budget_limited", report.domain.budget_limited},
        {"vertices", report.domain.vertex_count},
        {"faces", report.domain.face_count},
        {"vertices_per_class", per_class(report.candidates_per_class)}}},
      {"input",
       {{"vertices", check.input_vertices},
        {"faces", check.input_faces},
        {"welded_vertices", check.welded_vertices},
        {"unused_vertices", check.unused_vertices},
        {"degenerate_faces", check.degenerate_faces},
        {"duplicate_faces", check.duplicate_faces},
        {"boundary_edges", check.boundary_edges},
        {"non_manifold_edges", check.non_manifold_edges},
        {"non_manifold_vertices", check.non_manifold_vertices},
        {"components", check.components}}},
      {"timings_ms",
       {{"check", report.timings.check_ms},
        {"refine", report.timings.refine_ms},
        {"classify", report.timings.classify_ms},
        {"throw", report.timings.throw_ms},
        {"fill", report.timings.fill_ms},
        {"relax", report.timings.relax_ms},
        {"total", report.timings.total_ms}}},
  };
}

nlohmann::json remesh_report_to_json(const core::RemeshReport& report) {
  using nlohmann::json;
  return json{
      {"vertex_count", report.vertex_count},
      {"face_count", report.face_count},
      {"angles",
       {{"histogram_10_degrees", report.angle_histogram},
        {"min_degrees", report.min_angle_degrees},
        {"max_degrees", report.max_angle_degrees},
        {"below_30", report.angles_below_30},
        {"below_30_at_sharp_corners", report.angles_below_30_at_sharp_corners},
        {"below_30_away_from_sharp_corners", report.angles_below_30_away_from_sharp_corners}}},
      {"hausdorff", report.hausdorff},
      {"hausdorff_over_diagonal", report.hausdorff_over_diagonal},
      {"repairs",
       {{"added_vertices", report.added_vertices},
        {"dropped_triangles", report.dropped_triangles},
        {"filled_holes", report.filled_holes},
        {"snapped_vertices", report.snapped_vertices},
        {"inserted_vertices", report.inserted_vertices},
        {"joined_pieces", report.joined_pieces},
        {"closed_bare_parts", report.closed_bare_parts},
        {"count_fill_vertices", report.count_fill_vertices}}},
      {"count_rounds", report.count_rounds},
      {"vertex_floor", report.vertex_floor},
      {"flips", report.flips},
      {"angle_repair",
       {{"moves", report.angle_repair_moves},
        {"flips", report.angle_repair_flips},
        {"collapses", report.angle_repair_collapses},
        {"splits", report.angle_repair_splits}}},
      {"feature_edges", report.feature_edges},
      {"topology",
       {{"output_manifold", report.output_manifold},
        {"input_components", report.input_components},
        {"output_components", report.output_components},
        {"input_euler", report.input_euler},
        {"output_euler", report.output_euler},
        {"input_boundary_loops", report.input_boundary_loops},
        {"output_boundary_loops", report.output_boundary_loops}}},
      {"timings_ms",
       {{"sample", report.sample_ms},
        {"connect", report.connect_ms},
        {"improve", report.improve_ms},
        {"measure", report.measure_ms},
        {"total", report.total_ms}}},
      {"sampling", report_to_json(report.sampling)},
  };
}

nlohmann::json attribute_report_to_json(const core::AttributeReport& report) {
  nlohmann::json warnings = nlohmann::json::array();
  for (const std::string& warning : report.warnings) warnings.push_back(proto::valid_utf8(warning));
  return nlohmann::json{{"written", server::attribute_names(report.written)},
                        {"texture_lookups", report.texture_lookups},
                        {"warnings", std::move(warnings)},
                        {"ms", report.ms}};
}

}  // namespace bluedart::cli
