#include "bluedart/server/service.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <regex>
#include <thread>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "auth.h"
#include "bluedart/proto/error.h"
#include "bluedart/proto/job.h"
#include "connection_guard.h"
#include "embedded_store.h"
#include "job_memory.h"
#include "job_requests.h"
#include "job_store.h"
#include "metrics.h"
#include "page_assets.h"
#include "translate.h"

namespace bluedart::server {
namespace {

using detail::Clock;

// Route table: the single source of what is registered; proto/openapi.yaml documents exactly
// these (server_openapi_doc_test).
enum class RouteId {
  kSubmit,
  kList,
  kStatus,
  kPoints,
  kMesh,
  kSpectrum,
  kSpectrumSvg,
  kCancel,
  kHealth,
  kReady,
  kMetrics,
  kPage,
  kPageAsset,
  kOpenApi,
};

struct RouteEntry {
  RouteId id;
  Route route;
  std::string pattern;  // httplib regex
};

const std::vector<RouteEntry>& route_entries() {
  static const std::vector<RouteEntry> kEntries = {
      {RouteId::kSubmit, {"POST", "/v1/jobs"}, R"(/v1/jobs)"},
      {RouteId::kList, {"GET", "/v1/jobs"}, R"(/v1/jobs)"},
      {RouteId::kStatus, {"GET", "/v1/jobs/{id}"}, R"(/v1/jobs/([^/]+))"},
      {RouteId::kPoints, {"GET", "/v1/jobs/{id}/points"}, R"(/v1/jobs/([^/]+)/points)"},
      {RouteId::kMesh, {"GET", "/v1/jobs/{id}/mesh"}, R"(/v1/jobs/([^/]+)/mesh)"},
      {RouteId::kSpectrum, {"GET", "/v1/jobs/{id}/spectrum"}, R"(/v1/jobs/([^/]+)/spectrum)"},
      {RouteId::kSpectrumSvg,
       {"GET", "/v1/jobs/{id}/spectrum.svg"},
       R"(/v1/jobs/([^/]+)/spectrum\.svg)"},
      {RouteId::kCancel, {"DELETE", "/v1/jobs/{id}"}, R"(/v1/jobs/([^/]+))"},
      {RouteId::kHealth, {"GET", "/healthz"}, R"(/healthz)"},
      {RouteId::kReady, {"GET", "/readyz"}, R"(/readyz)"},
      {RouteId::kMetrics, {"GET", "/metrics"}, R"(/metrics)"},
      {RouteId::kPage, {"GET", "/"}, R"(/)"},
      {RouteId::kPageAsset, {"GET", "/assets/{name}"}, R"(/assets/([^/]+))"},
      {RouteId::kOpenApi, {"GET", "/openapi.json"}, R"(/openapi\.json)"},
  };
  return kEntries;
}

// Request start time for the access log, set by the pre-routing handler on the thread that
// serves the request (cpp-httplib runs a request start to end on one thread).
thread_local std::optional<Clock::time_point> request_started;

// The tenant of the request on this thread: the token's name with --auth-token-file, ""
// without (every job then shares one owner, as before tenants). Set by pre_route.
thread_local std::string request_tenant;

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm parts{};
  gmtime_r(&seconds, &parts);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", parts.tm_year + 1900,
                parts.tm_mon + 1, parts.tm_mday, parts.tm_hour, parts.tm_min, parts.tm_sec,
                static_cast<int>(millis));
  return buffer;
}

void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(proto::to_text(body), "application/json");
}

void send_error(httplib::Response& res, int status, std::string_view code, std::string message) {
  res.status = status;
  res.set_content(proto::error_body(proto::Error{std::string(code), std::move(message)}),
                  "application/json");
}

// For answers given before the body was read: the unread bytes must not be parsed as the next
// request on this connection.
void close_after(httplib::Response& res) { res.set_header("Connection", "close"); }

// Answers `res` (an error with its JSON body) and then closes the connection. cpp-httplib 0.11
// keeps a connection open whatever the response headers say, so a request refused before its
// body was read would be followed by that body parsed as further requests (a log line per
// line of it, or a request smuggled inside it). The body goes out through a content provider
// that writes it whole and then reports failure, which makes the server drop the connection
// right after the answer.
void answer_and_close(httplib::Response& res) {
  close_after(res);
  auto body = std::make_shared<const std::string>(std::move(res.body));
  res.body.clear();
  std::string type = res.get_header_value("Content-Type");
  if (type.empty()) type = "application/json";
  res.headers.erase("Content-Type");
  res.set_content_provider(
      body->size(), type, [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        if (offset < body->size())
          sink.write(body->data() + offset, std::min(length, body->size() - offset));
        return false;
      });
}

// GET / and the page's files, built into the binary (page_assets.h).
void serve_embedded(const httplib::Request& req, httplib::Response& res) {
  const auto file = detail::find_embedded_file(req.path);
  if (!file) {
    return send_error(
        res, 404, proto::error_code::kNotFound,
        "no page file '" + req.path + "' (the page has /assets/app.js and /assets/app.css)");
  }
  res.status = 200;
  res.set_header("Content-Security-Policy", std::string(detail::kPageSecurityPolicy));
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Cache-Control", "no-cache");
  res.set_content(file->bytes.data(), file->bytes.size(), std::string(file->media_type));
}

