#pragma once
/// \file The sampling service: the HTTP API of proto/openapi.yaml on cpp-httplib, a bounded job queue
/// and a worker pool, result retention, limits, metrics, access log and drain. Sampling never
/// runs on an HTTP thread.

#include <expected>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bluedart/server/config.h"
#include "bluedart/server/engine.h"

namespace bluedart::server {

/// One registered endpoint: method and documented path ("/v1/jobs/{id}").
struct Route {
  std::string method;
  std::string path;
};

/// Every endpoint the service registers; proto/openapi.yaml documents exactly these (checked
/// by server_openapi_doc_test).
const std::vector<Route>& routes();

/// Receives one access-log line (a JSON object, no newline). Default: stdout.
using LogSink = std::function<void(std::string_view line)>;

/// A running service. Created by start(); destroying it stops it (queued and running jobs are
/// cancelled). Thread-safe.
class Service {
 public:
  /// Binds host:port (port 0: a free port), starts the workers and the HTTP threads.
  /// Errors: the address cannot be bound, or the configuration is invalid.
  static std::expected<std::unique_ptr<Service>, std::string> start(const ServerConfig& config,
                                                                    Engine engine = core_engine(),
                                                                    LogSink log = {});
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// The bound TCP port.
  int port() const;
  /// Starts draining: /readyz answers 503 and new jobs 503; queued and running jobs go on.
  void begin_drain();
  /// Blocks until no job is queued or running (call after begin_drain).
  void wait_idle();
  /// True when no job is queued or running.
  bool is_idle() const;
  /// Reads --auth-token-file again (SIGHUP); returns the number of tokens. On error the old
  /// tokens stay in force.
  std::expected<std::size_t, std::string> reload_tokens();
  /// Stops accepting connections and joins every thread; unfinished jobs are cancelled.
  void stop();

  struct Impl;

 private:
  explicit Service(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The whole server process after flag parsing: starts, serves until SIGTERM or SIGINT, drains
/// (jobs finish, results stay readable for config.drain_grace; a --role worker finishes and
/// acknowledges its running jobs and exits without the grace), returns the exit code (0 after a
/// clean drain; 1 when the service cannot start or a second signal forced the stop). SIGHUP
/// reloads --auth-token-file.
int run_until_signalled(const ServerConfig& config);

}  // namespace bluedart::server
