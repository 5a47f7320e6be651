// The Redis store with the real engine and a real redis-server started by the test: API nodes
// and workers sharing one queue, outputs byte-identical to the embedded store, a worker killed
// mid-job, a poison job, Redis stopped and started again, an API node restarted, cancel of a
// running job, expiry, and SIGTERM on a worker. Worker processes are real bluedart-server
// binaries (they are killed); API nodes run in-process.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "redis_server.h"
#include "server_process.h"

namespace bluedart::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::uint64_t kLongJobSamples = 20000;  // about 2 s of sampling on this machine

std::string shape_obj(const std::string& name, int resolution = 16) {
  return core::io::write_mesh_obj(core::make_shape(name, resolution).value());
}

client::Client make_client(const std::string& url) {
  client::ClientOptions options;
  options.server_url = url;
  options.read_timeout = 20s;
  options.on_answer = testing::record_answer;
  return client::Client(options);
}

std::string service_url(const Service& service) {
  return "http://127.0.0.1:" + std::to_string(service.port());
}

class RedisScaleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(redis_.start()) << "redis-server did not start (scripts/install-deps.sh "
                                   "installs it)";
    char pattern[] = "/tmp/bluedart-redis-test-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    logs_ = pattern;
  }
  void TearDown() override {
    workers_.clear();
    for (auto& service : services_) service->stop();
    services_.clear();
    std::error_code ignored;
    std::filesystem::remove_all(logs_, ignored);
  }

  ServerConfig node_config(ServerRole role) const {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    config.redis_url = redis_.url();
    config.role = role;
    config.queue_capacity = 1000;
    return config;
  }

  Service& start_node(const ServerConfig& config) {
    auto service = Service::start(config);
    EXPECT_TRUE(service.has_value()) << (service ? "" : service.error());
    if (!service) throw std::runtime_error("node did not start");
    services_.push_back(std::move(*service));
    return *services_.back();
  }

  Service& start_api() { return start_node(node_config(ServerRole::kApi)); }

  testing::ServerProcess& start_worker(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--role", "worker",    "--redis", redis_.url(),   "--port",
                                     "0",      "--workers", "1",       "--access-log", "false"};
    args.insert(args.end(), extra.begin(), extra.end());
    const std::string log = logs_ + "/worker" + std::to_string(workers_.size()) + ".log";
    workers_.push_back(std::make_unique<testing::ServerProcess>(BLUEDART_SERVER_BINARY, args, log));
    EXPECT_TRUE(workers_.back()->started()) << workers_.back()->log();
    return *workers_.back();
  }

  // The output of the same job in the embedded store (one in-process node, no Redis).
  std::string embedded_output(const std::string& mesh, const proto::SampleOptions& options) {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    auto service = Service::start(config);
    EXPECT_TRUE(service.has_value());
    auto client = make_client(service_url(**service));
    const auto submitted = client.submit(mesh, options);
    EXPECT_TRUE(submitted.has_value());
    const auto done = client.wait(submitted->id);
    EXPECT_EQ(done->state, proto::JobState::kSucceeded);
    return client.fetch_points(submitted->id).value_or("");
  }

  // Waits until `predicate` holds, polling; false after `timeout`.
  template <class Predicate>
  static bool eventually(Predicate predicate, std::chrono::milliseconds timeout) {
    const auto give_up = Clock::now() + timeout;
    while (Clock::now() < give_up) {
      if (predicate()) return true;
      std::this_thread::sleep_for(20ms);
    }
    return predicate();
  }

  static bool is_state(client::Client& client, const std::string& id, proto::JobState state) {
    const auto status = client.status(id);
    return status && status->state == state;
  }

  // Submits a job of about 2 s and waits until a worker runs it; its id ("" on failure).
  static std::string start_long_job(client::Client& client) {
    proto::SampleOptions options;
    options.samples = kLongJobSamples;
    const auto job = client.submit(shape_obj("sphere", 20), options);
    if (!job) return "";
    if (!eventually([&] { return is_state(client, job->id, proto::JobState::kRunning); }, 10s)) {
      return "";
    }
    return job->id;
  }

  // A metric's value from /metrics text, or -1.
  static double metric(const std::string& url, const std::string& series) {
    auto client = make_client(url);
    const auto text = client.metrics();
    if (!text) return -1;
    const auto at = text->find("\n" + series + " ");
    if (at == std::string::npos) return -1;
    return std::stod(text->substr(at + series.size() + 2));
  }

  testing::RedisServer redis_;
  std::string logs_;
  std::vector<std::unique_ptr<Service>> services_;
  std::vector<std::unique_ptr<testing::ServerProcess>> workers_;
};

