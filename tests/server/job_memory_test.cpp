// The per-job memory budget (--max-job-memory, issue 19) through the service with the real
// engine: a job whose estimated peak is above it is refused at submission with 422
// limit_exceeded naming the limit and its value, in the embedded store and in the Redis store;
// a job under it runs; a Redis worker with a smaller budget than its API node fails the job
// early with the same error; a two-thread job that fits only with the input's features computed
// before the domain is estimated so and runs so.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "redis_server.h"

namespace bluedart::server {
namespace {

constexpr std::size_t kBudget = std::size_t{48} << 20;  // 48 MiB

std::string sphere_obj() {
  return core::io::write_mesh_obj(core::make_shape("sphere", 24).value());
}

proto::SampleOptions samples(std::uint64_t count) {
  proto::SampleOptions options;
  options.samples = count;
  return options;
}

class JobMemoryTest : public ::testing::Test {
 protected:
  Service& start(ServerConfig config) {
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    auto service = Service::start(config);
    EXPECT_TRUE(service.has_value()) << (service ? "" : service.error());
    if (!service) throw std::runtime_error("the service did not start");
    services_.push_back(std::move(*service));
    return *services_.back();
  }
  void TearDown() override {
    for (auto& service : services_) service->stop();
  }
  static client::Client client_of(const Service& service) {
    return client::Client(testing::recorded_client_options(service.port()));
  }

  // Over the budget: 422 limit_exceeded naming the limit and its value, for points and mesh.
  static void expect_refused(const Service& service) {
    client::Client client = client_of(service);
    for (const proto::OutputKind output : {proto::OutputKind::kPoints, proto::OutputKind::kMesh}) {
      proto::SampleOptions options = samples(40000);
      options.output = output;
      const auto refused = client.submit(sphere_obj(), options);
      ASSERT_FALSE(refused.has_value());
      EXPECT_EQ(refused.error().http_status, 422) << refused.error().describe();
      EXPECT_EQ(refused.error().error.code, "limit_exceeded");
      const std::string& message = refused.error().error.message;
      EXPECT_NE(message.find("--max-job-memory"), std::string::npos) << message;
      EXPECT_NE(message.find("48.0 MiB (50331648 bytes"), std::string::npos) << message;
      EXPECT_NE(message.find("40000 samples"), std::string::npos) << message;
    }
  }

  // Under the budget: the job runs.
  static void expect_runs(const Service& service) {
    client::Client client = client_of(service);
    const auto submitted = client.submit(sphere_obj(), samples(300));
    ASSERT_TRUE(submitted.has_value()) << submitted.error().describe();
    const auto done = client.wait(submitted->id);
    ASSERT_TRUE(done.has_value());
    EXPECT_EQ(done->state, proto::JobState::kSucceeded)
        << (done->error ? done->error->message : std::string());
  }

  std::vector<std::unique_ptr<Service>> services_;
};

TEST_F(JobMemoryTest, EmbeddedStoreRefusesAJobOverTheBudgetWith422) {
  ServerConfig config;
  config.max_job_memory_bytes = kBudget;
  const Service& service = start(config);
  expect_refused(service);
  expect_runs(service);
}

TEST_F(JobMemoryTest, RedisStoreRefusesTheSameJobTheSameWay) {
  testing::RedisServer redis;
  if (!redis.start()) GTEST_SKIP() << "redis-server did not start (scripts/install-deps.sh)";
  ServerConfig config;
  config.max_job_memory_bytes = kBudget;
  config.redis_url = redis.url();  // role all: API and worker in this process
  const Service& service = start(config);
  expect_refused(service);
  expect_runs(service);
}

TEST_F(JobMemoryTest, RedisWorkerWithASmallerBudgetFailsTheJobEarly) {
  testing::RedisServer redis;
  if (!redis.start()) GTEST_SKIP() << "redis-server did not start (scripts/install-deps.sh)";
  ServerConfig api;
  api.redis_url = redis.url();
  api.role = ServerRole::kApi;  // the machine's default budget: the job is accepted
  const Service& api_node = start(api);
  ServerConfig worker = api;
  worker.role = ServerRole::kWorker;
  worker.max_job_memory_bytes = kBudget;
  start(worker);
  client::Client client = client_of(api_node);
  const auto submitted = client.submit(sphere_obj(), samples(40000));
  ASSERT_TRUE(submitted.has_value()) << submitted.error().describe();
  const auto done = client.wait(submitted->id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kFailed);
  ASSERT_TRUE(done->error.has_value());
  EXPECT_EQ(done->error->code, "limit_exceeded");
  EXPECT_NE(done->error->message.find("--max-job-memory"), std::string::npos)
      << done->error->message;
  EXPECT_NE(done->error->message.find("48.0 MiB"), std::string::npos) << done->error->message;
}

// The job's threads and budget reach both the check and the run: with two threads and a budget
// that holds the job only with the input's features computed before the domain, the service
// accepts the job, and sample() computes the features first under that budget and gives the bytes of one
// thread.
TEST_F(JobMemoryTest, TwoThreadJobThatFitsOnlyWithFeaturesFirstRuns) {
  const std::string obj = core::io::write_mesh_obj(core::make_shape("holed_box", 24).value());
  auto read = core::io::read_mesh(obj, core::io::ReadOptions{});
  ASSERT_TRUE(read.has_value());
  const core::TriangleMesh& mesh = read->mesh;  // what the service decodes
  core::SampleOptions core_options;
  core_options.target_count = 1500;
  core_options.seed = 3;
  core_options.threads = 1;
  const core::MemoryEstimate first = core::estimate_sample_memory(mesh, core_options);
  auto serial = core::sample(mesh, core_options);
  ASSERT_TRUE(serial.has_value());
  core_options.threads = 2;
  const core::MemoryEstimate beside = core::estimate_sample_memory(mesh, core_options);
  ASSERT_TRUE(beside.features_beside_domain);
  ASSERT_GT(beside.peak_bytes, first.peak_bytes);

  ServerConfig config;
  config.job_threads = 2;
  config.max_job_memory_bytes = first.peak_bytes;  // not with the features beside at all
  config.max_faces = mesh.faces.size();            // the default follows the budget: too few here
  const Service& service = start(config);
  client::Client client = client_of(service);
  proto::SampleOptions options = samples(1500);
  options.seed = 3;
  const auto submitted = client.submit(obj, options);
  ASSERT_TRUE(submitted.has_value()) << submitted.error().describe();
  const auto done = client.wait(submitted->id);
  ASSERT_TRUE(done.has_value());
  ASSERT_EQ(done->state, proto::JobState::kSucceeded)
      << (done->error ? done->error->message : std::string());
  ASSERT_TRUE(done->result.has_value());
  EXPECT_EQ(done->result->count, serial->points.size());
}

}  // namespace
}  // namespace bluedart::server
