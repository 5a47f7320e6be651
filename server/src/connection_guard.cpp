#include "connection_guard.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <httplib.h>

#include "bluedart/proto/error.h"

namespace bluedart::server::detail {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// How long a closing connection is drained (its write side already shut) before the close.
constexpr milliseconds kLinger{500};
// Closing connections kept draining at most; beyond, they are closed at once.
constexpr std::size_t kMaxClosing = 256;
// Connections accepted per event-loop turn, so that a flood cannot starve the others.
constexpr int kAcceptsPerTurn = 64;

enum class Phase {
  kFresh,    // accepted, waiting for the first request's headers (deadline from accept)
  kIdle,     // between keep-alive requests (keep_alive_idle)
  kHeaders,  // a further request's first bytes came (header_timeout from then)
  kClosing,  // write side shut; drained until EOF or kLinger
};

struct Connection {
  int fd = -1;
  std::string peer;
  int peer_port = 0;
  std::string local;
  int local_port = 0;
  std::string buffer;        // bytes received, not yet consumed
  std::size_t consumed = 0;  // of `buffer`, by the pool thread's reads
  Phase phase = Phase::kFresh;
  Clock::time_point deadline;
  int requests = 0;
  bool counted = false;  // holds a place in the open / per-peer counts
};
using ConnectionPtr = std::shared_ptr<Connection>;

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

// Where the header block ends (just past the blank line), or npos while it is incomplete. Lines
// may end in CRLF or LF, as cpp-httplib's reader accepts both.
std::size_t end_of_headers(std::string_view buffer) {
  const std::size_t crlf = buffer.find("\n\r\n");
  const std::size_t lf = buffer.find("\n\n");
  if (crlf == std::string_view::npos && lf == std::string_view::npos) return std::string_view::npos;
  if (lf == std::string_view::npos || (crlf != std::string_view::npos && crlf < lf)) {
    return crlf + 3;
  }
  return lf + 2;
}

// The parts of a header block the guard looks at.
struct ParsedHead {
  RequestHead head;
  bool wants_close = false;
};

ParsedHead parse_head(std::string_view block, std::string_view remote) {
  ParsedHead parsed;
  parsed.head.remote_addr = remote;
  std::size_t line_end = block.find('\n');
  const std::string_view request_line = trim(block.substr(0, line_end));
  const std::size_t method_end = request_line.find(' ');
  const std::size_t target_end = request_line.find(' ', method_end + 1);
  std::string_view version;
  if (method_end != std::string_view::npos) {
    parsed.head.method = request_line.substr(0, method_end);
    const std::string_view target = request_line.substr(
        method_end + 1, target_end == std::string_view::npos ? std::string_view::npos
                                                             : target_end - method_end - 1);
    parsed.head.path = target.substr(0, target.find('?'));
    if (target_end != std::string_view::npos) version = request_line.substr(target_end + 1);
  }
  std::string_view connection;
  while (line_end != std::string_view::npos && line_end + 1 < block.size()) {
    const std::size_t start = line_end + 1;
    line_end = block.find('\n', start);
    const std::string_view line = block.substr(
        start, line_end == std::string_view::npos ? std::string_view::npos : line_end - start);
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    const std::string_view name = trim(line.substr(0, colon));
    const std::string_view value = trim(line.substr(colon + 1));
    if (equals_ignoring_case(name, "Content-Length")) {
      parsed.head.has_body = parsed.head.has_body || value != "0";
    } else if (equals_ignoring_case(name, "Transfer-Encoding")) {
      parsed.head.has_body = true;
    } else if (equals_ignoring_case(name, "Connection")) {
      connection = value;
    }
  }
  parsed.wants_close = equals_ignoring_case(connection, "close") ||
                       (version == "HTTP/1.0" && !equals_ignoring_case(connection, "keep-alive"));
  return parsed;
}

std::string_view reason_phrase(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 408: return "Request Timeout";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Unknown";
  }
}

std::string render_answer(const InlineAnswer& answer, bool close) {
  std::string text = "HTTP/1.1 " + std::to_string(answer.status) + " " +
                     std::string(reason_phrase(answer.status)) + "\r\n";
  text += "Content-Type: " + answer.content_type + "\r\n";
  text += "Content-Length: " + std::to_string(answer.body.size()) + "\r\n";
  for (const auto& [name, value] : answer.headers) text += name + ": " + value + "\r\n";
  if (close) text += "Connection: close\r\n";
  text += "\r\n";
  text += answer.body;
  return text;
}

