// The service's HTTP behaviour with a controllable engine: statuses, limits, queue, cancel,
// expiry, timeouts, drain, metrics and the access log. A real server on 127.0.0.1, an
// ephemeral port, driven through bluedart::client (and raw sockets where a client would refuse).

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "bluedart/client/client.h"
#include "bluedart/server/service.h"
#include "fake_engine.h"
#include "raw_http.h"

#include <httplib.h>  // after the core headers (TLS headers' macros upset Eigen otherwise)

namespace bluedart::server {
namespace {

using testing::FakeControl;
using testing::raw_body;
using testing::raw_exchange;

class ServiceTest : public ::testing::Test {
 protected:
  void start(ServerConfig config = {}) {
    config.host = "127.0.0.1";
    config.port = 0;
    if (config.workers == 0) config.workers = 2;
    auto service =
        Service::start(config, testing::fake_engine(control_), [this](std::string_view line) {
          const std::lock_guard lock(log_mutex_);
          log_.emplace_back(line);
        });
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
  }

  void TearDown() override {
    control_.open_gate();
    if (service_) service_->stop();
  }

  client::Client make_client() const {
    client::ClientOptions options;
    options.server_url = url();
    options.read_timeout = std::chrono::seconds(10);
    options.on_answer = testing::record_answer;
    return client::Client(options);
  }

  std::string url() const { return "http://127.0.0.1:" + std::to_string(service_->port()); }

  proto::JobStatus submit_ok(client::Client& client, proto::SampleOptions options = {}) {
    auto status = client.submit("mesh bytes", options);
    EXPECT_TRUE(status.has_value()) << (status ? "" : status.error().describe());
    return status.value_or(proto::JobStatus{});
  }

  std::vector<std::string> log_lines() {
    const std::lock_guard lock(log_mutex_);
    return log_;
  }

  FakeControl control_;
  std::unique_ptr<Service> service_;
  std::mutex log_mutex_;
  std::vector<std::string> log_;
};

TEST_F(ServiceTest, HealthReadyAndMetricsAnswer) {
  start();
  client::Client client = make_client();
  EXPECT_TRUE(client.health().has_value());
  EXPECT_TRUE(client.ready().has_value());
  const auto metrics = client.metrics();
  ASSERT_TRUE(metrics.has_value());
  for (const char* series :
       {"bluedart_jobs{state=\"queued\"}", "bluedart_queue_depth", "bluedart_running_jobs",
        "bluedart_job_duration_seconds_bucket{le=\"+Inf\"}", "bluedart_http_request_bytes_total",
        "bluedart_http_response_bytes_total", "# TYPE bluedart_job_duration_seconds histogram"}) {
    EXPECT_NE(metrics->find(series), std::string::npos) << series;
  }
}

TEST_F(ServiceTest, SubmitAnswers202WithLocationThenSucceeds) {
  start();
  httplib::Client http(url());
  testing::record_answers_of(http);
  const auto answer = http.Post("/v1/jobs?samples=321&seed=9", "mesh", "application/octet-stream");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 202);
  const auto status = proto::parse_job_status(answer->body);
  ASSERT_TRUE(status.has_value()) << status.error().message;
  EXPECT_EQ(answer->get_header_value("Location"), "/v1/jobs/" + status->id);
  EXPECT_NE(status->state, proto::JobState::kFailed);  // may already have finished
  EXPECT_EQ(status->options.samples, 321u);

  client::Client client = make_client();
  const auto done = client.wait(status->id);
  ASSERT_TRUE(done.has_value()) << done.error().describe();
  EXPECT_EQ(done->state, proto::JobState::kSucceeded);
  EXPECT_EQ(done->progress, 1.0);
  ASSERT_TRUE(done->result.has_value());
  EXPECT_EQ(done->result->count, 321u);

  proto::SampleOptions options;
  options.samples = 321;
  options.seed = 9;
  const auto points = client.fetch_points(status->id);
  ASSERT_TRUE(points.has_value()) << points.error().describe();
  EXPECT_EQ(*points, testing::fake_points(options, proto::PointFormat::kGlb, 1000));
  const auto ply = client.fetch_points(status->id, proto::PointFormat::kPly);
  ASSERT_TRUE(ply.has_value());
  EXPECT_TRUE(ply->starts_with("re-encoded points:ply:"));

