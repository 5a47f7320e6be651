// The service with the real core engine: uploads in every input format give the same points
// as local mode for the same seed, real inputs provoke the real error statuses, many clients
// at once lose nothing, and cancellation and the time limit stop real sampling runs.

#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>
#include <vector>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "bluedart/server/service.h"
#include "crafted_draco.h"
#include "test_data.h"
#include "utf8_checks.h"

namespace bluedart::server {
namespace {

std::string shape_obj(const char* name, int resolution) {
  auto mesh = core::make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value());
  return core::io::write_mesh_obj(mesh.value_or(core::TriangleMesh{}));
}

std::string read_bytes(const std::string& path) {
  auto bytes = core::io::read_file_bytes(path, std::size_t{1} << 28);
  EXPECT_TRUE(bytes.has_value()) << path;
  return bytes.value_or("");
}

// Local mode, as the CLI does it: read_mesh, sample, encode as PLY, decode again (so both
// sides go through the same float32 encoding).
core::Result<core::PointSet> local_points(std::string_view bytes,
                                          const proto::SampleOptions& options) {
  auto loaded = core::io::read_mesh(bytes);
  if (!loaded) return std::unexpected(loaded.error());
  core::SampleOptions core_options;
  core_options.target_count = options.samples;
  core_options.seed = options.seed;
  core_options.use_features = options.features;
  core_options.use_adaptive_radius = options.adaptive;
  core_options.exact_count = options.exact;
  core_options.domain.unfolded_edges = options.unfolded;
  core_options.fill_gaps = options.fill;
  core_options.relax_sweeps = options.relax;
  auto sampled = core::sample(loaded->mesh, core_options);
  if (!sampled) return std::unexpected(sampled.error());
  auto encoded = core::io::write_points(sampled->points, core::io::Format::kPly);
  if (!encoded) return std::unexpected(encoded.error());
  return core::io::read_points(*encoded);
}

void expect_same_points(const core::PointSet& a, const core::PointSet& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 0u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.positions[i], b.positions[i]) << "point " << i;
  }
  EXPECT_EQ(a.classes, b.classes);
  EXPECT_EQ(a.radii, b.radii);
}

// True when core cannot read this format in this build yet (glTF/Draco land separately).
bool format_not_built(std::string_view bytes) {
  const auto loaded = core::io::read_mesh(bytes);
  return !loaded && loaded.error().code == core::ErrorCode::kUnsupported;
}

class EndToEndTest : public ::testing::Test {
 protected:
  void start(ServerConfig config = {}) {
    config.host = "127.0.0.1";
    config.port = 0;
    config.access_log = false;
    if (config.workers == 0) config.workers = 2;
    auto service = Service::start(config);
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
  }
  void TearDown() override {
    if (service_) service_->stop();
  }
  client::Client make_client() const {
    return client::Client(testing::recorded_client_options(service_->port()));
  }

  // Submits, waits, fetches as PLY and decodes.
  core::PointSet remote_points(client::Client& client, std::string_view bytes,
                               const proto::SampleOptions& options) {
    const auto submitted = client.submit(bytes, options);
    EXPECT_TRUE(submitted.has_value()) << (submitted ? "" : submitted.error().describe());
    if (!submitted) return {};
    const auto done = client.wait(submitted->id);
    EXPECT_TRUE(done.has_value());
    if (!done) return {};
    EXPECT_EQ(done->state, proto::JobState::kSucceeded)
        << (done->error ? done->error->message : std::string());
    const auto ply = client.fetch_points(submitted->id, proto::PointFormat::kPly);
    EXPECT_TRUE(ply.has_value()) << (ply ? "" : ply.error().describe());
    if (!ply) return {};
    auto points = core::io::read_points(*ply);
    EXPECT_TRUE(points.has_value());
    return points.value_or(core::PointSet{});
  }

  void expect_identical_to_local(std::string_view bytes, proto::SampleOptions options) {
    options.format = proto::PointFormat::kPly;
    const auto local = local_points(bytes, options);
    ASSERT_TRUE(local.has_value()) << local.error().message;
    client::Client client = make_client();
    expect_same_points(remote_points(client, bytes, options), *local);
  }

  std::unique_ptr<Service> service_;
};

