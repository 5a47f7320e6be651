// The service under slow, stuck and greedy clients (issue 12): whole-phase deadlines, connection
// limits, health that answers while every HTTP thread is busy, no leak afterwards. A real
// server with the core engine on 127.0.0.1 and an ephemeral port; the hostile clients are raw
// sockets (SlowClient), the normal ones bluedart::client. Deadlines are short so the suite is
// quick; the defaults are the same code with larger numbers.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "raw_http.h"
#include "server_process.h"
#include "slow_client.h"

#include <httplib.h>  // after the core headers (TLS headers' macros upset Eigen otherwise)

namespace bluedart::server {
namespace {

using testing::SlowClient;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double ms_since(Clock::time_point start, Clock::time_point end = Clock::now()) {
  return std::chrono::duration<double, std::milli>(end - start).count();
}

std::string cube_obj() {
  static const std::string kBytes = core::io::write_mesh_obj(core::make_shape("cube", 4).value());
  return kBytes;
}

// A value of /metrics (first series starting with `series`), -1 when absent.
double metric(const std::string& text, const std::string& series) {
  const auto at = text.find("\n" + series + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + series.size() + 2));
}

// Polls GET /healthz on a fresh connection every `period` until stopped; records the slowest
// answer and the failures.
class HealthProbe {
 public:
  HealthProbe(int port, milliseconds period) {
    thread_ = std::thread([this, port, period] {
      while (!stop_) {
        const auto start = Clock::now();
        const testing::RawAnswer answer = testing::raw_exchange(
            port, "GET /healthz HTTP/1.1\r\nHost: probe\r\nConnection: close\r\n\r\n", 3);
        const double took = ms_since(start);
        {
          const std::lock_guard lock(mutex_);
          slowest_ms_ = std::max(slowest_ms_, took);
          ++probes_;
          if (answer.status != 200) ++failures_;
        }
        std::this_thread::sleep_for(period);
      }
    });
  }
  ~HealthProbe() { finish(); }
  void finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  double slowest_ms() const {
    const std::lock_guard lock(mutex_);
    return slowest_ms_;
  }
  int probes() const {
    const std::lock_guard lock(mutex_);
    return probes_;
  }
  int failures() const {
    const std::lock_guard lock(mutex_);
    return failures_;
  }

 private:
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  double slowest_ms_ = 0;
  int probes_ = 0;
  int failures_ = 0;
  std::thread thread_;
};

class ConnectionGuardTest : public ::testing::Test {
 protected:
  // Short deadlines so that the suite is quick.
  static ServerConfig quick_config() {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 2;
    config.http_threads = 8;
    config.access_log = false;
    config.header_timeout = milliseconds(800);
    config.body_grace = milliseconds(400);
    config.min_body_rate = 2048;
    config.keep_alive = std::chrono::seconds(1);
    config.io_timeout = std::chrono::seconds(1);
    config.max_connections = 400;
    config.max_connections_per_client = 400;
    return config;
  }

  void start(const ServerConfig& config) {
    config_ = config;
    auto service = Service::start(config);
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
    port_ = service_->port();
  }

  // The same configuration in a bluedart-server process (to watch its threads and memory).
  void start_process(const ServerConfig& config) {
    config_ = config;
    const auto ms = [](milliseconds value) { return std::to_string(value.count()) + "ms"; };
    const std::string log_path =
        ::testing::TempDir() + "guard-server-" + std::to_string(::getpid()) + ".log";
    child_ = std::make_unique<testing::ServerProcess>(
        BLUEDART_SERVER_BINARY,
        std::vector<std::string>{"--port",
                                 "0",
                                 "--workers",
                                 std::to_string(config.workers),
                                 "--http-threads",
                                 std::to_string(config.http_threads),
                                 "--access-log",
                                 "false",
                                 "--header-timeout",
                                 ms(config.header_timeout),
                                 "--body-grace",
                                 ms(config.body_grace),
                                 "--min-body-rate",
                                 std::to_string(config.min_body_rate),
                                 "--keep-alive",
                                 std::to_string(config.keep_alive.count()) + "s",
                                 "--io-timeout",
                                 std::to_string(config.io_timeout.count()) + "s",
                                 "--max-connections",
                                 std::to_string(config.max_connections),
                                 "--max-connections-per-client",
                                 std::to_string(config.max_connections_per_client),
                                 "--result-ttl",
                                 ms(config.result_ttl),
                                 "--drain-grace",
                                 "0s"},
        log_path);
    ASSERT_TRUE(child_->started()) << "the server did not report its port: " << child_->log();
    port_ = child_->port();
  }

