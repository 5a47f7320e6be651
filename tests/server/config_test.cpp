#include "bluedart/server/config.h"
#include "env_of.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <thread>

namespace bluedart::server {
namespace {

using testing::env_of;

const EnvLookup kNoEnv = env_of({});

TEST(ServerConfig, DefaultsWithoutFlagsOrEnvironment) {
  const auto command = parse_command({}, kNoEnv);
  ASSERT_TRUE(command.has_value()) << command.error();
  EXPECT_EQ(command->config.host, "127.0.0.1");
  EXPECT_EQ(command->config.port, 8080);
  EXPECT_GE(command->config.resolved_workers(), 1);
  EXPECT_GT(command->config.resolved_http_threads(), command->config.resolved_workers());
  EXPECT_FALSE(command->show_help);
}

TEST(ServerConfig, FlagsInBothFormsAndEnvironmentWithFlagsWinning) {
  const auto command = parse_command(
      {"--host", "0.0.0.0", "--port=9000", "--max-body", "2M", "--job-timeout", "1500ms",
       "--result-ttl=2m", "--access-log", "false"},
      env_of({{"BLUEDART_PORT", "7000"}, {"BLUEDART_WORKERS", "3"}, {"BLUEDART_HOST", "::1"}}));
  ASSERT_TRUE(command.has_value()) << command.error();
  EXPECT_EQ(command->config.host, "0.0.0.0");
  EXPECT_EQ(command->config.port, 9000);
  EXPECT_EQ(command->config.workers, 3);
  EXPECT_EQ(command->config.max_body_bytes, 2u << 20);
  EXPECT_EQ(command->config.job_timeout, std::chrono::milliseconds(1500));
  EXPECT_EQ(command->config.result_ttl, std::chrono::minutes(2));
  EXPECT_FALSE(command->config.access_log);
}

struct BadSetting {
  std::vector<std::string> args;
  std::map<std::string, std::string> env;
  std::string message;  // exact
};

class ServerConfigErrors : public ::testing::TestWithParam<BadSetting> {};

TEST_P(ServerConfigErrors, ExactMessage) {
  const auto command = parse_command(GetParam().args, env_of(GetParam().env));
  ASSERT_FALSE(command.has_value());
  EXPECT_EQ(command.error(), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    All, ServerConfigErrors,
    ::testing::Values(
        BadSetting{
            {"--port", "70000"}, {}, "--port: expected an integer in [0, 65535], got '70000'"},
        BadSetting{{},
                   {{"BLUEDART_PORT", "http"}},
                   "BLUEDART_PORT: expected an integer in [0, 65535], got 'http'"},
        BadSetting{{"--port"}, {}, "--port: missing value (N)"},
        BadSetting{{"--colour", "blue"}, {}, "unknown option '--colour' (see --help)"},
        BadSetting{{"serve"}, {}, "unexpected argument 'serve' (see --help)"},
        BadSetting{{"--job-timeout", "30"},
                   {},
                   "--job-timeout: expected a duration with a unit (ms, s, m or h) in [1ms, "
                   "86400000ms], got '30'"},
        BadSetting{{"--max-body=12X"},
                   {},
                   "--max-body: expected a byte count (optional k, M or G suffix) in [1, "
                   "17179869184], got '12X'"},
        BadSetting{{"--keep-alive", "1500ms"},
                   {},
                   "--keep-alive: expected whole seconds (e.g. 2s), got '1500ms'"},
        BadSetting{{},
                   {{"BLUEDART_ACCESS_LOG", "yes"}},
                   "BLUEDART_ACCESS_LOG: expected true, false, 1 or 0, got 'yes'"},
        BadSetting{{"--host", "a b"}, {}, "--host: expected a host name or IP address, got 'a b'"},
        BadSetting{{"--workers", "8", "--http-threads", "8"},
                   {},
                   "--http-threads (8) must be larger than --workers (8) so status requests are "
                   "served while every worker is busy"}));

TEST(ServerConfig, HelpVersionAndHealthcheckFlags) {
  const auto command = parse_command({"--help", "--version", "--healthcheck"}, kNoEnv);
  ASSERT_TRUE(command.has_value());
  EXPECT_TRUE(command->show_help);
  EXPECT_TRUE(command->show_version);
  EXPECT_TRUE(command->healthcheck);
}

TEST(ServerConfig, UsageNamesEveryVariable) {
  const std::string usage = usage_text();
  for (const char* name :
       {"BLUEDART_HOST", "BLUEDART_PORT", "BLUEDART_WORKERS", "BLUEDART_HTTP_THREADS",
        "BLUEDART_QUEUE_CAPACITY", "BLUEDART_MAX_BODY", "BLUEDART_MAX_SAMPLES",
        "BLUEDART_MAX_FACES", "BLUEDART_JOB_TIMEOUT", "BLUEDART_RESULT_TTL",
        "BLUEDART_RESULT_MEMORY", "BLUEDART_DRAIN_GRACE", "BLUEDART_KEEP_ALIVE",
        "BLUEDART_IO_TIMEOUT", "BLUEDART_RETRY_AFTER", "BLUEDART_ACCESS_LOG"}) {
    EXPECT_NE(usage.find(name), std::string::npos) << name;
  }
}

TEST(ServerConfig, ScaleOutSettingsFromFlagsAndEnvironment) {
  const auto command = parse_command(
      {"--redis", "redis://worker:s3cret@redis.internal:6380/2", "--role=worker", "--claim-after",
       "5s", "--max-attempts", "4"},
      env_of({{"BLUEDART_AUTH_TOKEN_FILE", "/run/tokens"}, {"BLUEDART_AUTH_METRICS", "true"}}));
  ASSERT_TRUE(command.has_value()) << command.error();
  EXPECT_EQ(command->config.redis_url, "redis://worker:s3cret@redis.internal:6380/2");
  EXPECT_EQ(command->config.role, ServerRole::kWorker);
  EXPECT_EQ(command->config.claim_after, std::chrono::seconds(5));
  EXPECT_EQ(command->config.max_attempts, 4);
  EXPECT_EQ(command->config.auth_token_file, "/run/tokens");
  EXPECT_TRUE(command->config.auth_metrics);
  const auto defaults = parse_command({}, kNoEnv);
  EXPECT_EQ(defaults->config.role, ServerRole::kAll);
  EXPECT_TRUE(defaults->config.redis_url.empty());
  EXPECT_EQ(defaults->config.claim_after, std::chrono::seconds(30));
  EXPECT_EQ(defaults->config.max_attempts, 3);
}

TEST(ServerConfig, ScaleOutErrorsNameTheFlagAndHideThePassword) {
  const auto bad_scheme = parse_command({"--redis", "http://user:hunter2@host:6379"}, kNoEnv);
  ASSERT_FALSE(bad_scheme.has_value());
  EXPECT_NE(bad_scheme.error().find("--redis: expected redis://"), std::string::npos)
      << bad_scheme.error();
  EXPECT_EQ(bad_scheme.error().find("hunter2"), std::string::npos) << bad_scheme.error();
  const auto bad_port = parse_command({"--redis", "redis://host:70000"}, kNoEnv);
  ASSERT_FALSE(bad_port.has_value());
  EXPECT_NE(bad_port.error().find("port '70000'"), std::string::npos) << bad_port.error();
  const auto bad_db = parse_command({}, env_of({{"BLUEDART_REDIS_URL", "redis://host/99"}}));
  ASSERT_FALSE(bad_db.has_value());
  EXPECT_NE(bad_db.error().find("BLUEDART_REDIS_URL: database '99'"), std::string::npos)
      << bad_db.error();
  const auto api_alone = parse_command({"--role", "api"}, kNoEnv);
  ASSERT_FALSE(api_alone.has_value());
  EXPECT_NE(api_alone.error().find("--role api needs --redis"), std::string::npos)
      << api_alone.error();
  const auto bad_role = parse_command({"--role", "scheduler"}, kNoEnv);
  ASSERT_FALSE(bad_role.has_value());
  EXPECT_NE(bad_role.error().find("--role: expected all, api or worker, got 'scheduler'"),
            std::string::npos);
  const auto zero_attempts = parse_command({"--max-attempts", "0"}, kNoEnv);
  ASSERT_FALSE(zero_attempts.has_value());
  EXPECT_NE(zero_attempts.error().find("--max-attempts"), std::string::npos);
  const auto metrics_alone = parse_command({"--auth-metrics", "true"}, kNoEnv);
  ASSERT_FALSE(metrics_alone.has_value());
  EXPECT_NE(metrics_alone.error().find("--auth-metrics needs --auth-token-file"),
            std::string::npos);
  EXPECT_NE(usage_text().find("--redis URL"), std::string::npos);
  EXPECT_NE(usage_text().find("BLUEDART_AUTH_TOKEN_FILE"), std::string::npos);
}

TEST(Config, TenantMaxActiveFromFlagOrEnvironmentInItsRange) {
  const auto defaults = parse_command({}, kNoEnv);
  ASSERT_TRUE(defaults.has_value());
  EXPECT_EQ(defaults->config.tenant_max_active, 0u);  // no per-tenant limit
  const auto from_env = parse_command({}, env_of({{"BLUEDART_TENANT_MAX_ACTIVE", "12"}}));
  ASSERT_TRUE(from_env.has_value()) << from_env.error();
  EXPECT_EQ(from_env->config.tenant_max_active, 12u);
  const auto flag_wins =
      parse_command({"--tenant-max-active", "3"}, env_of({{"BLUEDART_TENANT_MAX_ACTIVE", "12"}}));
  ASSERT_TRUE(flag_wins.has_value());
  EXPECT_EQ(flag_wins->config.tenant_max_active, 3u);
  for (const char* bad : {"-1", "100001", "many"}) {
    const auto refused = parse_command({"--tenant-max-active", bad}, kNoEnv);
    ASSERT_FALSE(refused.has_value()) << bad;
    EXPECT_NE(refused.error().find("--tenant-max-active: expected an integer in [0, 100000]"),
              std::string::npos)
        << refused.error();
  }
  EXPECT_NE(usage_text().find("BLUEDART_TENANT_MAX_ACTIVE"), std::string::npos);
}

TEST(Config, JobThreadsShareTheCoresAmongTheWorkersUnlessSet) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const auto one_worker = parse_command({"--workers", "1"}, kNoEnv);
  ASSERT_TRUE(one_worker.has_value()) << one_worker.error();
  EXPECT_EQ(one_worker->config.job_threads, 0);
  EXPECT_EQ(one_worker->config.resolved_job_threads(), static_cast<int>(cores));
  // More workers than cores: each job still gets one thread.
  const auto many = parse_command({"--workers", std::to_string(4 * cores)}, kNoEnv);
  ASSERT_TRUE(many.has_value()) << many.error();
  EXPECT_EQ(many->config.resolved_job_threads(), 1);
  const auto defaults = parse_command({}, kNoEnv);
  ASSERT_TRUE(defaults.has_value());
  EXPECT_EQ(defaults->config.resolved_job_threads(),
            std::max(1, static_cast<int>(cores) / defaults->config.resolved_workers()));
  const auto set = parse_command({"--job-threads", "3"}, env_of({{"BLUEDART_JOB_THREADS", "5"}}));
  ASSERT_TRUE(set.has_value()) << set.error();
  EXPECT_EQ(set->config.resolved_job_threads(), 3);
  const auto from_env = parse_command({}, env_of({{"BLUEDART_JOB_THREADS", "5"}}));
  ASSERT_TRUE(from_env.has_value()) << from_env.error();
  EXPECT_EQ(from_env->config.resolved_job_threads(), 5);
  for (const char* bad : {"-1", "1025", "all"}) {
    const auto refused = parse_command({"--job-threads", bad}, kNoEnv);
    ASSERT_FALSE(refused.has_value()) << bad;
    EXPECT_NE(refused.error().find("--job-threads: expected an integer in [0, 1024]"),
              std::string::npos)
        << refused.error();
  }
  EXPECT_NE(usage_text().find("BLUEDART_JOB_THREADS"), std::string::npos);
}

}  // namespace
}  // namespace bluedart::server