  const auto glb_answer = http.Get(("/v1/jobs/" + status->id + "/points").c_str());
  ASSERT_TRUE(glb_answer);
  EXPECT_EQ(glb_answer->get_header_value("Content-Type"), "model/gltf-binary");
}

TEST_F(ServiceTest, ProgressAndStageAreReportedWhileRunning) {
  start();
  control_.close_gate();
  client::Client client = make_client();
  const auto job = submit_ok(client);
  ASSERT_TRUE(control_.wait_running(1));
  proto::JobStatus status;
  for (int i = 0; i < 200; ++i) {
    status = client.status(job.id).value();
    if (status.progress > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(status.state, proto::JobState::kRunning);
  EXPECT_EQ(status.stage, "throw");
  EXPECT_GT(status.progress, 0.0);
  EXPECT_LT(status.progress, 1.0);
  const auto points = client.fetch_points(job.id);
  ASSERT_FALSE(points.has_value());
  EXPECT_EQ(points.error().http_status, 409);
  EXPECT_EQ(points.error().error.code, "conflict");
}

TEST_F(ServiceTest, StatusLongPollReturnsAtEachChangeUntilTheJobFinishes) {
  start();
  control_.close_gate();
  client::Client client = make_client();
  const auto job = submit_ok(client);
  ASSERT_TRUE(control_.wait_running(1));
  std::thread opener([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    control_.open_gate();
  });
  // Each answer is a change (state or stage) from the one before; at most a few changes
  // (running check -> throw -> succeeded) before the end.
  auto previous = client.status(job.id);
  ASSERT_TRUE(previous.has_value());
  for (int changes = 0; changes < 6 && !proto::is_terminal(previous->state); ++changes) {
    const auto status = client.status(job.id, std::chrono::seconds(20));
    ASSERT_TRUE(status.has_value()) << status.error().describe();
    EXPECT_TRUE(status->state != previous->state || status->stage != previous->stage)
        << status->stage;
    previous = status;
  }
  opener.join();
  EXPECT_EQ(previous->state, proto::JobState::kSucceeded);

  httplib::Client http(url());
  testing::record_answers_of(http);
  for (const char* query :
       {"?wait_ms=abc", "?wait_ms=30001", "?other=1", "?wait=31s", "?wait=1h", "?wait=-1",
        "?wait=1.5s", "?wait=99999999999999999999", "?wait=1s&wait_ms=10"}) {
    const auto answer = http.Get(("/v1/jobs/" + job.id + query).c_str());
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 400) << query;
    EXPECT_NE(answer->body.find("parameter '"), std::string::npos) << answer->body;
  }
}

TEST_F(ServiceTest, BadOptionIs400NamingTheField) {
  start();
  httplib::Client http(url());
  testing::record_answers_of(http);
  for (const char* query : {"samples=abc", "runs=0", "colour=blue", "exact=maybe", "format=stl"}) {
    const auto answer = http.Post((std::string("/v1/jobs?") + query).c_str(), "mesh", "text/plain");
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 400) << query;
    const auto error = proto::parse_error_body(answer->body);
    ASSERT_TRUE(error.has_value()) << answer->body;
    EXPECT_EQ(error->code, "invalid_argument");
    const std::string name = std::string(query).substr(0, std::string(query).find('='));
    EXPECT_NE(error->message.find("'" + name + "'"), std::string::npos) << error->message;
  }
}

TEST_F(ServiceTest, TooManySamplesIs422WithTheLimit) {
  ServerConfig config;
  config.max_samples = 5000;
  start(config);
  client::Client client = make_client();
  proto::SampleOptions options;
  options.samples = 5001;
  const auto status = client.submit("mesh", options);
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().kind, client::FailureKind::kApi);
  EXPECT_EQ(status.error().http_status, 422);
  EXPECT_EQ(status.error().error.code, "limit_exceeded");
  EXPECT_NE(status.error().error.message.find("5000"), std::string::npos);
}