TEST_F(EndToEndTest, BuiltinShapeAsObjMatchesLocalMode) {
  start();
  proto::SampleOptions options;
  options.samples = 200;
  options.seed = 5;
  expect_identical_to_local(shape_obj("cube", 8), options);
  options.seed = 6;
  options.adaptive = false;
  options.features = false;
  expect_identical_to_local(shape_obj("torus", 8), options);
  options.unfolded = true;
  expect_identical_to_local(shape_obj("torus", 8), options);
  options.relax = 2;  // the relaxation reaches the engine
  expect_identical_to_local(shape_obj("torus", 8), options);
  options.fill = false;  // and so does the gap fill's switch
  expect_identical_to_local(shape_obj("torus", 8), options);
}

TEST_F(EndToEndTest, SameSeedSameOutputDifferentSeedDifferentOutput) {
  start();
  client::Client client = make_client();
  const std::string mesh = shape_obj("cube", 6);
  proto::SampleOptions options;
  options.samples = 150;
  options.seed = 11;
  options.format = proto::PointFormat::kPly;
  const core::PointSet first = remote_points(client, mesh, options);
  const core::PointSet again = remote_points(client, mesh, options);
  expect_same_points(first, again);
  options.seed = 12;
  const core::PointSet other = remote_points(client, mesh, options);
  EXPECT_NE(first.positions, other.positions);
}

struct SharedInput {
  const char* path;
};

class SharedInputs : public EndToEndTest, public ::testing::WithParamInterface<SharedInput> {};

TEST_P(SharedInputs, MatchesLocalMode) {
  BLUEDART_REQUIRE_SHARED(path, GetParam().path);
  const std::string bytes = read_bytes(path);
  if (format_not_built(bytes)) GTEST_SKIP() << "core cannot read this format yet: " << path;
  start();
  proto::SampleOptions options;
  options.samples = 250;
  options.seed = 3;
  expect_identical_to_local(bytes, options);
}

