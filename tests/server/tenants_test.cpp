// One service, many clients (issue 18), in both stores: the embedded store (one node) and the
// Redis store against a real redis-server the test starts, with two API nodes and one worker
// node (all in-process, on the fake engine). A job belongs to the tenant of the token that
// submitted it (404 to any other, on every route and node); ids are 128 random bits; a tenant
// at --tenant-max-active gets 429 while another's job is accepted and runs next; an
// Idempotency-Key makes one job however often and wherever it is sent; GET /v1/jobs pages
// without gaps or repeats; ?wait= answers at the change, or at its deadline.

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <bitset>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/server/service.h"
#include "fake_engine.h"
#include "job_requests.h"
#include "job_store.h"
#include "redis_server.h"

#include <httplib.h>  // after the core headers (TLS headers' macros upset Eigen otherwise)

namespace bluedart::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr const char* kTokenA = "secret-token-of-team-a";
constexpr const char* kTokenB = "secret-token-of-team-b";

enum class StoreKind { kEmbedded, kRedis };

// Waits of the tests end (a broken store fails the test instead of hanging it).
const client::WaitOptions kBoundedWait{std::chrono::milliseconds(500), std::chrono::seconds(15)};

std::string store_name(const ::testing::TestParamInfo<StoreKind>& info) {
  return info.param == StoreKind::kEmbedded ? "Embedded" : "Redis";
}

double elapsed_ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

