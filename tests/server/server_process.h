#pragma once
// The bluedart-server binary as a child process, for the tests that need the real process
// (signals, exit codes, its own thread count and memory): spawn, read the port it reports,
// wait for its exit.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace bluedart::testing {

using namespace std::chrono_literals;

// A child process with its stderr on a pipe.
struct Child {
  pid_t pid = -1;
  int stderr_fd = -1;
};

inline Child spawn(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    ::dup2(null_fd, STDOUT_FILENO);
    ::close(pipe_fds[0]);
    std::vector<char*> argv;
    for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  return Child{pid, pipe_fds[0]};
}

// Reads the child's stderr until "listening on HOST:PORT" and returns the port.
inline std::optional<int> read_port(const Child& child) {
  std::string text;
  char buffer[256];
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < give_up) {
    const ssize_t n = ::read(child.stderr_fd, buffer, sizeof buffer);
    if (n <= 0) return std::nullopt;
    text.append(buffer, static_cast<std::size_t>(n));
    const auto at = text.find("listening on 127.0.0.1:");
    if (at != std::string::npos) {
      const auto end = text.find(' ', at + 23);
      if (end != std::string::npos) return std::stoi(text.substr(at + 23, end - at - 23));
    }
  }
  return std::nullopt;
}

// Waits for the child to exit; its exit status, or nullopt (then it is killed) on timeout.
inline std::optional<int> wait_exit(pid_t pid, std::chrono::seconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < give_up) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(20ms);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return std::nullopt;
}

}  // namespace bluedart::testing