std::string default_message(int status) {
  switch (status) {
    case 400: return "malformed HTTP request";
    case 404: return "no such resource";
    case 413: return "request body too large";
    case 414: return "request URI too long";
    default: return "request failed with HTTP status " + std::to_string(status);
  }
}

std::string_view default_code(int status) {
  switch (status) {
    case 400: return proto::error_code::kInvalidArgument;
    case 404: return proto::error_code::kNotFound;
    case 413: return proto::error_code::kPayloadTooLarge;
    default:
      return status >= 500 ? proto::error_code::kInternal : proto::error_code::kInvalidArgument;
  }
}

// cpp-httplib's request processing over the connection guard's streams: the guard accepts,
// reads headers and keeps connections; this serves one request at a time.
class GuardedHttp : public httplib::Server {
 public:
  /// cpp-httplib writes content-provider bodies only while its listening socket is valid;
  /// the guard's stands in for it. `accepting` false makes running providers stop.
  void set_accepting(bool accepting, int listen_fd) {
    svr_sock_ = accepting ? listen_fd : INVALID_SOCKET;
  }
  /// True when the connection may carry a further request.
  bool serve_one(httplib::Stream& stream, bool last) {
    bool connection_closed = false;
    const bool written = process_request(stream, last, connection_closed, nullptr);
    return written && !connection_closed;
  }
};

}  // namespace

const std::vector<Route>& routes() {
  static const std::vector<Route> kRoutes = [] {
    std::vector<Route> list;
    for (const RouteEntry& entry : route_entries()) list.push_back(entry.route);
    return list;
  }();
  return kRoutes;
}

struct Service::Impl {
  ServerConfig config;
  Engine engine;
  LogSink log;
  detail::Metrics metrics;
  std::unique_ptr<detail::JobStore> store;
  detail::TokenSet tokens;  // consulted only when config.auth_token_file is set
  GuardedHttp http;
  std::unique_ptr<detail::ConnectionGuard> guard;
  int port = 0;
  std::atomic<bool> draining{false};
  std::atomic<int> long_polls{0};  // GET status requests currently waiting
  std::mutex log_mutex;
  std::once_flag stopped;

  void install();
  void handle(RouteId id, const httplib::Request& req, httplib::Response& res);
  httplib::Server::HandlerResponse pre_route(const httplib::Request& req, httplib::Response& res);
  bool refuse_submit(const httplib::Request& req, httplib::Response& res);
  void access_log(const httplib::Request& req, const httplib::Response& res);
  detail::Gauges gauges() const;

  void submit(const httplib::Request& req, std::string_view body, httplib::Response& res);
  // POST /v1/jobs: reads the body itself (Content-Length or chunked; raw or the first part
  // of a multipart form), so that cpp-httplib applies none of its form handling to it.
  void submit_streamed(const httplib::Request& req, httplib::Response& res,
                       const httplib::ContentReader& reader);
  void status(const std::string& id, const httplib::Request& req, httplib::Response& res);
  // GET .../points (kPoints: the samples, or a mesh job's vertices) and GET .../mesh (kMesh).
  void download(const std::string& id, proto::OutputKind kind, const httplib::Request& req,
                httplib::Response& res);
  // The spectrum document, or (as_svg) the CLI's SVG figure of it.
  void spectrum(const std::string& id, const httplib::Request& req, httplib::Response& res,
                bool as_svg);
  void cancel(const std::string& id, httplib::Response& res);
  void list(const httplib::Request& req, httplib::Response& res);
  void ready(httplib::Response& res);
  // /healthz and /readyz on the guard's event thread (never blocks); nullopt for the rest.
  std::optional<detail::InlineAnswer> answer_inline(const detail::RequestHead& head);
  // Bearer token check of /v1/ (and /metrics with --auth-metrics); true when it answered 401.
  bool refuse_unauthorized(const httplib::Request& req, httplib::Response& res);
  // Looks a job up and answers 404/410/503 itself when it cannot be read.
  std::optional<detail::Lookup> find_or_answer(const std::string& id, bool with_output,
                                               httplib::Response& res);
  // The finished output of a job, or answers 409 (not finished / not succeeded).
  std::shared_ptr<const JobOutput> output_or_answer(const detail::Lookup& job,
                                                    httplib::Response& res);
  void answer_unavailable(httplib::Response& res, const std::string& why);
};

detail::Gauges Service::Impl::gauges() const {
  detail::Gauges gauges;
  gauges.store = store->gauges();
  gauges.queue_capacity = config.queue_capacity;
  gauges.workers = config.role == ServerRole::kApi ? 0 : config.resolved_workers();
  gauges.draining = draining;
  if (guard) gauges.connections = guard->counters();
  return gauges;
}

// Bytes of the body the current thread's request streamed (cpp-httplib leaves req.body empty
// for a content-reader route); read and reset by access_log on the same thread.
thread_local std::size_t streamed_body_bytes = 0;

