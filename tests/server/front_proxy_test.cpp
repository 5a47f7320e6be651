// nginx in front of the service (issue 12, the production option of docker/README.md): the test
// starts Debian's nginx itself, as a foreground single process on a free loopback port with a
// generated configuration, pid and logs in a temporary directory, proxying to a real service
// on 127.0.0.1. A slow client is held off by nginx (the service never sees its connection);
// an upload and its result pass through unchanged.

#include <gtest/gtest.h>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "slow_client.h"

namespace bluedart::server {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
namespace fs = std::filesystem;

std::string find_nginx() {
  for (const char* path : {"/usr/sbin/nginx", "/usr/bin/nginx", "/usr/local/sbin/nginx"}) {
    if (::access(path, X_OK) == 0) return path;
  }
  return "";
}

// A port nobody listens on right now (the kernel's choice for a socket bound to port 0).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t length = sizeof address;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

// The deployment's proxy settings (docker/nginx.conf has the same limits), with short client
// timeouts so that the test is quick, and every path inside `dir`.
std::string nginx_config(const fs::path& dir, int listen_port, int upstream_port) {
  const std::string d = dir.string();
  return "daemon off;\nmaster_process off;\nworker_processes 1;\n"
         "pid " +
         d + "/nginx.pid;\nerror_log " + d +
         "/error.log info;\n"
         "events { worker_connections 256; }\n"
         "http {\n"
         "  access_log " +
         d +
         "/access.log;\n"
         "  client_body_temp_path " +
         d + "/body;\n  proxy_temp_path " + d +
         "/proxy;\n"
         "  fastcgi_temp_path " +
         d + "/fastcgi;\n  uwsgi_temp_path " + d +
         "/uwsgi;\n"
         "  scgi_temp_path " +
         d +
         "/scgi;\n"
         "  client_header_timeout 1s;\n  client_body_timeout 1s;\n  send_timeout 10s;\n"
         "  keepalive_timeout 2s;\n  client_max_body_size 64m;\n"
         "  limit_conn_zone $binary_remote_addr zone=per_client:1m;\n"
         "  upstream bluedart { server 127.0.0.1:" +
         std::to_string(upstream_port) +
         "; keepalive 8; }\n"
         "  server {\n"
         "    listen 127.0.0.1:" +
         std::to_string(listen_port) +
         ";\n"
         "    limit_conn per_client 64;\n"
         "    location / {\n"
         "      proxy_pass http://bluedart;\n"
         "      proxy_http_version 1.1;\n"
         "      proxy_set_header Connection \"\";\n"
         "      proxy_request_buffering on;\n"
         "      proxy_read_timeout 40s;\n"
         "    }\n"
         "  }\n"
         "}\n";
}

double metric(const std::string& text, const std::string& series) {
  const auto at = text.find("\n" + series + " ");
  return at == std::string::npos ? -1 : std::stod(text.substr(at + series.size() + 2));
}

class FrontProxyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    nginx_ = find_nginx();
    if (nginx_.empty()) GTEST_SKIP() << "nginx is not installed (scripts/install-deps.sh adds it)";
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 2;
    config.access_log = false;
    auto service = Service::start(config);
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);

    char pattern[] = "/tmp/bluedart-nginx-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
    // The port may be taken between free_port() and nginx's bind: try a few.
    for (int attempt = 0; attempt < 5 && proxy_port_ == 0; ++attempt) {
      const int port = free_port();
      std::ofstream(dir_ / "nginx.conf") << nginx_config(dir_, port, service_->port());
      pid_ = ::fork();
      if (pid_ == 0) {
        const std::string conf = (dir_ / "nginx.conf").string();
        const std::string prefix = dir_.string() + "/";
        const std::string error_log = (dir_ / "error.log").string();
        ::execl(nginx_.c_str(), nginx_.c_str(), "-p", prefix.c_str(), "-e", error_log.c_str(), "-c",
                conf.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
      }
      const auto give_up = Clock::now() + std::chrono::seconds(10);
      while (Clock::now() < give_up) {
        if (testing::SlowClient(port).connected()) {
          proxy_port_ = port;
          break;
        }
        if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
          pid_ = -1;
          break;  // exited: bind failed, try another port
        }
        std::this_thread::sleep_for(milliseconds(20));
      }
    }
    ASSERT_NE(proxy_port_, 0) << "nginx did not start; see " << (dir_ / "error.log");
  }

  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
    if (service_) service_->stop();
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  client::Client client_for(int port) const {
    client::ClientOptions options;
    options.server_url = "http://127.0.0.1:" + std::to_string(port);
    options.read_timeout = std::chrono::seconds(20);
    return client::Client(options);
  }

  double accepted_by_service() const {
    auto text = client_for(service_->port()).metrics();
    return text ? metric(*text, "bluedart_http_connections_accepted_total") : -1;
  }

  std::string nginx_;
  std::unique_ptr<Service> service_;
  fs::path dir_;
  pid_t pid_ = -1;
  int proxy_port_ = 0;
};