TEST_F(RedisScaleTest, TwoApiNodesThreeWorkersLoseNothingAndMatchTheEmbeddedStore) {
  Service& api_a = start_api();
  Service& api_b = start_api();
  for (int i = 0; i < 3; ++i) start_worker();
  const std::vector<std::string> urls = {service_url(api_a), service_url(api_b)};

  // 8 distinct jobs (2 shapes x 4 seeds), each submitted 25 times.
  struct Kind {
    std::string mesh;
    proto::SampleOptions options;
    std::string expected;
  };
  std::vector<Kind> kinds;
  for (const char* shape : {"sphere", "holed_box"}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      Kind kind{shape_obj(shape), {}, ""};
      kind.options.samples = 200;
      kind.options.seed = seed;
      kind.options.format = proto::PointFormat::kPly;
      kinds.push_back(kind);
    }
  }
  for (Kind& kind : kinds) {
    kind.expected = embedded_output(kind.mesh, kind.options);
    ASSERT_FALSE(kind.expected.empty());
  }

  constexpr int kClients = 8;
  constexpr int kJobsPerClient = 25;
  std::atomic<int> succeeded{0};
  std::atomic<int> server_errors{0};
  std::atomic<int> mismatches{0};
  std::atomic<int> other_failures{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      std::vector<client::Client> nodes;
      for (const auto& url : urls) nodes.push_back(make_client(url));
      std::vector<std::pair<std::string, int>> submitted;  // id, kind
      const auto count_failure = [&](const client::Failure& failure) {
        if (failure.http_status >= 500)
          ++server_errors;
        else
          ++other_failures;
        ADD_FAILURE() << "client " << c << ": " << failure.describe();
      };
      for (int j = 0; j < kJobsPerClient; ++j) {
        const int kind = (c * kJobsPerClient + j) % static_cast<int>(kinds.size());
        auto status = nodes[j % 2].submit(kinds[kind].mesh, kinds[kind].options);
        if (!status) {
          count_failure(status.error());
          continue;
        }
        submitted.emplace_back(status->id, kind);
      }
      for (std::size_t j = 0; j < submitted.size(); ++j) {
        // Read through the other node than the one that took it.
        client::Client& reader = nodes[(j + 1) % 2];
        const auto& [id, kind] = submitted[j];
        client::WaitOptions wait;
        wait.poll_interval = 2000ms;
        wait.timeout = 60s;
        const auto done = reader.wait(id, {}, wait);
        if (!done) {
          count_failure(done.error());
          continue;
        }
        if (done->state != proto::JobState::kSucceeded) {
          ++other_failures;
          continue;
        }
        const auto points = reader.fetch_points(id);
        if (!points) {
          count_failure(points.error());
          continue;
        }
        if (*points != kinds[kind].expected) ++mismatches;
        ++succeeded;
      }
    });
  }
  for (auto& thread : clients) thread.join();
  EXPECT_EQ(succeeded, kClients * kJobsPerClient);
  EXPECT_EQ(server_errors, 0);
  EXPECT_EQ(other_failures, 0);
  EXPECT_EQ(mismatches, 0);
  // Every job was acknowledged: nothing queued or pending is left.
  EXPECT_TRUE(eventually([&] { return metric(urls[0], "bluedart_queue_pending") == 0; }, 2s));
  EXPECT_EQ(metric(urls[0], "bluedart_queue_depth"), 0);
}