// Writes without waiting; true when all of it went out.
bool send_now(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t sent = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent < 0 && errno == EINTR) continue;
    if (sent <= 0) return false;
    bytes.remove_prefix(static_cast<std::size_t>(sent));
  }
  return true;
}

int poll_one(int fd, short events, milliseconds timeout) {
  pollfd entry{fd, events, 0};
  for (;;) {
    const int ready = ::poll(&entry, 1, static_cast<int>(std::max<long long>(0, timeout.count())));
    if (ready < 0 && errno == EINTR) continue;
    return ready;
  }
}

std::pair<std::string, int> address_of(const sockaddr_storage& address) {
  char text[INET6_ADDRSTRLEN] = {};
  int port = 0;
  if (address.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(address);
    ::inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text);
    port = ntohs(v4.sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(address);
    ::inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text);
    port = ntohs(v6.sin6_port);
  }
  return {text, port};
}

}  // namespace

struct ConnectionGuard::Impl {
  GuardLimits limits;
  GuardHooks hooks;
  int listen_fd = -1;
  int wake_fd = -1;
  int port = 0;
  std::thread event_thread;
  std::unique_ptr<httplib::ThreadPool> pool;
  std::atomic<bool> stopping{false};
  std::once_flag stopped;

  // Event thread only.
  std::vector<ConnectionPtr> waiting;  // reading headers, or idle
  std::vector<ConnectionPtr> closing;
  Clock::time_point accept_paused_until{};

  // Shared, under `mutex`.
  mutable std::mutex mutex;
  std::vector<ConnectionPtr> returned;  // handed back by pool threads
  std::set<int> serving_fds;
  std::map<std::string, std::size_t> per_peer;
  std::size_t open = 0;
  bool event_loop_done = false;

  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> refused_total{0};
  std::atomic<std::uint64_t> refused_per_client{0};
  std::atomic<std::uint64_t> header_timeouts{0};
  std::atomic<std::uint64_t> body_timeouts{0};
  std::atomic<std::uint64_t> answered_inline{0};

  void run();
  void accept_ready(Clock::time_point now);
  // Reads what is there; false when the peer closed or failed (the connection is closed).
  bool receive(Connection& connection);
  // Acts on a waiting connection's buffer: answers inline, hands it to the pool, or refuses
  // it. Returns false when the connection left `waiting`.
  bool dispatch(const ConnectionPtr& connection, Clock::time_point now);
  void serve(const ConnectionPtr& connection);
  void hand_back(const ConnectionPtr& connection);
  void wake();

  void release(Connection& connection);
  void close_now(Connection& connection);
  // Writes `answer` (best effort), shuts the write side and queues the connection for draining.
  void close_with(const ConnectionPtr& connection, const InlineAnswer* answer);
  InlineAnswer error_answer(int status, std::string_view code, const std::string& message) const;
};

namespace {

// The stream a pool thread's request is served through: the headers come from the event
// thread's buffer, the body from the socket under the rate deadline.
class GuardStream final : public httplib::Stream {
 public:
  GuardStream(ConnectionGuard::Impl& guard, Connection& connection)
      : guard_(guard), connection_(connection), body_start_(Clock::now()) {
    const std::size_t headers = end_of_headers(connection.buffer);
    body_received_ = headers == std::string::npos ? 0 : connection.buffer.size() - headers;
  }

  bool timed_out() const { return timed_out_; }

  bool is_readable() const override {
    return connection_.consumed < connection_.buffer.size() ||
           poll_one(connection_.fd, POLLIN, guard_.limits.io_timeout) > 0;
  }
  bool is_writable() const override {
    return !dead_ && poll_one(connection_.fd, POLLOUT, guard_.limits.io_timeout) > 0;
  }

