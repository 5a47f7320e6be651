// Connection benchmark (issue 12): requests per second of status polls and of point downloads
// at 1, 8 and 32 keep-alive clients, first with no other connection open, then with 64 stuck
// connections (a request line and one header, then nothing) held open the whole time; prints
// both side by side and their ratio. The README's figures come from here.
//
// usage: bluedart_connection_bench [--seconds S] [--stuck N] [--samples N]

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "slow_client.h"

#include <httplib.h>  // after the core headers (TLS headers' macros upset Eigen otherwise)

namespace {

using Clock = std::chrono::steady_clock;
using namespace bluedart;

struct Settings {
  double seconds = 2.0;  // per measurement
  int stuck = 64;
  std::uint64_t samples = 5000;
};

// Requests per second of GET `path` from `clients` keep-alive clients for `seconds`; -1 when
// any request failed.
double requests_per_second(int port, const std::string& path, int clients, double seconds) {
  std::atomic<long> done{0};
  std::atomic<bool> failed{false};
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&] {
      httplib::Client http("127.0.0.1", port);
      http.set_keep_alive(true);
      http.set_read_timeout(10, 0);
      while (!stop) {
        const auto answer = http.Get(path.c_str());
        if (!answer || answer->status != 200) {
          failed = true;
          return;
        }
        ++done;
      }
    });
  }
  const auto start = Clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop = true;
  for (auto& thread : threads) thread.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  return failed ? -1.0 : static_cast<double>(done) / elapsed;
}

}  // namespace

int main(int argc, char** argv) {
  Settings settings;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--seconds")
      settings.seconds = std::atof(argv[i + 1]);
    else if (flag == "--stuck")
      settings.stuck = std::atoi(argv[i + 1]);
    else if (flag == "--samples")
      settings.samples = std::strtoull(argv[i + 1], nullptr, 10);
    else {
      std::fprintf(stderr,
                   "usage: bluedart_connection_bench [--seconds S] [--stuck N] [--samples N]\n");
      return 2;
    }
  }
  server::ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.access_log = false;
  config.header_timeout = std::chrono::minutes(10);  // the stuck connections stay for the run
  config.max_connections_per_client = config.max_connections;
  auto service = server::Service::start(config);
  if (!service) {
    std::fprintf(stderr, "bluedart_connection_bench: %s\n", service.error().c_str());
    return 1;
  }
  const int port = (*service)->port();
  client::ClientOptions options;
  options.server_url = "http://127.0.0.1:" + std::to_string(port);
  client::Client client(options);
  proto::SampleOptions job_options;
  job_options.samples = settings.samples;
  auto job =
      client.submit(core::io::write_mesh_obj(core::make_shape("sphere", 16).value()), job_options);
  if (!job || !client.wait(job->id)) {
    std::fprintf(stderr, "bluedart_connection_bench: the setup job failed\n");
    return 1;
  }
  const auto points = client.fetch_points(job->id);
  std::printf("server: %d HTTP threads, %d workers; download: %zu bytes (%llu samples, glb)\n",
              config.resolved_http_threads(), config.resolved_workers(),
              points ? points->size() : 0, static_cast<unsigned long long>(settings.samples));
  std::printf("%-16s %8s %14s %20s %8s\n", "request", "clients", "req/s alone",
              ("req/s, " + std::to_string(settings.stuck) + " stuck").c_str(), "ratio");

  const std::vector<std::pair<std::string, std::string>> kinds = {
      {"status poll", "/v1/jobs/" + job->id}, {"download", "/v1/jobs/" + job->id + "/points"}};
  for (const auto& [name, path] : kinds) {
    for (const int clients : {1, 8, 32}) {
      const double alone = requests_per_second(port, path, clients, settings.seconds);
      std::vector<std::unique_ptr<testing::SlowClient>> stuck;
      for (int i = 0; i < settings.stuck; ++i) {
        stuck.push_back(std::make_unique<testing::SlowClient>(port));
        stuck.back()->send("GET /v1/jobs/stuck HTTP/1.1\r\nHost: stuck\r\n");
      }
      const double beside_stuck = requests_per_second(port, path, clients, settings.seconds);
      std::printf("%-16s %8d %14.0f %20.0f %8.2f\n", name.c_str(), clients, alone, beside_stuck,
                  alone > 0 ? beside_stuck / alone : 0.0);
      std::fflush(stdout);
    }
  }
  (*service)->stop();
  return 0;
}
