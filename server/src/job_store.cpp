#include "job_store.h"

#include <random>

#include "embedded_store.h"
#include "redis/redis_store.h"

namespace bluedart::server::detail {

std::int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string new_job_id() {
  // A per-thread generator seeded from the OS: ids must not be guessable from each other.
  thread_local std::mt19937_64 generator{std::random_device{}() ^
                                         (static_cast<std::uint64_t>(std::random_device{}()) << 32)};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(32, '0');
  for (int half = 0; half < 2; ++half) {
    std::uint64_t bits = generator();
    for (int i = 0; i < 16; ++i) {
      id[half * 16 + i] = kHex[bits & 15];
      bits >>= 4;
    }
  }
  return id;
}

std::expected<std::unique_ptr<JobStore>, std::string> make_store(const ServerConfig& config,
                                                                 const Engine& engine,
                                                                 Metrics& metrics) {
  if (config.redis_url.empty()) {
    StoreLimits limits;
    limits.workers = config.resolved_workers();
    limits.queue_capacity = config.queue_capacity;
    limits.job_timeout = config.job_timeout;
    limits.result_ttl = config.result_ttl;
    limits.result_memory_bytes = config.result_memory_bytes;
    return std::make_unique<EmbeddedStore>(limits, engine, metrics);
  }
  return make_redis_store(config, engine, metrics);
}

}  // namespace bluedart::server::detail