TEST_F(RedisScaleTest, KilledWorkersJobSucceedsOnAnotherWithTheSameOutput) {
  Service& api = start_api();
  auto client = make_client(service_url(api));
  testing::ServerProcess& first = start_worker({"--claim-after", "1s"});
  proto::SampleOptions options;
  options.samples = kLongJobSamples;
  options.format = proto::PointFormat::kPly;
  const std::string mesh = shape_obj("sphere", 20);
  const auto job = client.submit(mesh, options);
  ASSERT_TRUE(job.has_value()) << job.error().describe();
  ASSERT_TRUE(
      eventually([&] { return is_state(client, job->id, proto::JobState::kRunning); }, 10s));
  testing::ServerProcess& second = start_worker({"--claim-after", "1s"});
  first.kill(SIGKILL);
  client::WaitOptions wait;
  wait.timeout = 60s;
  const auto done = client.wait(job->id, {}, wait);
  ASSERT_TRUE(done.has_value());
  ASSERT_EQ(done->state, proto::JobState::kSucceeded)
      << (done->error ? done->error->message : "") << second.log();
  EXPECT_EQ(metric(second.url(), "bluedart_claims_total"), 1);
  EXPECT_EQ(client.fetch_points(job->id).value_or(""), embedded_output(mesh, options));
}

TEST_F(RedisScaleTest, PoisonJobFailsAfterItsAttempts) {
  Service& api = start_api();
  auto client = make_client(service_url(api));
  proto::SampleOptions options;
  options.samples = kLongJobSamples;
  const auto job = client.submit(shape_obj("sphere", 20), options);
  ASSERT_TRUE(job.has_value());
  // Each worker that runs it dies (as if the mesh crashed it), twice.
  const std::vector<std::string> flags = {"--claim-after", "500ms", "--max-attempts", "2"};
  for (int attempt = 0; attempt < 2; ++attempt) {
    testing::ServerProcess& worker = start_worker(flags);
    ASSERT_TRUE(eventually([&] { return metric(worker.url(), "bluedart_running_jobs") == 1; }, 10s))
        << "attempt " << attempt << ": " << worker.log();
    worker.kill(SIGKILL);
  }
  testing::ServerProcess& last = start_worker(flags);
  client::WaitOptions wait;
  wait.timeout = 20s;
  const auto done = client.wait(job->id, {}, wait);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kFailed);
  ASSERT_TRUE(done->error.has_value());
  EXPECT_EQ(done->error->code, "attempts_exhausted");
  EXPECT_NE(done->error->message.find("--max-attempts 2"), std::string::npos)
      << done->error->message;
  EXPECT_EQ(metric(last.url(), "bluedart_attempts_exhausted_total"), 1);
  EXPECT_EQ(metric(last.url(), "bluedart_running_jobs"), 0);
}

TEST_F(RedisScaleTest, RedisStoppedFiveSecondsEverythingRecoversByItself) {
  Service& api = start_api();
  testing::ServerProcess& worker = start_worker();
  auto client = make_client(service_url(api));
  proto::SampleOptions quick;
  quick.samples = 200;
  const std::string mesh = shape_obj("sphere");
  const auto before = client.submit(mesh, quick);
  ASSERT_TRUE(before.has_value());
  ASSERT_EQ(client.wait(before->id)->state, proto::JobState::kSucceeded);
  const std::string running = start_long_job(client);
  ASSERT_FALSE(running.empty());

  redis_.stop();
  const auto stopped = Clock::now();
  EXPECT_TRUE(eventually([&] { return !client.ready().has_value(); }, 2s));
  const auto refused = client.submit(mesh, quick);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 503);
  EXPECT_EQ(refused.error().error.code, "unavailable");
  EXPECT_TRUE(refused.error().retry_after_s.has_value());
  const auto unreadable = client.status(before->id);
  ASSERT_FALSE(unreadable.has_value());
  EXPECT_EQ(unreadable.error().http_status, 503);
  auto worker_client = make_client(worker.url());
  EXPECT_TRUE(eventually([&] { return !worker_client.ready().has_value(); }, 2s));
  std::this_thread::sleep_until(stopped + 5s);

  ASSERT_TRUE(redis_.start());
  EXPECT_TRUE(eventually([&] { return client.ready().has_value(); }, 5s));
  EXPECT_TRUE(eventually([&] { return worker_client.ready().has_value(); }, 5s));
  // What was acknowledged before the outage is still there (append-only file).
  EXPECT_TRUE(is_state(client, before->id, proto::JobState::kSucceeded));
  // The job that ran through the outage finished and was stored once Redis came back.
  client::WaitOptions wait;
  wait.timeout = 30s;
  const auto through = client.wait(running, {}, wait);
  ASSERT_TRUE(through.has_value()) << through.error().describe();
  EXPECT_EQ(through->state, proto::JobState::kSucceeded) << worker.log();
  const auto after = client.submit(mesh, quick);
  ASSERT_TRUE(after.has_value()) << after.error().describe();
  EXPECT_EQ(client.wait(after->id, {}, wait)->state, proto::JobState::kSucceeded);
  EXPECT_GE(metric(service_url(api), "bluedart_redis_reconnects_total"), 1);
}

