#pragma once
/// \file Configuration of bluedart-server: one struct with defaults, filled from command-line
/// flags and BLUEDART_* environment variables (flags win) by a parser whose messages say exactly
/// which flag or variable was wrong and what it expects.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace bluedart::server {

/// What a process does (--role). kAll: HTTP API and sampling workers in one process (the only
/// role of the embedded store); kApi: the HTTP API only, jobs go to Redis for workers elsewhere;
/// kWorker: samples jobs from Redis and serves only /healthz, /readyz and /metrics.
enum class ServerRole { kAll, kApi, kWorker };

/// Every setting of the server. Each field documents its flag, variable, unit and range.
struct ServerConfig {
  std::string host = "127.0.0.1";     ///< --host, BLUEDART_HOST: address to listen on
  int port = 8080;                    ///< --port, BLUEDART_PORT: [0, 65535]; 0 picks a free port
  int workers = 0;                    ///< --workers, BLUEDART_WORKERS: sampling threads [1, 256];
                                      ///< 0 = number of cores
  int job_threads = 0;                ///< --job-threads, BLUEDART_JOB_THREADS: threads each job's
                                      ///< core stages use [0, 1024]; 0 = cores / workers (>= 1)
  int http_threads = 0;               ///< --http-threads, BLUEDART_HTTP_THREADS: [2, 1024], must
                                      ///< exceed workers; 0 = max(16, 4 * workers + 8)
  std::size_t queue_capacity = 64;    ///< --queue-capacity, BLUEDART_QUEUE_CAPACITY: jobs waiting
                                      ///< for a worker [1, 100000]; beyond it POST answers 429
  std::size_t tenant_max_active = 0;  ///< --tenant-max-active, BLUEDART_TENANT_MAX_ACTIVE:
                                      ///< jobs of one tenant (token name) queued or running
                                      ///< [0, 100000]; beyond, its POST answers 429; 0: no limit
  std::size_t max_body_bytes = std::size_t{64} << 20;  ///< --max-body, BLUEDART_MAX_BODY: 413
  std::uint64_t max_samples = 1'000'000;  ///< --max-samples, BLUEDART_MAX_SAMPLES: 422 above
  std::size_t max_faces = 0;              ///< --max-faces, BLUEDART_MAX_FACES: 422 above [0, 10^8];
      ///< 0 = what the per-job memory budget holds (derive_max_faces)
  std::size_t max_job_memory_bytes = 0;  ///< --max-job-memory, BLUEDART_MAX_JOB_MEMORY: a job
      ///< whose estimated peak (core/memory_estimate.h) is above it
      ///< is refused, 422 limit_exceeded; 0 = the machine's memory
      ///< shared by the workers (derive_job_memory)
  std::size_t max_image_pixels = std::size_t{8192} * 8192;  ///< --max-image-pixels,
      ///< BLUEDART_MAX_IMAGE_PIXELS: largest texture decoded (width x height)
      ///< [1, 2^30]; a larger one is not decoded, its material uses its factor
      ///< and the job's warnings say so
  std::chrono::milliseconds job_timeout{std::chrono::minutes(5)};  ///< --job-timeout,
      ///< BLUEDART_JOB_TIMEOUT: running time after which a job fails
  std::chrono::milliseconds result_ttl{std::chrono::minutes(15)};  ///< --result-ttl,
      ///< BLUEDART_RESULT_TTL: finished jobs kept; then 410
  std::size_t result_memory_bytes = std::size_t{1} << 30;  ///< --result-memory,
      ///< BLUEDART_RESULT_MEMORY: budget of kept results; the
      ///< oldest are expired (410) to stay within it
  std::chrono::milliseconds drain_grace{std::chrono::seconds(10)};  ///< --drain-grace,
      ///< BLUEDART_DRAIN_GRACE: after SIGTERM and the last job,
      ///< results stay readable this long before exit
  std::chrono::seconds keep_alive{2};   ///< --keep-alive, BLUEDART_KEEP_ALIVE: idle
                                        ///< keep-alive connection timeout [1 s, 60 s]
  std::chrono::seconds io_timeout{10};  ///< --io-timeout, BLUEDART_IO_TIMEOUT: socket read
                                        ///< and write timeout [1 s, 600 s]
  int retry_after_s = 1;                ///< --retry-after, BLUEDART_RETRY_AFTER: Retry-After of 429
                                        ///< and 503 answers, seconds [1, 3600]
  bool access_log = true;  ///< --access-log, BLUEDART_ACCESS_LOG: JSON line per request

