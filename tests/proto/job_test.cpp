#include "bluedart/proto/job.h"

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::proto {
namespace {

JobStatus finished_status() {
  JobStatus status;
  status.id = "0123456789abcdef0123456789abcdef";
  status.state = JobState::kSucceeded;
  status.stage = "done";
  status.progress = 1;
  status.options.samples = 500;
  status.options.spectrum = true;
  status.timings.queued_ms = 1.5;
  status.timings.running_ms = 20.25;
  status.timings.sample_ms = 18;
  ResultSummary summary;
  summary.count = 498;
  summary.requested = 500;
  summary.per_class = {400, 90, 8};
  summary.input_vertices = 8;
  summary.input_faces = 12;
  summary.input_format = "obj";
  summary.surface_area = 6;
  summary.min_radius = 0.05;
  summary.radius_scale = 0.9;
  summary.passes = 3;
  summary.subdivision_levels = 4;
  summary.sub_vertices = 3000;
  summary.rho = 0.8;
  summary.has_spectrum = true;
  summary.points_format = "glb";
  summary.points_bytes = 12345;
  summary.attributes = {"face", "uv", "color"};
  summary.texture_lookups = 497;
  summary.warnings = {
      "image 0 'a.png' did not decode (truncated); material 0 uses its factor only"};
  status.options.attributes = "face,uv,color";
  status.timings.attributes_ms = 0.75;
  status.result = summary;
  return status;
}

struct Mutation {
  std::string pointer;  // JSON pointer of the field to change
  nlohmann::json value;
  std::string field;  // expected in the message
};

// A finished output=mesh job's status.
JobStatus mesh_status() {
  JobStatus status = finished_status();
  status.options.output = OutputKind::kMesh;
  status.options.flip_sweeps = 5;
  status.options.smoothing_iterations = 1;
  status.options.format = OutputFormat::kOff;
  status.result->output = OutputKind::kMesh;
  status.result->points_bytes = 0;
  MeshSummary mesh;
  mesh.vertices = 498;
  mesh.faces = 992;
  mesh.angle_histogram[3] = 10;
  mesh.angle_histogram[6] = 2966;
  mesh.min_angle_degrees = 31.5;
  mesh.max_angle_degrees = 110.25;
  mesh.hausdorff = 0.004;
  mesh.hausdorff_over_diagonal = 0.0023;
  mesh.added_vertices = 2;
  mesh.dropped_triangles = 1;
  mesh.filled_holes = 1;
  mesh.snapped_vertices = 3;
  mesh.inserted_vertices = 4;
  mesh.joined_pieces = 2;
  mesh.closed_bare_parts = 3;
  mesh.flips = 40;
  mesh.smoothing_moves = 1200;
  mesh.angles_below_30 = 12;
  mesh.angles_below_30_at_sharp_corners = 7;
  mesh.angles_below_30_away_from_sharp_corners = 3;
  mesh.angle_repair_moves = 25;
  mesh.angle_repair_flips = 6;
  mesh.angle_repair_collapses = 4;
  mesh.angle_repair_splits = 4;
  mesh.count_rounds = 2;
  mesh.feature_edges = 96;
  mesh.manifold = true;
  mesh.input_topology = {1, 2, 0};
  mesh.output_topology = {1, 2, 0};
  mesh.connect_ms = 3;
  mesh.improve_ms = 1.5;
  mesh.measure_ms = 2;
  mesh.format = "off";
  mesh.bytes = 40000;
  status.result->mesh = mesh;
  return status;
}

TEST(JobStatusJson, MeshStatusRoundTrips) {
  const JobStatus status = mesh_status();
  const nlohmann::json json = to_json(status);
  EXPECT_EQ(json["result"]["output"], "mesh");
  EXPECT_EQ(json["result"]["mesh"]["angle_histogram"].size(), 18u);
  EXPECT_EQ(json["result"]["mesh"]["repairs"]["added_vertices"], 2);
  EXPECT_EQ(json["result"]["mesh"]["count_rounds"], 2);
  EXPECT_EQ(json["result"]["mesh"]["angles_below_30_away_from_sharp_corners"], 3);
  EXPECT_TRUE(to_json(finished_status())["result"]["mesh"].is_null());
  const auto parsed = parse_job_status(to_text(json));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, status);
}

// A summary stored by a node of an earlier version (no angle repair or count-round fields)
// still reads, with one round and no repairs; a count of zero rounds is refused by name.
TEST(JobStatusJson, MeshSummaryWithoutTheLaterFieldsReads) {
  const JobStatus status = mesh_status();
  nlohmann::json json = to_json(status);
  nlohmann::json& mesh = json["result"]["mesh"];
  for (const char* field :
       {"angles_below_30_away_from_sharp_corners", "angle_repair_moves", "angle_repair_flips",
        "angle_repair_collapses", "angle_repair_splits", "count_rounds"}) {
    ASSERT_TRUE(mesh.contains(field)) << field;
    mesh.erase(field);
  }
  for (const char* field : {"joined_pieces", "closed_bare_parts"}) {
    ASSERT_TRUE(mesh["repairs"].contains(field)) << field;
    mesh["repairs"].erase(field);
  }
  const auto parsed = parse_job_status(to_text(json));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  ASSERT_TRUE(parsed->result.has_value() && parsed->result->mesh.has_value());
  EXPECT_EQ(parsed->result->mesh->count_rounds, 1u);
  EXPECT_EQ(parsed->result->mesh->angle_repair_moves, 0u);
  EXPECT_EQ(parsed->result->mesh->angle_repair_collapses, 0u);
  EXPECT_EQ(parsed->result->mesh->joined_pieces, 0u);
  EXPECT_EQ(parsed->result->mesh->closed_bare_parts, 0u);
  EXPECT_EQ(parsed->result->mesh->angles_below_30_away_from_sharp_corners, 0u);
  EXPECT_EQ(parsed->result->mesh->vertices, 498u);

  mesh["count_rounds"] = 0;
  const auto zero = parse_job_status(to_text(json));
  ASSERT_FALSE(zero.has_value());
  EXPECT_NE(zero.error().message.find("result.mesh.count_rounds"), std::string::npos)
      << zero.error().message;
}

TEST(JobStatusJson, MalformedMeshSummariesAreRejectedNamingTheField) {
  const Mutation mutations[] = {
      {"/result/output", "triangles", "result.output"},
      {"/result/mesh", nullptr, "result.mesh"},
      {"/result/mesh/vertices", -1, "result.mesh.vertices"},
      {"/result/mesh/angle_histogram", nlohmann::json::array({1, 2}),
       "result.mesh.angle_histogram"},
      {"/result/mesh/angle_histogram/4", -3, "result.mesh.angle_histogram"},
      {"/result/mesh/min_angle_degrees", 200, "result.mesh.min_angle_degrees"},
      {"/result/mesh/format", "xyz", "result.mesh.format"},
      {"/result/mesh/repairs/filled_holes", "one", "result.mesh.repairs.filled_holes"},
      {"/result/mesh/repairs/inserted_vertices", -4, "result.mesh.repairs.inserted_vertices"},
      {"/result/mesh/smoothing_moves", true, "result.mesh.smoothing_moves"},
      {"/result/mesh/topology/output/euler", 1.5, "result.mesh.topology.output.euler"},
      {"/result/mesh/topology/sideways", 1, "result.mesh.topology.sideways"},
      {"/result/mesh/extra", 1, "result.mesh.extra"},
      {"/options/output", "cloud", "options.output"},
      {"/options/smoothing_iterations", 51, "options.smoothing_iterations"},
  };
  for (const Mutation& mutation : mutations) {
    nlohmann::json json = to_json(mesh_status());
    json[nlohmann::json::json_pointer(mutation.pointer)] = mutation.value;
    const auto parsed = job_status_from_json(json);
    ASSERT_FALSE(parsed.has_value()) << mutation.pointer;
    EXPECT_NE(parsed.error().message.find("'" + mutation.field + "'"), std::string::npos)
        << mutation.pointer << ": " << parsed.error().message;
  }
  // A points job's summary has no mesh.
  nlohmann::json json = to_json(finished_status());
  json["result"]["mesh"] = to_json(*mesh_status().result->mesh);
  const auto parsed = job_status_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'result.mesh'"), std::string::npos)
      << parsed.error().message;
}

TEST(JobStatusJson, StatusesStoredBeforeOutputMeshStillRead) {
  nlohmann::json json = to_json(finished_status());
  for (const char* field : {"output", "flip_sweeps", "smoothing_iterations"})
    json["options"].erase(field);
  json["result"].erase("output");
  json["result"].erase("mesh");
  const auto parsed = job_status_from_json(json);
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, finished_status());
}

