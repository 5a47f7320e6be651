#include "bluedart/server/config.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <thread>

#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/sampler.h"

#include "redis/redis_url.h"

namespace bluedart::server {
namespace {

using Parser = std::function<std::expected<void, std::string>(ServerConfig&, const std::string&)>;

// One configurable setting: its flag, its variable, what it expects, how to apply a value.
struct Setting {
  std::string flag;      // without the leading "--"
  std::string variable;  // BLUEDART_*
  std::string expects;   // for --help
  std::string meaning;   // for --help
  Parser apply;
  std::function<std::string(const ServerConfig&)> show_default;
};

std::expected<unsigned long long, std::string> parse_integer(const std::string& text,
                                                             unsigned long long min,
                                                             unsigned long long max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  unsigned long long value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc() || end != text.data() + text.size() || value < min ||
      value > max) {
    return std::unexpected("expected an integer in " + range + ", got '" + text + "'");
  }
  return value;
}

std::expected<unsigned long long, std::string> parse_size(const std::string& text,
                                                          unsigned long long min,
                                                          unsigned long long max) {
  const std::string form = "expected a byte count (optional k, M or G suffix) in [" +
                           std::to_string(min) + ", " + std::to_string(max) + "], got '" + text +
                           "'";
  unsigned long long value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc()) return std::unexpected(form);
  const std::string suffix(end, text.data() + text.size());
  unsigned shift = 0;
  if (suffix == "k" || suffix == "K")
    shift = 10;
  else if (suffix == "m" || suffix == "M")
    shift = 20;
  else if (suffix == "g" || suffix == "G")
    shift = 30;
  else if (!suffix.empty())
    return std::unexpected(form);
  if (shift > 0 && value > (max >> shift)) return std::unexpected(form);
  value <<= shift;
  if (value < min || value > max) return std::unexpected(form);
  return value;
}

std::expected<std::chrono::milliseconds, std::string> parse_duration(
    const std::string& text, std::chrono::milliseconds min, std::chrono::milliseconds max) {
  const std::string form = "expected a duration with a unit (ms, s, m or h) in [" +
                           std::to_string(min.count()) + "ms, " + std::to_string(max.count()) +
                           "ms], got '" + text + "'";
  unsigned long long value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc()) return std::unexpected(form);
  const std::string unit(end, text.data() + text.size());
  unsigned long long factor = 0;
  if (unit == "ms")
    factor = 1;
  else if (unit == "s")
    factor = 1000;
  else if (unit == "m")
    factor = 60'000;
  else if (unit == "h")
    factor = 3'600'000;
  else
    return std::unexpected(form);
  if (value > static_cast<unsigned long long>(max.count()) / factor) return std::unexpected(form);
  const std::chrono::milliseconds duration(value * factor);
  if (duration < min || duration > max) return std::unexpected(form);
  return duration;
}

std::expected<bool, std::string> parse_flag(const std::string& text) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  return std::unexpected("expected true, false, 1 or 0, got '" + text + "'");
}

std::string show_ms(std::chrono::milliseconds value) {
  if (value.count() % 60'000 == 0) return std::to_string(value.count() / 60'000) + "m";
  if (value.count() % 1000 == 0) return std::to_string(value.count() / 1000) + "s";
  return std::to_string(value.count()) + "ms";
}

template <class Field>
Setting integer_setting(std::string flag, std::string variable, std::string meaning,
                        Field ServerConfig::*field, unsigned long long min,
                        unsigned long long max) {
  Setting setting;
  setting.flag = std::move(flag);
  setting.variable = std::move(variable);
  setting.expects = "N";
  setting.meaning = std::move(meaning);
  setting.apply = [field, min, max](ServerConfig& config,
                                    const std::string& text) -> std::expected<void, std::string> {
    const auto value = parse_integer(text, min, max);
    if (!value) return std::unexpected(value.error());
    config.*field = static_cast<Field>(*value);
    return {};
  };
  setting.show_default = [field](const ServerConfig& config) {
    return std::to_string(config.*field);
  };
  return setting;
}

