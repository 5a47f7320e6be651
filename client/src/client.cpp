#include "bluedart/client/client.h"

#include <fstream>

#include <algorithm>
#include <regex>
#include <thread>

#include <httplib.h>

namespace bluedart::client {
namespace {

constexpr std::string_view kTransportCode = "transport";
constexpr std::string_view kProtocolCode = "protocol";

Failure protocol_failure(int status, std::string message) {
  return Failure{FailureKind::kProtocol, status,
                 proto::Error{std::string(kProtocolCode), std::move(message)}, std::nullopt};
}

std::string transport_reason(httplib::Error error) {
  switch (error) {
    case httplib::Error::Connection: return "connection refused or failed";
    case httplib::Error::ConnectionTimeout: return "connection timed out";
    case httplib::Error::Read: return "no answer (read failed or timed out)";
    case httplib::Error::Write: return "sending failed (connection closed)";
    case httplib::Error::SSLConnection: return "TLS connection failed";
    default: return httplib::to_string(error);
  }
}

std::string strip_slash(std::string url) {
  while (!url.empty() && url.back() == '/') url.pop_back();
  return url;
}

}  // namespace

std::string Failure::describe() const {
  switch (kind) {
    case FailureKind::kTransport: return error.message;
    case FailureKind::kApi:
      return "HTTP " + std::to_string(http_status) + " " + error.code + ": " + error.message;
    case FailureKind::kProtocol:
      return "unexpected answer (HTTP " + std::to_string(http_status) + "): " + error.message;
  }
  return error.message;
}

std::expected<std::string, std::string> read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected("cannot read the token file '" + path + "'");
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto last = line.find_last_not_of(" \t\r");
    return line.substr(first, last - first + 1);
  }
  return std::unexpected("the token file '" + path + "' holds no token");
}

struct Client::Impl {
  ClientOptions options;
  std::string url;
  httplib::Client http;

  explicit Impl(ClientOptions opts)
      : options(std::move(opts)), url(strip_slash(options.server_url)), http(url) {
    http.set_connection_timeout(
        std::chrono::duration_cast<std::chrono::microseconds>(options.connect_timeout));
    http.set_read_timeout(
        std::chrono::duration_cast<std::chrono::microseconds>(options.read_timeout));
    http.set_write_timeout(
        std::chrono::duration_cast<std::chrono::microseconds>(options.read_timeout));
    http.set_keep_alive(true);
    http.set_tcp_nodelay(true);
    if (!options.bearer_token.empty()) http.set_bearer_token_auth(options.bearer_token.c_str());
    if (options.on_answer) {
      http.set_logger([observe = options.on_answer](const httplib::Request& req,
                                                    const httplib::Response& res) {
        observe(req.method, req.path, res.status, res.get_header_value("Content-Type"), res.body);
      });
    }
  }

  // A transport failure, or an API/protocol failure for a non-2xx answer; nullopt when the
  // answer is one of `ok_statuses`.
  std::optional<Failure> check(const httplib::Result& result, const char* what,
                               std::initializer_list<int> ok_statuses) const {
    if (!result) {
      return Failure{FailureKind::kTransport, 0,
                     proto::Error{std::string(kTransportCode),
                                  std::string("cannot reach ") + url + " (" + what +
                                      "): " + transport_reason(result.error())},
                     std::nullopt};
    }
    for (const int ok : ok_statuses) {
      if (result->status == ok) return std::nullopt;
    }
    Failure failure;
    failure.http_status = result->status;
    if (result->has_header("Retry-After")) {
      try {
        failure.retry_after_s = std::stoi(result->get_header_value("Retry-After"));
      } catch (const std::exception&) {
        failure.retry_after_s.reset();
      }
    }
    auto decoded = proto::parse_error_body(result->body);
    if (decoded) {
      failure.kind = FailureKind::kApi;
      failure.error = std::move(*decoded);
    } else {
      failure.kind = FailureKind::kProtocol;
      failure.error = proto::Error{std::string(kProtocolCode),
                                   "HTTP " + std::to_string(result->status) +
                                       " without an error document: " + decoded.error().message};
    }
    return failure;
  }

  Result<proto::JobStatus> status_from(const httplib::Result& result, const char* what,
                                       std::initializer_list<int> ok_statuses) const {
    if (auto failure = check(result, what, ok_statuses)) return std::unexpected(*failure);
    auto status = proto::parse_job_status(result->body);
    if (!status) {
      return std::unexpected(protocol_failure(result->status, status.error().message));
    }
    return std::move(*status);
  }
};