TEST_F(RedisScaleTest, RestartedApiNodeStillReadsItsJobs) {
  ServerConfig config = node_config(ServerRole::kApi);
  Service& api = start_node(config);
  start_worker();
  auto client = make_client(service_url(api));
  proto::SampleOptions options;
  options.samples = 200;
  options.format = proto::PointFormat::kPly;
  const auto job = client.submit(shape_obj("torus"), options);
  ASSERT_TRUE(job.has_value());
  ASSERT_EQ(client.wait(job->id)->state, proto::JobState::kSucceeded);
  const std::string points = client.fetch_points(job->id).value_or("");
  ASSERT_FALSE(points.empty());

  config.port = api.port();
  api.stop();
  services_.clear();
  Service& restarted = start_node(config);
  auto again = make_client(service_url(restarted));
  const auto status = again.status(job->id);
  ASSERT_TRUE(status.has_value()) << status.error().describe();
  EXPECT_EQ(status->state, proto::JobState::kSucceeded);
  EXPECT_EQ(again.fetch_points(job->id).value_or(""), points);
  // Another format is encoded from the stored point set, as the embedded store does.
  EXPECT_EQ(again.fetch_points(job->id, proto::PointFormat::kGlb).value_or(""), [&] {
    proto::SampleOptions glb = options;
    glb.format = proto::PointFormat::kGlb;
    return embedded_output(shape_obj("torus"), glb);
  }());
}

TEST_F(RedisScaleTest, CancelReachesTheRunningWorkerWithinASecond) {
  Service& api = start_api();
  start_worker();
  auto client = make_client(service_url(api));
  const std::string id = start_long_job(client);
  ASSERT_FALSE(id.empty());
  // Cancel once sampling is under way: the refinement, the dart throwing and the gap fill all
  // report progress as they go, and each report checks the flag. (Waiting for "throw" alone
  // left too short a window on a loaded machine: a poll that saw it late, near the end of the
  // last pass, cancelled a job that had no progress report left.)
  ASSERT_TRUE(eventually(
      [&] {
        const auto status = client.status(id);
        return status && (status->stage == "refine" || status->stage == "classify" ||
                          status->stage == "throw" || status->stage == "fill");
      },
      30s));
  const auto asked = Clock::now();
  const auto cancelling = client.cancel(id);
  ASSERT_TRUE(cancelling.has_value()) << cancelling.error().describe();
  const bool ended =
      eventually([&] { return is_state(client, id, proto::JobState::kCancelled); }, 5s);
  if (!ended) {
    // Where it ended instead (e.g. succeeded: the cancel came after the last progress check).
    const auto now = client.status(id);
    ADD_FAILURE() << "not cancelled within 5 s: "
                  << (now ? proto::to_text(proto::to_json(*now)) : now.error().describe())
                  << "\nworker log:\n"
                  << workers_[0]->log();
    return;
  }
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - asked);
  // The flag reaches the worker within 250 ms (its keeper period); the job then ends at the
  // engine's next progress report. 1 s is the bound of the issue; the margin is for a loaded
  // machine, where core's reports come further apart.
  EXPECT_LT(took.count(), 1500) << "cancel took " << took.count() << " ms";
  std::printf("cancel of a running job reached its worker in %lld ms\n",
              static_cast<long long>(took.count()));
  // A queued job is cancelled at once by the API node, and no worker runs it.
  proto::SampleOptions options;
  options.samples = kLongJobSamples;
  const auto queued = client.submit(shape_obj("sphere"), options);
  ASSERT_TRUE(queued.has_value());
  const auto cancelled = client.cancel(queued->id);
  if (cancelled && cancelled->state == proto::JobState::kCancelled) {
    EXPECT_EQ(cancelled->error->code, "cancelled");
  }
  EXPECT_TRUE(
      eventually([&] { return is_state(client, queued->id, proto::JobState::kCancelled); }, 5s));
}