template <class Field>
Setting size_setting(std::string flag, std::string variable, std::string meaning,
                     Field ServerConfig::*field, unsigned long long min, unsigned long long max) {
  Setting setting =
      integer_setting(std::move(flag), std::move(variable), std::move(meaning), field, min, max);
  setting.expects = "BYTES";
  setting.apply = [field, min, max](ServerConfig& config,
                                    const std::string& text) -> std::expected<void, std::string> {
    const auto value = parse_size(text, min, max);
    if (!value) return std::unexpected(value.error());
    config.*field = static_cast<Field>(*value);
    return {};
  };
  return setting;
}

Setting duration_setting(std::string flag, std::string variable, std::string meaning,
                         std::chrono::milliseconds ServerConfig::*field,
                         std::chrono::milliseconds min, std::chrono::milliseconds max) {
  Setting setting;
  setting.flag = std::move(flag);
  setting.variable = std::move(variable);
  setting.expects = "DURATION";
  setting.meaning = std::move(meaning);
  setting.apply = [field, min, max](ServerConfig& config,
                                    const std::string& text) -> std::expected<void, std::string> {
    const auto value = parse_duration(text, min, max);
    if (!value) return std::unexpected(value.error());
    config.*field = *value;
    return {};
  };
  setting.show_default = [field](const ServerConfig& config) { return show_ms(config.*field); };
  return setting;
}

Setting seconds_setting(std::string flag, std::string variable, std::string meaning,
                        std::chrono::seconds ServerConfig::*field, std::chrono::seconds min,
                        std::chrono::seconds max) {
  Setting setting;
  setting.flag = std::move(flag);
  setting.variable = std::move(variable);
  setting.expects = "DURATION";
  setting.meaning = std::move(meaning);
  setting.apply = [field, min, max](ServerConfig& config,
                                    const std::string& text) -> std::expected<void, std::string> {
    auto value = parse_duration(text, min, max);
    if (!value) return std::unexpected(value.error());
    if (value->count() % 1000 != 0) {
      return std::unexpected("expected whole seconds (e.g. 2s), got '" + text + "'");
    }
    config.*field = std::chrono::duration_cast<std::chrono::seconds>(*value);
    return {};
  };
  setting.show_default = [field](const ServerConfig& config) {
    return show_ms(std::chrono::duration_cast<std::chrono::milliseconds>(config.*field));
  };
  return setting;
}

Setting bool_setting(std::string flag, std::string variable, std::string meaning,
                     bool ServerConfig::*field) {
  Setting setting;
  setting.flag = std::move(flag);
  setting.variable = std::move(variable);
  setting.expects = "BOOL";
  setting.meaning = std::move(meaning);
  setting.apply = [field](ServerConfig& config,
                          const std::string& text) -> std::expected<void, std::string> {
    const auto value = parse_flag(text);
    if (!value) return std::unexpected(value.error());
    config.*field = *value;
    return {};
  };
  setting.show_default = [field](const ServerConfig& config) {
    return std::string(config.*field ? "true" : "false");
  };
  return setting;
}