  ssize_t read(char* ptr, size_t size) override {
    if (dead_) return -1;
    if (connection_.consumed >= connection_.buffer.size() && !fill()) return -1;
    const std::size_t count = std::min(size, connection_.buffer.size() - connection_.consumed);
    std::memcpy(ptr, connection_.buffer.data() + connection_.consumed, count);
    connection_.consumed += count;
    return static_cast<ssize_t>(count);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (dead_) return -1;
    if (!std::string_view(ptr, size).starts_with("HTTP/1.1 100 ")) response_started_ = true;
    std::size_t sent = 0;
    while (sent < size) {
      const ssize_t n =
          ::send(connection_.fd, ptr + sent, size - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        // A peer that does not read holds this thread for io_timeout at most.
        if (poll_one(connection_.fd, POLLOUT, guard_.limits.io_timeout) <= 0) {
          dead_ = true;
          return -1;
        }
      } else {
        dead_ = true;
        return -1;
      }
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = connection_.peer;
    port = connection_.peer_port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = connection_.local;
    port = connection_.local_port;
  }
  socket_t socket() const override { return connection_.fd; }

 private:
  // Receives more body bytes; false on EOF, error, io timeout or a missed body deadline.
  bool fill() {
    connection_.buffer.clear();
    connection_.consumed = 0;
    const GuardLimits& limits = guard_.limits;
    for (;;) {
      milliseconds wait = limits.io_timeout;
      bool deadline_bounds_wait = false;
      if (limits.min_body_rate > 0) {
        const auto allowance =
            milliseconds(static_cast<long long>(1000.0 * static_cast<double>(body_received_) /
                                                static_cast<double>(limits.min_body_rate)));
        const auto deadline = body_start_ + limits.body_grace + allowance;
        const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
        if (left.count() <= 0) return miss_deadline();
        if (left <= wait) {
          wait = left + milliseconds(1);
          deadline_bounds_wait = true;
        }
      }
      const int ready = poll_one(connection_.fd, POLLIN, wait);
      if (ready < 0) return false;
      if (ready == 0) {
        if (deadline_bounds_wait) continue;  // the check above answers 408
        return false;
      }
      char chunk[16 * 1024];
      const ssize_t n = ::recv(connection_.fd, chunk, sizeof chunk, 0);
      if (n > 0) {
        connection_.buffer.append(chunk, static_cast<std::size_t>(n));
        body_received_ += static_cast<std::size_t>(n);
        return true;
      }
      if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      return false;
    }
  }

  bool miss_deadline() {
    timed_out_ = true;
    dead_ = true;
    if (!response_started_) {
      const GuardLimits& limits = guard_.limits;
      const InlineAnswer answer = guard_.error_answer(
          408, proto::error_code::kTimeout,
          "the request body came slower than " + std::to_string(limits.min_body_rate) +
              " bytes/s after a grace of " + std::to_string(limits.body_grace.count()) +
              " ms (--min-body-rate, --body-grace)");
      send_now(connection_.fd, render_answer(answer, true));
    }
    return false;
  }

  ConnectionGuard::Impl& guard_;
  Connection& connection_;
  Clock::time_point body_start_;
  std::size_t body_received_ = 0;
  bool dead_ = false;
  bool timed_out_ = false;
  bool response_started_ = false;
};

}  // namespace

InlineAnswer ConnectionGuard::Impl::error_answer(int status, std::string_view code,
                                                 const std::string& message) const {
  InlineAnswer answer;
  answer.status = status;
  answer.body = hooks.error_body(code, message);
  if (status == 503)
    answer.headers.emplace_back("Retry-After", std::to_string(limits.retry_after_s));
  return answer;
}

void ConnectionGuard::Impl::wake() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(wake_fd, &one, sizeof one);
}

void ConnectionGuard::Impl::release(Connection& connection) {
  if (!connection.counted) return;
  connection.counted = false;
  const std::lock_guard lock(mutex);
  --open;
  const auto found = per_peer.find(connection.peer);
  if (found != per_peer.end() && --found->second == 0) per_peer.erase(found);
}

void ConnectionGuard::Impl::close_now(Connection& connection) {
  release(connection);
  if (connection.fd >= 0) ::close(connection.fd);
  connection.fd = -1;
}

void ConnectionGuard::Impl::close_with(const ConnectionPtr& connection,
                                       const InlineAnswer* answer) {
  release(*connection);
  if (answer != nullptr) send_now(connection->fd, render_answer(*answer, true));
  ::shutdown(connection->fd, SHUT_WR);
  connection->phase = Phase::kClosing;
  connection->deadline = Clock::now() + kLinger;
  if (closing.size() >= kMaxClosing) return close_now(*connection);
  closing.push_back(connection);
}

