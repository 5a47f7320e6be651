#pragma once
// A bluedart-server child process for tests: its stderr goes to a file (so a chatty child never
// blocks on a full pipe), its port is read from the "listening on" line, and it is stopped by
// signal (SIGTERM to drain, SIGKILL to crash it) and reaped.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace bluedart::testing {

class ServerProcess {
 public:
  /// Starts `binary args...` with stderr to `log_path`; port() is known once started() is true.
  ServerProcess(const std::string& binary, const std::vector<std::string>& args,
                std::string log_path)
      : log_path_(std::move(log_path)) {
    pid_ = ::fork();
    if (pid_ == 0) {
      // dup2, not freopen: freopen would flush the parent's buffered stdout a second time.
      const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int null_fd = ::open("/dev/null", O_WRONLY);
      ::dup2(log_fd, STDERR_FILENO);
      ::dup2(null_fd, STDOUT_FILENO);
      std::vector<std::string> all = {binary};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (std::string& arg : all) argv.push_back(arg.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < give_up && !port_) {
      const std::string text = log();
      const auto at = text.find("listening on 127.0.0.1:");
      if (at != std::string::npos)
        port_ = std::stoi(text.substr(at + 23));
      else if (exited())
        break;
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~ServerProcess() { kill(SIGKILL); }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  bool started() const { return port_.has_value(); }
  int port() const { return port_.value_or(0); }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port()); }
  pid_t pid() const { return pid_; }
  std::string log() const {
    std::ifstream in(log_path_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  /// Sends `signal` (when still running); SIGKILL also reaps it.
  void kill(int signal) {
    if (pid_ <= 0 || exit_status_) return;
    ::kill(pid_, signal);
    if (signal == SIGKILL) wait_exit(std::chrono::seconds(10));
  }
  /// Its exit status (128 + signal when killed), or nullopt if it still runs after `timeout`.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (!exited() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_status_;
  }

 private:
  bool exited() {
    if (exit_status_) return true;
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    return exit_status_.has_value();
  }

  std::string log_path_;
  pid_t pid_ = -1;
  std::optional<int> port_;
  std::optional<int> exit_status_;
};

}  // namespace bluedart::testing