// Redis scale-out, roles and bearer tokens (issue 10).
void add_scale_out_settings(std::vector<Setting>& list) {
  using std::chrono::hours;
  using std::chrono::milliseconds;
  Setting redis;
  redis.flag = "redis";
  redis.variable = "BLUEDART_REDIS_URL";
  redis.expects = "URL";
  redis.meaning = "redis://[user:password@]host:port[/db]: jobs, uploads and results in Redis";
  redis.apply = [](ServerConfig& config,
                   const std::string& text) -> std::expected<void, std::string> {
    if (auto parsed = detail::parse_redis_url(text); !parsed) {
      return std::unexpected(parsed.error());
    }
    config.redis_url = text;
    return {};
  };
  redis.show_default = [](const ServerConfig&) { return std::string("none: embedded store"); };
  list.push_back(redis);
  Setting role;
  role.flag = "role";
  role.variable = "BLUEDART_ROLE";
  role.expects = "ROLE";
  role.meaning = "all (API and workers), api (no sampling) or worker (health and metrics only)";
  role.apply = [](ServerConfig& config,
                  const std::string& text) -> std::expected<void, std::string> {
    if (text == "all")
      config.role = ServerRole::kAll;
    else if (text == "api")
      config.role = ServerRole::kApi;
    else if (text == "worker")
      config.role = ServerRole::kWorker;
    else
      return std::unexpected("expected all, api or worker, got '" + text + "'");
    return {};
  };
  role.show_default = [](const ServerConfig&) { return std::string("all"); };
  list.push_back(role);
  list.push_back(duration_setting("claim-after", "BLUEDART_CLAIM_AFTER",
                                  "a job whose worker went silent this long runs elsewhere",
                                  &ServerConfig::claim_after, milliseconds(100), hours(24)));
  list.push_back(integer_setting("max-attempts", "BLUEDART_MAX_ATTEMPTS",
                                 "deliveries of a job before it fails (a poison mesh)",
                                 &ServerConfig::max_attempts, 1, 100));
  Setting tokens;
  tokens.flag = "auth-token-file";
  tokens.variable = "BLUEDART_AUTH_TOKEN_FILE";
  tokens.expects = "PATH";
  tokens.meaning = "bearer tokens, one per line, for /v1/ (reloaded on SIGHUP)";
  tokens.apply = [](ServerConfig& config,
                    const std::string& text) -> std::expected<void, std::string> {
    if (text.empty()) return std::unexpected("expected a file path, got ''");
    config.auth_token_file = text;
    return {};
  };
  tokens.show_default = [](const ServerConfig&) { return std::string("none: no auth"); };
  list.push_back(tokens);
  list.push_back(bool_setting("auth-metrics", "BLUEDART_AUTH_METRICS",
                              "/metrics needs a bearer token too", &ServerConfig::auth_metrics));
}