bool ConnectionGuard::Impl::receive(Connection& connection) {
  char chunk[16 * 1024];
  for (;;) {
    const ssize_t n = ::recv(connection.fd, chunk, sizeof chunk, MSG_DONTWAIT);
    if (n > 0) {
      if (connection.phase != Phase::kClosing)
        connection.buffer.append(chunk, static_cast<std::size_t>(n));
      if (connection.buffer.size() > limits.max_header_bytes) return true;  // dispatch refuses it
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    close_now(connection);
    return false;
  }
}

bool ConnectionGuard::Impl::dispatch(const ConnectionPtr& connection, Clock::time_point now) {
  Connection& c = *connection;
  for (;;) {
    // Blank lines between requests are allowed (RFC 9112, 2.2).
    const std::size_t first = c.buffer.find_first_not_of("\r\n");
    c.buffer.erase(0, first == std::string::npos ? c.buffer.size() : first);
    if (c.buffer.empty()) return true;
    if (c.phase == Phase::kIdle) {
      c.phase = Phase::kHeaders;
      c.deadline = now + limits.header_timeout;
    }
    const std::size_t headers_end = end_of_headers(c.buffer);
    if (headers_end == std::string::npos) {
      if (c.buffer.size() <= limits.max_header_bytes) return true;
      const InlineAnswer answer =
          error_answer(431, proto::error_code::kInvalidArgument,
                       "the request line and headers exceed " +
                           std::to_string(limits.max_header_bytes) + " bytes");
      close_with(connection, &answer);
      return false;
    }
    const ParsedHead parsed = parse_head(std::string_view(c.buffer).substr(0, headers_end), c.peer);
    std::optional<InlineAnswer> answer;
    if (hooks.answer_inline) answer = hooks.answer_inline(parsed.head);
    if (!answer) {
      c.consumed = 0;
      ConnectionPtr task = connection;
      pool->enqueue([this, task] { serve(task); });
      return false;
    }
    ++answered_inline;
    ++c.requests;
    const bool close = parsed.wants_close || c.requests >= limits.keep_alive_max_requests;
    c.buffer.erase(0, headers_end);
    if (!send_now(c.fd, render_answer(*answer, close))) {
      close_now(c);
      return false;
    }
    if (close) {
      close_with(connection, nullptr);
      return false;
    }
    c.phase = Phase::kIdle;
    c.deadline = now + limits.keep_alive_idle;
  }
}

void ConnectionGuard::Impl::serve(const ConnectionPtr& connection) {
  Connection& c = *connection;
  {
    const std::lock_guard lock(mutex);
    if (!stopping) serving_fds.insert(c.fd);
  }
  bool keep = false;
  if (!stopping) {
    GuardStream stream(*this, c);
    const bool last = c.requests + 1 >= limits.keep_alive_max_requests;
    try {
      keep = hooks.serve(stream, last) && !last;
    } catch (...) {
      keep = false;
    }
    ++c.requests;
    if (stream.timed_out()) {
      ++body_timeouts;
      keep = false;
    }
  }
  {
    const std::lock_guard lock(mutex);
    serving_fds.erase(c.fd);
  }
  c.buffer.erase(0, c.consumed);
  c.consumed = 0;
  if (keep && !stopping) {
    c.phase = c.buffer.empty() ? Phase::kIdle : Phase::kHeaders;
    c.deadline = Clock::now() + (c.buffer.empty() ? limits.keep_alive_idle : limits.header_timeout);
  } else {
    release(c);
    ::shutdown(c.fd, SHUT_WR);
    c.phase = Phase::kClosing;
    c.deadline = Clock::now() + kLinger;
  }
  hand_back(connection);
}

void ConnectionGuard::Impl::hand_back(const ConnectionPtr& connection) {
  {
    const std::lock_guard lock(mutex);
    if (!event_loop_done) {
      returned.push_back(connection);
      wake();
      return;
    }
  }
  close_now(*connection);
}

void ConnectionGuard::Impl::accept_ready(Clock::time_point now) {
  for (int turn = 0; turn < kAcceptsPerTurn; ++turn) {
    sockaddr_storage address{};
    socklen_t length = sizeof address;
    const int fd = ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&address), &length,
                             SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      // Out of descriptors: leave the backlog alone for a moment instead of spinning on it.
      if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
        accept_paused_until = now + milliseconds(100);
      }
      return;
    }
    auto connection = std::make_shared<Connection>();
    connection->fd = fd;
    std::tie(connection->peer, connection->peer_port) = address_of(address);
    sockaddr_storage local{};
    socklen_t local_length = sizeof local;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &local_length) == 0) {
      std::tie(connection->local, connection->local_port) = address_of(local);
    }
    const int on = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
    std::optional<InlineAnswer> refusal;
    {
      const std::lock_guard lock(mutex);
      std::size_t& from_peer = per_peer[connection->peer];
      if (open >= limits.max_connections) {
        ++refused_total;
        refusal = error_answer(503, proto::error_code::kTooManyConnections,
                               "the server has " + std::to_string(limits.max_connections) +
                                   " connections open (--max-connections); retry after " +
                                   std::to_string(limits.retry_after_s) + " s");
      } else if (from_peer >= limits.max_connections_per_client) {
        ++refused_per_client;
        refusal =
            error_answer(503, proto::error_code::kTooManyConnections,
                         "client " + connection->peer + " has " +
                             std::to_string(limits.max_connections_per_client) +
                             " connections open (--max-connections-per-client); retry after " +
                             std::to_string(limits.retry_after_s) + " s");
      } else {
        ++open;
        ++from_peer;
        connection->counted = true;
      }
      if (from_peer == 0) per_peer.erase(connection->peer);
    }
    if (refusal) {
      close_with(connection, &*refusal);
      continue;
    }
    ++accepted;
    connection->phase = Phase::kFresh;
    connection->deadline = now + limits.header_timeout;
    waiting.push_back(std::move(connection));
  }
}

