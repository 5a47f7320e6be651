// output=mesh through the service with the real core engine: a sphere remeshed to about N
// vertices comes back from GET .../mesh as a closed two-manifold of genus 0 in every mesh
// format, its status carrying the remesh report; the vertices are also the job's points, with
// the attributes transferred onto them; the glb passes the Khronos validator; formats a mesh
// cannot take (drc, xyz) and points cannot take (obj, off) are refused with 422 naming the
// format; bad remesh options are refused with 400 naming the field; output=points gives the bytes of a request without the
// option and makes no mesh; a mesh job's spectrum is of its vertices; the Redis store gives
// the embedded store's mesh bytes.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "cli_run.h"
#include "gltf_validator.h"
#include "redis_server.h"
#include "textured_quad.h"

// After Eigen: <resolv.h>, which httplib includes, defines _res, a parameter name in Eigen.
#include <httplib.h>

namespace bluedart::server {
namespace {

constexpr std::uint64_t kVertices = 600;

// Every undirected edge of `mesh` with the number of triangles using it, and whether each
// directed edge occurs once (consistent orientation).
struct EdgeCensus {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  bool is_oriented = true;
};

EdgeCensus census(const core::TriangleMesh& mesh) {
  EdgeCensus result;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = face[k];
      const std::uint32_t b = face[(k + 1) % 3];
      if (++directed[{a, b}] > 1) result.is_oriented = false;
      ++result.uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return result;
}

// A closed, consistently oriented surface with Euler characteristic `euler`.
void expect_closed(const core::TriangleMesh& mesh, long long euler, const std::string& what) {
  ASSERT_FALSE(mesh.faces.empty()) << what;
  const EdgeCensus edges = census(mesh);
  std::size_t not_two = 0;
  for (const auto& [edge, count] : edges.uses) not_two += count != 2;
  EXPECT_EQ(not_two, 0u) << what << ": edges not in exactly two triangles";
  EXPECT_TRUE(edges.is_oriented) << what << ": a directed edge occurs twice";
  const long long v = static_cast<long long>(mesh.positions.size());
  const long long e = static_cast<long long>(edges.uses.size());
  const long long f = static_cast<long long>(mesh.faces.size());
  EXPECT_EQ(v - e + f, euler) << what;
}

class RemeshApiTest : public ::testing::Test {
 protected:
  void start(ServerConfig config = {}) {
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    auto service = Service::start(config);
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
    http_ = std::make_unique<httplib::Client>("127.0.0.1", service_->port());
    http_->set_read_timeout(60, 0);
    testing::record_answers_of(*http_);
  }
  void TearDown() override {
    if (service_) service_->stop();
  }
  client::Client make_client() const {
    return client::Client(testing::recorded_client_options(service_->port()));
  }

  // POST with a raw query (the client library validates options before sending).
  httplib::Result post(const std::string& query, const std::string& body) {
    return http_->Post(("/v1/jobs?" + query).c_str(), body, "application/octet-stream");
  }

  // Submits through the client and waits; the finished status.
  proto::JobStatus run(std::string_view bytes, const proto::SampleOptions& options) {
    client::Client client = make_client();
    const auto submitted = client.submit(bytes, options);
    EXPECT_TRUE(submitted.has_value()) << (submitted ? "" : submitted.error().describe());
    if (!submitted) return {};
    const auto done = client.wait(submitted->id);
    EXPECT_TRUE(done.has_value());
    return done.value_or(proto::JobStatus{});
  }

  // GET .../mesh (with ?format= unless empty): status and body.
  std::pair<int, std::string> get_mesh(const std::string& id, const std::string& format = "") {
    const std::string path =
        "/v1/jobs/" + id + "/mesh" + (format.empty() ? "" : "?format=" + format);
    const auto answer = http_->Get(path.c_str());
    if (!answer) return {0, ""};
    return {answer->status, answer->body};
  }