const std::vector<Setting>& settings() {
  using std::chrono::hours;
  using std::chrono::milliseconds;
  using std::chrono::seconds;
  static const std::vector<Setting> kSettings = [] {
    std::vector<Setting> list;
    Setting host;
    host.flag = "host";
    host.variable = "BLUEDART_HOST";
    host.expects = "ADDRESS";
    host.meaning = "address to listen on";
    host.apply = [](ServerConfig& config,
                    const std::string& text) -> std::expected<void, std::string> {
      if (text.empty() || text.find_first_of(" \t/") != std::string::npos) {
        return std::unexpected("expected a host name or IP address, got '" + text + "'");
      }
      config.host = text;
      return {};
    };
    host.show_default = [](const ServerConfig& config) { return config.host; };
    list.push_back(host);
    list.push_back(integer_setting("port", "BLUEDART_PORT", "TCP port (0: any free port)",
                                   &ServerConfig::port, 0, 65535));
    list.push_back(integer_setting("workers", "BLUEDART_WORKERS",
                                   "sampling threads (0: one per core)", &ServerConfig::workers, 0,
                                   256));
    Setting job_threads = integer_setting(
        "job-threads", "BLUEDART_JOB_THREADS",
        "threads of one job's parallel stages (the output is the same bytes for any value); 0: "
        "the cores over --workers, at least 1",
        &ServerConfig::job_threads, 0, 1024);
    job_threads.show_default = [](const ServerConfig& config) {
      return "0: " + std::to_string(config.resolved_job_threads()) + " here";
    };
    list.push_back(job_threads);
    list.push_back(integer_setting("http-threads", "BLUEDART_HTTP_THREADS",
                                   "HTTP threads, more than workers (0: max(16, 4*workers+8))",
                                   &ServerConfig::http_threads, 0, 1024));
    list.push_back(integer_setting("queue-capacity", "BLUEDART_QUEUE_CAPACITY",
                                   "jobs waiting for a worker before POST answers 429",
                                   &ServerConfig::queue_capacity, 1, 100000));
    list.push_back(integer_setting("tenant-max-active", "BLUEDART_TENANT_MAX_ACTIVE",
                                   "jobs one token's tenant may have queued or running before "
                                   "its POST answers 429 (0: no per-tenant limit)",
                                   &ServerConfig::tenant_max_active, 0, 100000));
    list.push_back(size_setting("max-body", "BLUEDART_MAX_BODY",
                                "largest accepted upload (413 above)",
                                &ServerConfig::max_body_bytes, 1, 1ULL << 34));
    list.push_back(integer_setting("max-samples", "BLUEDART_MAX_SAMPLES",
                                   "largest samples value (422 above)", &ServerConfig::max_samples,
                                   1, 10'000'000));
    Setting max_faces = integer_setting(
        "max-faces", "BLUEDART_MAX_FACES",
        "largest mesh in faces (422 above); 0: what --max-job-memory holds for a mesh as "
        "fine as its spacing",
        &ServerConfig::max_faces, 0, 100'000'000);
    max_faces.show_default = [](const ServerConfig& config) {
      return "0: " + std::to_string(config.resolved_max_faces()) + " here";
    };
    list.push_back(max_faces);
    Setting job_memory =
        size_setting("max-job-memory", "BLUEDART_MAX_JOB_MEMORY",
                     "memory budget of one job: a job whose estimated peak is above it is "
                     "refused (422); 0: 3/4 of the machine's memory over --workers",
                     &ServerConfig::max_job_memory_bytes, 0, 1ULL << 50);
    job_memory.show_default = [](const ServerConfig& config) {
      return "0: " + bluedart::core::format_bytes(config.resolved_max_job_memory()) +
             " here (3/4 of " +
             bluedart::core::format_bytes(bluedart::core::machine_memory_bytes()) + " over " +
             std::to_string(config.resolved_workers()) + " workers)";
    };
    list.push_back(job_memory);
    list.push_back(integer_setting("max-image-pixels", "BLUEDART_MAX_IMAGE_PIXELS",
                                   "largest texture image decoded, width x height pixels (a "
                                   "larger one is skipped: its material uses its factor, and the "
                                   "job's warnings name it)",
                                   &ServerConfig::max_image_pixels, 1, std::size_t{1} << 30));
    list.push_back(duration_setting("job-timeout", "BLUEDART_JOB_TIMEOUT",
                                    "running time after which a job fails",
                                    &ServerConfig::job_timeout, milliseconds(1), hours(24)));
    list.push_back(duration_setting("result-ttl", "BLUEDART_RESULT_TTL",
                                    "how long finished jobs are kept (410 after)",
                                    &ServerConfig::result_ttl, milliseconds(1), hours(24 * 7)));
    list.push_back(size_setting("result-memory", "BLUEDART_RESULT_MEMORY",
                                "memory budget of kept results (oldest expire first)",
                                &ServerConfig::result_memory_bytes, 1024, 1ULL << 40));
    list.push_back(duration_setting("drain-grace", "BLUEDART_DRAIN_GRACE",
                                    "after SIGTERM and the last job, time to fetch results",
                                    &ServerConfig::drain_grace, milliseconds(0), hours(1)));
    list.push_back(seconds_setting("keep-alive", "BLUEDART_KEEP_ALIVE",
                                   "idle keep-alive connection timeout", &ServerConfig::keep_alive,
                                   seconds(1), seconds(60)));
    list.push_back(seconds_setting("io-timeout", "BLUEDART_IO_TIMEOUT",
                                   "socket read and write timeout", &ServerConfig::io_timeout,
                                   seconds(1), seconds(600)));
    list.push_back(integer_setting("retry-after", "BLUEDART_RETRY_AFTER",
                                   "Retry-After seconds of 429 and 503 answers",
                                   &ServerConfig::retry_after_s, 1, 3600));
    list.push_back(bool_setting("access-log", "BLUEDART_ACCESS_LOG",
                                "one JSON line per request on stdout", &ServerConfig::access_log));
    add_scale_out_settings(list);
    // Connection guard.
    list.push_back(duration_setting("header-timeout", "BLUEDART_HEADER_TIMEOUT",
                                    "request line and headers must arrive within this (408)",
                                    &ServerConfig::header_timeout, milliseconds(10),
                                    std::chrono::minutes(10)));
    list.push_back(size_setting("min-body-rate", "BLUEDART_MIN_BODY_RATE",
                                "body bytes/s a client keeps to after --body-grace (408; 0 off)",
                                &ServerConfig::min_body_rate, 0, 1ULL << 30));
    list.push_back(duration_setting(
        "body-grace", "BLUEDART_BODY_GRACE", "body time before --min-body-rate counts",
        &ServerConfig::body_grace, milliseconds(0), std::chrono::minutes(10)));
    list.push_back(integer_setting("max-connections", "BLUEDART_MAX_CONNECTIONS",
                                   "connections open at once; beyond, 503 + Retry-After",
                                   &ServerConfig::max_connections, 1, 100000));
    list.push_back(integer_setting("max-connections-per-client",
                                   "BLUEDART_MAX_CONNECTIONS_PER_CLIENT",
                                   "connections open at once from one address; beyond, 503",
                                   &ServerConfig::max_connections_per_client, 1, 100000));
    return list;
  }();
  return kSettings;
}

}  // namespace