void ConnectionGuard::Impl::run() {
  std::vector<pollfd> entries;
  while (!stopping) {
    auto now = Clock::now();
    // Phase 1: wait for the wake-up, the listener, or bytes on a waiting/closing connection.
    entries.clear();
    entries.push_back({wake_fd, POLLIN, 0});
    const bool accepting = now >= accept_paused_until;
    entries.push_back({accepting ? listen_fd : -1, POLLIN, 0});
    auto next_deadline = now + milliseconds(1000);
    if (!accepting) next_deadline = std::min(next_deadline, accept_paused_until);
    for (const auto& c : waiting) {
      entries.push_back({c->fd, POLLIN, 0});
      next_deadline = std::min(next_deadline, c->deadline);
    }
    for (const auto& c : closing) {
      entries.push_back({c->fd, POLLIN, 0});
      next_deadline = std::min(next_deadline, c->deadline);
    }
    const auto wait =
        std::chrono::duration_cast<milliseconds>(next_deadline - now) + milliseconds(1);
    const int ready = ::poll(entries.data(), entries.size(),
                             static_cast<int>(std::max<long long>(0, wait.count())));
    if (ready < 0 && errno != EINTR) break;
    now = Clock::now();

    // Phase 2: bytes on the connections polled (their order matches `entries`).
    const std::size_t polled_waiting = waiting.size();
    const std::size_t polled_closing = closing.size();
    for (std::size_t i = 0; i < polled_waiting; ++i) {
      ConnectionPtr& c = waiting[i];
      if (entries[2 + i].revents == 0) continue;
      if (!receive(*c) || !dispatch(c, now)) c.reset();
    }
    for (std::size_t i = 0; i < polled_closing; ++i) {
      ConnectionPtr& c = closing[i];
      if (entries[2 + polled_waiting + i].revents == 0) continue;
      char discard[4096];
      ssize_t n = 0;
      while ((n = ::recv(c->fd, discard, sizeof discard, MSG_DONTWAIT)) > 0) {}
      if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        close_now(*c);
        c.reset();
      }
    }

    // Phase 3: connections handed back by pool threads, new connections.
    if (entries[0].revents != 0) {
      std::uint64_t count = 0;
      [[maybe_unused]] const ssize_t n = ::read(wake_fd, &count, sizeof count);
    }
    std::vector<ConnectionPtr> back;
    {
      const std::lock_guard lock(mutex);
      back.swap(returned);
    }
    for (ConnectionPtr& c : back) {
      if (c->phase == Phase::kClosing) {
        if (closing.size() >= kMaxClosing) {
          close_now(*c);
        } else {
          closing.push_back(std::move(c));
        }
      } else if (dispatch(c, now)) {
        waiting.push_back(std::move(c));
      }
    }
    if (entries[1].revents != 0) accept_ready(now);

    // Phase 4: deadlines.
    for (ConnectionPtr& c : waiting) {
      if (!c || c->deadline > now) continue;
      if (c->phase == Phase::kIdle) {
        close_now(*c);
      } else {
        ++header_timeouts;
        const InlineAnswer answer = error_answer(
            408, proto::error_code::kTimeout,
            "the request line and headers did not arrive within " +
                std::to_string(limits.header_timeout.count()) + " ms (--header-timeout)");
        close_with(c, &answer);
      }
      c.reset();
    }
    for (ConnectionPtr& c : closing) {
      if (c && c->deadline <= now) {
        close_now(*c);
        c.reset();
      }
    }
    std::erase(waiting, nullptr);
    std::erase(closing, nullptr);
  }
  // Stopped: nothing waits any more.
  {
    const std::lock_guard lock(mutex);
    event_loop_done = true;
    for (ConnectionPtr& c : returned) waiting.push_back(std::move(c));
    returned.clear();
  }
  for (ConnectionPtr& c : waiting) close_now(*c);
  for (ConnectionPtr& c : closing) close_now(*c);
  waiting.clear();
  closing.clear();
}