httplib::Server::HandlerResponse Service::Impl::pre_route(const httplib::Request& req,
                                                          httplib::Response& res) {
  using Handled = httplib::Server::HandlerResponse;
  request_started = Clock::now();
  request_tenant.clear();
  if (refuse_unauthorized(req, res)) {
    answer_and_close(res);
    return Handled::Handled;
  }
  if (config.role == ServerRole::kWorker && req.path.starts_with("/v1/")) {
    close_after(res);
    send_error(res, 404, proto::error_code::kNotFound,
               "this node runs --role worker and serves only /healthz, /readyz and /metrics; "
               "send " +
                   req.path + " to an API node");
    answer_and_close(res);
    return Handled::Handled;
  }
  // Bodies we would have to decode are refused before cpp-httplib reads them; a chunked
  // upload is read (and bounded) by submit_streamed.
  const bool is_submit = req.method == "POST" && req.path == "/v1/jobs";
  const bool chunked = req.get_header_value("Transfer-Encoding") == "chunked";
  if (req.has_header("Transfer-Encoding") && !(chunked && is_submit)) {
    close_after(res);
    send_error(res, 411, proto::error_code::kLengthRequired,
               "Transfer-Encoding '" + req.get_header_value("Transfer-Encoding") +
                   "' is not accepted" +
                   (is_submit ? ": send the body chunked or with a Content-Length"
                              : ": " + req.method + " " + req.path + " takes no body"));
    answer_and_close(res);
    return Handled::Handled;
  }
  if (req.has_header("Content-Encoding")) {
    close_after(res);
    send_error(res, 415, proto::error_code::kUnsupported,
               "Content-Encoding '" + req.get_header_value("Content-Encoding") +
                   "' is not accepted: send the mesh bytes uncompressed");
    answer_and_close(res);
    return Handled::Handled;
  }
  // Known path, wrong method: 405 with Allow.
  std::string allowed;
  bool path_known = false;
  bool method_known = false;
  static const std::vector<std::regex> kPatterns = [] {
    std::vector<std::regex> patterns;
    for (const RouteEntry& entry : route_entries()) patterns.emplace_back(entry.pattern);
    return patterns;
  }();
  for (std::size_t i = 0; i < route_entries().size(); ++i) {
    const RouteEntry& entry = route_entries()[i];
    if (!std::regex_match(req.path, kPatterns[i])) continue;
    path_known = true;
    if (entry.route.method == req.method || (req.method == "HEAD" && entry.route.method == "GET")) {
      method_known = true;
    }
    if (allowed.find(entry.route.method) == std::string::npos) {
      allowed += (allowed.empty() ? "" : ", ") + entry.route.method;
    }
  }
  if (path_known && !method_known) {
    close_after(res);
    res.set_header("Allow", allowed);
    send_error(
        res, 405, proto::error_code::kInvalidArgument,
        "method " + req.method + " is not allowed on " + req.path + " (allowed: " + allowed + ")");
    answer_and_close(res);
    return Handled::Handled;
  }
  if (!is_submit && req.has_header("Content-Length") &&
      req.get_header_value("Content-Length") != "0") {
    // cpp-httplib would leave a GET body unread in the connection: refuse it outright.
    close_after(res);
    const std::string length_text = req.get_header_value("Content-Length");
    unsigned long long length = 0;
    std::from_chars(length_text.data(), length_text.data() + length_text.size(), length);
    if (length > config.max_body_bytes) {
      send_error(res, 413, proto::error_code::kPayloadTooLarge,
                 "body of " + length_text + " bytes exceeds the limit of " +
                     std::to_string(config.max_body_bytes) + " bytes (--max-body)");
    } else {
      send_error(res, 400, proto::error_code::kInvalidArgument,
                 req.method + " " + req.path + " takes no body");
    }
    answer_and_close(res);
    return Handled::Handled;
  }
  if (is_submit && refuse_submit(req, res)) {
    answer_and_close(res);
    return Handled::Handled;
  }
  return Handled::Unhandled;
}

bool Service::Impl::refuse_unauthorized(const httplib::Request& req, httplib::Response& res) {
  if (config.auth_token_file.empty()) return false;
  const bool guarded = req.path.starts_with("/v1/") || req.path == "/v1" ||
                       (config.auth_metrics && req.path == "/metrics");
  if (!guarded) return false;
  if (!req.has_header("Authorization")) {
    res.set_header("WWW-Authenticate", "Bearer realm=\"bluedart\"");
    send_error(res, 401, proto::error_code::kUnauthorized,
               req.path + " needs an Authorization: Bearer <token> header");
  } else if (auto tenant = tokens.identify(req.get_header_value("Authorization")); !tenant) {
    res.set_header("WWW-Authenticate", "Bearer realm=\"bluedart\", error=\"invalid_token\"");
    send_error(res, 401, proto::error_code::kUnauthorized,
               "the bearer token is not accepted by this server");
  } else {
    request_tenant = std::move(*tenant);
    return false;
  }
  if (req.method == "POST" && req.path == "/v1/jobs") metrics.job_rejected(401);
  return true;
}

void Service::Impl::answer_unavailable(httplib::Response& res, const std::string& why) {
  res.set_header("Retry-After", std::to_string(config.retry_after_s));
  send_error(res, 503, proto::error_code::kUnavailable, why);
}