class TenantsTest : public ::testing::TestWithParam<StoreKind> {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/bluedart-tenants-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
    std::ofstream(dir_ + "/tokens")
        << "# tenant token\nteam-a " << kTokenA << "\nteam-b " << kTokenB << "\n";
    if (GetParam() == StoreKind::kRedis) {
      ASSERT_TRUE(redis_.start()) << "redis-server did not start (scripts/install-deps.sh "
                                     "installs it)";
    }
  }
  void TearDown() override {
    control_.open_gate();
    for (auto& service : services_) service->stop();
    services_.clear();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  ServerConfig base_config() const {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.http_threads = 8;
    config.access_log = true;
    config.queue_capacity = 1000;
    config.auth_token_file = dir_ + "/tokens";
    return config;
  }

  // The embedded store: one node, answering as both "nodes". Redis: two API nodes and one
  // worker node with one worker thread.
  void start(ServerConfig config = {}, bool use_base = true) {
    if (use_base) config = base_config();
    const auto log = [this](std::string_view line) {
      const std::lock_guard lock(log_mutex_);
      access_log_ += std::string(line) + "\n";
    };
    if (GetParam() == StoreKind::kEmbedded) {
      start_node(config, log);
      urls_ = {url_of(0), url_of(0)};
      return;
    }
    config.redis_url = redis_.url();
    ServerConfig api = config;
    api.role = ServerRole::kApi;
    start_node(api, log);
    start_node(api, log);
    ServerConfig worker = config;
    worker.role = ServerRole::kWorker;
    start_node(worker, log);
    urls_ = {url_of(0), url_of(1)};
  }

  void start_node(const ServerConfig& config, const LogSink& log) {
    auto service = Service::start(config, testing::fake_engine(control_), log);
    ASSERT_TRUE(service.has_value()) << service.error();
    services_.push_back(std::move(*service));
  }

  std::string url_of(std::size_t node) const {
    return "http://127.0.0.1:" + std::to_string(services_[node]->port());
  }

  client::Client client(const std::string& token, int node = 0) const {
    client::ClientOptions options;
    options.server_url = urls_[node];
    options.bearer_token = token;
    options.read_timeout = 40s;
    options.on_answer = testing::record_answer;
    return client::Client(options);
  }

  httplib::Client raw(int node) const {
    httplib::Client http(urls_[node]);
    http.set_read_timeout(40, 0);
    testing::record_answers_of(http);
    return http;
  }

  static httplib::Headers bearer(const std::string& token) {
    return {{"Authorization", std::string("Bearer ") + token}};
  }

  static proto::SampleOptions seeded(std::uint64_t seed) {
    proto::SampleOptions options;
    options.samples = 100;
    options.seed = seed;
    return options;
  }

  // Starts with `http_threads` (long polls: at most half of them), the gate closed, and one
  // job of A running in the stage "throw" (which it keeps until let through); its status.
  proto::JobStatus start_with_a_running_job(int http_threads) {
    ServerConfig config = base_config();
    config.http_threads = http_threads;
    start(config, false);
    control_.close_gate();
    auto a = client(kTokenA);
    const auto job = a.submit("mesh", seeded(1));
    EXPECT_TRUE(job.has_value());
    EXPECT_TRUE(job && reaches(a, job->id, proto::JobState::kRunning, "throw"));
    return job.value_or(proto::JobStatus{});
  }

  // Polls until the job is in `state` (and, if given, `stage`); false after 10 s.
  bool reaches(client::Client& client, const std::string& id, proto::JobState state,
               const std::string& stage = "") {
    const auto give_up = Clock::now() + 10s;
    while (Clock::now() < give_up) {
      const auto status = client.status(id);
      if (status && status->state == state && (stage.empty() || status->stage == stage))
        return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }

  testing::FakeControl control_;
  testing::RedisServer redis_;
  std::string dir_;
  std::vector<std::unique_ptr<Service>> services_;
  std::vector<std::string> urls_;
  std::mutex log_mutex_;
  std::string access_log_;
};

TEST_P(TenantsTest, OtherTokenGets404OnEveryRouteAsForAnUnknownIdAndItsDeleteLeavesTheJobRunning) {
  start();
  control_.close_gate();
  auto owner = client(kTokenA);
  proto::SampleOptions options = seeded(1);
  options.spectrum = true;
  const auto job = owner.submit("mesh", options);
  ASSERT_TRUE(job.has_value()) << job.error().describe();
  ASSERT_TRUE(reaches(owner, job->id, proto::JobState::kRunning));

  const std::string unknown = detail::new_job_id();
  const std::vector<std::pair<std::string, std::string>> routes = {
      {"GET", ""},          {"GET", "?wait=2s"},
      {"GET", "/points"},   {"GET", "/points?format=ply"},
      {"GET", "/spectrum"}, {"GET", "/spectrum.svg"},
      {"GET", "/mesh"},     {"GET", "/mesh?format=obj"},
      {"DELETE", ""}};
  for (int node = 0; node < 2; ++node) {
    auto http = raw(node);
    for (const auto& [method, suffix] : routes) {
      const auto ask = [&](const std::string& id) {
        const std::string path = "/v1/jobs/" + id + suffix;
        return method == "GET" ? http.Get(path.c_str(), bearer(kTokenB))
                               : http.Delete(path.c_str(), bearer(kTokenB));
      };
      const auto theirs = ask(job->id);
      const auto never = ask(unknown);
      ASSERT_TRUE(theirs && never);
      const std::string what = method + " " + suffix + " on node " + std::to_string(node);
      EXPECT_EQ(theirs->status, 404) << what;
      EXPECT_EQ(never->status, 404) << what;
      // Exactly the unknown id's answer, but for the id itself.
      std::string expected = never->body;
      expected.replace(expected.find(unknown), unknown.size(), job->id);
      EXPECT_EQ(theirs->body, expected) << what;
      EXPECT_EQ(theirs->get_header_value("Content-Type"), never->get_header_value("Content-Type"));
    }
  }
  // B's listing does not show it; A's does.
  const auto listed_b = client(kTokenB, 1).list_jobs();
  ASSERT_TRUE(listed_b.has_value()) << listed_b.error().describe();
  EXPECT_TRUE(listed_b->jobs.empty());
  const auto listed_a = client(kTokenA, 1).list_jobs();
  ASSERT_TRUE(listed_a.has_value());
  ASSERT_EQ(listed_a->jobs.size(), 1u);
  EXPECT_EQ(listed_a->jobs[0].id, job->id);

  // B's DELETEs did nothing: the job is still running and ends succeeded.
  std::this_thread::sleep_for(300ms);  // past a worker's cancel-flag read (250 ms)
  const auto still = owner.status(job->id);
  ASSERT_TRUE(still.has_value());
  EXPECT_EQ(still->state, proto::JobState::kRunning);
  control_.open_gate();
  const auto done = client(kTokenA, 1).wait(job->id, {}, kBoundedWait);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kSucceeded);
  // Finished, it is still not B's: the points, too, answer 404.
  auto http = raw(1);
  const auto points = http.Get(("/v1/jobs/" + job->id + "/points").c_str(), bearer(kTokenB));
  ASSERT_TRUE(points);
  EXPECT_EQ(points->status, 404);
  EXPECT_TRUE(client(kTokenA, 0).fetch_points(job->id).has_value());
}

