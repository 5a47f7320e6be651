// Bearer tokens (--auth-token-file): 401 with WWW-Authenticate without or with a wrong token,
// the right token accepted, /healthz and /readyz open, /metrics open unless --auth-metrics,
// reload on SIGHUP in the real process; and the token file parser.

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "answer_log.h"
#include "auth.h"
#include "bluedart/client/client.h"
#include "bluedart/server/service.h"
#include "fake_engine.h"
#include "server_process.h"

#include <httplib.h>  // after the core headers (TLS headers' macros upset Eigen otherwise)

namespace bluedart::server {
namespace {

using namespace std::chrono_literals;

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/bluedart-auth-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
    token_file_ = dir_ + "/tokens";
    write_tokens("# deploy tokens\n  alpha-token-1  \n\nbeta-token-2\n");
  }
  void TearDown() override {
    control_.open_gate();
    if (service_) service_->stop();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  void write_tokens(const std::string& text) {
    std::ofstream out(token_file_, std::ios::trunc);
    out << text;
  }
  void start(bool auth_metrics = false) {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    config.auth_token_file = token_file_;
    config.auth_metrics = auth_metrics;
    auto service = Service::start(config, testing::fake_engine(control_));
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
  }
  client::Client client(const std::string& token) const {
    client::ClientOptions options;
    options.server_url = "http://127.0.0.1:" + std::to_string(service_->port());
    options.bearer_token = token;
    options.on_answer = testing::record_answer;
    return client::Client(options);
  }
  httplib::Result raw_get(const std::string& path, const std::string& authorization = "") {
    httplib::Client http("127.0.0.1", service_->port());
    testing::record_answers_of(http);
    httplib::Headers headers;
    if (!authorization.empty()) headers.emplace("Authorization", authorization);
    return http.Get(path.c_str(), headers);
  }

  testing::FakeControl control_;
  std::unique_ptr<Service> service_;
  std::string dir_;
  std::string token_file_;
};

TEST_F(AuthTest, V1NeedsAnAcceptedBearerToken) {
  start();
  auto anonymous = client("");
  const auto missing = anonymous.submit("mesh bytes", {});
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().http_status, 401);
  EXPECT_EQ(missing.error().error.code, "unauthorized");

  auto wrong = client("alpha-token-2");
  const auto refused = wrong.submit("mesh bytes", {});
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 401);

  auto right = client("alpha-token-1");
  const auto accepted = right.submit("mesh bytes", {});
  ASSERT_TRUE(accepted.has_value()) << accepted.error().describe();
  EXPECT_TRUE(right.status(accepted->id).has_value());
  EXPECT_FALSE(anonymous.status(accepted->id).has_value());
  // Another accepted token is another tenant: the job is not its to see (issue 18).
  const auto other = client("beta-token-2").status(accepted->id);
  ASSERT_FALSE(other.has_value());
  EXPECT_EQ(other.error().http_status, 404);
}

TEST_F(AuthTest, RefusalsCarryWwwAuthenticateAndNeverEchoTheToken) {
  start();
  const auto missing = raw_get("/v1/jobs/" + std::string(32, 'a'));
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 401);
  EXPECT_EQ(missing->get_header_value("WWW-Authenticate"), "Bearer realm=\"bluedart\"");
  const auto wrong = raw_get("/v1/jobs/" + std::string(32, 'a'), "Bearer secret-guess");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_NE(wrong->get_header_value("WWW-Authenticate").find("invalid_token"), std::string::npos);
  EXPECT_EQ(wrong->body.find("secret-guess"), std::string::npos);
  const auto basic = raw_get("/v1/jobs/" + std::string(32, 'a'), "Basic YWxwaGEtdG9rZW4tMQ==");
  ASSERT_TRUE(basic);
  EXPECT_EQ(basic->status, 401);
  const auto lower = raw_get("/v1/jobs/" + std::string(32, 'a'), "bearer alpha-token-1");
  ASSERT_TRUE(lower);
  EXPECT_EQ(lower->status, 404);  // authorized: the job does not exist
}