// Admission of POST /v1/jobs: draining, Content-Length, body limit, queue. Called before the
// body is read (pre_route, also for a client waiting for "100 Continue", which then never
// sends it; the answer closes the connection) and again after it was read (the queue may
// have filled meanwhile). True when it answered `res`.
bool Service::Impl::refuse_submit(const httplib::Request& req, httplib::Response& res) {
  const bool chunked = req.get_header_value("Transfer-Encoding") == "chunked";
  const std::string retry_after = std::to_string(config.retry_after_s);
  if (draining) {
    close_after(res);
    res.set_header("Retry-After", retry_after);
    send_error(res, 503, proto::error_code::kDraining,
               "the server is draining for shutdown and accepts no new jobs");
    metrics.job_rejected(503);
    return true;
  }
  if (!store->is_reachable()) {
    close_after(res);
    answer_unavailable(res,
                       "the job store (Redis) is unreachable; retry after " + retry_after + " s");
    metrics.job_rejected(503);
    return true;
  }
  if (!req.has_header("Content-Length") && !chunked) {
    close_after(res);
    send_error(res, 411, proto::error_code::kLengthRequired,
               "POST /v1/jobs needs a Content-Length header or a chunked body (the mesh "
               "file as the body)");
    metrics.job_rejected(411);
    return true;
  }
  // A chunked body's size is checked while it is read (submit_streamed).
  const std::string length_text =
      chunked ? std::string("0") : req.get_header_value("Content-Length");
  unsigned long long length = 0;
  const auto [end, status] =
      std::from_chars(length_text.data(), length_text.data() + length_text.size(), length);
  if (length_text.empty() || status != std::errc() ||
      end != length_text.data() + length_text.size()) {
    close_after(res);
    send_error(res, 400, proto::error_code::kInvalidArgument,
               "Content-Length '" + length_text + "' is not a byte count");
    metrics.job_rejected(400);
    return true;
  }
  if (length > config.max_body_bytes) {
    close_after(res);
    send_error(res, 413, proto::error_code::kPayloadTooLarge,
               "body of " + length_text + " bytes exceeds the limit of " +
                   std::to_string(config.max_body_bytes) + " bytes (--max-body)");
    metrics.job_rejected(413);
    return true;
  }
  if (req.has_header("Idempotency-Key")) {
    const std::string key = req.get_header_value("Idempotency-Key");
    std::optional<std::string> problem = detail::idempotency_key_problem(key);
    if (req.get_header_value_count("Idempotency-Key") > 1) problem = "given more than once";
    if (problem) {
      close_after(res);
      send_error(res, 400, proto::error_code::kInvalidArgument,
                 "header 'Idempotency-Key': " + *problem);
      metrics.job_rejected(400);
      return true;
    }
  }
  // With an Idempotency-Key the store decides: a repeat of a kept job is answered with it
  // even while the queue is full (a retry whose first answer was lost must find its job).
  if (!req.has_header("Idempotency-Key") && store->is_queue_full()) {
    close_after(res);
    res.set_header("Retry-After", retry_after);
    send_error(res, 429, proto::error_code::kQueueFull,
               "the job queue is full (" + std::to_string(config.queue_capacity) +
                   " jobs waiting); retry after " + retry_after + " s");
    metrics.job_rejected(429);
    return true;
  }
  return false;
}

void Service::Impl::access_log(const httplib::Request& req, const httplib::Response& res) {
  const std::size_t bytes_in = req.body.size() + std::exchange(streamed_body_bytes, 0);
  const std::size_t bytes_out = res.body.empty() ? res.content_length_ : res.body.size();
  metrics.request(res.status, bytes_in, bytes_out);
  if (!config.access_log) return;
  nlohmann::json line = {
      {"time", utc_now()},      {"remote", req.remote_addr}, {"method", req.method},
      {"path", req.path},       {"status", res.status},      {"bytes_in", bytes_in},
      {"bytes_out", bytes_out},
  };
  if (!config.auth_token_file.empty() && !request_tenant.empty()) line["tenant"] = request_tenant;
  if (request_started) {
    line["duration_ms"] =
        std::chrono::duration<double, std::milli>(Clock::now() - *request_started).count();
    request_started.reset();
  }
  const std::string text = proto::to_text(line);
  const std::lock_guard lock(log_mutex);
  if (log) {
    log(text);
  } else {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);
  }
}

void Service::Impl::install() {
  // Accepting, timeouts and keep-alive are the connection guard's; these set what
  // cpp-httplib writes in the Keep-Alive header.
  http.set_keep_alive_timeout(config.keep_alive.count());
  http.set_keep_alive_max_count(100);
  http.set_payload_max_length(config.max_body_bytes);
  http.set_pre_routing_handler(
      [this](const httplib::Request& req, httplib::Response& res) { return pre_route(req, res); });
  // A client that waits for "100 Continue" gets the refusal instead, before sending the body.
  http.set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
    return pre_route(req, res) == httplib::Server::HandlerResponse::Handled ? res.status : 100;
  });
  http.set_logger(
      [this](const httplib::Request& req, const httplib::Response& res) { access_log(req, res); });
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        // Never echo what() into the answer: it may carry anything.
        res.headers.clear();
        send_error(res, 500, proto::error_code::kInternal, "internal error");
      });
  http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty() || res.content_length_ > 0) return;  // ours (answer_and_close)
    send_error(res, res.status, default_code(res.status), default_message(res.status));
  });
  for (const RouteEntry& entry : route_entries()) {
    const RouteId id = entry.id;
    auto handler = [this, id](const httplib::Request& req, httplib::Response& res) {
      try {
        handle(id, req, res);
      } catch (const std::exception& error) {
        std::fprintf(stderr, "bluedart-server: %s %s: %s\n", req.method.c_str(), req.path.c_str(),
                     error.what());
        res.headers.clear();
        send_error(res, 500, proto::error_code::kInternal, "internal error");
      }
    };
    if (entry.route.method == "GET") http.Get(entry.pattern, handler);
    if (entry.route.method == "POST") {
      http.Post(entry.pattern, [this](const httplib::Request& req, httplib::Response& res,
                                      const httplib::ContentReader& reader) {
        try {
          submit_streamed(req, res, reader);
        } catch (const std::exception& error) {
          std::fprintf(stderr, "bluedart-server: %s %s: %s\n", req.method.c_str(), req.path.c_str(),
                       error.what());
          res.headers.clear();
          close_after(res);
          send_error(res, 500, proto::error_code::kInternal, "internal error");
        }
      });
    }
    if (entry.route.method == "DELETE") http.Delete(entry.pattern, handler);
  }
}