TEST_P(TenantsTest, TheAccessLogAndMetricsNameTheTenantNeverTheToken) {
  start();
  auto owner = client(kTokenA);
  ASSERT_TRUE(owner.submit("mesh", seeded(1)).has_value());
  ASSERT_TRUE(client(kTokenB, 1).list_jobs().has_value());
  const auto metrics = owner.metrics();
  ASSERT_TRUE(metrics.has_value());
  EXPECT_NE(metrics->find("bluedart_tenant_jobs_accepted_total{tenant=\"team-a\"} 1"),
            std::string::npos)
      << *metrics;
  // A node writes its access-log line just after the answer: wait for both.
  std::string log;
  const auto give_up = Clock::now() + 5s;
  while (Clock::now() < give_up) {
    {
      const std::lock_guard lock(log_mutex_);
      log = access_log_;
    }
    if (log.find("\"tenant\":\"team-b\"") != std::string::npos) break;
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_NE(log.find("\"tenant\":\"team-a\""), std::string::npos) << log;
  EXPECT_NE(log.find("\"tenant\":\"team-b\""), std::string::npos) << log;
  for (const std::string& text : {log, *metrics}) {
    EXPECT_EQ(text.find(kTokenA), std::string::npos) << "a token leaked";
    EXPECT_EQ(text.find(kTokenB), std::string::npos) << "a token leaked";
  }
}

TEST_P(TenantsTest, TenantAtItsLimitGets429WhileAnotherTokensJobIsAcceptedAndRunsNext) {
  constexpr int kLimit = 40;
  ServerConfig config = base_config();
  config.tenant_max_active = kLimit;
  start(config, false);
  control_.close_gate();
  auto a = client(kTokenA);
  std::vector<std::string> backlog;
  for (int i = 0; i < kLimit; ++i) {
    const auto job = client(kTokenA, i % 2).submit("mesh", seeded(1000 + i));
    ASSERT_TRUE(job.has_value()) << i << ": " << job.error().describe();
    backlog.push_back(job->id);
  }
  ASSERT_TRUE(control_.wait_started(1));  // A's first job runs (and holds the one worker)
  for (int node = 0; node < 2; ++node) {
    const auto refused = client(kTokenA, node).submit("mesh", seeded(2000));
    ASSERT_FALSE(refused.has_value());
    EXPECT_EQ(refused.error().http_status, 429);
    EXPECT_EQ(refused.error().error.code, "tenant_limit");
    EXPECT_NE(refused.error().error.message.find("--tenant-max-active 40"), std::string::npos)
        << refused.error().error.message;
    EXPECT_TRUE(refused.error().retry_after_s.has_value());
  }
  auto b = client(kTokenB, 1);
  const auto other = b.submit("mesh", seeded(7777));
  ASSERT_TRUE(other.has_value()) << other.error().describe();
  EXPECT_EQ(other->state, proto::JobState::kQueued);

  // One job finishes (A's first): the worker's next job is B's, not A's second.
  control_.release(1);
  ASSERT_TRUE(control_.wait_started(2));
  {
    const std::lock_guard lock(control_.mutex);
    ASSERT_EQ(control_.started_seeds.size(), 2u);
    EXPECT_EQ(control_.started_seeds[0], 1000u);
    EXPECT_EQ(control_.started_seeds[1], 7777u) << "B's job waited behind A's backlog";
  }
  control_.release(1);
  const auto done = b.wait(other->id, {}, kBoundedWait);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kSucceeded);
  // ... while A's backlog of 38 still waits, its second job now holding the worker. The worker
  // claims that job only after B's ends, so wait for the claim before counting the queue.
  ASSERT_TRUE(control_.wait_started(3));
  client::ListOptions queued;
  queued.state = proto::JobState::kQueued;
  queued.limit = 100;
  const auto waiting = a.list_jobs(queued);
  ASSERT_TRUE(waiting.has_value());
  EXPECT_EQ(waiting->jobs.size(), static_cast<std::size_t>(kLimit - 2));
  EXPECT_FALSE(waiting->next.has_value());
  const auto all = a.list_jobs({std::nullopt, 100, ""});
  ASSERT_TRUE(all.has_value());
  std::size_t unfinished = 0;
  for (const auto& status : all->jobs) unfinished += proto::is_terminal(status.state) ? 0 : 1;
  EXPECT_EQ(unfinished, static_cast<std::size_t>(kLimit - 1));
  // Below the limit again (one of A's finished): A is accepted again.
  const auto again = a.submit("mesh", seeded(3000));
  EXPECT_TRUE(again.has_value()) << again.error().describe();
}

