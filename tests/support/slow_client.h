#pragma once
// A hostile HTTP client on a raw loopback socket, for the connection guard's tests and
// benchmark: it sends what it is told (a request line and one header, a header now and then, a
// body byte by byte) and never more, and it reports what came back and when the server closed.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

namespace bluedart::testing {

class SlowClient {
 public:
  using Clock = std::chrono::steady_clock;

  /// Connects to 127.0.0.1:port. `receive_buffer_bytes` > 0 shrinks the socket's receive buffer
  /// (set before connecting, for a client that does not read).
  explicit SlowClient(int port, int receive_buffer_bytes = 0) : opened_(Clock::now()) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) return;
    if (receive_buffer_bytes > 0) {
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~SlowClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  SlowClient(const SlowClient&) = delete;
  SlowClient& operator=(const SlowClient&) = delete;

  bool connected() const { return fd_ >= 0; }
  Clock::time_point opened() const { return opened_; }

  /// Sends all of `text` unless the connection fails; false then.
  bool send(const std::string& text) {
    std::size_t sent = 0;
    while (fd_ >= 0 && sent < text.size()) {
      const ssize_t n = ::send(fd_, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return fd_ >= 0;
  }

  /// Reads what is there within `wait`; records the time the server closed (EOF or reset).
  void poll_for(std::chrono::milliseconds wait) {
    if (fd_ < 0 || closed_at_) return;
    const auto end = Clock::now() + wait;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
      pollfd entry{fd_, POLLIN, 0};
      const int ready = ::poll(&entry, 1, static_cast<int>(std::max<long long>(0, left.count())));
      if (ready <= 0) return;
      char buffer[4096];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n > 0) {
        received_.append(buffer, static_cast<std::size_t>(n));
        continue;
      }
      closed_at_ = Clock::now();
      return;
    }
  }

  /// Waits until the server closes, at most `wait`; true when it did.
  bool wait_closed(std::chrono::milliseconds wait) {
    poll_for(wait);
    return closed_at_.has_value();
  }

  std::optional<Clock::time_point> closed_at() const { return closed_at_; }
  const std::string& received() const { return received_; }
  /// The status of the first answer received, 0 when none.
  int status() const {
    if (received_.rfind("HTTP/1.1 ", 0) != 0 || received_.size() < 12) return 0;
    return std::stoi(received_.substr(9, 3));
  }

 private:
  int fd_ = -1;
  Clock::time_point opened_;
  std::optional<Clock::time_point> closed_at_;
  std::string received_;
};

/// A /proc/<pid>/status field in its own unit (Threads: a count, VmRSS: kB); -1 when absent.
inline long process_status_field(int pid, const std::string& name) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(name + ":", 0) == 0) return std::stol(line.substr(name.size() + 1));
  }
  return -1;
}

}  // namespace bluedart::testing