TEST_F(ServiceTest, DecodeErrorsMapToTheirStatuses) {
  start();
  client::Client client = make_client();
  auto status = client.submit("UNSUPPORTED stuff", {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 415);
  EXPECT_EQ(status.error().error.code, "unsupported");
  status = client.submit("BAD mesh", {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 422);
  EXPECT_EQ(status.error().error.code, "bad_input");
  status = client.submit("", {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 422);
}

TEST_F(ServiceTest, ExceptionsNeverLeakIntoTheAnswer) {
  start();
  client::Client client = make_client();
  const auto decode = client.submit("THROW", {});
  ASSERT_FALSE(decode.has_value());
  EXPECT_EQ(decode.error().http_status, 500);
  EXPECT_EQ(decode.error().error.message.find("secret"), std::string::npos);

  proto::SampleOptions options;
  options.seed = 666;  // the fake engine throws while running
  const auto job = submit_ok(client, options);
  const auto done = client.wait(job.id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kFailed);
  ASSERT_TRUE(done->error.has_value());
  EXPECT_EQ(done->error->code, "internal");
  EXPECT_TRUE(client.health().has_value());
}

TEST_F(ServiceTest, BodyOverTheLimitIs413BeforeTheBodyIsSent) {
  ServerConfig config;
  config.max_body_bytes = 1000;
  start(config);
  client::Client client = make_client();
  const auto status = client.submit(std::string(1001, 'x'), {});
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 413);
  EXPECT_EQ(status.error().error.code, "payload_too_large");
  EXPECT_NE(status.error().error.message.find("1000"), std::string::npos);
  // Headers announcing a huge body, and no body: the answer must come without waiting for it.
  const auto raw = raw_exchange(
      service_->port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 999999999\r\n\r\n");
  EXPECT_EQ(raw.status, 413) << raw.text;
  // The limit applies to every route, not only POST /v1/jobs; other routes take no body.
  auto other = raw_exchange(service_->port(),
                            "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 5000\r\n\r\n");
  EXPECT_EQ(other.status, 413) << other.text;
  other = raw_exchange(service_->port(),
                       "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello");
  EXPECT_EQ(other.status, 400) << other.text;
  EXPECT_NE(raw_body(other).find("takes no body"), std::string::npos) << other.text;
}

TEST_F(ServiceTest, MissingContentLengthIs411) {
  start();
  const auto raw = raw_exchange(service_->port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(raw.status, 411) << raw.text;
  const auto error = proto::parse_error_body(raw_body(raw));
  ASSERT_TRUE(error.has_value()) << raw.text;
  EXPECT_EQ(error->code, "length_required");
}

// What real clients send: curl --data-binary labels the body application/x-www-form-urlencoded
// (cpp-httplib would parse it as a form and refuse it over 8 KB), requests/Node streams send it
// chunked, curl -F sends a multipart form. Each must reach the decoder as the file's bytes.
TEST_F(ServiceTest, UploadsAsClientsSendThemReachTheDecoderIntact) {
  ServerConfig config;
  config.max_body_bytes = 100'000;
  start(config);
  std::string mesh(20'000, '\0');
  for (std::size_t i = 0; i < mesh.size(); ++i) mesh[i] = "v 0 1 2\nf=1&2 3\n"[i % 16];
  const auto expect_received = [&](const testing::RawAnswer& answer, const std::string& what) {
    EXPECT_EQ(answer.status, 202) << what << ": " << answer.text;
    const std::lock_guard lock(control_.mutex);
    EXPECT_TRUE(control_.last_body == mesh)
        << what << ": " << control_.last_body.size() << " bytes";
  };
  expect_received(raw_exchange(service_->port(),
                               "POST /v1/jobs?samples=10 HTTP/1.1\r\nHost: x\r\nContent-Type: "
                               "application/x-www-form-urlencoded\r\nContent-Length: " +
                                   std::to_string(mesh.size()) + "\r\n\r\n" + mesh),
                  "form-labelled");
  std::string chunked;
  for (std::size_t at = 0; at < mesh.size(); at += 7000) {
    const std::string piece = mesh.substr(at, 7000);
    char size[16];
    std::snprintf(size, sizeof size, "%zx", piece.size());
    chunked += std::string(size) + "\r\n" + piece + "\r\n";
  }
  chunked += "0\r\n\r\n";
  expect_received(raw_exchange(service_->port(),
                               "POST /v1/jobs?samples=10 HTTP/1.1\r\nHost: x\r\n"
                               "Transfer-Encoding: chunked\r\n\r\n" +
                                   chunked),
                  "chunked");
  const std::string form =
      "--XyZ\r\nContent-Disposition: form-data; name=\"mesh\"; "
      "filename=\"m.obj\"\r\nContent-Type: application/octet-stream\r\n\r\n" +
      mesh +
      "\r\n--XyZ\r\nContent-Disposition: form-data; name=\"note\"\r\n\r\n"
      "ignored\r\n--XyZ--\r\n";
  expect_received(raw_exchange(service_->port(),
                               "POST /v1/jobs?samples=10 HTTP/1.1\r\nHost: x\r\nContent-Type: "
                               "multipart/form-data; boundary=XyZ\r\nContent-Length: " +
                                   std::to_string(form.size()) + "\r\n\r\n" + form),
                  "multipart");
  // A chunked body over the limit is read to its end and refused.
  std::string big;
  for (int k = 0; k < 30; ++k) big += "1000\r\n" + std::string(0x1000, 'x') + "\r\n";
  big += "0\r\n\r\n";
  const auto refused = raw_exchange(service_->port(),
                                    "POST /v1/jobs HTTP/1.1\r\nHost: x\r\n"
                                    "Transfer-Encoding: chunked\r\n\r\n" +
                                        big);
  EXPECT_EQ(refused.status, 413) << refused.text;
  // Other transfer codings are refused without reading.
  const auto gzip = raw_exchange(service_->port(),
                                 "POST /v1/jobs HTTP/1.1\r\nHost: x\r\n"
                                 "Transfer-Encoding: gzip, chunked\r\n\r\n");
  EXPECT_EQ(gzip.status, 411) << gzip.text;
  EXPECT_NE(gzip.text.find("Connection: close"), std::string::npos);
}

// A request refused before its body was read must not leave that body in the connection:
// whatever follows it (here a request smuggled in the refused body) is never answered, and the
// server closes the connection right after the refusal.
TEST_F(ServiceTest, ARefusedBodyIsNeverParsedAsFurtherRequests) {
  ServerConfig config;
  config.max_body_bytes = 1000;
  start(config);
  const std::string smuggled = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
  for (const std::string& request :
       {"POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 2000\r\n\r\n" + smuggled +
            std::string(2000 - smuggled.size(), 'x'),
        "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(smuggled.size()) +
            "\r\n\r\n" + smuggled,
        "DELETE /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: " +
            std::to_string(smuggled.size()) + "\r\n\r\n" + smuggled}) {
    const auto start_time = std::chrono::steady_clock::now();
    const auto answer = raw_exchange(service_->port(), request, 5, /*until_closed=*/true);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    EXPECT_GE(answer.status, 400) << answer.text;
    std::size_t answers = 0;
    for (std::size_t at = answer.text.find("HTTP/1.1 "); at != std::string::npos;
         at = answer.text.find("HTTP/1.1 ", at + 1)) {
      ++answers;
    }
    EXPECT_EQ(answers, 1u) << answer.text;
    EXPECT_LT(seconds, 4.0) << "the server kept the connection open";
  }
}

TEST_F(ServiceTest, ExpectContinueIsAnsweredWithTheRefusalInsteadOf100) {
  ServerConfig config;
  config.max_body_bytes = 1000;
  start(config);
  const auto raw = raw_exchange(service_->port(),
                                "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 5000\r\n"
                                "Expect: 100-continue\r\n\r\n");
  EXPECT_EQ(raw.status, 413) << raw.text;
  EXPECT_EQ(raw.text.find("100 Continue"), std::string::npos);
  const auto ok = raw_exchange(service_->port(),
                               "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 4\r\n"
                               "Expect: 100-continue\r\n\r\n");
  EXPECT_NE(ok.text.find("100 Continue"), std::string::npos) << ok.text;
}

TEST_F(ServiceTest, ContentEncodingIs415) {
  start();
  const auto raw = raw_exchange(service_->port(),
                                "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 4\r\n"
                                "Content-Encoding: gzip\r\n\r\n");
  EXPECT_EQ(raw.status, 415) << raw.text;
  const auto error = proto::parse_error_body(raw_body(raw));
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->message.find("gzip"), std::string::npos);
}

TEST_F(ServiceTest, MalformedRequestsGetJsonErrors) {
  start();
  auto raw = raw_exchange(service_->port(), "GARBAGE\r\n\r\n");
  EXPECT_EQ(raw.status, 400) << raw.text;
  raw = raw_exchange(service_->port(), "GET /nowhere HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(raw.status, 404);
  EXPECT_TRUE(proto::parse_error_body(raw_body(raw)).has_value()) << raw.text;
  raw = raw_exchange(service_->port(),
                     "PUT /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(raw.status, 405) << raw.text;
  EXPECT_NE(raw.text.find("Allow: POST"), std::string::npos);
  EXPECT_TRUE(client::Client(client::ClientOptions{url()}).health().has_value());
}

TEST_F(ServiceTest, FullQueueIs429WithRetryAfterAndNotReady) {
  ServerConfig config;
  config.workers = 1;
  config.queue_capacity = 1;
  config.retry_after_s = 7;
  start(config);
  control_.close_gate();
  client::Client client = make_client();
  const auto running = submit_ok(client);
  ASSERT_TRUE(control_.wait_running(1));
  const auto queued = submit_ok(client);
  const auto refused = client.submit("mesh", {});
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 429);
  EXPECT_EQ(refused.error().error.code, "queue_full");
  EXPECT_EQ(refused.error().retry_after_s, 7);
  const auto ready = client.ready();
  ASSERT_FALSE(ready.has_value());
  EXPECT_EQ(ready.error().http_status, 503);

  control_.open_gate();
  for (const auto& job : {running, queued}) {
    const auto done = client.wait(job.id);
    ASSERT_TRUE(done.has_value());
    EXPECT_EQ(done->state, proto::JobState::kSucceeded);
  }
  EXPECT_TRUE(client.ready().has_value());
  const auto metrics = client.metrics();
  ASSERT_TRUE(metrics.has_value());
  EXPECT_NE(metrics->find("bluedart_jobs_rejected_total{status=\"429\"} 1"), std::string::npos);
  EXPECT_NE(metrics->find("bluedart_jobs_finished_total{state=\"succeeded\"} 2"),
            std::string::npos);
}

TEST_F(ServiceTest, CancelQueuedRunningFinishedAndUnknownJobs) {
  ServerConfig config;
  config.workers = 1;
  start(config);
  control_.close_gate();
  client::Client client = make_client();
  const auto running = submit_ok(client);
  ASSERT_TRUE(control_.wait_running(1));
  const auto queued = submit_ok(client);

  const auto cancelled_queued = client.cancel(queued.id);
  ASSERT_TRUE(cancelled_queued.has_value()) << cancelled_queued.error().describe();
  EXPECT_EQ(cancelled_queued->state, proto::JobState::kCancelled);

  const auto cancelling = client.cancel(running.id);
  ASSERT_TRUE(cancelling.has_value());
  const auto done = client.wait(running.id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kCancelled);
  ASSERT_TRUE(done->error.has_value());
  EXPECT_EQ(done->error->code, "cancelled");
  EXPECT_EQ(control_.started, 1);  // the queued job never ran

  const auto again = client.cancel(running.id);
  ASSERT_FALSE(again.has_value());
  EXPECT_EQ(again.error().http_status, 409);
  const auto unknown = client.cancel("0123456789abcdef0123456789abcdef");
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().http_status, 404);
  const auto points = client.fetch_points(running.id);
  ASSERT_FALSE(points.has_value());
  EXPECT_EQ(points.error().http_status, 409);
}

TEST_F(ServiceTest, JobOverTheTimeLimitFailsWithAClearError) {
  ServerConfig config;
  config.job_timeout = std::chrono::milliseconds(50);
  start(config);
  control_.close_gate();  // the run would go on forever
  client::Client client = make_client();
  const auto job = submit_ok(client);
  const auto done = client.wait(job.id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kFailed);
  ASSERT_TRUE(done->error.has_value());
  EXPECT_EQ(done->error->code, "timeout");
  EXPECT_NE(done->error->message.find("50 ms"), std::string::npos) << done->error->message;
}

TEST_F(ServiceTest, FinishedJobsExpireAfterTheirTimeToLive) {
  ServerConfig config;
  config.result_ttl = std::chrono::milliseconds(150);
  start(config);
  client::Client client = make_client();
  const auto job = submit_ok(client);
  ASSERT_EQ(client.wait(job.id)->state, proto::JobState::kSucceeded);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const auto status = client.status(job.id);
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().http_status, 410);
  EXPECT_EQ(status.error().error.code, "gone");
  const auto points = client.fetch_points(job.id);
  ASSERT_FALSE(points.has_value());
  EXPECT_EQ(points.error().http_status, 410);
  const auto unknown = client.status("ffffffffffffffffffffffffffffffff");
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().http_status, 404);
}

TEST_F(ServiceTest, MemoryBudgetExpiresTheOldestResults) {
  ServerConfig config;
  config.workers = 1;
  control_.payload_bytes = 4000;
  config.result_memory_bytes = 6000;  // room for one result, not two
  start(config);
  client::Client client = make_client();
  const auto first = submit_ok(client);
  ASSERT_EQ(client.wait(first.id)->state, proto::JobState::kSucceeded);
  const auto second = submit_ok(client);
  ASSERT_EQ(client.wait(second.id)->state, proto::JobState::kSucceeded);
  const auto old = client.fetch_points(first.id);
  ASSERT_FALSE(old.has_value());
  EXPECT_EQ(old.error().http_status, 410);
  EXPECT_TRUE(client.fetch_points(second.id).has_value());

  control_.payload_bytes = 10000;  // one result alone over the budget: the job fails
  const auto huge = submit_ok(client);
  const auto done = client.wait(huge.id);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->state, proto::JobState::kFailed);
  EXPECT_EQ(done->error->code, "limit_exceeded");
}

TEST_F(ServiceTest, SpectrumOnlyWhenAsked) {
  start();
  client::Client client = make_client();
  const auto plain = submit_ok(client);
  ASSERT_EQ(client.wait(plain.id)->state, proto::JobState::kSucceeded);
  const auto none = client.fetch_spectrum_json(plain.id);
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().http_status, 404);
  EXPECT_NE(none.error().error.message.find("spectrum=true"), std::string::npos);

  proto::SampleOptions options;
  options.spectrum = true;
  const auto with = submit_ok(client, options);
  ASSERT_EQ(client.wait(with.id)->state, proto::JobState::kSucceeded);
  const auto text = client.fetch_spectrum_json(with.id);
  ASSERT_TRUE(text.has_value());
  EXPECT_EQ(*text, testing::fake_spectrum_json());
}