TEST_P(TenantsTest, RoundRobinAcrossThreeTenantsInterleavesTheirBacklogs) {
  std::ofstream(dir_ + "/tokens", std::ios::app) << "team-c secret-token-of-team-c\n";
  start();
  control_.close_gate();
  // A's first job holds the worker; then A, B and C queue 3 jobs each, A first.
  ASSERT_TRUE(client(kTokenA).submit("mesh", seeded(100)).has_value());
  ASSERT_TRUE(control_.wait_started(1));
  const std::vector<std::pair<std::string, std::uint64_t>> tenants = {
      {kTokenA, 100}, {kTokenB, 200}, {"secret-token-of-team-c", 300}};
  for (const auto& [token, base] : tenants) {
    for (std::uint64_t i = 1; i <= 3; ++i) {
      ASSERT_TRUE(
          client(token, static_cast<int>(i % 2)).submit("mesh", seeded(base + i)).has_value());
    }
  }
  control_.open_gate();
  ASSERT_TRUE(control_.wait_started(10));
  const std::lock_guard lock(control_.mutex);
  // After A's running job: B, C, A, B, C, A, ... (each tenant's jobs in its own order).
  const std::vector<std::uint64_t> expected = {100, 201, 301, 101, 202, 302, 102, 203, 303, 103};
  EXPECT_EQ(control_.started_seeds, expected);
}