  void TearDown() override {
    if (service_) service_->stop();
    if (child_) {
      child_->kill(SIGTERM);
      EXPECT_EQ(child_->wait_exit(std::chrono::seconds(20)), 0) << child_->log();
    }
  }

  client::Client make_client() const {
    client::ClientOptions options;
    options.server_url = "http://127.0.0.1:" + std::to_string(port_);
    options.read_timeout = std::chrono::seconds(20);
    return client::Client(options);
  }

  std::string metrics() const {
    auto text = make_client().metrics();
    return text.value_or("");
  }

  // Waits until only the metrics request's own connection is open (or `limit` passes).
  double open_connections_after_settling(milliseconds limit) const {
    const auto end = Clock::now() + limit;
    double open = -1;
    while (Clock::now() < end) {
      open = metric(metrics(), "bluedart_http_connections_open");
      if (open <= 1) break;
      std::this_thread::sleep_for(milliseconds(50));
    }
    return open;
  }

  // Runs one job of the cube to success; its id ("" when it failed).
  std::string finished_job(std::uint64_t samples) const {
    client::Client client = make_client();
    proto::SampleOptions options;
    options.samples = samples;
    auto job = client.submit(cube_obj(), options);
    if (!job) return "";
    auto done = client.wait(job->id);
    return done && done->state == proto::JobState::kSucceeded ? job->id : "";
  }

  // Lets the kept results pass their TTL and has the store drop them (a lookup expires them).
  void expire_results() const {
    std::this_thread::sleep_for(config_.result_ttl + milliseconds(100));
    (void)make_client().status("none");
  }

  // `clients` threads, each submitting `jobs_each` jobs one after another and fetching the
  // points; returns how many finished with points.
  int run_normal_clients(int clients, int jobs_each) const {
    std::atomic<int> succeeded{0};
    std::vector<std::thread> threads;
    for (int c = 0; c < clients; ++c) {
      threads.emplace_back([&, c] {
        client::Client client = make_client();
        for (int j = 0; j < jobs_each; ++j) {
          proto::SampleOptions options;
          options.samples = 150;
          options.seed = static_cast<std::uint64_t>(c * 100 + j + 1);
          auto status = client.submit(cube_obj(), options);
          if (!status) continue;
          auto done = client.wait(status->id);
          if (!done || done->state != proto::JobState::kSucceeded) continue;
          auto points = client.fetch_points(status->id);
          if (points && !points->empty()) ++succeeded;
        }
      });
    }
    for (auto& thread : threads) thread.join();
    return succeeded;
  }

