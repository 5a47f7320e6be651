#pragma once
// The connection guard: everything between an accepted socket and the HTTP handlers. Private
// to server.
//
// It accepts connections itself and reads each request's line and headers on one event thread
// (poll), so a connection that is slow, stuck or idle never holds an HTTP thread:
// - the request line and headers must arrive within `header_timeout` (from accept, or from the
//   first byte of a further keep-alive request); otherwise 408 and the connection is closed;
// - an idle keep-alive connection is closed after `keep_alive_idle`;
// - connections are counted at accept, in all and per peer address; beyond either limit the
//   connection gets 503 + Retry-After at once and is closed, without taking a thread;
// - GET /healthz and /readyz are answered on the event thread itself (answer_inline), so they
//   answer while every HTTP thread is busy or stuck;
// - a request whose headers are complete goes to one of `threads` pool threads (serve), where
//   its body must keep to `min_body_rate` bytes/s after `body_grace` (the deadline is start +
//   grace + received/min_rate); otherwise 408 and close. Each read and write there also has
//   `io_timeout`. After the answer the connection goes back to the event thread.
// Closing is graceful: the guard shuts the write side and drains the peer briefly, so an answer
// written just before the close is not lost to a reset.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace httplib {
class Stream;
}

namespace bluedart::server::detail {

/// Deadlines and limits of the guard (from ServerConfig).
struct GuardLimits {
  std::chrono::milliseconds header_timeout{5000};   ///< request line + headers, whole phase
  std::chrono::milliseconds keep_alive_idle{2000};  ///< idle time between requests
  std::chrono::milliseconds body_grace{10000};      ///< body time before the rate counts
  std::size_t min_body_rate = 16 * 1024;            ///< body bytes/s after the grace; 0: off
  std::chrono::milliseconds io_timeout{10000};      ///< each read/write on a pool thread
  std::size_t max_connections = 1024;               ///< open at once, in all
  std::size_t max_connections_per_client = 128;     ///< open at once from one peer address
  std::size_t max_header_bytes = 64 * 1024;         ///< request line + headers (431 above)
  int threads = 16;                                 ///< pool threads serving requests
  int keep_alive_max_requests = 100;                ///< requests per connection
  int retry_after_s = 1;                            ///< Retry-After of the 503 refusal
};

/// The request line of a request whose headers arrived, for answer_inline.
struct RequestHead {
  std::string_view method;
  std::string_view path;  ///< without the query
  std::string_view remote_addr;
  bool has_body = false;  ///< Content-Length > 0 or a Transfer-Encoding
};

/// An answer written by the event thread.
struct InlineAnswer {
  int status = 200;
  std::string content_type = "application/json";
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
};

/// What the guard calls.
struct GuardHooks {
  /// On a pool thread: serves the one request at the head of `stream` (its headers are
  /// buffered; the body is read through the stream). `last` asks for Connection: close.
  /// Returns true when the connection may carry a further request.
  std::function<bool(httplib::Stream& stream, bool last)> serve;
  /// On the event thread, must not block: an answer for this request, or nullopt to send it to
  /// the pool.
  std::function<std::optional<InlineAnswer>(const RequestHead& head)> answer_inline;
  /// The JSON error body of the guard's own answers (408, 431, 503).
  std::function<std::string(std::string_view code, const std::string& message)> error_body;
};

/// Counters since start (for /metrics and tests).
struct GuardCounters {
  std::size_t open = 0;                  ///< connections open now (not counting closing ones)
  std::size_t serving = 0;               ///< of which on a pool thread now
  std::uint64_t accepted = 0;            ///< connections accepted
  std::uint64_t refused_total = 0;       ///< 503: over max_connections
  std::uint64_t refused_per_client = 0;  ///< 503: over max_connections_per_client
  std::uint64_t header_timeouts = 0;     ///< 408: headers not in within header_timeout
  std::uint64_t body_timeouts = 0;       ///< 408: body below min_body_rate after the grace
  std::uint64_t answered_inline = 0;     ///< requests answered on the event thread
};

/// A listening socket with its event thread and pool. Thread-safe.
class ConnectionGuard {
 public:
  /// Binds host:port (0: a free port) and starts the event thread and the pool.
  /// Errors: the address cannot be resolved or bound.
  static std::expected<std::unique_ptr<ConnectionGuard>, std::string> start(
      const std::string& host, int port, const GuardLimits& limits, GuardHooks hooks);
  ~ConnectionGuard();
  ConnectionGuard(const ConnectionGuard&) = delete;
  ConnectionGuard& operator=(const ConnectionGuard&) = delete;

  /// The bound port.
  int port() const;
  /// The listening socket (owned by the guard; closed by stop()).
  int listen_fd() const;
  GuardCounters counters() const;
  /// Stops accepting, closes idle connections, cuts the ones being served once their handler
  /// returns (reads fail at once), joins every thread. Idempotent.
  void stop();

  struct Impl;

 private:
  explicit ConnectionGuard(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace bluedart::server::detail