TEST_F(ServiceTest, SpectrumSvgOnlyWhenAsked) {
  start();
  client::Client client = make_client();
  const auto plain = submit_ok(client);
  proto::SampleOptions options;
  options.spectrum = true;
  const auto with = submit_ok(client, options);
  ASSERT_EQ(client.wait(plain.id)->state, proto::JobState::kSucceeded);
  ASSERT_EQ(client.wait(with.id)->state, proto::JobState::kSucceeded);
  httplib::Client http(url());
  testing::record_answers_of(http);
  const auto none = http.Get(("/v1/jobs/" + plain.id + "/spectrum.svg").c_str());
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 404);
  EXPECT_NE(none->body.find("spectrum=true"), std::string::npos) << none->body;
  const auto svg = http.Get(("/v1/jobs/" + with.id + "/spectrum.svg").c_str());
  ASSERT_TRUE(svg);
  EXPECT_EQ(svg->status, 200);
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_EQ(svg->body, testing::fake_spectrum_svg());
  EXPECT_NE(svg->get_header_value("Content-Security-Policy").find("default-src 'none'"),
            std::string::npos);
  const auto unknown = http.Get("/v1/jobs/00000000000000000000000000000000/spectrum.svg");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
}

TEST_F(ServiceTest, PageFilesAreBuiltInWithAPolicyThatAllowsNothingElsewhere) {
  start();
  httplib::Client http(url());
  testing::record_answers_of(http);
  for (const auto& [path, type] : {std::pair{"/", "text/html"},
                                   {"/assets/app.js", "text/javascript"},
                                   {"/assets/app.css", "text/css"},
                                   {"/openapi.json", "application/json"}}) {
    const auto answer = http.Get(path);
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 200) << path;
    EXPECT_TRUE(answer->get_header_value("Content-Type").starts_with(type)) << path;
    EXPECT_GT(answer->body.size(), 100u) << path;
    const std::string policy = answer->get_header_value("Content-Security-Policy");
    EXPECT_NE(policy.find("default-src 'none'"), std::string::npos) << path;
    EXPECT_NE(policy.find("script-src 'self'"), std::string::npos) << path;
    EXPECT_EQ(policy.find("http"), std::string::npos) << "no other origin allowed: " << policy;
  }
  const auto page = http.Get("/");
  ASSERT_TRUE(page);
  EXPECT_NE(page->body.find("/assets/app.js"), std::string::npos);
  EXPECT_EQ(page->body.find("<script>"), std::string::npos) << "no inline script";
  const auto missing = http.Get("/assets/app.map");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  const auto post = http.Post("/", "x", "text/plain");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);
}