int ServerConfig::resolved_workers() const {
  if (workers > 0) return workers;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(std::min(cores, 256u));
}

int ServerConfig::resolved_job_threads() const {
  if (job_threads > 0) return job_threads;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return std::max(1, static_cast<int>(cores) / resolved_workers());
}

int ServerConfig::resolved_http_threads() const {
  if (http_threads > 0) return http_threads;
  return std::max(16, 4 * resolved_workers() + 8);
}

std::size_t ServerConfig::resolved_max_job_memory() const {
  if (max_job_memory_bytes > 0) return max_job_memory_bytes;
  static const std::size_t kMachine = bluedart::core::machine_memory_bytes();
  return derive_job_memory(kMachine, resolved_workers());
}

std::size_t ServerConfig::resolved_max_faces() const {
  if (max_faces > 0) return max_faces;
  return derive_max_faces(resolved_max_job_memory());
}

std::size_t derive_job_memory(std::size_t machine_bytes, int workers) {
  constexpr std::size_t kUnknown = std::size_t{2} << 30;
  constexpr std::size_t kFloor = std::size_t{256} << 20;
  if (machine_bytes == 0) return kUnknown;
  const std::size_t usable = machine_bytes / 4 * 3;
  return std::max(kFloor, usable / static_cast<std::size_t>(std::max(1, workers)));
}

std::size_t derive_max_faces(std::size_t job_memory_bytes) {
  constexpr std::size_t kLow = 10'000;
  constexpr std::size_t kHigh = 100'000'000;
  bluedart::core::SampleOptions typical;
  // Under the budget a job runs with: its features computed before the domain when only that
  // fits (core::MemoryEstimate::features_beside_domain).
  typical.max_memory_bytes = job_memory_bytes;
  const auto fits = [&](std::size_t faces) {
    return bluedart::core::estimate_peak_bytes(faces / 2, faces, faces / 2, typical) <=
           job_memory_bytes;
  };
  if (!fits(kLow)) return kLow;
  if (fits(kHigh)) return kHigh;
  std::size_t low = kLow;    // fits
  std::size_t high = kHigh;  // does not
  while (high - low > 1) {
    const std::size_t middle = low + (high - low) / 2;
    (fits(middle) ? low : high) = middle;
  }
  // Rounded down to a thousand faces, for readable defaults.
  return std::max(kLow, low / 1000 * 1000);
}

EnvLookup process_environment() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* value = std::getenv(name.c_str());
    if (value == nullptr) return std::nullopt;
    return std::string(value);
  };
}

