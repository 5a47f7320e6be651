#pragma once
// A real redis-server for tests: started on 127.0.0.1 on a free port with its own temporary
// directory (append-only file on, fsync always by default, so a stop/start keeps what was
// acknowledged),
// stopped and started again on the same port and directory, removed at the end.

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace bluedart::testing {

class RedisServer {
 public:
  /// `password`: when not empty, clients must AUTH with it (--requirepass). `appendfsync`:
  /// always (every write on disk before its answer) or everysec (Redis's AOF default).
  explicit RedisServer(std::string password = "", std::string appendfsync = "always")
      : password_(std::move(password)), appendfsync_(std::move(appendfsync)) {
    char pattern[] = "/tmp/bluedart-redis-XXXXXX";
    if (::mkdtemp(pattern) != nullptr) dir_ = pattern;
    port_ = free_port();
  }
  ~RedisServer() {
    stop();
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }
  RedisServer(const RedisServer&) = delete;
  RedisServer& operator=(const RedisServer&) = delete;

  /// Starts redis-server and waits until it answers; false when it does not within 10 s.
  bool start() {
    if (pid_ > 0) return true;
    const std::string port = std::to_string(port_);
    pid_ = ::fork();
    if (pid_ == 0) {
      const int null_fd = ::open("/dev/null", O_WRONLY);
      ::dup2(null_fd, STDOUT_FILENO);
      ::dup2(null_fd, STDERR_FILENO);
      std::vector<const char*> argv = {"redis-server",
                                       "--bind",
                                       "127.0.0.1",
                                       "--port",
                                       port.c_str(),
                                       "--dir",
                                       dir_.c_str(),
                                       "--save",
                                       "",
                                       "--appendonly",
                                       "yes",
                                       "--appendfsync",
                                       appendfsync_.c_str(),
                                       "--protected-mode",
                                       "yes"};
      if (!password_.empty()) {
        argv.push_back("--requirepass");
        argv.push_back(password_.c_str());
      }
      argv.push_back(nullptr);
      ::execvp("redis-server", const_cast<char* const*>(argv.data()));
      ::_exit(127);
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < give_up) {
      if (answers_ping()) return true;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  /// Stops it (SIGTERM: it writes its append-only file and exits) and waits for the exit.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

  int port() const { return port_; }
  std::string url() const { return "redis://127.0.0.1:" + std::to_string(port_); }

 private:
  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = 0;
    ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
    socklen_t length = sizeof address;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
    ::close(fd);
    return ntohs(address.sin_port);
  }

  // One RESP PING over a plain socket.
  bool answers_ping() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = htons(static_cast<uint16_t>(port_));
    bool ok = false;
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
      const char ping[] = "PING\r\n";
      char reply[16] = {};
      // Without the password the answer is -NOAUTH: up all the same.
      ok = ::write(fd, ping, sizeof ping - 1) == sizeof ping - 1 &&
           ::read(fd, reply, sizeof reply - 1) > 0 &&
           (std::string(reply).starts_with("+PONG") || std::string(reply).starts_with("-NOAUTH"));
    }
    ::close(fd);
    return ok;
  }

  std::string password_;
  std::string appendfsync_;
  std::string dir_;
  int port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace bluedart::testing