  std::unique_ptr<Service> service_;
  std::unique_ptr<httplib::Client> http_;
};

proto::SampleOptions mesh_options() {
  proto::SampleOptions options;
  options.samples = kVertices;
  options.seed = 3;
  options.output = proto::OutputKind::kMesh;
  return options;
}

std::string sphere_obj() {
  return core::io::write_mesh_obj(core::make_shape("sphere", 24).value());
}

TEST_F(RemeshApiTest, SphereComesBackAsAClosedMeshOfAboutNVerticesInEveryFormat) {
  start();
  const proto::JobStatus done = run(sphere_obj(), mesh_options());
  ASSERT_EQ(done.state, proto::JobState::kSucceeded)
      << (done.error ? done.error->message : std::string());
  EXPECT_EQ(done.options.output, proto::OutputKind::kMesh);
  ASSERT_TRUE(done.result.has_value());
  EXPECT_EQ(done.result->output, proto::OutputKind::kMesh);
  ASSERT_TRUE(done.result->mesh.has_value());
  const proto::MeshSummary& report = *done.result->mesh;
  // Within 1% of N before repairs; repairs add at most a few vertices (the report counts them).
  EXPECT_NEAR(static_cast<double>(report.vertices), kVertices,
              0.01 * kVertices + static_cast<double>(report.added_vertices));
  EXPECT_EQ(done.result->count, report.vertices);
  EXPECT_TRUE(report.manifold);
  EXPECT_EQ(report.output_topology.components, 1);
  EXPECT_EQ(report.output_topology.euler, 2);
  EXPECT_EQ(report.output_topology.boundary_loops, 0u);
  EXPECT_EQ(report.input_topology.euler, 2);
  // A closed triangle mesh: F = 2V - 4 on a sphere, three angles per face in the histogram.
  EXPECT_EQ(report.faces, 2 * report.vertices - 4);
  std::uint64_t angles = 0;
  for (const std::uint64_t bin : report.angle_histogram) angles += bin;
  EXPECT_EQ(angles, 3 * report.faces);
  EXPECT_GT(report.min_angle_degrees, 0);
  EXPECT_LT(report.min_angle_degrees, 60.0 + 1e-9);
  // The angle figures split the small angles by where they are; a sphere has no corners.
  EXPECT_EQ(report.angles_below_30_at_sharp_corners, 0u);
  EXPECT_LE(report.angles_below_30_away_from_sharp_corners, report.angles_below_30);
  if (report.min_angle_degrees < 30) EXPECT_GT(report.angles_below_30, 0u);
  EXPECT_GE(report.count_rounds, 1u);
  EXPECT_LE(report.count_rounds, 6u);  // at most 6 runs (openapi)
  EXPECT_GT(report.hausdorff, 0);
  EXPECT_LT(report.hausdorff_over_diagonal, 0.05);
  EXPECT_EQ(report.format, "glb");

  // The default download is the job's format (glb); every mesh format reads back as the same
  // closed surface.
  const auto [status, glb] = get_mesh(done.id);
  ASSERT_EQ(status, 200);
  EXPECT_EQ(glb.size(), report.bytes);
  EXPECT_EQ(glb.compare(0, 4, "glTF"), 0);
  for (const std::string format : {"", "glb", "ply", "obj", "off"}) {
    const auto [code, bytes] = get_mesh(done.id, format);
    ASSERT_EQ(code, 200) << format << ": " << bytes;
    auto read = core::io::read_mesh(bytes);
    ASSERT_TRUE(read.has_value()) << format << ": " << read.error().message;
    EXPECT_EQ(read->mesh.positions.size(), report.vertices) << format;
    EXPECT_EQ(read->mesh.faces.size(), report.faces) << format;
    expect_closed(read->mesh, 2, format.empty() ? "default" : format);
    // On the unit sphere, up to the chord sag between the spacing's vertices.
    for (const Eigen::Vector3d& p : read->mesh.positions) {
      ASSERT_NEAR(p.norm(), 1.0, 0.02) << format;
    }
  }
  // The mesh's vertices are also the job's points.
  client::Client client = make_client();
  const auto points_bytes = client.fetch_points(done.id, proto::PointFormat::kPly);
  ASSERT_TRUE(points_bytes.has_value()) << points_bytes.error().describe();
  const auto points = core::io::read_points(*points_bytes);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_EQ(points->size(), report.vertices);
}

// `bluedart submit --mesh`: the CLI asks for output=mesh and writes the mesh by extension;
// an extension the mesh cannot take is refused before anything is sent.
TEST_F(RemeshApiTest, CliSubmitWithMeshWritesTheRemeshedSurface) {
  start();
  char pattern[] = "/tmp/bluedart-remesh-cli-XXXXXX";
  ASSERT_NE(::mkdtemp(pattern), nullptr);
  const std::filesystem::path dir = pattern;
  const std::string server = " --server http://127.0.0.1:" + std::to_string(service_->port());
  const auto out = dir / "sphere.off";
  const auto run = testing::run_cli("submit builtin:sphere -n " + std::to_string(kVertices) +
                                        " --mesh --flips 10 -o '" + out.string() + "'" + server,
                                    dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  auto mesh = core::io::read_mesh_file(out.string());
  ASSERT_TRUE(mesh.has_value()) << (mesh ? "" : mesh.error().message);
  const auto vertices = static_cast<double>(mesh->mesh.positions.size());
  EXPECT_NEAR(vertices, kVertices, 0.02 * kVertices);
  // Closed sphere: V - E + F = 2 with E = 3F / 2.
  EXPECT_EQ(static_cast<long long>(mesh->mesh.positions.size()) -
                static_cast<long long>(mesh->mesh.faces.size()) / 2,
            2);
  const auto refused = testing::run_cli(
      "submit builtin:sphere -n 100 --mesh -o '" + (dir / "s.drc").string() + "'" + server, dir);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find(".glb, .ply, .obj or .off for mesh"), std::string::npos)
      << refused.err;
  const auto bad = testing::run_cli(
      "submit builtin:sphere -n 100 --mesh --flips 101 -o '" + out.string() + "'" + server, dir);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--flips must be in [0, 100]"), std::string::npos) << bad.err;
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

TEST_F(RemeshApiTest, FormatsTheResultCannotTakeAreRefusedWith422NamingTheFormat) {
  start();
  const std::string sphere = sphere_obj();
  for (const std::string format : {"xyz", "drc"}) {
    const auto answer = post("samples=200&output=mesh&format=" + format, sphere);
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 422) << format;
    const auto error = proto::parse_error_body(answer->body);
    ASSERT_TRUE(error.has_value()) << answer->body;
    EXPECT_EQ(error->code, proto::error_code::kUnsupported);
    EXPECT_NE(error->message.find("'" + format + "'"), std::string::npos) << error->message;
    EXPECT_NE(error->message.find("parameter 'format'"), std::string::npos) << error->message;
  }
  for (const std::string format : {"obj", "off"}) {
    const auto answer = post("samples=200&format=" + format, sphere);
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 422) << format;
    EXPECT_NE(answer->body.find("'" + format + "' is a mesh format"), std::string::npos)
        << answer->body;
  }
  // And the downloads of a finished mesh job.
  const proto::JobStatus done = run(sphere, mesh_options());
  ASSERT_EQ(done.state, proto::JobState::kSucceeded);
  for (const std::string format : {"xyz", "drc"}) {
    const auto [status, body] = get_mesh(done.id, format);
    EXPECT_EQ(status, 422) << format;
    EXPECT_NE(body.find("'" + format + "' is a point-set format"), std::string::npos) << body;
  }
  const auto obj_points = http_->Get(("/v1/jobs/" + done.id + "/points?format=obj").c_str());
  ASSERT_TRUE(obj_points);
  EXPECT_EQ(obj_points->status, 422);
  EXPECT_EQ(get_mesh(done.id, "stl").first, 400);
}

TEST_F(RemeshApiTest, BadRemeshOptionsAreRefusedNamingTheField) {
  start();
  const std::string sphere = sphere_obj();
  const std::pair<std::string, std::string> cases[] = {
      {"flip_sweeps=101", "parameter 'flip_sweeps'"},
      {"flip_sweeps=-1", "parameter 'flip_sweeps'"},
      {"flip_sweeps=many", "parameter 'flip_sweeps'"},
      {"smoothing_iterations=51", "parameter 'smoothing_iterations'"},
      {"output=triangles", "parameter 'output'"},
      // (cpp-httplib drops a repeated identical pair, so the repeat differs.)
      {"output=points&output=mesh", "parameter 'output': given more than once"},
  };
  for (const auto& [query, named] : cases) {
    const auto answer = post("samples=200&output=mesh&" + query, sphere);
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 400) << query;
    const auto error = proto::parse_error_body(answer->body);
    ASSERT_TRUE(error.has_value()) << answer->body;
    EXPECT_EQ(error->code, proto::error_code::kInvalidArgument) << query;
    EXPECT_NE(error->message.find(named), std::string::npos) << query << ": " << error->message;
  }
  // In range, they are taken and reported back.
  const auto accepted =
      post("samples=200&output=mesh&flip_sweeps=0&smoothing_iterations=3", sphere);
  ASSERT_TRUE(accepted);
  ASSERT_EQ(accepted->status, 202) << accepted->body;
  const auto status = proto::parse_job_status(accepted->body);
  ASSERT_TRUE(status.has_value()) << status.error().message;
  EXPECT_EQ(status->options.flip_sweeps, 0);
  EXPECT_EQ(status->options.smoothing_iterations, 3);
  const auto done = make_client().wait(status->id);
  ASSERT_TRUE(done.has_value());
  ASSERT_EQ(done->state, proto::JobState::kSucceeded)
      << (done->error ? done->error->message : std::string());
  EXPECT_EQ(done->result->mesh->flips, 0u);  // no sweep ran
}

