#include "job_store.h"

#include <sys/random.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "embedded_store.h"
#include "job_memory.h"
#include "redis/redis_store.h"

namespace bluedart::server::detail {

std::int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string new_job_id() {
  // Every id straight from the kernel's CSPRNG: no generator state in the process from which
  // one id would tell another.
  unsigned char bytes[16];
  std::size_t filled = 0;
  while (filled < sizeof bytes) {
    const ssize_t got = ::getrandom(bytes + filled, sizeof bytes - filled, 0);
    if (got < 0) {
      if (errno == EINTR) continue;
      std::perror("bluedart-server: getrandom");
      std::abort();  // no safe fallback: a guessable id would be worse than no server
    }
    filled += static_cast<std::size_t>(got);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(32, '0');
  for (std::size_t i = 0; i < sizeof bytes; ++i) {
    id[2 * i] = kHex[bytes[i] >> 4];
    id[2 * i + 1] = kHex[bytes[i] & 15];
  }
  return id;
}

std::expected<std::unique_ptr<JobStore>, std::string> make_store(const ServerConfig& config,
                                                                 const Engine& engine,
                                                                 Metrics& metrics) {
  if (config.redis_url.empty()) {
    StoreLimits limits;
    limits.workers = config.resolved_workers();
    limits.job = job_resources(config);
    limits.queue_capacity = config.queue_capacity;
    limits.job_timeout = config.job_timeout;
    limits.result_ttl = config.result_ttl;
    limits.result_memory_bytes = config.result_memory_bytes;
    return std::make_unique<EmbeddedStore>(limits, engine, metrics);
  }
  return make_redis_store(config, engine, metrics);
}

}  // namespace bluedart::server::detail