TEST_F(AuthTest, HealthReadinessAndMetricsStayOpen) {
  start();
  auto anonymous = client("");
  EXPECT_TRUE(anonymous.health().has_value());
  EXPECT_TRUE(anonymous.ready().has_value());
  EXPECT_TRUE(anonymous.metrics().has_value());
}

TEST_F(AuthTest, AuthMetricsGuardsMetricsToo) {
  start(true);
  EXPECT_EQ(client("").metrics().error().http_status, 401);
  EXPECT_TRUE(client("beta-token-2").metrics().has_value());
  EXPECT_TRUE(client("").health().has_value());
}

TEST_F(AuthTest, ReloadSwapsTheTokensAndABadFileKeepsTheOldOnes) {
  start();
  write_tokens("gamma-token-3\n");
  const auto loaded = service_->reload_tokens();
  ASSERT_TRUE(loaded.has_value()) << loaded.error();
  EXPECT_EQ(*loaded, 1u);
  EXPECT_EQ(client("alpha-token-1").submit("mesh bytes", {}).error().http_status, 401);
  EXPECT_TRUE(client("gamma-token-3").submit("mesh bytes", {}).has_value());
  write_tokens("# nothing left\n");
  const auto empty = service_->reload_tokens();
  ASSERT_FALSE(empty.has_value());
  EXPECT_NE(empty.error().find("holds no token"), std::string::npos);
  EXPECT_TRUE(client("gamma-token-3").submit("mesh bytes", {}).has_value());
}

TEST_F(AuthTest, UnreadableOrEmptyTokenFileIsAStartupErrorNamingTheFlag) {
  ServerConfig config;
  config.port = 0;
  config.access_log = false;
  config.auth_token_file = dir_ + "/absent";
  auto missing = Service::start(config, testing::fake_engine(control_));
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().find("--auth-token-file"), std::string::npos) << missing.error();
  write_tokens("with blank inside\n");
  config.auth_token_file = token_file_;
  auto blank = Service::start(config, testing::fake_engine(control_));
  ASSERT_FALSE(blank.has_value());
  EXPECT_NE(blank.error().find("line 1"), std::string::npos) << blank.error();
  EXPECT_EQ(blank.error().find("with blank"), std::string::npos) << "the token leaked";
}