TEST_F(RemeshApiTest, PointsOutputIsUnchanged) {
  start();
  const std::string sphere = sphere_obj();
  const auto implicit = post("samples=500&seed=9", sphere);
  const auto explicit_points = post("samples=500&seed=9&output=points", sphere);
  ASSERT_TRUE(implicit && explicit_points);
  ASSERT_EQ(implicit->status, 202) << implicit->body;
  ASSERT_EQ(explicit_points->status, 202) << explicit_points->body;
  client::Client client = make_client();
  std::vector<std::string> bytes;
  for (const auto* answer : {&implicit, &explicit_points}) {
    const auto status = proto::parse_job_status((*answer)->body);
    ASSERT_TRUE(status.has_value());
    const auto done = client.wait(status->id);
    ASSERT_TRUE(done.has_value());
    ASSERT_EQ(done->state, proto::JobState::kSucceeded);
    EXPECT_EQ(done->options.output, proto::OutputKind::kPoints);
    EXPECT_EQ(done->result->output, proto::OutputKind::kPoints);
    EXPECT_FALSE(done->result->mesh.has_value());
    EXPECT_GT(done->result->points_bytes, 0u);
    // No mesh was made.
    const auto [mesh_status, body] = get_mesh(done->id);
    EXPECT_EQ(mesh_status, 404) << body;
    EXPECT_NE(body.find("output=points"), std::string::npos) << body;
    const auto points = client.fetch_points(done->id);
    ASSERT_TRUE(points.has_value());
    bytes.push_back(*points);
  }
  ASSERT_EQ(bytes.size(), 2u);
  EXPECT_EQ(bytes[0], bytes[1]);
  // xyz, a point-set format, for points.
  const auto xyz_job = client.submit(sphere, [] {
    proto::SampleOptions xyz;
    xyz.samples = 300;
    xyz.format = proto::OutputFormat::kXyz;
    return xyz;
  }());
  ASSERT_TRUE(xyz_job.has_value()) << xyz_job.error().describe();
  const auto xyz_done = client.wait(xyz_job->id);
  ASSERT_TRUE(xyz_done.has_value());
  ASSERT_EQ(xyz_done->state, proto::JobState::kSucceeded);
  const auto xyz = client.fetch_points(xyz_job->id);
  ASSERT_TRUE(xyz.has_value());
  const auto xyz_points = core::io::read_points(*xyz);
  ASSERT_TRUE(xyz_points.has_value()) << xyz_points.error().message;
  EXPECT_EQ(xyz_points->size(), xyz_done->result->count);
}