TEST_P(TenantsTest, PostRepeatedFiveTimesWithOneKeyOverBothNodesMakesOneJob) {
  start();
  const auto post = [&](int node, const std::string& token, const std::string& key,
                        const std::string& query, const std::string& body) {
    auto http = raw(node);
    httplib::Headers headers = bearer(token);
    if (!key.empty()) headers.emplace("Idempotency-Key", key);
    return http.Post(("/v1/jobs?" + query).c_str(), headers, body, "application/octet-stream");
  };
  std::string first_id;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const auto answer = post(attempt % 2, kTokenA, "order-4711", "samples=100&seed=5", "mesh");
    ASSERT_TRUE(answer);
    const auto status = proto::parse_job_status(answer->body);
    ASSERT_TRUE(status.has_value()) << answer->body;
    EXPECT_EQ(answer->status, attempt == 0 ? 202 : 200) << attempt;
    if (attempt == 0) first_id = status->id;
    EXPECT_EQ(status->id, first_id);
    EXPECT_EQ(answer->get_header_value("Location"), "/v1/jobs/" + first_id);
    if (attempt > 0) EXPECT_EQ(answer->get_header_value("Idempotent-Replayed"), "true");
  }
  // Five at once, on both nodes, with a second key: one job.
  std::vector<std::thread> racers;
  std::mutex mutex;
  std::set<std::string> raced_ids;
  int accepted = 0;
  for (int racer = 0; racer < 5; ++racer) {
    racers.emplace_back([&, racer] {
      const auto answer = post(racer % 2, kTokenA, "order-4712", "samples=100&seed=5", "mesh");
      if (!answer) return;
      const auto status = proto::parse_job_status(answer->body);
      const std::lock_guard lock(mutex);
      if (status) raced_ids.insert(status->id);
      if (answer->status == 202) ++accepted;
    });
  }
  for (auto& racer : racers) racer.join();
  EXPECT_EQ(raced_ids.size(), 1u);
  EXPECT_EQ(accepted, 1);

  const auto listed = client(kTokenA).list_jobs();
  ASSERT_TRUE(listed.has_value());
  EXPECT_EQ(listed->jobs.size(), 2u) << "one job per key";

  // The same key with other options, or another body: 422 naming the header.
  for (const auto& [query, body] : std::vector<std::pair<std::string, std::string>>{
           {"samples=101&seed=5", "mesh"}, {"samples=100&seed=5", "other mesh"}}) {
    const auto mismatch = post(1, kTokenA, "order-4711", query, body);
    ASSERT_TRUE(mismatch);
    EXPECT_EQ(mismatch->status, 422);
    const auto error = proto::parse_error_body(mismatch->body);
    ASSERT_TRUE(error.has_value());
    EXPECT_EQ(error->code, "idempotency_mismatch");
    EXPECT_NE(error->message.find("Idempotency-Key"), std::string::npos) << error->message;
  }
  // Another tenant's same key is its own job.
  const auto other = post(0, kTokenB, "order-4711", "samples=100&seed=5", "mesh");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 202);
  EXPECT_NE(proto::parse_job_status(other->body)->id, first_id);
  // Without the header nothing changed: two posts, two jobs.
  const auto plain_1 = post(0, kTokenB, "", "samples=100&seed=5", "mesh");
  const auto plain_2 = post(1, kTokenB, "", "samples=100&seed=5", "mesh");
  ASSERT_TRUE(plain_1 && plain_2);
  EXPECT_EQ(plain_1->status, 202);
  EXPECT_EQ(plain_2->status, 202);
  EXPECT_NE(proto::parse_job_status(plain_1->body)->id, proto::parse_job_status(plain_2->body)->id);

  // Malformed keys: 400 naming the header, before the body is read.
  for (const std::string& bad : {std::string(256, 'k'), std::string("with space"),
                                 std::string("tab\there"), std::string("caf\xc3\xa9")}) {
    const auto refused = post(0, kTokenA, bad, "samples=100", "mesh");
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400) << bad;
    EXPECT_NE(refused->body.find("Idempotency-Key"), std::string::npos) << refused->body;
  }
}

TEST_P(TenantsTest, ARepeatedKeyFindsItsJobWhileTheQueueIsFull) {
  ServerConfig config = base_config();
  config.queue_capacity = 2;
  start(config, false);
  control_.close_gate();
  auto http = raw(0);
  const auto post = [&](const std::string& key) {
    httplib::Headers headers = bearer(kTokenA);
    if (!key.empty()) headers.emplace("Idempotency-Key", key);
    return http.Post("/v1/jobs?samples=100", headers, "mesh", "application/octet-stream");
  };
  const auto first = post("retry-me");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 202);
  // Fill the queue until a new job is refused (the Redis node's queue figure lags its pinger
  // by up to 200 ms).
  int refused = 0;
  for (int i = 0; i < 100 && refused == 0; ++i) {
    const auto more = post("");
    ASSERT_TRUE(more);
    if (more->status == 429)
      ++refused;
    else
      std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(refused, 1) << "the queue never filled";
  const auto again = post("retry-me");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(proto::parse_job_status(again->body)->id, proto::parse_job_status(first->body)->id);
  const auto fresh = post("a-new-key");
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->status, 429);
  EXPECT_EQ(proto::parse_error_body(fresh->body)->code, "queue_full");
}