INSTANTIATE_TEST_SUITE_P(All, SharedInputs,
                         ::testing::Values(SharedInput{"meshes/block.glb"},
                                           SharedInput{"meshes/block.draco.glb"},
                                           SharedInput{"meshes/block.drc"},
                                           SharedInput{"meshes/hourglass_ico.obj"},
                                           SharedInput{"meshes/block.off"}),
                         [](const ::testing::TestParamInfo<SharedInput>& info) {
                           std::string name = std::string(info.param.path).substr(7);
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

// A crafted Draco upload (a 32-bit count libdraco trusts) is decoded in a child under a CPU
// limit: the upload is refused with a clear error and the server goes on serving.
TEST_F(EndToEndTest, CraftedDracoUploadIsRefusedAndTheServerGoesOn) {
  start();
  client::Client client = make_client();
  const int cells = 12;
  const std::string stream = testing::textured_grid_stream(cells);
  ASSERT_FALSE(stream.empty());
  proto::SampleOptions options;
  options.samples = 60;
  int refused_for_cpu = 0;
  for (const std::string& crafted : testing::crafted_orientation_streams(stream, cells)) {
    const auto submitted = client.submit(crafted, options);
    if (submitted) {
      const auto done = client.wait(submitted->id);
      ASSERT_TRUE(done.has_value());
      continue;  // an ordinary corrupt stream that still decodes to something
    }
    ASSERT_EQ(submitted.error().kind, client::FailureKind::kApi) << submitted.error().describe();
    if (submitted.error().error.message.find("CPU time") != std::string::npos) {
      EXPECT_EQ(submitted.error().http_status, 422) << submitted.error().describe();
      ++refused_for_cpu;
    }
  }
  EXPECT_GE(refused_for_cpu, 1);
  const auto plain = client.submit(stream, options);
  ASSERT_TRUE(plain.has_value()) << plain.error().describe();
  const auto done = client.wait(plain->id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kSucceeded)
      << (done->error ? done->error->message : std::string());
}

TEST_F(EndToEndTest, DefaultOutputIsGlbWhenTheWriterIsBuilt) {
  start();
  client::Client client = make_client();
  proto::SampleOptions options;
  options.samples = 100;
  const auto submitted = client.submit(shape_obj("cube", 4), options);
  ASSERT_TRUE(submitted.has_value());
  const auto done = client.wait(submitted->id);
  ASSERT_TRUE(done.has_value());
  if (done->state == proto::JobState::kFailed && done->error &&
      done->error->code == "unsupported") {
    GTEST_SKIP() << "glb writer not built yet: " << done->error->message;
  }
  ASSERT_EQ(done->state, proto::JobState::kSucceeded);
  const auto glb = client.fetch_points(submitted->id);
  ASSERT_TRUE(glb.has_value());
  EXPECT_EQ(glb->substr(0, 4), "glTF");
  const auto points = core::io::read_points(*glb);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_EQ(points->size(), done->result->count);
}

TEST_F(EndToEndTest, SpectrumMatchesLocalAnalysisOfTheSameRuns) {
  start();
  client::Client client = make_client();
  const std::string mesh = shape_obj("cube", 4);
  proto::SampleOptions options;
  options.samples = 120;
  options.seed = 21;
  options.spectrum = true;
  options.runs = 2;
  options.format = proto::PointFormat::kPly;
  const auto submitted = client.submit(mesh, options);
  ASSERT_TRUE(submitted.has_value()) << submitted.error().describe();
  const auto done = client.wait(submitted->id);
  ASSERT_TRUE(done.has_value());
  ASSERT_EQ(done->state, proto::JobState::kSucceeded)
      << (done->error ? done->error->message : std::string());
  ASSERT_TRUE(done->result->has_spectrum);
  const auto remote = client.fetch_spectrum(submitted->id);
  ASSERT_TRUE(remote.has_value()) << remote.error().describe();

  // Local: the same runs (seed, seed + 1) through core::analyze with its defaults.
  auto loaded = core::io::read_mesh(mesh);
  ASSERT_TRUE(loaded.has_value());
  std::vector<core::PointSet> runs;
  for (int k = 0; k < options.runs; ++k) {
    core::SampleOptions sample_options;
    sample_options.target_count = options.samples;
    sample_options.seed = options.seed + static_cast<std::uint64_t>(k);
    auto sampled = core::sample(loaded->mesh, sample_options);
    ASSERT_TRUE(sampled.has_value());
    runs.push_back(std::move(sampled->points));
  }
  const auto local = core::analyze(loaded->mesh, runs);
  ASSERT_TRUE(local.has_value()) << local.error().message;
  ASSERT_EQ(remote->runs.size(), 2u);
  EXPECT_EQ(remote->grid_size, local->grid_size);
  ASSERT_EQ(remote->average.raps.size(), local->average.raps.size());
  for (std::size_t i = 0; i < local->average.raps.size(); ++i) {
    EXPECT_EQ(remote->average.raps[i], std::optional<double>(local->average.raps[i])) << i;
  }
  EXPECT_EQ(remote->average.rho, std::optional<double>(local->average.stats.rho));
  EXPECT_EQ(remote->runs[0].point_count, done->result->count);
  ASSERT_TRUE(done->result->rho.has_value());
  EXPECT_EQ(*done->result->rho, local->average.stats.rho);
}

TEST_F(EndToEndTest, UnknownFormatIs415) {
  start();
  client::Client client = make_client();
  std::string junk(512, '\0');
  for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<char>((i * 37 + 11) % 256);
  const auto status = client.submit(junk, {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 415);
  EXPECT_EQ(status.error().error.code, "unsupported");
}

TEST_F(EndToEndTest, TruncatedGlbIs422) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/block.glb");
  const std::string bytes = read_bytes(path);
  if (format_not_built(bytes)) GTEST_SKIP() << "glTF reader not built yet";
  start();
  client::Client client = make_client();
  const auto status = client.submit(std::string_view(bytes).substr(0, bytes.size() / 2), {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 422) << status.error().describe();
  EXPECT_EQ(status.error().error.code, "bad_input");
}

TEST_F(EndToEndTest, IllFormedUtf8InTheInputIsQuotedAsValidUtf8) {
  start();
  client::Client client = make_client();
  const auto status = client.submit(testing::invalid_utf8_glb(), {});
  ASSERT_FALSE(status.has_value());
  // The client decodes the body strictly: an ill-formed message would not parse as an API error.
  EXPECT_EQ(status.error().http_status, 422) << status.error().describe();
  EXPECT_EQ(status.error().error.code, "bad_input");
  EXPECT_NE(status.error().error.message.find("\xEF\xBF\xBD"), std::string::npos)
      << status.error().error.message;
}

TEST_F(EndToEndTest, BrokenObjIs422WithTheReason) {
  start();
  client::Client client = make_client();
  const auto status = client.submit("v 0 0 0\nv 1 0 0\nf 1 2 7\n", {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 422) << status.error().describe();
  EXPECT_FALSE(status.error().error.message.empty());
}

TEST_F(EndToEndTest, TooManyFacesIs422WithTheLimit) {
  ServerConfig config;
  config.max_faces = 100;
  start(config);
  client::Client client = make_client();
  const auto status = client.submit(shape_obj("cube", 8), {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 422);
  EXPECT_EQ(status.error().error.code, "limit_exceeded");
  EXPECT_NE(status.error().error.message.find("100"), std::string::npos)
      << status.error().error.message;
}

TEST_F(EndToEndTest, EightClientsTimesTenJobsAllCorrectNoneLostNo5xx) {
  ServerConfig config;
  config.workers = 2;
  config.queue_capacity = 100;
  start(config);
  const std::string mesh = shape_obj("cube", 4);
  constexpr int kSeeds = 3;
  std::map<int, core::PointSet> reference;
  for (int seed = 0; seed < kSeeds; ++seed) {
    proto::SampleOptions options;
    options.samples = 60;
    options.seed = static_cast<std::uint64_t>(seed);
    auto local = local_points(mesh, options);
    ASSERT_TRUE(local.has_value()) << local.error().message;
    reference[seed] = std::move(*local);
  }
  constexpr int kClients = 8;
  constexpr int kJobs = 10;
  std::atomic<int> correct{0};
  std::atomic<int> server_errors{0};
  std::atomic<int> other_failures{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      client::Client client = make_client();
      std::vector<std::pair<std::string, int>> jobs;
      for (int j = 0; j < kJobs; ++j) {
        proto::SampleOptions options;
        options.samples = 60;
        options.seed = static_cast<std::uint64_t>((c * kJobs + j) % kSeeds);
        options.format = proto::PointFormat::kPly;
        const auto submitted = client.submit(mesh, options);
        if (!submitted) {
          (submitted.error().http_status >= 500 ? server_errors : other_failures)++;
          continue;
        }
        jobs.emplace_back(submitted->id, static_cast<int>(options.seed));
      }
      for (const auto& [id, seed] : jobs) {
        const auto done = client.wait(id);
        if (!done || done->state != proto::JobState::kSucceeded) {
          ((done ? 0 : done.error().http_status) >= 500 ? server_errors : other_failures)++;
          continue;
        }
        const auto ply = client.fetch_points(id);
        if (!ply) {
          (ply.error().http_status >= 500 ? server_errors : other_failures)++;
          continue;
        }
        const auto points = core::io::read_points(*ply);
        if (points && points->positions == reference[seed].positions) {
          ++correct;
        } else {
          ++other_failures;
        }
      }
    });
  }
  for (auto& thread : clients) thread.join();
  EXPECT_EQ(server_errors, 0);
  EXPECT_EQ(other_failures, 0);
  EXPECT_EQ(correct, kClients * kJobs);
  const auto metrics = make_client().metrics();
  ASSERT_TRUE(metrics.has_value());
  EXPECT_NE(metrics->find("bluedart_jobs_finished_total{state=\"succeeded\"} 80"),
            std::string::npos);
}

TEST_F(EndToEndTest, CancelStopsARealRunMidJob) {
  start();
  client::Client client = make_client();
  proto::SampleOptions options;
  options.samples = 8000;
  const auto submitted = client.submit(shape_obj("sphere", 24), options);
  ASSERT_TRUE(submitted.has_value()) << submitted.error().describe();
  auto running = client.status(submitted->id);
  while (running && running->state == proto::JobState::kQueued) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    running = client.status(submitted->id);
  }
  ASSERT_TRUE(running.has_value());
  ASSERT_EQ(running->state, proto::JobState::kRunning) << "the job finished before the cancel";
  const auto cancelled = client.cancel(submitted->id);
  ASSERT_TRUE(cancelled.has_value()) << cancelled.error().describe();
  const auto done = client.wait(submitted->id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kCancelled);
  EXPECT_LT(done->progress, 1.0);
  EXPECT_FALSE(done->result.has_value());
}

TEST_F(EndToEndTest, RealRunOverTheTimeLimitFails) {
  ServerConfig config;
  config.job_timeout = std::chrono::milliseconds(5);
  start(config);
  client::Client client = make_client();
  proto::SampleOptions options;
  options.samples = 500;
  const auto submitted = client.submit(shape_obj("torus", 8), options);
  ASSERT_TRUE(submitted.has_value());
  const auto done = client.wait(submitted->id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kFailed);
  ASSERT_TRUE(done->error.has_value());
  EXPECT_EQ(done->error->code, "timeout");
}

}  // namespace
}  // namespace bluedart::server