TEST_F(AuthTest, SighupReloadsTheTokenFileOfTheRunningProcess) {
  testing::ServerProcess server(BLUEDART_SERVER_BINARY,
                                {"--port", "0", "--workers", "1", "--access-log", "false",
                                 "--drain-grace", "0s", "--auth-token-file", token_file_},
                                dir_ + "/server.log");
  ASSERT_TRUE(server.started()) << server.log();
  const auto ask = [&](const std::string& token) {
    client::ClientOptions options;
    options.server_url = server.url();
    options.bearer_token = token;
    options.on_answer = testing::record_answer;
    client::Client client(options);
    const auto answer = client.status(std::string(32, 'b'));
    return answer ? 200 : answer.error().http_status;
  };
  EXPECT_EQ(ask("alpha-token-1"), 404);
  EXPECT_EQ(ask("delta-token-4"), 401);
  write_tokens("delta-token-4\n");
  server.kill(SIGHUP);
  const auto give_up = std::chrono::steady_clock::now() + 5s;
  while (ask("delta-token-4") != 404 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(ask("delta-token-4"), 404);
  EXPECT_EQ(ask("alpha-token-1"), 401);
  EXPECT_NE(server.log().find("SIGHUP: 1 tokens loaded"), std::string::npos) << server.log();
  EXPECT_EQ(server.log().find("delta-token-4"), std::string::npos) << "a token was logged";
  server.kill(SIGTERM);
  EXPECT_EQ(server.wait_exit(30s), std::optional<int>(0));
}

// The CLI's stderr and exit code for `bluedart status ID` with `prefix` (environment) and
// `extra` arguments.
// Exit code and output (stdout and stderr) of a CLI command line.
std::pair<int, std::string> run_cli(const std::string& command_line) {
  FILE* pipe = ::popen((command_line + " 2>&1").c_str(), "r");
  std::string output;
  char buffer[512];
  while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pipe != nullptr ? ::pclose(pipe) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

std::pair<int, std::string> cli_status(const std::string& prefix, const std::string& url,
                                       const std::string& extra) {
  return run_cli(prefix + " " + BLUEDART_CLI_BINARY + " status " + std::string(32, 'c') +
                 " --server " + url + " " + extra);
}

TEST_F(AuthTest, CliTakesTheTokenFromTokenFileOrBluedartToken) {
  start();
  const std::string url = "http://127.0.0.1:" + std::to_string(service_->port());
  const auto anonymous = cli_status("env -u BLUEDART_TOKEN", url, "");
  EXPECT_NE(anonymous.second.find("HTTP 401 unauthorized"), std::string::npos) << anonymous.second;
  const auto from_env = cli_status("BLUEDART_TOKEN=beta-token-2", url, "");
  EXPECT_NE(from_env.second.find("HTTP 404 not_found"), std::string::npos) << from_env.second;
  write_tokens("alpha-token-1\n");
  ASSERT_TRUE(service_->reload_tokens().has_value());
  const std::string client_file = dir_ + "/client-token";
  std::ofstream(client_file) << "# for the CLI\nalpha-token-1\n";
  const auto from_file =
      cli_status("BLUEDART_TOKEN=beta-token-2", url, "--token-file " + client_file);
  EXPECT_NE(from_file.second.find("HTTP 404 not_found"), std::string::npos) << from_file.second;
  const auto missing = cli_status("", url, "--token-file " + dir_ + "/absent");
  EXPECT_EQ(missing.first, 1);
  EXPECT_NE(missing.second.find("--token-file: cannot read the token file"), std::string::npos)
      << missing.second;
}

TEST_F(AuthTest, CliListsTheTokensOwnJobsAndStatusWaitsForTheNextChange) {
  start();
  control_.close_gate();
  const std::string url = "http://127.0.0.1:" + std::to_string(service_->port());
  const auto job = client("alpha-token-1").submit("mesh bytes", {});
  ASSERT_TRUE(job.has_value());
  ASSERT_TRUE(control_.wait_running(1));
  const std::string cli = std::string(BLUEDART_CLI_BINARY);
  const auto mine = run_cli("BLUEDART_TOKEN=alpha-token-1 " + cli + " jobs --server " + url);
  EXPECT_EQ(mine.first, 0) << mine.second;
  const auto listed = proto::parse_job_list(mine.second);
  ASSERT_TRUE(listed.has_value()) << mine.second;
  ASSERT_EQ(listed->jobs.size(), 1u);
  EXPECT_EQ(listed->jobs[0].id, job->id);
  const auto theirs =
      run_cli("BLUEDART_TOKEN=beta-token-2 " + cli + " jobs --state running --server " + url);
  EXPECT_EQ(theirs.first, 0) << theirs.second;
  EXPECT_NE(theirs.second.find("\"jobs\":[]"), std::string::npos) << theirs.second;
  const auto bad =
      run_cli("BLUEDART_TOKEN=beta-token-2 " + cli + " jobs --limit 0 --server " + url);
  EXPECT_EQ(bad.first, 1) << bad.second;

  // `status --wait 1s` on a job that does not change: answered after the second.
  for (int i = 0; i < 500; ++i) {
    const auto now = client("alpha-token-1").status(job->id);
    if (now && now->stage == "throw") break;
    std::this_thread::sleep_for(10ms);
  }
  const auto asked = std::chrono::steady_clock::now();
  const auto waited = run_cli("BLUEDART_TOKEN=alpha-token-1 " + cli + " status " + job->id +
                              " --wait 1s --server " + url);
  const auto held = std::chrono::steady_clock::now() - asked;
  EXPECT_EQ(waited.first, 0) << waited.second;
  EXPECT_NE(waited.second.find("\"state\":\"running\""), std::string::npos) << waited.second;
  EXPECT_GE(held, 1s);
  const auto too_long = run_cli("BLUEDART_TOKEN=alpha-token-1 " + cli + " status " + job->id +
                                " --wait 31s --server " + url);
  EXPECT_EQ(too_long.first, 1);
  EXPECT_NE(too_long.second.find("--wait"), std::string::npos) << too_long.second;
}

TEST(ConstantTimeEqual, ComparesWholeStrings) {
  EXPECT_TRUE(detail::constant_time_equal("abc", "abc"));
  EXPECT_FALSE(detail::constant_time_equal("abc", "abd"));
  EXPECT_FALSE(detail::constant_time_equal("abc", "abcd"));
  EXPECT_FALSE(detail::constant_time_equal("abcd", "abc"));
  EXPECT_FALSE(detail::constant_time_equal("", "a"));
  EXPECT_TRUE(detail::constant_time_equal("", ""));
}

TEST(TokenSet, AcceptsOnlyBearerWithAListedToken) {
  detail::TokenSet tokens;
  EXPECT_FALSE(tokens.identify("Bearer anything"));  // nothing loaded: nothing accepted
  EXPECT_FALSE(tokens.identify("Bearer "));
  EXPECT_FALSE(tokens.identify(""));
}

TEST_F(AuthTest, TokenFileNamesTenantsAndBareTokensGetAStableDerivedName) {
  write_tokens(
      "# name token\nteam-a  secret-a-1\nteam-a\tsecret-a-2\nteam.b_2 secret-b\nbare-secret\n");
  detail::TokenSet tokens;
  const auto loaded = tokens.load(token_file_);
  ASSERT_TRUE(loaded.has_value()) << loaded.error();
  EXPECT_EQ(*loaded, 4u);
  EXPECT_EQ(tokens.identify("Bearer secret-a-1"), std::optional<std::string>("team-a"));
  EXPECT_EQ(tokens.identify("bearer secret-a-2"), std::optional<std::string>("team-a"));
  EXPECT_EQ(tokens.identify("Bearer secret-b"), std::optional<std::string>("team.b_2"));
  EXPECT_FALSE(tokens.identify("Bearer team-a"));  // a name is not a token
  const auto bare = tokens.identify("Bearer bare-secret");
  ASSERT_TRUE(bare.has_value());
  EXPECT_TRUE(std::regex_match(*bare, std::regex("token-[0-9a-f]{12}"))) << *bare;
  EXPECT_EQ(bare->find("bare-secret"), std::string::npos);
  detail::TokenSet again;  // the same name after a reload or on another node
  ASSERT_TRUE(again.load(token_file_).has_value());
  EXPECT_EQ(again.identify("Bearer bare-secret"), bare);

  for (const std::string& bad :
       std::vector<std::string>{"one two three\n", "-leading secret-x\n", "name/slash secret-x\n",
                                "a secret-x\nb secret-x\n", std::string(65, 'n') + " secret-x\n"}) {
    write_tokens(bad);
    const auto refused = tokens.load(token_file_);
    ASSERT_FALSE(refused.has_value()) << bad;
    EXPECT_NE(refused.error().find("line "), std::string::npos) << refused.error();
    EXPECT_EQ(refused.error().find("secret-x"), std::string::npos) << "a token leaked";
  }
  EXPECT_EQ(tokens.identify("Bearer secret-b"), std::optional<std::string>("team.b_2"))
      << "a refused file keeps the old tokens";
}

}  // namespace
}  // namespace bluedart::server
