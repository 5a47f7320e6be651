// Redis store benchmark: per-job overhead of the Redis store over the embedded store (one job
// at a time, interleaved pairs, same mesh and seed; target: within 10 ms plus the upload's
// transfer), jobs per second with 1 and 2 worker processes against the embedded store with 1 and
// 2 worker threads in the same run, and Redis memory per queued job and per kept result. Starts
// its own redis-server on a free loopback port (as the tests do). Prints Markdown tables; the
// README's figures come from here.
//
// usage: bluedart_redis_bench [--repeats R] [--jobs J] [--samples N]

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "redis_server.h"
#include "server_process.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace bluedart;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

int arg_value(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == name) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

client::Client make_client(int port) {
  client::ClientOptions options;
  options.server_url = "http://127.0.0.1:" + std::to_string(port);
  options.read_timeout = std::chrono::seconds(60);
  return client::Client(options);
}

// Where the time of one job went, ms.
struct JobTimes {
  double total = 0;
  double submit = 0;    // POST answered (upload stored)
  double wait = 0;      // until the status says succeeded
  double fetch = 0;     // GET points
  double run = 0;       // the worker's running time (status timings.running_ms)
  double plumbing = 0;  // total minus decode + sample + encode: what the store itself costs
};

// One job end to end: submit, wait (long polls), fetch the points.
std::optional<JobTimes> one_job(client::Client& client, const std::string& mesh,
                                const proto::SampleOptions& options) {
  JobTimes times;
  const auto start = Clock::now();
  const auto submitted = client.submit(mesh, options);
  if (!submitted) {
    std::fprintf(stderr, "submit: %s\n", submitted.error().describe().c_str());
    return std::nullopt;
  }
  const auto accepted = Clock::now();
  client::WaitOptions wait;
  wait.poll_interval = std::chrono::milliseconds(5000);
  const auto done = client.wait(submitted->id, {}, wait);
  if (!done || done->state != proto::JobState::kSucceeded) return std::nullopt;
  const auto finished = Clock::now();
  if (!client.fetch_points(submitted->id)) return std::nullopt;
  const auto fetched = Clock::now();
  times.total = ms_between(start, fetched);
  times.submit = ms_between(start, accepted);
  times.wait = ms_between(accepted, finished);
  times.fetch = ms_between(finished, fetched);
  times.run = done->timings.running_ms;
  times.plumbing =
      times.total - (done->timings.decode_ms + done->timings.sample_ms + done->timings.encode_ms);
  return times;
}

// `jobs` jobs from 4 clients at once; jobs per second over the wall time.
double throughput(int port, int jobs, const std::string& mesh,
                  const proto::SampleOptions& options) {
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  constexpr int kClients = 4;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      auto client = make_client(port);
      for (int j = c; j < jobs; j += kClients) one_job(client, mesh, options);
    });
  }
  for (auto& thread : threads) thread.join();
  return jobs / (ms_between(start, Clock::now()) / 1000.0);
}

std::unique_ptr<server::Service> start_service(const server::ServerConfig& config) {
  auto service = server::Service::start(config);
  if (!service) {
    std::fprintf(stderr, "cannot start a node: %s\n", service.error().c_str());
    std::exit(1);
  }
  return std::move(*service);
}