  // One round of the scenario: 64 half-open + 20 drip-feeding + 4 trickling
  // connections while 8 normal clients run 40 jobs, /healthz probed every 100 ms. Checks each
  // property; `normal_ms` receives the normal clients' time.
  void hostile_round(double& normal_ms) {
    const int port = port_;
    HealthProbe probe(port, milliseconds(100));
    // 64 half-open connections: a request line and one header, then nothing.
    std::vector<std::unique_ptr<SlowClient>> half_open;
    for (int i = 0; i < 64; ++i) {
      half_open.push_back(std::make_unique<SlowClient>(port));
      ASSERT_TRUE(half_open.back()->connected());
      half_open.back()->send("GET /v1/jobs/x HTTP/1.1\r\nHost: slow\r\n");
    }
    // 20 drip-feeders: a header line every 200 ms, each well within any per-read timeout.
    std::vector<std::unique_ptr<SlowClient>> drip;
    for (int i = 0; i < 20; ++i) {
      drip.push_back(std::make_unique<SlowClient>(port));
      drip.back()->send("POST /v1/jobs?samples=100 HTTP/1.1\r\nHost: drip\r\n");
    }
    // 4 slow uploads: headers complete, then a body byte every 100 ms (10 B/s).
    std::vector<std::unique_ptr<SlowClient>> trickle;
    for (int i = 0; i < 4; ++i) {
      trickle.push_back(std::make_unique<SlowClient>(port));
      trickle.back()->send(
          "POST /v1/jobs?samples=100 HTTP/1.1\r\nHost: trickle\r\n"
          "Content-Length: 100000\r\n\r\n");
    }
    std::atomic<bool> hostile_done{false};
    std::thread feeder([&] {
      for (int tick = 0; !hostile_done; ++tick) {
        for (auto& client : trickle) client->send("x");
        if (tick % 2 == 0) {
          for (auto& client : drip) client->send("X-Drip-" + std::to_string(tick) + ": 1\r\n");
        }
        std::this_thread::sleep_for(milliseconds(100));
      }
    });

    // Watches the hostile connections while the normal clients run, so that each close is
    // timed when it happens (the only thread reading them).
    std::thread watcher([&] {
      const auto give_up = Clock::now() + std::chrono::seconds(20);
      while (Clock::now() < give_up) {
        bool all_closed = true;
        for (auto* group : {&half_open, &drip, &trickle}) {
          for (auto& client : *group) {
            client->poll_for(milliseconds(0));
            all_closed = all_closed && client->closed_at().has_value();
          }
        }
        if (all_closed) return;
        std::this_thread::sleep_for(milliseconds(5));
      }
    });
    // 8 normal clients run 40 jobs meanwhile.
    const auto normal_start = Clock::now();
    EXPECT_EQ(run_normal_clients(8, 5), 40);
    normal_ms = ms_since(normal_start);
    watcher.join();

    // Every slow connection is closed by its deadline, with a 408 first.
    for (auto& client : half_open) {
      ASSERT_TRUE(client->wait_closed(milliseconds(3000)));
      EXPECT_EQ(client->status(), 408);
      const double lived_ms = ms_since(client->opened(), *client->closed_at());
      EXPECT_GE(lived_ms, config_.header_timeout.count() - 50.0);
      EXPECT_LE(lived_ms, config_.header_timeout.count() + 1500.0);
    }
    for (auto& client : drip) {
      ASSERT_TRUE(client->wait_closed(milliseconds(3000)));
      EXPECT_EQ(client->status(), 408) << client->received();
      EXPECT_LE(ms_since(client->opened(), *client->closed_at()),
                config_.header_timeout.count() + 1500.0);
    }
    for (auto& client : trickle) {
      // Grace 400 ms + (bytes received / 2048 B/s): the trickle falls behind right after it.
      // Its body clock starts when an HTTP thread takes the request, which may wait behind the
      // normal clients' requests; at 10 B/s the body would take 10^4 s.
      ASSERT_TRUE(client->wait_closed(milliseconds(5000)));
      EXPECT_EQ(client->status(), 408) << client->received();
      EXPECT_LE(ms_since(client->opened(), *client->closed_at()),
                3.0 * (config_.body_grace.count() + 1000.0));
    }
    hostile_done = true;
    feeder.join();
    probe.finish();
    EXPECT_GT(probe.probes(), 5);
    EXPECT_EQ(probe.failures(), 0);
    EXPECT_LT(probe.slowest_ms(), 1000.0);

    const std::string text = metrics();
    EXPECT_GE(metric(text, "bluedart_http_deadline_closes_total{phase=\"header\"}"), 84);
    EXPECT_GE(metric(text, "bluedart_http_deadline_closes_total{phase=\"body\"}"), 4);

    half_open.clear();
    drip.clear();
    trickle.clear();
    EXPECT_LE(open_connections_after_settling(milliseconds(3000)), 1);
  }