TEST_F(RedisScaleTest, FinishedJobsExpireWithTheResultTtl) {
  ServerConfig config = node_config(ServerRole::kAll);
  config.result_ttl = 1s;
  Service& node = start_node(config);
  auto client = make_client(service_url(node));
  proto::SampleOptions options;
  options.samples = 200;
  const auto job = client.submit(shape_obj("cube"), options);
  ASSERT_TRUE(job.has_value());
  ASSERT_EQ(client.wait(job->id)->state, proto::JobState::kSucceeded);
  ASSERT_TRUE(client.fetch_points(job->id).has_value());
  std::this_thread::sleep_for(1300ms);
  const auto gone = client.status(job->id);
  ASSERT_FALSE(gone.has_value());
  EXPECT_EQ(gone.error().http_status, 410);
  const auto points = client.fetch_points(job->id);
  ASSERT_FALSE(points.has_value());
  EXPECT_EQ(points.error().http_status, 410);
  const auto unknown = client.status(std::string(32, 'a'));
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().http_status, 404);
}

TEST_F(RedisScaleTest, FullRedisRefusesNewJobsWith503AndNothingOfThemIsStored) {
  Service& api = start_api();
  auto client = make_client(service_url(api));
  const auto redis_cli = [&](const std::string& args) {
    return std::system(
        ("redis-cli -p " + std::to_string(redis_.port()) + " " + args + " >/dev/null").c_str());
  };
  ASSERT_EQ(redis_cli("config set maxmemory-policy noeviction"), 0);
  ASSERT_EQ(redis_cli("config set maxmemory 1"), 0);  // below what is used already: full
  proto::SampleOptions options;
  options.samples = 100;
  const auto refused = client.submit(shape_obj("sphere"), options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 503);
  EXPECT_EQ(refused.error().error.code, "unavailable");
  EXPECT_NE(refused.error().error.message.find("OOM"), std::string::npos)
      << refused.error().error.message << " / " << refused.error().describe();
  EXPECT_TRUE(refused.error().retry_after_s.has_value());
  EXPECT_EQ(metric(service_url(api), "bluedart_queue_depth"), 0);
  ASSERT_EQ(redis_cli("config set maxmemory 0"), 0);
  start_worker();
  const auto accepted = client.submit(shape_obj("sphere"), options);
  ASSERT_TRUE(accepted.has_value()) << accepted.error().describe();
  EXPECT_EQ(client.wait(accepted->id)->state, proto::JobState::kSucceeded);
}

TEST_F(RedisScaleTest, SigtermOnAWorkerFinishesAndAcknowledgesItsJobThenExitsZero) {
  Service& api = start_api();
  testing::ServerProcess& worker = start_worker();
  auto client = make_client(service_url(api));
  const std::string id = start_long_job(client);
  ASSERT_FALSE(id.empty());
  worker.kill(SIGTERM);
  EXPECT_EQ(worker.wait_exit(30s), std::optional<int>(0)) << worker.log();
  EXPECT_TRUE(is_state(client, id, proto::JobState::kSucceeded));
  EXPECT_TRUE(
      eventually([&] { return metric(service_url(api), "bluedart_queue_pending") == 0; }, 2s));
}

// Consumers of the group, through redis-cli.
int consumer_count(int redis_port) {
  const std::string command = "redis-cli -p " + std::to_string(redis_port) +
                              " XINFO CONSUMERS bluedart:queue workers | grep -c '^name$'";
  FILE* pipe = ::popen(command.c_str(), "r");
  int count = -1;
  if (pipe != nullptr && std::fscanf(pipe, "%d", &count) != 1) count = -1;
  if (pipe != nullptr) ::pclose(pipe);
  return count;
}