// used_memory of INFO memory, through redis-cli.
long long redis_used_memory(int port) {
  const std::string command = "redis-cli -p " + std::to_string(port) +
                              " info memory | sed -n 's/^used_memory:\\([0-9]*\\).*/\\1/p'";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  long long value = -1;
  if (std::fscanf(pipe, "%lld", &value) != 1) value = -1;
  ::pclose(pipe);
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = arg_value(argc, argv, "--repeats", 21);
  const int jobs = arg_value(argc, argv, "--jobs", 60);
  const int samples = arg_value(argc, argv, "--samples", 200);

  testing::RedisServer redis("", "everysec");
  if (!redis.start()) {
    std::fprintf(stderr, "redis-server did not start (scripts/install-deps.sh installs it)\n");
    return 1;
  }
  char logs[] = "/tmp/bluedart-redis-bench-XXXXXX";
  if (::mkdtemp(logs) == nullptr) return 1;

  const std::string mesh = core::io::write_mesh_obj(core::make_shape("torus", 8).value());
  proto::SampleOptions options;
  options.samples = static_cast<std::uint64_t>(samples);
  options.seed = 7;
  options.format = proto::PointFormat::kPly;

  server::ServerConfig embedded;
  embedded.port = 0;
  embedded.access_log = false;
  embedded.queue_capacity = 10000;
  embedded.workers = 1;
  server::ServerConfig shared = embedded;
  shared.redis_url = redis.url();

  std::printf(
      "bluedart Redis store benchmark: torus (OBJ, 512 faces, %zu bytes), %d samples, "
      "PLY output\n\n",
      mesh.size(), samples);

  // 1. Per-job overhead, one job at a time, interleaved pairs, against Redis with the
  // append-only file synced every second (the compose setting) and on every write.
  testing::RedisServer redis_always("", "always");
  if (!redis_always.start()) return 1;
  std::printf(
      "Per-job overhead (one job at a time, %d interleaved pairs, medians; one node "
      "with 1 worker thread each)\n",
      repeats);
  std::printf(
      "| store | total ms | submit ms | wait ms | fetch ms | worker running ms | "
      "plumbing ms | paired diff ms | plumbing diff ms |\n"
      "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const auto& [label, url] : {std::pair{"redis, appendfsync everysec", redis.url()},
                                   std::pair{"redis, appendfsync always", redis_always.url()}}) {
    server::ServerConfig config = shared;
    config.redis_url = url;
    auto local = start_service(embedded);
    auto remote = start_service(config);
    auto local_client = make_client(local->port());
    auto remote_client = make_client(remote->port());
    one_job(local_client, mesh, options);
    one_job(remote_client, mesh, options);
    std::vector<JobTimes> local_runs;
    std::vector<JobTimes> remote_runs;
    std::vector<double> diff_ms;
    std::vector<double> plumbing_diff_ms;
    for (int r = 0; r < repeats; ++r) {
      const auto a = one_job(local_client, mesh, options);
      const auto b = one_job(remote_client, mesh, options);
      if (!a || !b) return 1;
      local_runs.push_back(*a);
      remote_runs.push_back(*b);
      diff_ms.push_back(b->total - a->total);
      plumbing_diff_ms.push_back(b->plumbing - a->plumbing);
    }
    const auto column = [](const std::vector<JobTimes>& runs, double JobTimes::*field) {
      std::vector<double> values;
      for (const JobTimes& run : runs) values.push_back(run.*field);
      return median(values);
    };
    // sample() itself varies by tens of ms between runs on a shared machine; the plumbing
    // (end to end minus the server's decode + sample + encode) takes that noise out.
    for (const auto& [name, runs] :
         {std::pair{"embedded", &local_runs}, std::pair{label, &remote_runs}}) {
      char diffs[64] = "| |";
      if (runs == &remote_runs) {
        std::snprintf(diffs, sizeof diffs, "%.1f | %.1f |", median(diff_ms),
                      median(plumbing_diff_ms));
      }
      std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %s\n", name,
                  column(*runs, &JobTimes::total), column(*runs, &JobTimes::submit),
                  column(*runs, &JobTimes::wait), column(*runs, &JobTimes::fetch),
                  column(*runs, &JobTimes::run), column(*runs, &JobTimes::plumbing), diffs);
    }
  }
  std::printf("\ntarget: the Redis store within 10 ms plus the upload's transfer per job\n\n");

  // 2. Throughput: embedded with 1 and 2 worker threads, Redis with 1 and 2 worker processes.
  std::printf("Throughput (%d jobs from 4 clients; jobs per second)\n", jobs);
  std::printf("| store | workers | jobs/s | vs embedded |\n| --- | --- | ---: | ---: |\n");
  for (int workers = 1; workers <= 2; ++workers) {
    server::ServerConfig config = embedded;
    config.workers = workers;
    auto local = start_service(config);
    one_job(*std::make_unique<client::Client>(make_client(local->port())), mesh, options);
    const double local_rate = throughput(local->port(), jobs, mesh, options);
    local->stop();

    server::ServerConfig api = shared;
    api.role = server::ServerRole::kApi;
    auto node = start_service(api);
    std::vector<std::unique_ptr<testing::ServerProcess>> processes;
    for (int w = 0; w < workers; ++w) {
      processes.push_back(std::make_unique<testing::ServerProcess>(
          BLUEDART_SERVER_BINARY,
          std::vector<std::string>{"--role", "worker", "--redis", redis.url(), "--port", "0",
                                   "--workers", "1", "--access-log", "false"},
          std::string(logs) + "/worker" + std::to_string(w) + ".log"));
    }
    auto warm = make_client(node->port());
    one_job(warm, mesh, options);
    const double redis_rate = throughput(node->port(), jobs, mesh, options);
    std::printf("| embedded | %d thread%s | %.1f | 1.00 |\n", workers, workers > 1 ? "s" : "",
                local_rate);
    std::printf("| redis | %d process%s | %.1f | %.2f |\n", workers, workers > 1 ? "es" : "",
                redis_rate, redis_rate / local_rate);
    for (auto& process : processes) process->kill(SIGTERM);
    for (auto& process : processes) process->wait_exit(std::chrono::seconds(10));
  }
  std::printf("\n");

  // 3. Redis memory: K jobs queued with no worker, then run and kept.
  {
    constexpr int kJobs = 200;
    server::ServerConfig api = shared;
    api.role = server::ServerRole::kApi;
    auto node = start_service(api);
    auto client = make_client(node->port());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const long long before = redis_used_memory(redis.port());
    std::vector<std::string> ids;
    for (int i = 0; i < kJobs; ++i) {
      const auto submitted = client.submit(mesh, options);
      if (!submitted) return 1;
      ids.push_back(submitted->id);
    }
    const long long queued = redis_used_memory(redis.port());
    testing::ServerProcess worker(BLUEDART_SERVER_BINARY,
                                  {"--role", "worker", "--redis", redis.url(), "--port", "0",
                                   "--workers", "2", "--access-log", "false"},
                                  std::string(logs) + "/memory-worker.log");
    std::string points;
    for (const std::string& id : ids) {
      client.wait(id);
      if (points.empty()) points = client.fetch_points(id).value_or("");
    }
    const long long kept = redis_used_memory(redis.port());
    std::printf(
        "Redis memory (used_memory, %d jobs; upload %zu bytes, points file %zu bytes, "
        "%d samples)\n",
        kJobs, mesh.size(), points.size(), samples);
    std::printf(
        "| per queued job, bytes | of which upload | per kept result, bytes | of which points file |\n");
    std::printf("| ---: | ---: | ---: | ---: |\n");
    std::printf("| %lld | %zu | %lld | %zu |\n", (queued - before) / kJobs, mesh.size(),
                (kept - before) / kJobs, points.size());
    worker.kill(SIGTERM);
    worker.wait_exit(std::chrono::seconds(10));
  }
  std::error_code ignored;
  std::filesystem::remove_all(logs, ignored);
  return 0;
}