TEST_F(ServiceTest, DrainRefusesNewJobsButFinishesQueuedAndRunningOnes) {
  ServerConfig config;
  config.workers = 1;
  start(config);
  control_.close_gate();
  client::Client client = make_client();
  const auto running = submit_ok(client);
  ASSERT_TRUE(control_.wait_running(1));
  const auto queued = submit_ok(client);
  service_->begin_drain();

  const auto ready = client.ready();
  ASSERT_FALSE(ready.has_value());
  EXPECT_EQ(ready.error().http_status, 503);
  const auto refused = client.submit("mesh", {});
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 503);
  EXPECT_EQ(refused.error().error.code, "draining");
  EXPECT_TRUE(client.status(queued.id).has_value());
  EXPECT_FALSE(service_->is_idle());

  control_.open_gate();
  service_->wait_idle();
  for (const auto& job : {running, queued}) {
    const auto done = client.status(job.id);
    ASSERT_TRUE(done.has_value());
    EXPECT_EQ(done->state, proto::JobState::kSucceeded);
    EXPECT_TRUE(client.fetch_points(job.id).has_value());
  }
  EXPECT_TRUE(client.health().has_value());
}

TEST_F(ServiceTest, OneJsonAccessLogLinePerRequest) {
  start();
  client::Client client = make_client();
  ASSERT_TRUE(client.health().has_value());
  ASSERT_FALSE(client.status("nope").has_value());
  const auto job = submit_ok(client);
  // The line is written just after the answer is sent: give the server a moment.
  std::vector<std::string> lines;
  for (int i = 0; i < 500 && lines.size() < 3; ++i) {
    lines = log_lines();
    if (lines.size() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(lines.size(), 3u);
  const auto first = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(first["method"], "GET");
  EXPECT_EQ(first["path"], "/healthz");
  EXPECT_EQ(first["status"], 200);
  EXPECT_TRUE(first.contains("duration_ms"));
  EXPECT_TRUE(first.contains("time"));
  EXPECT_EQ(nlohmann::json::parse(lines[1])["status"], 404);
  const auto third = nlohmann::json::parse(lines[2]);
  EXPECT_EQ(third["status"], 202);
  EXPECT_EQ(third["bytes_in"], std::string("mesh bytes").size());
}

TEST_F(ServiceTest, UnreachableServerIsATransportFailure) {
  start();
  const int port = service_->port();
  service_->stop();
  client::ClientOptions options;
  options.server_url = "http://127.0.0.1:" + std::to_string(port);
  options.connect_timeout = std::chrono::milliseconds(500);
  client::Client client(options);
  const auto status = client.status("0123456789abcdef0123456789abcdef");
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().kind, client::FailureKind::kTransport);
  EXPECT_EQ(status.error().http_status, 0);
}

TEST(ClientUrl, ChecksTheForm) {
  EXPECT_TRUE(client::Client::check_url("http://127.0.0.1:8080").has_value());
  EXPECT_TRUE(client::Client::check_url("http://svc.example:80/").has_value());
  EXPECT_FALSE(client::Client::check_url("ftp://x").has_value());
  EXPECT_FALSE(client::Client::check_url("http://host:80/api").has_value());
  EXPECT_FALSE(client::Client::check_url("127.0.0.1:8080").has_value());
}

}  // namespace
}  // namespace bluedart::server
