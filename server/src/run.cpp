// The server process: signal handling and the drain sequence around a Service.

#include <sys/resource.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>

#include "bluedart/server/service.h"

namespace bluedart::server {
namespace {

sigset_t handled_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  return signals;
}

// Waits up to `timeout` for SIGTERM or SIGINT (blocked in every thread); true when one came.
// A SIGHUP meanwhile reloads the tokens and the wait goes on.
bool wait_for_signal(Service& service, std::chrono::milliseconds timeout) {
  const sigset_t signals = handled_signals();
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    timespec wait{};
    wait.tv_sec = static_cast<time_t>(left.count() / 1000);
    wait.tv_nsec = static_cast<long>((left.count() % 1000) * 1'000'000);
    const int signal = sigtimedwait(&signals, nullptr, &wait);
    if (signal == SIGTERM || signal == SIGINT) return true;
    if (signal == SIGHUP) {
      if (const auto loaded = service.reload_tokens()) {
        std::fprintf(stderr, "bluedart-server: SIGHUP: %zu tokens loaded\n", *loaded);
      } else {
        std::fprintf(stderr, "bluedart-server: SIGHUP: %s (the previous tokens stay)\n",
                     loaded.error().c_str());
      }
    }
  }
}

// --max-connections needs as many descriptors (plus a few for the rest): raise the soft limit
// toward the hard one when it is lower, and say so when even that is short.
void raise_descriptor_limit(std::size_t max_connections) {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) return;
  const rlim_t wanted = static_cast<rlim_t>(max_connections) + 256;
  if (limit.rlim_cur >= wanted) return;
  limit.rlim_cur = limit.rlim_max == RLIM_INFINITY ? wanted : std::min(wanted, limit.rlim_max);
  ::setrlimit(RLIMIT_NOFILE, &limit);
  if (limit.rlim_cur < wanted) {
    std::fprintf(stderr,
                 "bluedart-server: warning: %llu file descriptors allowed (ulimit -n), fewer than "
                 "--max-connections (%zu) needs; new connections beyond them wait in the backlog\n",
                 static_cast<unsigned long long>(limit.rlim_cur), max_connections);
  }
}

}  // namespace

int run_until_signalled(const ServerConfig& config) {
  raise_descriptor_limit(config.max_connections);
  // Block the signals before any thread starts so that only sigtimedwait sees them.
  const sigset_t signals = handled_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  auto service = Service::start(config);
  if (!service) {
    std::fprintf(stderr, "bluedart-server: %s\n", service.error().c_str());
    return 1;
  }
  const char* role = config.role == ServerRole::kAll   ? "all"
                     : config.role == ServerRole::kApi ? "api"
                                                       : "worker";
  std::fprintf(stderr,
               "bluedart-server: listening on %s:%d (%d workers, %d HTTP threads, role %s, %s)\n",
               config.host.c_str(), (*service)->port(),
               config.role == ServerRole::kApi ? 0 : config.resolved_workers(),
               config.resolved_http_threads(), role,
               config.redis_url.empty() ? "embedded store" : "redis store");

  while (!wait_for_signal(**service, std::chrono::milliseconds(1000))) {}
  std::fprintf(stderr, "bluedart-server: draining (queued and running jobs finish)\n");
  (*service)->begin_drain();
  while (!(*service)->is_idle()) {
    if (wait_for_signal(**service, std::chrono::milliseconds(50))) {
      std::fprintf(stderr, "bluedart-server: second signal, stopping now\n");
      (*service)->stop();
      return 1;
    }
  }
  if (config.role == ServerRole::kWorker) {
    (*service)->stop();
    std::fprintf(stderr, "bluedart-server: running jobs finished and acknowledged; stopped\n");
    return 0;
  }
  std::fprintf(stderr, "bluedart-server: jobs done; results readable for %lld ms\n",
               static_cast<long long>(config.drain_grace.count()));
  const auto end = std::chrono::steady_clock::now() + config.drain_grace;
  while (std::chrono::steady_clock::now() < end) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (wait_for_signal(**service, std::min(left, std::chrono::milliseconds(100)))) break;
  }
  (*service)->stop();
  std::fprintf(stderr, "bluedart-server: stopped\n");
  return 0;
}

}  // namespace bluedart::server