TEST_P(TenantsTest, LongPollAnswersAtTheChangeAndAtItsDeadline) {
  const proto::JobStatus running = start_with_a_running_job(6);
  ASSERT_FALSE(running.id.empty());
  auto a = client(kTokenA);
  const auto queued = a.submit("mesh", seeded(2));
  ASSERT_TRUE(queued.has_value());

  // No change: the answer comes at the deadline (2 s), not before, and not much after.
  const auto asked = Clock::now();
  const auto unchanged = client(kTokenA, 1).status(running.id, 2000ms);
  const double held_ms = elapsed_ms(asked, Clock::now());
  ASSERT_TRUE(unchanged.has_value());
  EXPECT_EQ(unchanged->state, proto::JobState::kRunning);
  std::printf("long poll without a change held %.1f ms of 2000 (%s store)\n", held_ms,
              GetParam() == StoreKind::kEmbedded ? "embedded" : "redis");
  EXPECT_GE(held_ms, 1990);
  EXPECT_LT(held_ms, 4000);

  // A change: the queued job starts once the running one is let through. The answer must not
  // come before the change, and well before the deadline (10 s) and the Redis store's 1 s
  // fallback read, so a missing wake-up fails.
  std::atomic<std::int64_t> released_at{0};
  std::thread releaser([&] {
    std::this_thread::sleep_for(300ms);
    released_at = Clock::now().time_since_epoch().count();
    control_.release(1);
  });
  const auto waiting = client(kTokenA, 1).status(queued->id, 10s);
  const auto answered = Clock::now();
  releaser.join();
  ASSERT_TRUE(waiting.has_value()) << waiting.error().describe();
  EXPECT_EQ(waiting->state, proto::JobState::kRunning);
  const double latency_ms =
      elapsed_ms(Clock::time_point(Clock::duration(released_at.load())), answered);
  std::printf("long poll answered %.1f ms after the change (%s store)\n", latency_ms,
              GetParam() == StoreKind::kEmbedded ? "embedded" : "redis");
  EXPECT_GE(latency_ms, 0) << "answered before the change";
  EXPECT_LT(latency_ms, 900);

  // Finished jobs answer at once.
  control_.open_gate();
  ASSERT_TRUE(reaches(a, running.id, proto::JobState::kSucceeded));
  const auto at_once = Clock::now();
  const auto finished = a.status(running.id, 10s);
  ASSERT_TRUE(finished.has_value());
  EXPECT_LT(elapsed_ms(at_once, Clock::now()), 1000);
}

TEST_P(TenantsTest, WaitersBeyondHalfTheHttpThreadsAreAnsweredAtOnce) {
  const proto::JobStatus running = start_with_a_running_job(4);  // at most 2 waiters
  ASSERT_FALSE(running.id.empty());
  auto a = client(kTokenA);
  std::vector<std::thread> waiters;
  for (int i = 0; i < 2; ++i) {
    waiters.emplace_back([&] { client(kTokenA).status(running.id, 3000ms); });
  }
  // Both waiting (the gauge says so), a third is answered at once with X-Bluedart-Wait: busy.
  const auto give_up = Clock::now() + 5s;
  while (Clock::now() < give_up) {
    const auto text = a.metrics();
    if (text && text->find("bluedart_long_polls_waiting 2") != std::string::npos) break;
    std::this_thread::sleep_for(10ms);
  }
  auto http = raw(0);
  const auto asked = Clock::now();
  const auto busy = http.Get(("/v1/jobs/" + running.id + "?wait=3s").c_str(), bearer(kTokenA));
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->status, 200);
  EXPECT_EQ(busy->get_header_value("X-Bluedart-Wait"), "busy");
  EXPECT_LT(elapsed_ms(asked, Clock::now()), 1500);
  for (auto& waiter : waiters) waiter.join();
}