Client::Client(ClientOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Client::~Client() = default;
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;

std::expected<void, std::string> Client::check_url(std::string_view url) {
  static const std::regex kUrl(
      R"(^https?://([A-Za-z0-9.\-]+|\[[0-9A-Fa-f:.]+\])(:[0-9]{1,5})?/*$)");
  if (!std::regex_match(std::string(url), kUrl)) {
    return std::unexpected("server URL '" + std::string(url) +
                           "' is not of the form http://HOST:PORT");
  }
  return {};
}

Result<proto::JobStatus> Client::submit(std::string_view mesh_bytes,
                                        const proto::SampleOptions& options,
                                        const std::string& idempotency_key) {
  const std::string path = "/v1/jobs?" + proto::to_query_string(options);
  httplib::Headers headers;
  if (!idempotency_key.empty()) headers.emplace("Idempotency-Key", idempotency_key);
  const auto result = impl_->http.Post(path.c_str(), headers, mesh_bytes.data(), mesh_bytes.size(),
                                       "application/octet-stream");
  // 200: the job an earlier call with the same Idempotency-Key made.
  return impl_->status_from(result, "submit", {202, 200});
}

Result<proto::JobList> Client::list_jobs(const ListOptions& options) {
  std::string path = "/v1/jobs?limit=" + std::to_string(options.limit);
  if (options.state) path += "&state=" + std::string(proto::to_string(*options.state));
  if (!options.cursor.empty())
    path += "&cursor=" + httplib::detail::encode_query_param(options.cursor);
  const auto result = impl_->http.Get(path.c_str());
  if (auto failure = impl_->check(result, "list", {200})) return std::unexpected(*failure);
  auto list = proto::parse_job_list(result->body);
  if (!list) return std::unexpected(protocol_failure(result->status, list.error().message));
  return std::move(*list);
}

Result<proto::JobStatus> Client::status(const std::string& id, std::chrono::milliseconds wait) {
  std::string path = "/v1/jobs/" + id;
  if (wait.count() > 0) {
    path += "?wait=" + std::to_string(std::min<long long>(wait.count(), proto::kMaxWait.count())) +
            "ms";
  }
  const auto result = impl_->http.Get(path.c_str());
  return impl_->status_from(result, "status", {200});
}

Result<proto::JobStatus> Client::wait(const std::string& id, const WaitCallback& progress,
                                      const WaitOptions& options) {
  using std::chrono::milliseconds;
  const auto start = std::chrono::steady_clock::now();
  const milliseconds window = std::clamp(options.poll_interval, milliseconds(1), proto::kMaxWait);
  for (;;) {
    milliseconds hold = window;
    if (options.timeout.count() > 0) {
      const auto left = options.timeout - std::chrono::duration_cast<milliseconds>(
                                              std::chrono::steady_clock::now() - start);
      hold = std::clamp(left, milliseconds(0), window);
    }
    const auto asked = std::chrono::steady_clock::now();
    auto current = status(id, hold);
    if (!current) return current;
    if (progress && !progress(*current)) return current;
    if (proto::is_terminal(current->state)) return current;
    const auto now = std::chrono::steady_clock::now();
    if (options.timeout.count() > 0 && now - start >= options.timeout) return current;
    // A server too busy to hold the request answered at once: do not spin.
    if (now - asked < hold / 2) std::this_thread::sleep_for(std::min(hold, milliseconds(50)));
  }
}

Result<std::string> Client::fetch_points(const std::string& id,
                                         std::optional<proto::PointFormat> format) {
  std::string path = "/v1/jobs/" + id + "/points";
  if (format) path += "?format=" + std::string(proto::to_string(*format));
  const auto result = impl_->http.Get(path.c_str());
  if (auto failure = impl_->check(result, "points", {200})) return std::unexpected(*failure);
  return std::move(result->body);
}

Result<std::string> Client::fetch_mesh(const std::string& id,
                                       std::optional<proto::OutputFormat> format) {
  std::string path = "/v1/jobs/" + id + "/mesh";
  if (format) path += "?format=" + std::string(proto::to_string(*format));
  const auto result = impl_->http.Get(path.c_str());
  if (auto failure = impl_->check(result, "mesh", {200})) return std::unexpected(*failure);
  return std::move(result->body);
}

Result<std::string> Client::fetch_spectrum_json(const std::string& id) {
  const auto result = impl_->http.Get(("/v1/jobs/" + id + "/spectrum").c_str());
  if (auto failure = impl_->check(result, "spectrum", {200})) return std::unexpected(*failure);
  return std::move(result->body);
}

Result<proto::Spectrum> Client::fetch_spectrum(const std::string& id) {
  auto text = fetch_spectrum_json(id);
  if (!text) return std::unexpected(text.error());
  auto spectrum = proto::parse_spectrum(*text);
  if (!spectrum) return std::unexpected(protocol_failure(200, spectrum.error().message));
  return std::move(*spectrum);
}

Result<proto::JobStatus> Client::cancel(const std::string& id) {
  const auto result = impl_->http.Delete(("/v1/jobs/" + id).c_str());
  return impl_->status_from(result, "cancel", {200, 202});
}

Result<void> Client::health() {
  const auto result = impl_->http.Get("/healthz");
  if (auto failure = impl_->check(result, "healthz", {200})) return std::unexpected(*failure);
  return {};
}

Result<void> Client::ready() {
  const auto result = impl_->http.Get("/readyz");
  if (auto failure = impl_->check(result, "readyz", {200})) return std::unexpected(*failure);
  return {};
}

Result<std::string> Client::metrics() {
  const auto result = impl_->http.Get("/metrics");
  if (auto failure = impl_->check(result, "metrics", {200})) return std::unexpected(*failure);
  return std::move(result->body);
}

}  // namespace bluedart::client