TEST_F(RemeshApiTest, AttributesAreTransferredOntoTheMeshVertices) {
  start();
  proto::SampleOptions options = mesh_options();
  options.samples = 300;
  options.attributes = "uv,color";
  const proto::JobStatus done = run(testing::textured_quad_glb(), options);
  ASSERT_EQ(done.state, proto::JobState::kSucceeded)
      << (done.error ? done.error->message : std::string());
  EXPECT_EQ(done.result->attributes, (std::vector<std::string>{"uv", "color"}));
  EXPECT_EQ(done.result->mesh->output_topology.boundary_loops, 1u);  // the quad's border
  // The vertices as points carry them: the quad's UV is (x, 1 - y).
  client::Client client = make_client();
  const auto bytes = client.fetch_points(done.id, proto::PointFormat::kGlb);
  ASSERT_TRUE(bytes.has_value());
  const auto points = core::io::read_points(*bytes);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  ASSERT_EQ(points->size(), done.result->mesh->vertices);
  ASSERT_EQ(points->texcoords.size(), points->size());
  ASSERT_EQ(points->colors.size(), points->size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    ASSERT_NEAR(points->texcoords[i].x(), points->positions[i].x(), 1e-5) << i;
    ASSERT_NEAR(points->texcoords[i].y(), 1 - points->positions[i].y(), 1e-5) << i;
  }
  // The mesh's glb has them on its triangle primitive.
  const auto [status, glb] = get_mesh(done.id);
  ASSERT_EQ(status, 200);
  std::uint32_t length = 0;
  ASSERT_GT(glb.size(), 20u);
  std::memcpy(&length, glb.data() + 12, 4);
  const nlohmann::json json = nlohmann::json::parse(glb.substr(20, length), nullptr, false);
  ASSERT_TRUE(json.is_object());
  const nlohmann::json& primitive = json["meshes"][0]["primitives"][0];
  EXPECT_EQ(primitive.value("mode", 4), 4);  // TRIANGLES
  EXPECT_TRUE(primitive["attributes"].contains("TEXCOORD_0")) << primitive.dump();
  EXPECT_TRUE(primitive["attributes"].contains("COLOR_0")) << primitive.dump();
}