TEST_F(FrontProxyTest, SlowClientsAreHeldOffByNginx) {
  const double accepted_before = accepted_by_service();
  // Headers that never finish, and an upload whose body never comes.
  testing::SlowClient headers(proxy_port_);
  headers.send("POST /v1/jobs HTTP/1.1\r\nHost: slow\r\n");
  testing::SlowClient body(proxy_port_);
  body.send("POST /v1/jobs HTTP/1.1\r\nHost: slow\r\nContent-Length: 5000\r\n\r\nabc");
  ASSERT_TRUE(headers.wait_closed(milliseconds(4000))) << "nginx kept the slow client";
  ASSERT_TRUE(body.wait_closed(milliseconds(4000))) << "nginx kept the stalled upload";
  EXPECT_LT(std::chrono::duration<double>(*headers.closed_at() - headers.opened()).count(), 3.0);
  // The service saw none of it: only this test's own metrics requests.
  EXPECT_EQ(accepted_by_service(), accepted_before + 1);
}

TEST_F(FrontProxyTest, UploadAndResultPassThroughUnchanged) {
  const std::string mesh = core::io::write_mesh_obj(core::make_shape("torus", 8).value());
  client::Client proxied = client_for(proxy_port_);
  client::Client direct = client_for(service_->port());
  proto::SampleOptions options;
  options.samples = 500;
  options.seed = 42;
  options.spectrum = true;
  auto job = proxied.submit(mesh, options);
  ASSERT_TRUE(job.has_value()) << job.error().describe();
  auto done = proxied.wait(job->id);  // long polls through nginx
  ASSERT_TRUE(done.has_value()) << done.error().describe();
  ASSERT_EQ(done->state, proto::JobState::kSucceeded);
  const auto seen_directly = direct.status(job->id);
  ASSERT_TRUE(seen_directly.has_value());
  EXPECT_EQ(seen_directly->result->count, done->result->count);
  for (const auto format : {proto::PointFormat::kGlb, proto::PointFormat::kPly}) {
    const auto via_proxy = proxied.fetch_points(job->id, format);
    const auto via_service = direct.fetch_points(job->id, format);
    ASSERT_TRUE(via_proxy.has_value()) << via_proxy.error().describe();
    ASSERT_TRUE(via_service.has_value());
    EXPECT_EQ(*via_proxy, *via_service);
    EXPECT_FALSE(via_proxy->empty());
  }
  const auto spectrum_proxy = proxied.fetch_spectrum_json(job->id);
  const auto spectrum_direct = direct.fetch_spectrum_json(job->id);
  ASSERT_TRUE(spectrum_proxy.has_value() && spectrum_direct.has_value());
  EXPECT_EQ(*spectrum_proxy, *spectrum_direct);
  // And the same job submitted directly gives the same points (same seed): nginx changed no
  // byte of the upload either.
  auto again = direct.submit(mesh, options);
  ASSERT_TRUE(again.has_value());
  ASSERT_TRUE(direct.wait(again->id).has_value());
  EXPECT_EQ(direct.fetch_points(again->id).value_or("a"),
            proxied.fetch_points(job->id).value_or("b"));
}

}  // namespace
}  // namespace bluedart::server