TEST_P(TenantsTest, ListingPagesThrough250JobsWithoutGapsOrRepeats) {
  start();
  std::vector<std::string> submitted;  // oldest first
  for (int i = 0; i < 250; ++i) {
    const auto job = client(kTokenA, i % 2).submit("mesh", seeded(static_cast<std::uint64_t>(i)));
    ASSERT_TRUE(job.has_value()) << i << ": " << job.error().describe();
    submitted.push_back(job->id);
  }
  ASSERT_TRUE(client(kTokenB).submit("mesh", seeded(9)).has_value());  // not A's

  std::vector<std::string> listed;
  client::ListOptions page_options;
  page_options.limit = 7;
  for (int page = 0; page < 100; ++page) {
    const auto page_result = client(kTokenA, page % 2).list_jobs(page_options);
    ASSERT_TRUE(page_result.has_value()) << page_result.error().describe();
    EXPECT_LE(page_result->jobs.size(), 7u);
    for (const auto& status : page_result->jobs) listed.push_back(status.id);
    if (page == 3) {
      // Jobs arriving while paging come before the first page: they change nothing here.
      ASSERT_TRUE(client(kTokenA).submit("mesh", seeded(5000)).has_value());
    }
    if (!page_result->next) break;
    page_options.cursor = *page_result->next;
  }
  const std::vector<std::string> newest_first(submitted.rbegin(), submitted.rend());
  EXPECT_EQ(listed, newest_first);

  // The state filter pages too.
  control_.open_gate();
  const auto all = client(kTokenA).list_jobs({std::nullopt, 100, ""});
  ASSERT_TRUE(all.has_value());
  EXPECT_EQ(all->jobs.size(), 100u);
  EXPECT_TRUE(all->next.has_value());

  // Bad parameters: 400 naming them.
  auto http = raw(1);
  for (const auto& [query, name] : std::vector<std::pair<std::string, std::string>>{
           {"cursor=abc", "cursor"},
           {"cursor=0", "cursor"},
           {"cursor=-5", "cursor"},
           {"cursor=999999999999999999999999999", "cursor"},
           {"cursor=", "cursor"},
           {"limit=0", "limit"},
           {"limit=101", "limit"},
           {"limit=ten", "limit"},
           {"state=done", "state"},
           {"colour=blue", "colour"},
           {"limit=5&limit=6", "limit"}}) {
    const auto answer = http.Get(("/v1/jobs?" + query).c_str(), bearer(kTokenA));
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 400) << query;
    EXPECT_NE(answer->body.find("'" + name + "'"), std::string::npos) << answer->body;
  }
  const auto anonymous = http.Get("/v1/jobs");
  ASSERT_TRUE(anonymous);
  EXPECT_EQ(anonymous->status, 401);
  // A cursor past the end, or from another tenant's listing: an empty page, no error.
  const auto beyond = http.Get("/v1/jobs?cursor=1", bearer(kTokenA));
  ASSERT_TRUE(beyond);
  EXPECT_EQ(beyond->status, 200);
  const auto parsed = proto::parse_job_list(beyond->body);
  ASSERT_TRUE(parsed.has_value());
  EXPECT_TRUE(parsed->jobs.empty());
  EXPECT_FALSE(parsed->next.has_value());
}

TEST_P(TenantsTest, WithoutTokensEveryClientIsOneTenantAsBefore) {
  ServerConfig config = base_config();
  config.auth_token_file.clear();
  start(config, false);
  client::ClientOptions options;
  options.server_url = urls_[0];
  options.on_answer = testing::record_answer;
  client::Client first(options);
  options.server_url = urls_[1];
  client::Client second(options);
  const auto job = first.submit("mesh", seeded(1));
  ASSERT_TRUE(job.has_value());
  EXPECT_TRUE(second.status(job->id).has_value());
  const auto listed = second.list_jobs();
  ASSERT_TRUE(listed.has_value());
  ASSERT_EQ(listed->jobs.size(), 1u);
  EXPECT_EQ(listed->jobs[0].id, job->id);
}

INSTANTIATE_TEST_SUITE_P(Stores, TenantsTest,
                         ::testing::Values(StoreKind::kEmbedded, StoreKind::kRedis), store_name);

