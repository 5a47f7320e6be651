// The server process: signal handling and the drain sequence around a Service.

#include <csignal>
#include <cstdio>
#include <ctime>

#include "bluedart/server/service.h"

namespace bluedart::server {
namespace {

// Waits up to `timeout` for SIGTERM or SIGINT (blocked in every thread); true when one came.
bool wait_for_signal(std::chrono::milliseconds timeout) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  timespec wait{};
  wait.tv_sec = static_cast<time_t>(timeout.count() / 1000);
  wait.tv_nsec = static_cast<long>((timeout.count() % 1000) * 1'000'000);
  return sigtimedwait(&signals, nullptr, &wait) > 0;
}

}  // namespace

int run_until_signalled(const ServerConfig& config) {
  // Block the signals before any thread starts so that only sigtimedwait sees them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  auto service = Service::start(config);
  if (!service) {
    std::fprintf(stderr, "bluedart-server: %s\n", service.error().c_str());
    return 1;
  }
  std::fprintf(stderr, "bluedart-server: listening on %s:%d (%d workers, %d HTTP threads)\n",
               config.host.c_str(), (*service)->port(), config.resolved_workers(),
               config.resolved_http_threads());

  while (!wait_for_signal(std::chrono::milliseconds(1000))) {
  }
  std::fprintf(stderr, "bluedart-server: draining (queued and running jobs finish)\n");
  (*service)->begin_drain();
  while (!(*service)->is_idle()) {
    if (wait_for_signal(std::chrono::milliseconds(50))) {
      std::fprintf(stderr, "bluedart-server: second signal, stopping now\n");
      (*service)->stop();
      return 1;
    }
  }
  std::fprintf(stderr, "bluedart-server: jobs done; results readable for %lld ms\n",
               static_cast<long long>(config.drain_grace.count()));
  const auto end = std::chrono::steady_clock::now() + config.drain_grace;
  while (std::chrono::steady_clock::now() < end) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (wait_for_signal(std::min(left, std::chrono::milliseconds(100)))) break;
  }
  (*service)->stop();
  std::fprintf(stderr, "bluedart-server: stopped\n");
  return 0;
}

}  // namespace bluedart::server