  // Scale-out on Redis and bearer tokens (docs/scale-out.md).
  std::string redis_url;               ///< --redis, BLUEDART_REDIS_URL:
                                       ///< redis://[user:password@]host:port[/db]; empty = embedded
  ServerRole role = ServerRole::kAll;  ///< --role, BLUEDART_ROLE: all, api or worker (the
                                       ///< last two need --redis)
  std::chrono::milliseconds claim_after{std::chrono::seconds(30)};  ///< --claim-after,
      ///< BLUEDART_CLAIM_AFTER: a job whose worker stopped renewing
      ///< its claim this long is taken over by another worker
  int max_attempts = 3;         ///< --max-attempts, BLUEDART_MAX_ATTEMPTS: deliveries of a
                                ///< job [1, 100]; the next one fails it
  std::string auth_token_file;  ///< --auth-token-file, BLUEDART_AUTH_TOKEN_FILE: one bearer
                                ///< token per line, reloaded on SIGHUP; empty = no auth
  bool auth_metrics = false;    ///< --auth-metrics, BLUEDART_AUTH_METRICS: /metrics needs a
                                ///< token too
  // Connection guard (slow, stuck and greedy clients; see README "Slow and greedy clients").
  std::chrono::milliseconds header_timeout{std::chrono::seconds(5)};  ///< --header-timeout,
      ///< BLUEDART_HEADER_TIMEOUT: request line + headers, whole
      ///< phase [10 ms, 10 min]; then 408 and close
  std::size_t min_body_rate = 16 * 1024;  ///< --min-body-rate, BLUEDART_MIN_BODY_RATE: body
                                          ///< bytes/s after --body-grace [0 (off), 1G]; then 408
  std::chrono::milliseconds body_grace{std::chrono::seconds(10)};  ///< --body-grace,
      ///< BLUEDART_BODY_GRACE: body time before the rate counts
      ///< [0, 10 min]
  std::size_t max_connections = 1024;  ///< --max-connections, BLUEDART_MAX_CONNECTIONS: open at
                                       ///< once [1, 100000]; beyond, 503 + Retry-After and close
  std::size_t max_connections_per_client = 128;  ///< --max-connections-per-client,
      ///< BLUEDART_MAX_CONNECTIONS_PER_CLIENT: open at once from
      ///< one peer address [1, 100000]; beyond, 503 and close

  /// Workers after resolving 0 to the number of cores.
  int resolved_workers() const;
  /// HTTP threads after resolving 0.
  int resolved_http_threads() const;
  /// job_threads after resolving 0: the cores the system reports over resolved_workers(), at
  /// least 1, so that the workers share the cores rather than each taking all of them.
  int resolved_job_threads() const;
  /// max_job_memory_bytes after resolving 0: derive_job_memory(core::machine_memory_bytes(),
  /// resolved_workers()).
  std::size_t resolved_max_job_memory() const;
  /// max_faces after resolving 0: derive_max_faces(resolved_max_job_memory()).
  std::size_t resolved_max_faces() const;
};

/// The default per-job memory budget: three quarters of `machine_bytes` (the rest for the
/// system, the HTTP side, queued uploads and kept results) over `workers` jobs running at
/// once, at least 256 MiB. With `machine_bytes` 0 (unknown): 2 GiB.
std::size_t derive_job_memory(std::size_t machine_bytes, int workers);

/// The default --max-faces: the largest mesh (faces, with half as many vertices) whose job
/// fits `job_memory_bytes` by core::estimate_peak_bytes when its sampling domain is the input
/// itself (an input finer than its spacing, the usual large scan) at the default options under
/// that budget (so with the features computed before the domain where only that fits), in
/// [10^4, 10^8].
std::size_t derive_max_faces(std::size_t job_memory_bytes);

/// What the command line asks for besides the configuration.
struct Command {
  ServerConfig config;
  bool show_help = false;     ///< --help
  bool show_version = false;  ///< --version
  bool healthcheck = false;   ///< --healthcheck: GET /healthz on host:port, exit 0 when 200
};

/// Looks up an environment variable (nullopt when unset). Tests pass a map-backed lookup.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;
/// The process environment.
EnvLookup process_environment();

/// Fills the configuration: defaults, then BLUEDART_* variables, then flags (`--name value` or
/// `--name=value`). Sizes take an optional k/M/G suffix (binary), durations a unit (ms, s, m,
/// h), booleans true/false/1/0. Errors: one line naming the flag or variable, its expected form
/// and the bad value, e.g. "--port: expected an integer in [0, 65535], got '70000'".
std::expected<Command, std::string> parse_command(const std::vector<std::string>& args,
                                                  const EnvLookup& env);

/// Checks cross-field rules (http_threads > workers); parse_command calls it.
std::expected<void, std::string> validate(const ServerConfig& config);

/// The --help text: every flag with its variable, default and meaning.
std::string usage_text();

}  // namespace bluedart::server