void Service::Impl::handle(RouteId id, const httplib::Request& req, httplib::Response& res) {
  const std::string job_id = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
  switch (id) {
    case RouteId::kSubmit: return submit(req, req.body, res);
    case RouteId::kList: return list(req, res);
    case RouteId::kStatus: return status(job_id, req, res);
    case RouteId::kPoints: return download(job_id, proto::OutputKind::kPoints, req, res);
    case RouteId::kMesh: return download(job_id, proto::OutputKind::kMesh, req, res);
    case RouteId::kSpectrum: return spectrum(job_id, req, res, false);
    case RouteId::kSpectrumSvg: return spectrum(job_id, req, res, true);
    case RouteId::kCancel: return cancel(job_id, res);
    case RouteId::kHealth: return send_json(res, 200, {{"status", "ok"}});
    case RouteId::kReady: return ready(res);
    case RouteId::kMetrics:
      res.status = 200;
      res.set_content(metrics.render(gauges()), "text/plain; version=0.0.4");
      return;
    case RouteId::kPage:
    case RouteId::kPageAsset:
    case RouteId::kOpenApi: return serve_embedded(req, res);
  }
}

void Service::Impl::submit_streamed(const httplib::Request& req, httplib::Response& res,
                                    const httplib::ContentReader& reader) {
  std::string body;
  bool too_large = false;
  // Past the limit the rest is read and dropped, so that the connection stays in step.
  const auto append = [&](const char* data, std::size_t length) {
    if (too_large || body.size() + length > config.max_body_bytes) {
      too_large = true;
      body.clear();
      return true;
    }
    body.append(data, length);
    return true;
  };
  bool read = false;
  std::size_t parts = 0;
  if (req.is_multipart_form_data()) {
    // A form upload (curl -F mesh=@file.glb): the first part is the mesh, the rest is ignored.
    read = reader(
        [&](const httplib::MultipartFormData&) {
          ++parts;
          return true;
        },
        [&](const char* data, std::size_t length) {
          return parts == 1 ? append(data, length) : true;
        });
  } else {
    read = reader(append);
  }
  streamed_body_bytes = body.size();
  if (refuse_submit(req, res)) return;
  if (too_large) {
    close_after(res);
    metrics.job_rejected(413);
    return send_error(res, 413, proto::error_code::kPayloadTooLarge,
                      "body exceeds the limit of " + std::to_string(config.max_body_bytes) +
                          " bytes (--max-body)");
  }
  if (!read) {
    close_after(res);
    metrics.job_rejected(400);
    return send_error(res, 400, proto::error_code::kInvalidArgument,
                      req.is_multipart_form_data()
                          ? "the multipart body could not be read (boundary or part headers)"
                          : "the request body could not be read to its end");
  }
  submit(req, body, res);
}