TEST_F(RemeshApiTest, SpectrumOfAMeshJobIsOfItsVertices) {
  start();
  proto::SampleOptions options = mesh_options();
  options.samples = 300;
  options.spectrum = true;
  options.runs = 2;
  const proto::JobStatus done = run(sphere_obj(), options);
  ASSERT_EQ(done.state, proto::JobState::kSucceeded)
      << (done.error ? done.error->message : std::string());
  EXPECT_TRUE(done.result->has_spectrum);
  EXPECT_TRUE(done.result->rho.has_value());
  client::Client client = make_client();
  const auto spectrum = client.fetch_spectrum(done.id);
  ASSERT_TRUE(spectrum.has_value()) << spectrum.error().describe();
  ASSERT_EQ(spectrum->runs.size(), 2u);
  // Run 0 is the job's own output: the mesh's vertices.
  EXPECT_EQ(spectrum->runs[0].point_count, done.result->mesh->vertices);
}

TEST_F(RemeshApiTest, MeshGlbDownloadsPassTheKhronosValidator) {
  BLUEDART_REQUIRE_GLTF_VALIDATOR();
  start();
  proto::SampleOptions quad = mesh_options();
  quad.samples = 300;
  quad.attributes = "all";
  const std::pair<std::string, proto::SampleOptions> jobs[] = {
      {sphere_obj(), mesh_options()}, {testing::textured_quad_glb(), quad}};
  std::vector<std::string> files;
  const std::filesystem::path folder = std::filesystem::temp_directory_path();
  for (const auto& [upload, options] : jobs) {
    const proto::JobStatus done = run(upload, options);
    ASSERT_EQ(done.state, proto::JobState::kSucceeded)
        << (done.error ? done.error->message : std::string());
    const auto [status, glb] = get_mesh(done.id, "glb");
    ASSERT_EQ(status, 200);
    files.push_back((folder / ("bluedart_remesh_api_" + done.id + ".glb")).string());
    std::ofstream(files.back(), std::ios::binary) << glb;
  }
  const testing::ValidatorRun run = testing::run_gltf_validator(files);
  for (const std::string& file : files) {
    EXPECT_NE(run.output.find(testing::validator_clean_line(file)), std::string::npos)
        << run.output;
    std::filesystem::remove(file);
  }
  EXPECT_EQ(run.status, 0) << run.output;
}

TEST_F(RemeshApiTest, RedisStoreGivesTheEmbeddedStoresMeshBytes) {
  testing::RedisServer redis;
  if (!redis.start()) GTEST_SKIP() << "redis-server did not start (scripts/install-deps.sh)";
  const std::string sphere = sphere_obj();
  proto::SampleOptions options = mesh_options();
  options.format = proto::OutputFormat::kPly;

  start();
  const proto::JobStatus reference = run(sphere, options);
  ASSERT_EQ(reference.state, proto::JobState::kSucceeded);
  const auto expected_ply = get_mesh(reference.id);
  const auto expected_obj = get_mesh(reference.id, "obj");
  ASSERT_EQ(expected_ply.first, 200);
  service_->stop();
  service_.reset();

  ServerConfig config;
  config.redis_url = redis.url();  // role all: API and worker in this process, jobs in Redis
  start(config);
  const proto::JobStatus done = run(sphere, options);
  ASSERT_EQ(done.state, proto::JobState::kSucceeded)
      << (done.error ? done.error->message : std::string());
  ASSERT_TRUE(done.result->mesh.has_value() && reference.result->mesh.has_value());
  // The report is the same but for the timings.
  proto::MeshSummary same = *reference.result->mesh;
  same.connect_ms = done.result->mesh->connect_ms;
  same.improve_ms = done.result->mesh->improve_ms;
  same.measure_ms = done.result->mesh->measure_ms;
  EXPECT_EQ(*done.result->mesh, same);
  EXPECT_EQ(get_mesh(done.id), expected_ply);         // the stored encoding
  EXPECT_EQ(get_mesh(done.id, "obj"), expected_obj);  // re-encoded from the stored mesh
}

}  // namespace
}  // namespace bluedart::server