  ServerConfig config_;
  std::unique_ptr<Service> service_;
  std::unique_ptr<testing::ServerProcess> child_;
  int port_ = 0;
};

TEST_F(ConnectionGuardTest, SlowAndStuckClientsDoNotStopHealthOrJobs) {
  ServerConfig config = quick_config();
  config.header_timeout = milliseconds(1500);  // the hostile clients outlast the 40 jobs
  // Kept results are not what RSS should compare; 2 s still lets a loaded machine fetch them.
  config.result_ttl = milliseconds(2000);
  start_process(config);
  // The first round warms up (allocator arenas of every thread, the engine); a leak shows as
  // growth from the end of one round to the end of the next.
  double normal_ms = 0;
  hostile_round(normal_ms);
  expire_results();
  const long threads_before = testing::process_status_field(child_->pid(), "Threads");
  const long rss_before_kb = testing::process_status_field(child_->pid(), "VmRSS");
  hostile_round(normal_ms);
  expire_results();
  const long threads_after = testing::process_status_field(child_->pid(), "Threads");
  const long rss_after_kb = testing::process_status_field(child_->pid(), "VmRSS");
  EXPECT_LE(std::abs(threads_after - threads_before), threads_before / 10);
  // A leak grows; freed is fine. Under a loaded machine the rounds interleave differently and
  // the allocator keeps a few MB more or less: 10% or 8 MB, whichever is larger.
  EXPECT_LE(rss_after_kb - rss_before_kb, std::max(rss_before_kb / 10, 8192L))
      << "RSS " << rss_before_kb << " kB before, " << rss_after_kb << " kB after";
  std::printf(
      "[ measured ] 40 jobs in %.0f ms beside 88 hostile connections; "
      "threads %ld -> %ld; RSS %ld -> %ld kB\n",
      normal_ms, threads_before, threads_after, rss_before_kb, rss_after_kb);
}

TEST_F(ConnectionGuardTest, SlowUploadAboveTheRateFloorPasses) {
  start(quick_config());  // 2048 B/s after 400 ms
  const std::string body = cube_obj();
  SlowClient upload(port_);
  upload.send("POST /v1/jobs?samples=100 HTTP/1.1\r\nHost: slow-link\r\nContent-Length: " +
              std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n");
  // About 2.5 kB/s (just above the floor): 256-byte pieces every 100 ms, well past the grace.
  const auto start = Clock::now();
  for (std::size_t at = 0; at < body.size(); at += 256) {
    ASSERT_TRUE(upload.send(body.substr(at, 256)));
    std::this_thread::sleep_for(milliseconds(100));
  }
  ASSERT_GT(ms_since(start), 2.0 * config_.body_grace.count()) << "the upload was not slow";
  ASSERT_TRUE(upload.wait_closed(milliseconds(3000)));
  EXPECT_EQ(upload.status(), 202) << upload.received();
}

TEST_F(ConnectionGuardTest, HealthAnswersWhileEveryHttpThreadIsBusy) {
  ServerConfig config = quick_config();
  config.http_threads = 3;
  config.body_grace = milliseconds(5000);
  config.min_body_rate = 1;
  config.io_timeout = std::chrono::seconds(5);
  start(config);
  const int port = port_;
  // Uploads that send their headers and then wait: each holds an HTTP thread (the body is read
  // there), more of them than there are threads.
  std::vector<std::unique_ptr<SlowClient>> uploads;
  for (int i = 0; i < 6; ++i) {
    uploads.push_back(std::make_unique<SlowClient>(port));
    uploads.back()->send("POST /v1/jobs HTTP/1.1\r\nHost: busy\r\nContent-Length: 1000\r\n\r\n");
  }
  std::this_thread::sleep_for(milliseconds(200));
  for (const char* path : {"/healthz", "/readyz"}) {
    const auto start = Clock::now();
    const auto answer = testing::raw_exchange(
        port, std::string("GET ") + path + " HTTP/1.1\r\nHost: k\r\nConnection: close\r\n\r\n", 2);
    EXPECT_EQ(answer.status, 200) << path;
    EXPECT_LT(ms_since(start), 1000.0) << path;
  }
  // Status requests, by contrast, wait for a thread: the threads really are all taken.
  const auto answer =
      testing::raw_exchange(port, "GET /v1/jobs/none HTTP/1.1\r\nHost: k\r\n\r\n", 1);
  EXPECT_EQ(answer.status, 0) << "an HTTP thread was free: " << answer.text;
}

TEST_F(ConnectionGuardTest, ConnectionLimitsRefuseAtOnceWith503) {
  ServerConfig config = quick_config();
  config.max_connections = 12;
  config.max_connections_per_client = 5;
  config.header_timeout = std::chrono::seconds(10);
  start(config);
  const int port = port_;
  std::vector<std::unique_ptr<SlowClient>> held;
  for (int i = 0; i < 5; ++i) held.push_back(std::make_unique<SlowClient>(port));
  std::this_thread::sleep_for(milliseconds(100));
  // The sixth from this address is refused with 503 and Retry-After, without waiting.
  SlowClient sixth(port);
  const auto start = Clock::now();
  ASSERT_TRUE(sixth.wait_closed(milliseconds(2000)));
  EXPECT_LT(ms_since(start), 1000.0);
  EXPECT_EQ(sixth.status(), 503);
  EXPECT_NE(sixth.received().find("Retry-After: 1"), std::string::npos) << sixth.received();
  EXPECT_NE(sixth.received().find("too_many_connections"), std::string::npos);
  EXPECT_NE(sixth.received().find("--max-connections-per-client"), std::string::npos);
  // Closing one frees its place.
  held.pop_back();
  std::this_thread::sleep_for(milliseconds(200));
  const auto health = testing::raw_exchange(
      port, "GET /healthz HTTP/1.1\r\nHost: k\r\nConnection: close\r\n\r\n", 2);
  EXPECT_EQ(health.status, 200);
  const std::string text = metrics();
  EXPECT_EQ(metric(text, "bluedart_http_connections_refused_total{limit=\"per_client\"}"), 1);
  EXPECT_EQ(metric(text, "bluedart_http_connections_refused_total{limit=\"max_connections\"}"), 0);
}

TEST_F(ConnectionGuardTest, GlobalConnectionLimitRefusesBeyondIt) {
  ServerConfig config = quick_config();
  config.max_connections = 6;
  config.max_connections_per_client = 6;
  config.header_timeout = std::chrono::seconds(10);
  start(config);
  std::vector<std::unique_ptr<SlowClient>> held;
  for (int i = 0; i < 6; ++i) held.push_back(std::make_unique<SlowClient>(port_));
  std::this_thread::sleep_for(milliseconds(100));
  SlowClient extra(port_);
  ASSERT_TRUE(extra.wait_closed(milliseconds(2000)));
  EXPECT_EQ(extra.status(), 503);
  EXPECT_NE(extra.received().find("(--max-connections)"), std::string::npos) << extra.received();
}

TEST_F(ConnectionGuardTest, ClientThatUploadsAndNeverReadsIsCutOff) {
  ServerConfig config = quick_config();
  config.http_threads = 3;
  start(config);
  const int port = port_;
  client::Client client = make_client();
  const std::string id = finished_job(20000);  // a points file of a few hundred kB
  ASSERT_FALSE(id.empty());

  // More non-readers than HTTP threads: each uploads a mesh, then asks for the points many
  // times over, and never reads a byte.
  std::string request = "POST /v1/jobs?samples=100 HTTP/1.1\r\nHost: deaf\r\nContent-Length: " +
                        std::to_string(cube_obj().size()) + "\r\n\r\n" + cube_obj();
  for (int i = 0; i < 40; ++i) {
    request += "GET /v1/jobs/" + id + "/points HTTP/1.1\r\nHost: deaf\r\n\r\n";
  }
  std::vector<std::unique_ptr<SlowClient>> deaf;
  for (int i = 0; i < 5; ++i) {
    deaf.push_back(std::make_unique<SlowClient>(port, 4096));
    deaf.back()->send(request);
  }
  // Others are served meanwhile (each stuck writer gives its thread up after io_timeout).
  const auto start = Clock::now();
  EXPECT_TRUE(client.health().has_value());
  auto status = client.status(id);
  EXPECT_TRUE(status.has_value()) << status.error().describe();
  EXPECT_EQ(run_normal_clients(2, 1), 2);
  const double served_ms = ms_since(start);
  // And every non-reader's connection is closed, its thread back in the pool.
  EXPECT_LE(open_connections_after_settling(milliseconds(15000)), 1);
  EXPECT_EQ(metric(metrics(), "bluedart_http_connections_serving"), 1);  // the metrics request
  std::printf("[ measured ] served others in %.0f ms beside 5 non-reading clients\n", served_ms);
}

TEST_F(ConnectionGuardTest, MixedRequestsFrom32ClientsGetNo5xx) {
  ServerConfig config = quick_config();
  config.http_threads = 16;
  start(config);
  const int port = port_;
  const std::string id = finished_job(300);
  ASSERT_FALSE(id.empty());

  std::mutex mutex;
  std::map<int, int> by_status;
  std::vector<std::thread> threads;
  constexpr int kClients = 32;
  constexpr int kTotal = 1000;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      httplib::Client http("127.0.0.1", port);
      http.set_read_timeout(10, 0);
      std::map<int, int> mine;
      for (int i = c; i < kTotal; i += kClients) {
        int status = 0;
        switch (i % 8) {
          case 0:
            if (auto r = http.Get(("/v1/jobs/" + id).c_str())) status = r->status;
            break;
          case 1:
            if (auto r = http.Get(("/v1/jobs/" + id + "/points").c_str())) status = r->status;
            break;
          case 2:
            if (auto r = http.Get(("/v1/jobs/" + id + "/points?format=ply").c_str()))
              status = r->status;
            break;
          case 3:
            if (auto r = http.Get("/v1/jobs/no-such-job")) status = r->status;
            break;
          case 4:
            if (auto r = http.Get(("/v1/jobs/" + id + "?wait_ms=abc").c_str())) status = r->status;
            break;
          case 5:
            if (auto r = http.Get("/healthz")) status = r->status;
            break;
          case 6:
            status = testing::raw_exchange(port, "BREW /coffee HTCPCP/1.0 junk\r\n\r\n", 5).status;
            break;
          case 7:
            status =
                testing::raw_exchange(port, "POST /v1/jobs HTTP/1.1\r\nHost: x\r\n\r\n", 5).status;
            break;
        }
        ++mine[status];
      }
      const std::lock_guard lock(mutex);
      for (const auto& [status, count] : mine) by_status[status] += count;
    });
  }
  for (auto& thread : threads) thread.join();
  int total = 0;
  for (const auto& [status, count] : by_status) {
    total += count;
    EXPECT_TRUE(status >= 200 && status < 500) << count << " answers with status " << status;
  }
  EXPECT_EQ(total, kTotal);
  EXPECT_EQ(by_status[200], 125 * 4);  // status, two downloads, health
  EXPECT_EQ(by_status[404], 125);
  EXPECT_EQ(by_status[411], 125);
  EXPECT_EQ(by_status[400], 250);
}