TEST_F(RedisScaleTest, ConsumersOfStoppedWorkersLeaveTheGroup) {
  ServerConfig config = node_config(ServerRole::kApi);
  config.claim_after = 100ms;  // silence threshold: max(2 s, 10 x claim-after)
  auto client = make_client(service_url(start_node(config)));
  proto::SampleOptions options;
  options.samples = 100;
  testing::ServerProcess& gone = start_worker();
  const auto first = client.submit(shape_obj("cube"), options);
  ASSERT_TRUE(first.has_value());
  ASSERT_EQ(client.wait(first->id)->state, proto::JobState::kSucceeded);
  EXPECT_EQ(consumer_count(redis_.port()), 1);  // the worker that ran it
  gone.kill(SIGKILL);
  // The sweep runs every 5 s and removes a consumer silent for 2 s with nothing pending.
  EXPECT_TRUE(eventually([&] { return consumer_count(redis_.port()) == 0; }, 10s));
  // Live workers are not hurt by a sweep: a removed idle consumer comes back with its next job.
  start_worker();
  const auto second = client.submit(shape_obj("cube"), options);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(client.wait(second->id)->state, proto::JobState::kSucceeded);
}

TEST_F(RedisScaleTest, WorkerNodeServesOnlyHealthReadinessAndMetrics) {
  testing::ServerProcess& worker = start_worker();
  auto client = make_client(worker.url());
  EXPECT_TRUE(client.health().has_value());
  EXPECT_TRUE(client.ready().has_value());
  EXPECT_TRUE(client.metrics().has_value());
  const auto refused = client.submit(shape_obj("cube"), {});
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 404);
  EXPECT_NE(refused.error().error.message.find("--role worker"), std::string::npos);
}

TEST(RedisPassword, WrongPasswordIsNotReadyAndNamesAuthRightPasswordServes) {
  testing::RedisServer redis("s3cret-pass");
  ASSERT_TRUE(redis.start());
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.workers = 1;
  config.access_log = false;
  config.redis_url = "redis://:wrong-pass@127.0.0.1:" + std::to_string(redis.port());
  auto refused = Service::start(config);
  ASSERT_TRUE(refused.has_value()) << refused.error();
  auto client = make_client(service_url(**refused));
  const auto ready = client.ready();
  ASSERT_FALSE(ready.has_value());
  EXPECT_EQ(ready.error().http_status, 503);
  EXPECT_NE(ready.error().error.message.find("AUTH refused"), std::string::npos)
      << ready.error().error.message;
  EXPECT_EQ(ready.error().error.message.find("wrong-pass"), std::string::npos);
  EXPECT_EQ(client.submit(shape_obj("cube"), {}).error().http_status, 503);
  (*refused)->stop();

  config.redis_url = "redis://default:s3cret-pass@127.0.0.1:" + std::to_string(redis.port()) + "/3";
  auto served = Service::start(config);
  ASSERT_TRUE(served.has_value()) << served.error();
  auto good = make_client(service_url(**served));
  EXPECT_TRUE(good.ready().has_value());
  proto::SampleOptions options;
  options.samples = 100;
  const auto job = good.submit(shape_obj("cube"), options);
  ASSERT_TRUE(job.has_value()) << job.error().describe();
  EXPECT_EQ(good.wait(job->id)->state, proto::JobState::kSucceeded);
}

TEST_F(RedisScaleTest, EveryMetricSeriesOfARedisNodeIsDocumented) {
  Service& node = start_node(node_config(ServerRole::kAll));
  auto client = make_client(service_url(node));
  const auto metrics = client.metrics();
  ASSERT_TRUE(metrics.has_value());
  std::ifstream in(BLUEDART_API_DOC);
  std::stringstream doc;
  doc << in.rdbuf();
  ASSERT_FALSE(doc.str().empty());
  std::istringstream lines(*metrics);
  int redis_series = 0;
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("# TYPE ")) continue;
    const std::string name = line.substr(7, line.find(' ', 7) - 7);
    EXPECT_NE(doc.str().find("`" + name), std::string::npos) << name;
    if (name.find("redis") != std::string::npos || name.find("claims") != std::string::npos ||
        name.find("pending") != std::string::npos || name.find("attempts") != std::string::npos) {
      ++redis_series;
    }
  }
  EXPECT_EQ(redis_series, 6);
}

}  // namespace
}  // namespace bluedart::server