TEST(JobStatusJson, FinishedStatusRoundTrips) {
  const JobStatus status = finished_status();
  const auto parsed = parse_job_status(to_text(to_json(status)));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, status);
}

TEST(JobStatusJson, FailedStatusWithErrorAndNoRhoRoundTrips) {
  JobStatus status = finished_status();
  status.state = JobState::kFailed;
  status.result->rho.reset();
  status.result.reset();
  status.error = Error{std::string(error_code::kTimeout), "too slow"};
  const auto parsed = parse_job_status(to_text(to_json(status)));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, status);
  EXPECT_TRUE(to_json(status)["result"].is_null());
}

TEST(JobStatusJson, NullRhoIsAccepted) {
  JobStatus status = finished_status();
  status.result->rho.reset();
  const nlohmann::json json = to_json(status);
  EXPECT_TRUE(json["result"]["rho"].is_null());
  const auto parsed = job_status_from_json(json);
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_FALSE(parsed->result->rho.has_value());
}

class JobStatusErrors : public ::testing::TestWithParam<Mutation> {};

TEST_P(JobStatusErrors, RejectedNamingTheFieldPath) {
  nlohmann::json json = to_json(finished_status());
  json[nlohmann::json::json_pointer(GetParam().pointer)] = GetParam().value;
  const auto parsed = job_status_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'" + GetParam().field + "'"), std::string::npos)
      << parsed.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    All, JobStatusErrors,
    ::testing::Values(Mutation{"/state", "done", "state"}, Mutation{"/id", "XYZ", "id"},
                      Mutation{"/progress", 1.5, "progress"},
                      Mutation{"/progress", "half", "progress"},
                      Mutation{"/result/count", -3, "result.count"},
                      Mutation{"/result/per_class/sharp", "many", "result.per_class.sharp"},
                      Mutation{"/result/points_format", "obj", "result.points_format"},
                      Mutation{"/result/extra", 1, "result.extra"},
                      Mutation{"/timings/queued_ms", -1, "timings.queued_ms"},
                      Mutation{"/options/samples", 0, "options.samples"},
                      Mutation{"/options/attributes", "uv,texture", "options.attributes"},
                      Mutation{"/result/attributes", "uv", "result.attributes"},
                      Mutation{"/result/attributes/0", "normal", "result.attributes"},
                      Mutation{"/result/warnings/0", 7, "result.warnings"},
                      Mutation{"/timings/attributes_ms", -1, "timings.attributes_ms"},
                      Mutation{"/unexpected", true, "unexpected"}, Mutation{"/error", 5, "error"}));