void Service::Impl::submit(const httplib::Request& req, std::string_view body,
                           httplib::Response& res) {
  auto options = proto::parse_sample_options(req.params);
  if (!options) {
    metrics.job_rejected(400);
    return send_error(res, 400, options.error().code, options.error().message);
  }
  if (auto suits = proto::check_output_format(*options); !suits) {
    metrics.job_rejected(422);
    return send_error(res, 422, suits.error().code, suits.error().message);
  }
  if (options->samples > config.max_samples) {
    metrics.job_rejected(422);
    return send_error(res, 422, proto::error_code::kLimitExceeded,
                      "parameter 'samples': " + std::to_string(options->samples) +
                          " exceeds the server limit of " + std::to_string(config.max_samples) +
                          " (--max-samples)");
  }
  if (body.empty()) {
    metrics.job_rejected(422);
    return send_error(res, 422, proto::error_code::kBadInput,
                      "the body is empty: send the mesh file (glb, gltf, drc, obj, ply, off)");
  }
  DecodeLimits limits;
  limits.max_bytes = config.max_body_bytes;
  limits.max_faces = config.resolved_max_faces();
  limits.max_image_pixels = config.max_image_pixels;
  limits.threads = static_cast<unsigned>(config.resolved_job_threads());
  core::Result<DecodedInput> decoded = core::make_error(core::ErrorCode::kInternal, "no decoder");
  try {
    decoded = engine.decode(body, limits);
  } catch (const std::exception&) {
    decoded = core::make_error(core::ErrorCode::kInternal, "decoding failed with an exception");
  }
  if (!decoded) {
    const int status = detail::http_status_for(decoded.error().code);
    metrics.job_rejected(status);
    const proto::Error error = detail::to_proto(decoded.error());
    return send_error(res, status, error.code, error.message);
  }
  // A job over the per-job memory budget is refused now, with its estimate and the limit.
  if (auto fits = detail::check_job_memory(decoded->mesh, *options, detail::job_resources(config));
      !fits) {
    metrics.job_rejected(422);
    return send_error(res, 422, proto::error_code::kLimitExceeded, fits.error().message);
  }
  // An explicit list asks for what the input must have: refused now rather than as a failed job.
  for (const std::string& item : proto::attribute_items(options->attributes)) {
    const auto& available = decoded->available_attributes;
    if (std::find(available.begin(), available.end(), item) != available.end()) continue;
    std::string has;
    for (const std::string& name : available) has += (has.empty() ? "" : ", ") + name;
    metrics.job_rejected(422);
    return send_error(res, 422, proto::error_code::kBadInput,
                      "parameter 'attributes': '" + item + "' asked, but this " + decoded->format +
                          " input has no " + item + " values (it has: " +
                          (has.empty() ? "none" : has) + "); use attributes=auto for what it has");
  }
  detail::SubmitRequest request;
  request.upload = body;
  request.input = std::move(*decoded);
  request.options = *options;
  request.owner = request_tenant;
  request.idempotency_key = req.get_header_value("Idempotency-Key");
  if (!request.idempotency_key.empty())
    request.fingerprint = detail::submit_fingerprint(*options, body);
  request.tenant_max_active = config.tenant_max_active;
  const bool has_tenants = !config.auth_token_file.empty();
  auto job = store->submit(std::move(request));
  if (!job) {
    const detail::SubmitRefusal refusal = job.error().refusal;
    using detail::SubmitRefusal;
    const int status =
        refusal == SubmitRefusal::kQueueFull || refusal == SubmitRefusal::kTenantLimit ? 429
        : refusal == SubmitRefusal::kIdempotencyMismatch                               ? 422
                                                                                       : 503;
    metrics.job_rejected(status);
    if (has_tenants) metrics.tenant_rejected(request_tenant, status);
    switch (refusal) {
      case SubmitRefusal::kUnavailable: return answer_unavailable(res, job.error().message);
      case SubmitRefusal::kIdempotencyMismatch:
        return send_error(res, 422, proto::error_code::kIdempotencyMismatch,
                          "header 'Idempotency-Key': already used for job " + job.error().message +
                              " with another body or options; use a new key for a new job");
      case SubmitRefusal::kTenantLimit:
        res.set_header("Retry-After", std::to_string(config.retry_after_s));
        return send_error(res, 429, proto::error_code::kTenantLimit,
                          "this token's tenant has " + std::to_string(job.error().active) +
                              " jobs queued or running, the limit of --tenant-max-active " +
                              std::to_string(config.tenant_max_active) +
                              "; retry when one has finished");
      case SubmitRefusal::kQueueFull:
      case SubmitRefusal::kDraining: break;
    }
    const bool full = refusal == SubmitRefusal::kQueueFull;
    res.set_header("Retry-After", std::to_string(config.retry_after_s));
    return send_error(
        res, status, full ? proto::error_code::kQueueFull : proto::error_code::kDraining,
        full ? "the job queue is full (" + std::to_string(config.queue_capacity) + " jobs waiting)"
             : "the server is draining for shutdown and accepts no new jobs");
  }
  res.set_header("Location", "/v1/jobs/" + job->status.id);
  if (job->is_replay) {
    // The first answer, again: the same job, no second one (Stripe's and the IETF draft's
    // Idempotency-Key).
    res.set_header("Idempotent-Replayed", "true");
    return send_json(res, 200, proto::to_json(job->status));
  }
  metrics.job_accepted();
  if (has_tenants) metrics.tenant_accepted(request_tenant);
  send_json(res, 202, proto::to_json(job->status));
}

std::optional<detail::Lookup> Service::Impl::find_or_answer(const std::string& id, bool with_output,
                                                            httplib::Response& res) {
  detail::Lookup lookup = store->find(id, request_tenant, with_output);
  if (lookup.state == detail::LookupState::kUnavailable) {
    answer_unavailable(res, "the job store (Redis) is unreachable; retry after " +
                                std::to_string(config.retry_after_s) + " s");
    return std::nullopt;
  }
  if (lookup.state == detail::LookupState::kExpired) {
    send_error(res, 410, proto::error_code::kGone,
               "job " + id + " has expired (results are kept for " +
                   std::to_string(config.result_ttl.count()) +
                   " ms and within the result memory budget)");
    return std::nullopt;
  }
  if (lookup.state == detail::LookupState::kUnknown) {
    send_error(res, 404, proto::error_code::kNotFound, "no job with id '" + id + "'");
    return std::nullopt;
  }
  return lookup;
}

std::shared_ptr<const JobOutput> Service::Impl::output_or_answer(const detail::Lookup& job,
                                                                 httplib::Response& res) {
  const proto::JobStatus& status = job.status;
  if (status.state == proto::JobState::kSucceeded && job.output) return job.output;
  if (status.state == proto::JobState::kSucceeded) {
    // Succeeded, but its result expired between the status and the result read.
    send_error(res, 410, proto::error_code::kGone,
               "the result of job " + status.id + " has expired");
    return nullptr;
  }
  std::string message = "job " + status.id + " is " + std::string(proto::to_string(status.state));
  if (!proto::is_terminal(status.state)) {
    message += "; poll GET /v1/jobs/" + status.id + " until its state is succeeded";
  } else if (status.error) {
    message += ": " + status.error->message;
  }
  send_error(res, 409, proto::error_code::kConflict, message);
  return nullptr;
}