TEST_F(ConnectionGuardTest, DeadlinesAreConfigurableAndValidated) {
  auto parsed =
      parse_command({"--header-timeout", "250ms", "--min-body-rate", "1k", "--body-grace", "2s",
                     "--max-connections", "50", "--max-connections-per-client", "10"},
                    [](const std::string&) { return std::nullopt; });
  ASSERT_TRUE(parsed.has_value()) << parsed.error();
  EXPECT_EQ(parsed->config.header_timeout, milliseconds(250));
  EXPECT_EQ(parsed->config.min_body_rate, 1024u);
  EXPECT_EQ(parsed->config.body_grace, milliseconds(2000));
  EXPECT_EQ(parsed->config.max_connections, 50u);
  EXPECT_EQ(parsed->config.max_connections_per_client, 10u);
  const auto bad = parse_command({"--max-connections", "5", "--max-connections-per-client", "6"},
                                 [](const std::string&) { return std::nullopt; });
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("--max-connections-per-client (6)"), std::string::npos) << bad.error();
  const auto bad_timeout =
      parse_command({"--header-timeout", "5"}, [](const std::string&) { return std::nullopt; });
  ASSERT_FALSE(bad_timeout.has_value());
  EXPECT_NE(bad_timeout.error().find("--header-timeout"), std::string::npos);
  const std::string help = usage_text();
  for (const char* flag : {"--header-timeout", "--min-body-rate", "--body-grace",
                           "--max-connections", "--max-connections-per-client"}) {
    EXPECT_NE(help.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
}  // namespace bluedart::server
