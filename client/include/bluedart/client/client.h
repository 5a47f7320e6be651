#pragma once
/// \file C++ client of the bluedart sampling API (proto/openapi.yaml): submit a mesh, follow the job,
/// fetch points and spectrum, cancel. Every call returns either the decoded success value or a
/// Failure that keeps transport failures (nothing usable came back), API errors (the server's
/// decoded `{"error":{...}}` with its HTTP status) and protocol errors (an answer we cannot
/// decode) apart.

#include <chrono>
#include <expected>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "bluedart/proto/error.h"
#include "bluedart/proto/job.h"
#include "bluedart/proto/options.h"
#include "bluedart/proto/spectrum.h"

namespace bluedart::client {

/// Where and how to connect.
struct ClientOptions {
  /// "http://host:port" (or "https://..."); a trailing "/" is ignored, other paths are not
  /// supported.
  std::string server_url = "http://127.0.0.1:8080";
  std::chrono::milliseconds connect_timeout{5000};  ///< TCP connect, per request
  std::chrono::milliseconds read_timeout{60000};    ///< waiting for an answer, per request
  /// Sent as "Authorization: Bearer <token>" on every request; empty: no header.
  std::string bearer_token;
  /// Called with every answer received: method, request path (with its query), status,
  /// Content-Type and body. Empty: none. (The tests record the JSON bodies with it and check
  /// them against proto/openapi.yaml.)
  std::function<void(std::string_view method, std::string_view path, int status,
                     std::string_view content_type, std::string_view body)>
      on_answer;
};

/// The token of a token file: its first line that is neither blank nor a '#' comment, without
/// surrounding blanks. Errors name the file (never the token).
std::expected<std::string, std::string> read_token_file(const std::string& path);

/// Which way a call failed.
enum class FailureKind {
  kTransport,  ///< no HTTP answer: connection refused, timeout, reset (CLI exit 3)
  kApi,        ///< the server answered with an error status and a decoded error body
  kProtocol,   ///< the server answered something that is not the documented shape
};

/// A failed call. For kApi, `http_status` and `error` are the server's; for kTransport
/// `http_status` is 0 and `error.code` is "transport".
struct Failure {
  FailureKind kind = FailureKind::kTransport;
  int http_status = 0;
  proto::Error error;
  std::optional<int> retry_after_s;  ///< Retry-After of a 429/503 answer

  /// One line for people: "HTTP 422 bad_input: mesh has ...", "cannot reach ...: ...".
  std::string describe() const;
};

/// Result of a client call.
template <class T>
using Result = std::expected<T, Failure>;

/// Called after each poll of wait(); return false to stop waiting (wait then returns the last
/// status, not a failure).
using WaitCallback = std::function<bool(const proto::JobStatus& status)>;

/// Polling of wait(). wait() long-polls: each status request asks the server to hold the
/// answer until the job's state or stage changes or `poll_interval` passes, so every change
/// is seen at once and the progress callback runs at least once per interval.
struct WaitOptions {
  std::chrono::milliseconds poll_interval{500};  ///< long-poll window per request, [1, 30000]
  std::chrono::milliseconds timeout{0};          ///< 0: wait as long as it takes
};

/// What GET /v1/jobs asks for.
struct ListOptions {
  std::optional<proto::JobState> state;  ///< only jobs in this state; nullopt: all
  std::size_t limit = 20;                ///< jobs per page, [1, 100]
  std::string cursor;                    ///< `next` of the previous page; "": the first page
};

/// A connection to one server. Not thread-safe: use one Client per thread.
class Client {
 public:
  explicit Client(ClientOptions options = {});
  ~Client();
  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;

  /// Checks a server URL; the message says what is wrong with it.
  static std::expected<void, std::string> check_url(std::string_view url);

  /// POST /v1/jobs: uploads the mesh bytes with the options as query parameters.
  /// Returns the queued job's status (202).
  /// With `idempotency_key` (1-255 visible ASCII characters, sent as Idempotency-Key): a
  /// repeated call with the same key, body and options returns the first job (200) instead of
  /// making a second one, whichever node of the service it reaches; the same key with another
  /// body or options is an API failure 422 `idempotency_mismatch`.
  Result<proto::JobStatus> submit(std::string_view mesh_bytes, const proto::SampleOptions& options,
                                  const std::string& idempotency_key = "");
  /// GET /v1/jobs: one page of this token's jobs, newest first.
  Result<proto::JobList> list_jobs(const ListOptions& options = {});
  /// GET /v1/jobs/{id}; with `wait` > 0 the server holds the answer until the job's state or
  /// stage changes, or `wait` passes (long poll, `?wait=`, at most 30 s).
  Result<proto::JobStatus> status(const std::string& id,
                                  std::chrono::milliseconds wait = std::chrono::milliseconds(0));
  /// Polls status until the job is succeeded, failed or cancelled (or `progress` says stop, or
  /// the timeout passes: then the last status). A failed job is a success of wait(): look at
  /// the state.
  Result<proto::JobStatus> wait(const std::string& id, const WaitCallback& progress = {},
                                const WaitOptions& options = {});
  /// GET /v1/jobs/{id}/points, in the job's format or `format`.
  Result<std::string> fetch_points(const std::string& id,
                                   std::optional<proto::PointFormat> format = std::nullopt);
  /// GET /v1/jobs/{id}/mesh (an output=mesh job), in the job's format or `format`.
  Result<std::string> fetch_mesh(const std::string& id,
                                 std::optional<proto::OutputFormat> format = std::nullopt);
  /// GET /v1/jobs/{id}/spectrum, decoded.
  Result<proto::Spectrum> fetch_spectrum(const std::string& id);
  /// GET /v1/jobs/{id}/spectrum as the JSON text the server sent.
  Result<std::string> fetch_spectrum_json(const std::string& id);
  /// DELETE /v1/jobs/{id}: the status after the request (cancelled, or still running with the
  /// cancellation requested).
  Result<proto::JobStatus> cancel(const std::string& id);

  /// GET /healthz; success when 200.
  Result<void> health();
  /// GET /readyz; success when 200 (a draining or saturated server is an API failure 503).
  Result<void> ready();
  /// GET /metrics text.
  Result<std::string> metrics();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bluedart::client