void Service::Impl::status(const std::string& id, const httplib::Request& req,
                           httplib::Response& res) {
  const auto query = detail::parse_status_query(req.params);
  if (!query) return send_error(res, 400, proto::error_code::kInvalidArgument, query.error());
  const std::optional<std::chrono::milliseconds> wait = *query;
  auto job = find_or_answer(id, false, res);
  if (!job) return;
  // Long polling holds an HTTP thread: allow it on at most half of them, so submissions and
  // short requests always find a thread; beyond that, answer at once.
  if (wait && wait->count() > 0 && !proto::is_terminal(job->status.state)) {
    if (long_polls.fetch_add(1) < std::max(1, config.resolved_http_threads() / 2)) {
      metrics.waiter_started();
      store->wait_change(job->status, *wait);
      metrics.waiter_ended();
    } else {
      metrics.waiter_refused();
      res.set_header("X-Bluedart-Wait", "busy");
    }
    long_polls.fetch_sub(1);
    job = find_or_answer(id, false, res);
    if (!job) return;
  }
  send_json(res, 200, proto::to_json(job->status));
}

void Service::Impl::list(const httplib::Request& req, httplib::Response& res) {
  auto query = detail::parse_list_query(req.params);
  if (!query) return send_error(res, 400, proto::error_code::kInvalidArgument, query.error());
  query->owner = request_tenant;
  const detail::ListPage page = store->list(*query);
  if (page.is_unavailable) {
    return answer_unavailable(res, "the job store (Redis) is unreachable; retry after " +
                                       std::to_string(config.retry_after_s) + " s");
  }
  proto::JobList list;
  list.jobs = page.jobs;
  if (page.next) list.next = detail::cursor_text(*page.next);
  send_json(res, 200, proto::to_json(list));
}

void Service::Impl::download(const std::string& id, proto::OutputKind kind,
                             const httplib::Request& req, httplib::Response& res) {
  std::optional<proto::OutputFormat> format;
  for (const auto& [name, value] : req.params) {
    if (name != "format" || req.params.count(name) > 1) {
      return send_error(
          res, 400, proto::error_code::kInvalidArgument,
          "parameter '" + name +
              "': " + (name == "format" ? "given more than once" : "unknown (known: format)"));
    }
    format = proto::output_format_from_string(value);
    if (!format) {
      return send_error(
          res, 400, proto::error_code::kInvalidArgument,
          "parameter 'format': expected glb, ply, drc, xyz, obj or off, got '" + value + "'");
    }
    proto::SampleOptions asked;
    asked.output = kind;
    asked.format = *format;
    if (auto suits = proto::check_output_format(asked); !suits) {
      return send_error(res, 422, suits.error().code, suits.error().message);
    }
  }
  const auto job = find_or_answer(id, true, res);
  if (!job) return;
  const auto output = output_or_answer(*job, res);
  if (!output) return;
  if (kind == proto::OutputKind::kMesh && output->output != proto::OutputKind::kMesh) {
    return send_error(res, 404, proto::error_code::kNotFound,
                      "job " + id +
                          " was submitted with output=points; no mesh made (submit "
                          "with output=mesh for one)");
  }
  // A mesh job's own encoding serves GET .../mesh; its points default to glb unless the
  // job's format is one points take too.
  const proto::OutputFormat kept = output->format;
  const proto::OutputFormat wanted =
      format.value_or(proto::can_encode(kind, kept) ? kept : proto::OutputFormat::kGlb);
  std::string bytes;
  if (wanted == kept && kind == output->output) {
    bytes = output->encoded;
  } else {
    auto encoded = engine.encode(*output, kind, wanted);
    if (!encoded) {
      // Kind and format were checked above: what is left is the writer's own error.
      const proto::Error error = detail::to_proto(encoded.error());
      return send_error(res, detail::http_status_for(encoded.error().code), error.code,
                        error.message);
    }
    bytes = std::move(*encoded);
  }
  res.status = 200;
  const std::string suffix = kind == proto::OutputKind::kMesh ? ".mesh." : ".";
  res.set_header("Content-Disposition", "attachment; filename=\"" + id + suffix +
                                            std::string(proto::to_string(wanted)) + "\"");
  res.set_content(std::move(bytes), std::string(proto::media_type(wanted)));
}

void Service::Impl::spectrum(const std::string& id, const httplib::Request& req,
                             httplib::Response& res, bool as_svg) {
  if (!req.params.empty()) {
    return send_error(res, 400, proto::error_code::kInvalidArgument,
                      "parameter '" + req.params.begin()->first + "': unknown (none accepted)");
  }
  const auto job = find_or_answer(id, true, res);
  if (!job) return;
  const auto output = output_or_answer(*job, res);
  if (!output) return;
  if (!output->spectrum_json) {
    return send_error(res, 404, proto::error_code::kNotFound,
                      "job " + id + " was submitted without spectrum=true; no spectrum computed");
  }
  res.status = 200;
  if (!as_svg) return res.set_content(*output->spectrum_json, "application/json");
  if (!output->spectrum_svg) {
    return send_error(res, 404, proto::error_code::kNotFound,
                      "job " + id + " kept no spectrum figure (its engine renders none)");
  }
  res.set_header("Content-Security-Policy", std::string(detail::kSvgSecurityPolicy));
  res.set_content(*output->spectrum_svg, "image/svg+xml");
}