std::expected<void, std::string> validate(const ServerConfig& config) {
  if (config.role != ServerRole::kAll && config.redis_url.empty()) {
    return std::unexpected(std::string("--role ") +
                           (config.role == ServerRole::kApi ? "api" : "worker") +
                           " needs --redis URL (BLUEDART_REDIS_URL): API and worker nodes share "
                           "their jobs through Redis");
  }
  if (config.auth_metrics && config.auth_token_file.empty()) {
    return std::unexpected("--auth-metrics needs --auth-token-file PATH (the tokens to accept)");
  }
  if (config.resolved_http_threads() <= config.resolved_workers()) {
    return std::unexpected("--http-threads (" + std::to_string(config.resolved_http_threads()) +
                           ") must be larger than --workers (" +
                           std::to_string(config.resolved_workers()) +
                           ") so status requests are served while every worker is busy");
  }
  if (config.max_connections_per_client > config.max_connections) {
    return std::unexpected(
        "--max-connections-per-client (" + std::to_string(config.max_connections_per_client) +
        ") must not exceed --max-connections (" + std::to_string(config.max_connections) + ")");
  }
  return {};
}

std::expected<Command, std::string> parse_command(const std::vector<std::string>& args,
                                                  const EnvLookup& env) {
  Command command;
  for (const Setting& setting : settings()) {
    if (const auto value = env(setting.variable)) {
      if (auto applied = setting.apply(command.config, *value); !applied) {
        return std::unexpected(setting.variable + ": " + applied.error());
      }
    }
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      command.show_help = true;
      continue;
    }
    if (arg == "--version") {
      command.show_version = true;
      continue;
    }
    if (arg == "--healthcheck") {
      command.healthcheck = true;
      continue;
    }
    if (!arg.starts_with("--")) {
      return std::unexpected("unexpected argument '" + arg + "' (see --help)");
    }
    std::string name = arg.substr(2);
    std::optional<std::string> value;
    if (const auto equals = name.find('='); equals != std::string::npos) {
      value = name.substr(equals + 1);
      name = name.substr(0, equals);
    }
    const auto found = std::find_if(settings().begin(), settings().end(),
                                    [&](const Setting& setting) { return setting.flag == name; });
    if (found == settings().end()) {
      return std::unexpected("unknown option '--" + name + "' (see --help)");
    }
    if (!value) {
      if (i + 1 >= args.size()) {
        return std::unexpected("--" + name + ": missing value (" + found->expects + ")");
      }
      value = args[++i];
    }
    if (auto applied = found->apply(command.config, *value); !applied) {
      return std::unexpected("--" + name + ": " + applied.error());
    }
  }
  if (auto checked = validate(command.config); !checked) return std::unexpected(checked.error());
  return command;
}

std::string usage_text() {
  std::string text =
      "usage: bluedart-server [--host ADDRESS] [--port N] [options]\n"
      "       bluedart-server --healthcheck [--host ADDRESS] [--port N]\n"
      "       bluedart-server --version | --help\n\n"
      "Serves the bluedart sampling API (see proto/openapi.yaml, served at /openapi.json). Every option can also be set by\n"
      "its environment variable; flags win. Sizes take k/M/G; durations ms/s/m/h.\n\n";
  const ServerConfig defaults;
  for (const Setting& setting : settings()) {
    std::string left = "  --" + setting.flag + " " + setting.expects;
    left.resize(std::max<std::size_t>(left.size() + 1, 30), ' ');
    text += left + setting.meaning + "\n" + std::string(30, ' ') + "[" + setting.variable +
            ", default " + setting.show_default(defaults) + "]\n";
  }
  text +=
      "\nSIGTERM drains: /readyz answers 503, new jobs 503, queued and running jobs finish,\n"
      "results stay readable for --drain-grace, then the server exits 0. A --role worker\n"
      "finishes and acknowledges its running jobs, then exits 0. SIGHUP reloads\n"
      "--auth-token-file.\n\n"
      "Slow and greedy clients: headers arrive within --header-timeout and bodies at\n"
      "--min-body-rate after --body-grace, or the client gets 408 and is disconnected; beyond\n"
      "--max-connections (in all) or --max-connections-per-client (one address) a new\n"
      "connection gets 503 + Retry-After and is closed. Headers are read and /healthz and\n"
      "/readyz answered by one event thread, so those two answer while every HTTP thread is\n"
      "busy or stuck.\n";
  return text;
}

}  // namespace bluedart::server