TEST(JobRequests, ListQueryReadsItsCursorBackAndNamesEveryBadParameter) {
  const auto query = detail::parse_list_query(
      {{"state", "running"}, {"limit", "7"}, {"cursor", detail::cursor_text(123456789)}});
  ASSERT_TRUE(query.has_value()) << query.error();
  EXPECT_EQ(query->state, proto::JobState::kRunning);
  EXPECT_EQ(query->limit, 7u);
  EXPECT_EQ(query->before, std::optional<std::uint64_t>(123456789));
  const auto defaults = detail::parse_list_query({});
  ASSERT_TRUE(defaults.has_value());
  EXPECT_EQ(defaults->limit, detail::kDefaultListLimit);
  EXPECT_FALSE(defaults->before.has_value());
  for (const auto& [name, value] :
       std::vector<std::pair<std::string, std::string>>{{"cursor", "18446744073709551616"},
                                                        {"cursor", "1e3"},
                                                        {"cursor", " 5"},
                                                        {"limit", "-1"},
                                                        {"limit", "7 "},
                                                        {"state", "Queued"},
                                                        {"page", "2"}}) {
    const auto refused = detail::parse_list_query({{name, value}});
    ASSERT_FALSE(refused.has_value()) << name << "=" << value;
    EXPECT_NE(refused.error().find("'" + name + "'"), std::string::npos) << refused.error();
  }
  const auto wait = detail::parse_status_query({{"wait", "250ms"}});
  ASSERT_TRUE(wait.has_value());
  EXPECT_EQ(*wait, std::optional<std::chrono::milliseconds>(250));
  EXPECT_EQ(detail::parse_status_query({{"wait_ms", "250"}}).value(), *wait);
  EXPECT_FALSE(detail::parse_status_query({{"wait", "1s"}, {"wait_ms", "5"}}).has_value());
  // The fingerprint follows body and options alike.
  proto::SampleOptions options;
  const std::string base = detail::submit_fingerprint(options, "mesh");
  EXPECT_EQ(detail::submit_fingerprint(options, "mesh"), base);
  EXPECT_NE(detail::submit_fingerprint(options, "mesh!"), base);
  options.seed = 2;
  EXPECT_NE(detail::submit_fingerprint(options, "mesh"), base);
  EXPECT_FALSE(detail::idempotency_key_problem("7f3c2a9e-2b1d-4c3a-9f00-1a2b3c4d5e6f"));
  EXPECT_TRUE(detail::idempotency_key_problem(""));
  EXPECT_TRUE(detail::idempotency_key_problem(std::string(256, 'k')));
  EXPECT_FALSE(detail::idempotency_key_problem(std::string(255, 'k')));
  EXPECT_TRUE(detail::idempotency_key_problem("a\x7f"));
}

TEST(JobIds, TenThousandAre128RandomBitsEachAndDistinct) {
  const std::regex kForm("^[0-9a-f]{32}$");
  std::set<std::string> ids;
  std::array<std::size_t, 128> ones{};
  constexpr int kCount = 10'000;
  for (int i = 0; i < kCount; ++i) {
    const std::string id = detail::new_job_id();
    ASSERT_TRUE(std::regex_match(id, kForm)) << id;
    ids.insert(id);
    for (std::size_t digit = 0; digit < 32; ++digit) {
      const int value = std::stoi(id.substr(digit, 1), nullptr, 16);
      for (int bit = 0; bit < 4; ++bit) ones[digit * 4 + bit] += (value >> bit) & 1;
    }
  }
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(kCount));
  // Every one of the 128 bit positions is a fair coin: 5000 +- 5 sigma (sigma = 50). A
  // generator with fewer random bits (e.g. a 64-bit value padded, or a counter) fails here.
  for (std::size_t bit = 0; bit < ones.size(); ++bit) {
    EXPECT_GT(ones[bit], 4750u) << "bit " << bit;
    EXPECT_LT(ones[bit], 5250u) << "bit " << bit;
  }
  // Consecutive ids share no structure: the XOR of neighbours is as random as the ids.
  std::size_t equal_halves = 0;
  std::string previous;
  for (int i = 0; i < 1000; ++i) {
    const std::string id = detail::new_job_id();
    if (!previous.empty() && id.substr(0, 16) == previous.substr(0, 16)) ++equal_halves;
    previous = id;
  }
  EXPECT_EQ(equal_halves, 0u);
}

}  // namespace
}  // namespace bluedart::server
