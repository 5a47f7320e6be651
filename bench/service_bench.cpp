// Service benchmark: jobs per second and latency percentiles for small meshes under concurrent
// load, and the service's overhead over local mode on the same mesh and seed (target: within
// 10 % + 5 ms per job). Prints tables; the README's figures come from here.
//
// usage: bluedart_service_bench [--clients C] [--jobs J] [--samples N] [--repeats R]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "bluedart/server/service.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace bluedart;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double rank = p * static_cast<double>(values.size() - 1);
  const auto low = static_cast<std::size_t>(rank);
  const auto high = std::min(low + 1, values.size() - 1);
  return values[low] + (values[high] - values[low]) * (rank - static_cast<double>(low));
}

struct Input {
  std::string name;
  std::string bytes;
};

std::vector<Input> inputs() {
  std::vector<Input> list;
  list.push_back(
      {"cube (OBJ, 96 faces)", core::io::write_mesh_obj(core::make_shape("cube", 4).value())});
  list.push_back(
      {"torus (OBJ, 512 faces)", core::io::write_mesh_obj(core::make_shape("torus", 8).value())});
  const std::string block = std::string(BLUEDART_SHARED_DATA_DIR) + "/meshes/block.off";
  if (auto bytes = core::io::read_file_bytes(block, std::size_t{1} << 26)) {
    list.push_back({"block.off (4272 faces)", std::move(*bytes)});
  }
  return list;
}

// Local mode as the CLI runs it: decode, sample, encode.
bool run_local(const std::string& bytes, const proto::SampleOptions& options) {
  auto loaded = core::io::read_mesh(bytes);
  if (!loaded) return false;
  core::SampleOptions core_options;
  core_options.target_count = options.samples;
  core_options.seed = options.seed;
  auto sampled = core::sample(loaded->mesh, core_options);
  if (!sampled) return false;
  return core::io::write_points(sampled->points, core::io::Format::kPly).has_value();
}

// One job through the service: submit, wait (long polls), fetch the points. Returns the
// server's own compute time (decode + sample + encode, ms), nullopt on failure.
std::optional<double> run_remote(client::Client& client, const std::string& bytes,
                                 const proto::SampleOptions& options) {
  const auto submitted = client.submit(bytes, options);
  if (!submitted) {
    std::fprintf(stderr, "submit: %s\n", submitted.error().describe().c_str());
    return std::nullopt;
  }
  const auto done = client.wait(submitted->id);
  if (!done || done->state != proto::JobState::kSucceeded) return std::nullopt;
  if (!client.fetch_points(submitted->id)) return std::nullopt;
  return done->timings.decode_ms + done->timings.sample_ms + done->timings.encode_ms;
}

int arg_value(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == name) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const int clients = arg_value(argc, argv, "--clients", 8);
  const int jobs_per_client = arg_value(argc, argv, "--jobs", 5);
  const int samples = arg_value(argc, argv, "--samples", 200);
  const int repeats = arg_value(argc, argv, "--repeats", 15);

  server::ServerConfig config;
  config.port = 0;
  config.access_log = false;
  config.queue_capacity = 1000;
  auto service = server::Service::start(config);
  if (!service) {
    std::fprintf(stderr, "cannot start the service: %s\n", service.error().c_str());
    return 1;
  }
  client::ClientOptions client_options;
  client_options.server_url = "http://127.0.0.1:" + std::to_string((*service)->port());

  proto::SampleOptions options;
  options.samples = static_cast<std::uint64_t>(samples);
  options.seed = 7;
  options.format = proto::PointFormat::kPly;

  std::printf("bluedart service benchmark: %d workers, %d samples per job, PLY output\n\n",
              config.resolved_workers(), samples);

  // Overhead: one job at a time, local and service interleaved on the same mesh and seed.
  // The machine may be shared, so compare medians of paired runs and also give the service's
  // own share ("plumbing": end-to-end time minus the server's decode + sample + encode time),
  // which is what the 10 % + 5 ms target is checked against; the paired difference also
  // carries the run-to-run noise of sample() itself.
  std::printf("Overhead over local mode (one job at a time, %d interleaved pairs, medians)\n",
              repeats);
  std::printf(
      "| mesh | local ms | service ms | paired diff ms | diff %% | plumbing ms | "
      "within 10%% + 5 ms |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: | --- |\n");
  client::Client client(client_options);
  for (const Input& input : inputs()) {
    std::vector<double> local_ms;
    std::vector<double> remote_ms;
    std::vector<double> diff_ms;
    std::vector<double> plumbing_ms;
    run_local(input.bytes, options);  // warm-up
    run_remote(client, input.bytes, options);
    for (int r = 0; r < repeats; ++r) {
      auto start = Clock::now();
      if (!run_local(input.bytes, options)) return 1;
      local_ms.push_back(ms_between(start, Clock::now()));
      start = Clock::now();
      const auto compute = run_remote(client, input.bytes, options);
      if (!compute) return 1;
      remote_ms.push_back(ms_between(start, Clock::now()));
      diff_ms.push_back(remote_ms.back() - local_ms.back());
      plumbing_ms.push_back(remote_ms.back() - *compute);
    }
    const double local = percentile(local_ms, 0.5);
    const double remote = percentile(remote_ms, 0.5);
    const double diff = percentile(diff_ms, 0.5);
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %s |\n", input.name.c_str(), local,
                remote, diff, 100.0 * diff / local, percentile(plumbing_ms, 0.5),
                percentile(plumbing_ms, 0.5) <= 0.10 * local + 5.0 ? "yes" : "no");
  }

  // Throughput: `clients` threads, each running `jobs_per_client` jobs back to back.
  std::printf("\nConcurrent load (%d clients x %d jobs, each submit + wait (long poll) + fetch)\n",
              clients, jobs_per_client);
  std::printf("| mesh | jobs | wall s | jobs/s | p50 ms | p99 ms | failures |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Input& input : inputs()) {
    std::vector<std::vector<double>> latencies(static_cast<std::size_t>(clients));
    std::vector<int> failures(static_cast<std::size_t>(clients), 0);
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int c = 0; c < clients; ++c) {
      threads.emplace_back([&, c] {
        client::Client own(client_options);
        proto::SampleOptions job = options;
        for (int j = 0; j < jobs_per_client; ++j) {
          job.seed = static_cast<std::uint64_t>(c * jobs_per_client + j);
          const auto job_start = Clock::now();
          if (run_remote(own, input.bytes, job)) {
            latencies[static_cast<std::size_t>(c)].push_back(ms_between(job_start, Clock::now()));
          } else {
            ++failures[static_cast<std::size_t>(c)];
          }
        }
      });
    }
    for (auto& thread : threads) thread.join();
    const double wall_s = ms_between(start, Clock::now()) / 1000.0;
    std::vector<double> all;
    int failed = 0;
    for (std::size_t c = 0; c < latencies.size(); ++c) {
      all.insert(all.end(), latencies[c].begin(), latencies[c].end());
      failed += failures[c];
    }
    std::printf("| %s | %zu | %.2f | %.1f | %.0f | %.0f | %d |\n", input.name.c_str(), all.size(),
                wall_s, static_cast<double>(all.size()) / wall_s, percentile(all, 0.5),
                percentile(all, 0.99), failed);
  }
  (*service)->stop();
  return 0;
}
