// The bluedart-server process: SIGTERM mid-job drains (jobs finish, results readable, exit 0),
// --healthcheck and --version behave as the container expects.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/proto/job.h"

namespace bluedart::server {
namespace {

using namespace std::chrono_literals;

// A child process with its stderr on a pipe.
struct Child {
  pid_t pid = -1;
  int stderr_fd = -1;
};

Child spawn(const std::vector<std::string>& args) {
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
std::optional<int> read_port(const Child& child) {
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
std::optional<int> wait_exit(pid_t pid, std::chrono::seconds timeout) {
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

int run_to_exit(const std::vector<std::string>& args) {
  const Child child = spawn(args);
  char buffer[256];
  while (::read(child.stderr_fd, buffer, sizeof buffer) > 0) {}
  ::close(child.stderr_fd);
  return wait_exit(child.pid, 30s).value_or(-1);
}

std::string sphere_obj() {
  return core::io::write_mesh_obj(core::make_shape("sphere", 20).value());
}

TEST(ServerProcess, SigtermMidJobDrainsAndExitsZero) {
  const Child child = spawn({BLUEDART_SERVER_BINARY, "--port", "0", "--workers", "1",
                             "--drain-grace", "2s", "--access-log", "false"});
  ASSERT_GT(child.pid, 0);
  const auto port = read_port(child);
  ASSERT_TRUE(port.has_value()) << "the server did not report its port";
  client::ClientOptions options = testing::recorded_client_options(*port);
  client::Client client(options);

  proto::SampleOptions job_options;
  job_options.samples = 6000;
  job_options.format = proto::PointFormat::kPly;
  const std::string mesh = sphere_obj();
  const auto running = client.submit(mesh, job_options);
  ASSERT_TRUE(running.has_value()) << running.error().describe();
  job_options.samples = 100;
  const auto queued = client.submit(mesh, job_options);
  ASSERT_TRUE(queued.has_value()) << queued.error().describe();
  auto started = client.status(running->id);
  while (started && started->state == proto::JobState::kQueued) {
    std::this_thread::sleep_for(2ms);
    started = client.status(running->id);
  }
  ASSERT_TRUE(started.has_value());
  ASSERT_EQ(started->state, proto::JobState::kRunning) << "the job finished too soon";

  ASSERT_EQ(::kill(child.pid, SIGTERM), 0);
  // Draining: not ready, no new jobs, but status keeps answering.
  bool saw_not_ready = false;
  for (int i = 0; i < 200 && !saw_not_ready; ++i) {
    const auto ready = client.ready();
    saw_not_ready = !ready.has_value() && ready.error().http_status == 503;
    if (!saw_not_ready) std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(saw_not_ready);
  const auto refused = client.submit(mesh, job_options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 503);
  EXPECT_EQ(refused.error().error.code, "draining");

  for (const auto& job : {*running, *queued}) {
    const auto done = client.wait(job.id);
    ASSERT_TRUE(done.has_value()) << done.error().describe();
    EXPECT_EQ(done->state, proto::JobState::kSucceeded);
    const auto points = client.fetch_points(job.id);
    EXPECT_TRUE(points.has_value()) << (points ? "" : points.error().describe());
  }
  const auto exit_status = wait_exit(child.pid, 60s);
  ::close(child.stderr_fd);
  ASSERT_TRUE(exit_status.has_value()) << "the server did not exit after draining";
  EXPECT_EQ(*exit_status, 0);
  // Gone for good: the port is closed.
  client::ClientOptions quick = options;
  quick.connect_timeout = 500ms;
  const auto after = client::Client(quick).health();
  ASSERT_FALSE(after.has_value());
  EXPECT_EQ(after.error().kind, client::FailureKind::kTransport);
}

TEST(ServerProcess, HealthcheckVersionAndBadFlags) {
  const Child child = spawn(
      {BLUEDART_SERVER_BINARY, "--port", "0", "--drain-grace", "0ms", "--access-log", "false"});
  const auto port = read_port(child);
  ASSERT_TRUE(port.has_value());
  EXPECT_EQ(run_to_exit({BLUEDART_SERVER_BINARY, "--healthcheck", "--port", std::to_string(*port)}),
            0);
  ::kill(child.pid, SIGTERM);
  EXPECT_EQ(wait_exit(child.pid, 30s), 0);
  ::close(child.stderr_fd);
  EXPECT_EQ(run_to_exit({BLUEDART_SERVER_BINARY, "--healthcheck", "--port", std::to_string(*port)}),
            1);
  EXPECT_EQ(run_to_exit({BLUEDART_SERVER_BINARY, "--version"}), 0);
  EXPECT_EQ(run_to_exit({BLUEDART_SERVER_BINARY, "--port", "banana"}), 2);
}

// Runs a shell command, returns its exit status and stdout.
std::pair<int, std::string> shell(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(RemoteCli, SubmitStatusCancelAndExitCodes) {
  const Child child = spawn({BLUEDART_SERVER_BINARY, "--port", "0", "--workers", "1",
                             "--drain-grace", "0ms", "--access-log", "false"});
  const auto port = read_port(child);
  ASSERT_TRUE(port.has_value());
  const std::string cli = std::string(BLUEDART_CLI_BINARY);
  const std::string server = " --server http://127.0.0.1:" + std::to_string(*port);
  const std::string output = ::testing::TempDir() + "remote_cli_points.ply";

  auto [code, out] =
      shell(cli + " submit builtin:cube --resolution 4 -n 100 --seed 3 -o " + output + server);
  EXPECT_EQ(code, 0);
  const auto points = core::io::read_points_file(output);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_GT(points->size(), 90u);

  std::tie(code, out) =
      shell(cli + " submit builtin:cube --resolution 4 -n 100 --no-wait" + server);
  EXPECT_EQ(code, 0);
  const std::string id = out.substr(0, out.find('\n'));
  EXPECT_TRUE(proto::is_job_id(id)) << out;
  std::tie(code, out) = shell(cli + " status " + id + server);
  EXPECT_EQ(code, 0);
  const auto status = proto::parse_job_status(out);
  ASSERT_TRUE(status.has_value()) << out;
  EXPECT_EQ(status->id, id);

  std::tie(code, out) = shell("BLUEDART_URL=http://127.0.0.1:" + std::to_string(*port) + " " + cli +
                              " status ffffffffffffffffffffffffffffffff");
  EXPECT_EQ(code, 2);  // unknown job: bad input
  std::tie(code, out) = shell(cli + " cancel ffffffffffffffffffffffffffffffff" + server);
  EXPECT_EQ(code, 2);
  std::tie(code, out) =
      shell(cli + " submit builtin:cube -n 100 -o " + output + server + " --exact --runs 0");
  EXPECT_EQ(code, 1);  // bad option
  ::kill(child.pid, SIGTERM);
  EXPECT_EQ(wait_exit(child.pid, 30s), 0);
  ::close(child.stderr_fd);
  std::tie(code, out) = shell(cli + " status " + id + server);
  EXPECT_EQ(code, 3);  // service unavailable
}

}  // namespace
}  // namespace bluedart::server