ConnectionGuard::ConnectionGuard(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ConnectionGuard::~ConnectionGuard() { stop(); }

std::expected<std::unique_ptr<ConnectionGuard>, std::string> ConnectionGuard::start(
    const std::string& host, int port, const GuardLimits& limits, GuardHooks hooks) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int error = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); error != 0) {
    return std::unexpected("cannot resolve host '" + host + "': " + ::gai_strerror(error));
  }
  int fd = -1;
  for (addrinfo* candidate = found; candidate != nullptr && fd < 0;
       candidate = candidate->ai_next) {
    fd = ::socket(candidate->ai_family, candidate->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                  candidate->ai_protocol);
    if (fd < 0) continue;
    const int on = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
    if (::bind(fd, candidate->ai_addr, candidate->ai_addrlen) != 0 || ::listen(fd, 1024) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  if (fd < 0) {
    return std::unexpected("cannot bind " + host + ":" + std::to_string(port) +
                           " (in use, or not a local address)");
  }
  sockaddr_storage bound{};
  socklen_t length = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &length);

  auto impl = std::make_unique<Impl>();
  impl->limits = limits;
  impl->hooks = std::move(hooks);
  impl->listen_fd = fd;
  impl->port = address_of(bound).second;
  impl->wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (impl->wake_fd < 0) {
    ::close(fd);
    return std::unexpected(std::string("cannot create the guard's eventfd: ") +
                           std::strerror(errno));
  }
  impl->pool = std::make_unique<httplib::ThreadPool>(static_cast<std::size_t>(limits.threads));
  Impl* raw = impl.get();
  impl->event_thread = std::thread([raw] { raw->run(); });
  return std::unique_ptr<ConnectionGuard>(new ConnectionGuard(std::move(impl)));
}

int ConnectionGuard::port() const { return impl_->port; }

int ConnectionGuard::listen_fd() const { return impl_->listen_fd; }

GuardCounters ConnectionGuard::counters() const {
  GuardCounters counters;
  {
    const std::lock_guard lock(impl_->mutex);
    counters.open = impl_->open;
    counters.serving = impl_->serving_fds.size();
  }
  counters.accepted = impl_->accepted;
  counters.refused_total = impl_->refused_total;
  counters.refused_per_client = impl_->refused_per_client;
  counters.header_timeouts = impl_->header_timeouts;
  counters.body_timeouts = impl_->body_timeouts;
  counters.answered_inline = impl_->answered_inline;
  return counters;
}

void ConnectionGuard::stop() {
  if (!impl_) return;
  std::call_once(impl_->stopped, [this] {
    Impl& impl = *impl_;
    impl.stopping = true;
    impl.wake();
    if (impl.event_thread.joinable()) impl.event_thread.join();
    ::close(impl.listen_fd);
    {
      // Requests being served: their reads and writes fail from now on.
      const std::lock_guard lock(impl.mutex);
      for (const int fd : impl.serving_fds) ::shutdown(fd, SHUT_RDWR);
    }
    impl.pool->shutdown();
    ::close(impl.wake_fd);
  });
}

}  // namespace bluedart::server::detail