void Service::Impl::cancel(const std::string& id, httplib::Response& res) {
  const detail::CancelResult result = store->cancel(id, request_tenant);
  switch (result.outcome) {
    case detail::CancelOutcome::kCancelled:
      return send_json(res, 200, proto::to_json(result.status));
    case detail::CancelOutcome::kCancelling:
      return send_json(res, 202, proto::to_json(result.status));
    case detail::CancelOutcome::kAlreadyFinished:
      return send_error(res, 409, proto::error_code::kConflict,
                        "job " + id + " already finished (" +
                            std::string(proto::to_string(result.status.state)) + ")");
    case detail::CancelOutcome::kUnavailable:
      return answer_unavailable(res, "the job store (Redis) is unreachable; retry after " +
                                         std::to_string(config.retry_after_s) + " s");
    case detail::CancelOutcome::kExpired:
      return send_error(res, 410, proto::error_code::kGone, "job " + id + " has expired");
    case detail::CancelOutcome::kUnknown:
      return send_error(res, 404, proto::error_code::kNotFound, "no job with id '" + id + "'");
  }
}

void Service::Impl::ready(httplib::Response& res) {
  if (draining) {
    res.set_header("Retry-After", std::to_string(config.retry_after_s));
    return send_error(res, 503, proto::error_code::kDraining, "draining for shutdown");
  }
  if (const auto reason = store->unready_reason()) {
    res.set_header("Retry-After", std::to_string(config.retry_after_s));
    return send_error(
        res, 503,
        store->is_reachable() ? proto::error_code::kQueueFull : proto::error_code::kUnavailable,
        *reason);
  }
  send_json(res, 200, {{"status", "ready"}});
}

std::optional<detail::InlineAnswer> Service::Impl::answer_inline(const detail::RequestHead& head) {
  if (head.method != "GET" || head.has_body) return std::nullopt;
  const bool is_health = head.path == "/healthz";
  if (!is_health && head.path != "/readyz") return std::nullopt;
  request_started = Clock::now();
  httplib::Request req;
  req.method = std::string(head.method);
  req.path = std::string(head.path);
  req.remote_addr = std::string(head.remote_addr);
  httplib::Response res;
  handle(is_health ? RouteId::kHealth : RouteId::kReady, req, res);
  access_log(req, res);
  detail::InlineAnswer answer;
  answer.status = res.status;
  answer.content_type = res.get_header_value("Content-Type");
  for (const auto& [name, value] : res.headers) {
    if (name != "Content-Type" && name != "Content-Length")
      answer.headers.emplace_back(name, value);
  }
  answer.body = std::move(res.body);
  return answer;
}

Service::Service(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Service::~Service() { stop(); }

std::expected<std::unique_ptr<Service>, std::string> Service::start(const ServerConfig& config,
                                                                    Engine engine, LogSink log) {
  if (auto valid = validate(config); !valid) return std::unexpected(valid.error());
  if (!engine.decode || !engine.run || !engine.encode) {
    return std::unexpected("the engine needs decode, run and encode functions");
  }
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->engine = std::move(engine);
  impl->log = std::move(log);
  impl->install();
  if (!config.auth_token_file.empty()) {
    if (auto loaded = impl->tokens.load(config.auth_token_file); !loaded) {
      return std::unexpected("--auth-token-file: " + loaded.error());
    }
  }
  auto store = detail::make_store(config, impl->engine, impl->metrics);
  if (!store) return std::unexpected(store.error());
  impl->store = std::move(*store);
  detail::GuardLimits guard_limits;
  guard_limits.header_timeout = config.header_timeout;
  guard_limits.keep_alive_idle = config.keep_alive;
  guard_limits.body_grace = config.body_grace;
  guard_limits.min_body_rate = config.min_body_rate;
  guard_limits.io_timeout = config.io_timeout;
  guard_limits.max_connections = config.max_connections;
  guard_limits.max_connections_per_client = config.max_connections_per_client;
  guard_limits.threads = config.resolved_http_threads();
  guard_limits.retry_after_s = config.retry_after_s;
  Impl* raw = impl.get();
  detail::GuardHooks hooks;
  hooks.serve = [raw](httplib::Stream& stream, bool last) {
    return raw->http.serve_one(stream, last);
  };
  hooks.answer_inline = [raw](const detail::RequestHead& head) { return raw->answer_inline(head); };
  hooks.error_body = [](std::string_view code, const std::string& message) {
    return proto::error_body(proto::Error{std::string(code), message});
  };
  auto guard =
      detail::ConnectionGuard::start(config.host, config.port, guard_limits, std::move(hooks));
  if (!guard) {
    impl->store->shutdown();
    return std::unexpected(guard.error());
  }
  impl->guard = std::move(*guard);
  impl->port = impl->guard->port();
  impl->http.set_accepting(true, impl->guard->listen_fd());
  return std::unique_ptr<Service>(new Service(std::move(impl)));
}

int Service::port() const { return impl_->port; }

void Service::begin_drain() {
  impl_->draining = true;
  impl_->store->begin_drain();
}

void Service::wait_idle() { impl_->store->wait_idle(); }

bool Service::is_idle() const { return impl_->store->is_idle(); }

std::expected<std::size_t, std::string> Service::reload_tokens() {
  if (impl_->config.auth_token_file.empty()) {
    return std::unexpected(std::string("no --auth-token-file to reload"));
  }
  return impl_->tokens.load(impl_->config.auth_token_file);
}

void Service::stop() {
  if (!impl_) return;
  std::call_once(impl_->stopped, [this] {
    impl_->http.set_accepting(false, -1);
    impl_->guard->stop();
    impl_->store->shutdown();
  });
}

}  // namespace bluedart::server