TEST(JobStatusJson, StatusesStoredBeforeTheAttributeStageStillRead) {
  nlohmann::json json = to_json(finished_status());
  json["options"].erase("attributes");
  json["timings"].erase("attributes_ms");
  for (const char* field : {"attributes", "texture_lookups", "warnings"})
    json["result"].erase(field);
  const auto parsed = job_status_from_json(json);
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(parsed->options.attributes, "auto");
  EXPECT_TRUE(parsed->result->attributes.empty());
  EXPECT_TRUE(parsed->result->warnings.empty());
}

TEST(JobStatusJson, MissingFieldIsNamed) {
  nlohmann::json json = to_json(finished_status());
  json.erase("stage");
  const auto parsed = job_status_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'stage': missing"), std::string::npos)
      << parsed.error().message;
}

TEST(JobStatusJson, NotJsonIsAnError) {
  EXPECT_FALSE(parse_job_status("{not json").has_value());
  EXPECT_FALSE(parse_job_status("").has_value());
}

TEST(JobState, NamesRoundTripAndTerminality) {
  for (const JobState state : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                               JobState::kFailed, JobState::kCancelled}) {
    EXPECT_EQ(job_state_from_string(to_string(state)), state);
  }
  EXPECT_FALSE(is_terminal(JobState::kQueued));
  EXPECT_FALSE(is_terminal(JobState::kRunning));
  EXPECT_TRUE(is_terminal(JobState::kSucceeded));
  EXPECT_TRUE(is_terminal(JobState::kFailed));
  EXPECT_TRUE(is_terminal(JobState::kCancelled));
}

TEST(JobId, Shape) {
  EXPECT_TRUE(is_job_id("0123456789abcdef0123456789abcdef"));
  EXPECT_FALSE(is_job_id("0123456789ABCDEF0123456789abcdef"));
  EXPECT_FALSE(is_job_id("0123456789abcdef"));
  EXPECT_FALSE(is_job_id("../../etc/passwd"));
}

TEST(ErrorBody, RoundTripsAndRejectsOtherShapes) {
  const Error error{std::string(error_code::kQueueFull), "full \"really\" \n"};
  const auto parsed = parse_error_body(error_body(error));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, error);
  EXPECT_FALSE(parse_error_body(R"({"error": "x"})").has_value());
  EXPECT_FALSE(parse_error_body(R"({"error": {"code": "x"}})").has_value());
  EXPECT_FALSE(parse_error_body(R"({"error": {"code": "x", "message": "y", "z": 1}})").has_value());
  EXPECT_FALSE(parse_error_body("<html>").has_value());
}

TEST(ErrorBody, InvalidUtf8IsReplacedNotThrown) {
  const Error error{"bad_input", std::string("name \xff\xfe here")};
  std::string body;
  EXPECT_NO_THROW(body = error_body(error));
  EXPECT_TRUE(parse_error_body(body).has_value());
}

TEST(JobListJson, RoundTripsAndRejectsMalformedListings) {
  JobList list;
  list.jobs = {finished_status(), finished_status()};
  list.jobs[1].id = "fedcba9876543210fedcba9876543210";
  list.next = "42";
  const auto parsed = parse_job_list(to_text(to_json(list)));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, list);
  list.next.reset();
  EXPECT_TRUE(to_json(list)["next"].is_null());
  EXPECT_EQ(parse_job_list(to_text(to_json(list))).value(), list);
  for (const char* bad :
       {"", "[]", "{not json", R"({"jobs": {}, "next": null})", R"({"next": null})",
        R"({"jobs": []})", R"({"jobs": [], "next": 5})", R"({"jobs": [], "next": null, "more": 1})",
        R"({"jobs": [{}], "next": null})"}) {
    EXPECT_FALSE(parse_job_list(bad).has_value()) << bad;
  }
  const auto nested = parse_job_list(R"({"jobs": [{"id": 1}], "next": null})");
  ASSERT_FALSE(nested.has_value());
  EXPECT_NE(nested.error().message.find("jobs[0]"), std::string::npos) << nested.error().message;
}

TEST(WaitDuration, TakesMillisecondsSecondsOrBareSecondsUpTo30s) {
  using std::chrono::milliseconds;
  EXPECT_EQ(parse_wait("500ms"), milliseconds(500));
  EXPECT_EQ(parse_wait("10s"), milliseconds(10000));
  EXPECT_EQ(parse_wait("10"), milliseconds(10000));
  EXPECT_EQ(parse_wait("0"), milliseconds(0));
  EXPECT_EQ(parse_wait("30s"), kMaxWait);
  EXPECT_EQ(parse_wait("30000ms"), kMaxWait);
  for (const char* bad : {"", "s", "ms", "-1", "+1", "1.5s", "31", "30001ms", "1m", "1 s", "10S",
                          "99999999999999999999999", "18446744073709551615ms"}) {
    EXPECT_FALSE(parse_wait(bad).has_value()) << bad;
  }
}

}  // namespace
}  // namespace bluedart::proto
