#pragma once
// The sampling workers of the Redis store: each takes its next job round-robin across owners,
// added to the stream and read through the consumer group in one script (kTakeScript; idle,
// it sleeps on the submits' wake tokens), takes over jobs whose worker went silent for --claim-after (XAUTOCLAIM),
// keeps its own claim alive while it samples (XCLAIM ... JUSTID every quarter second, with the
// throttled progress write and the cancel-flag read in the same round trip), fails a job
// delivered more than --max-attempts times, and acknowledges a job only once its end is stored.
// Private to server.

#include <atomic>
#include <cstdint>
#include <string>

#include "bluedart/server/config.h"
#include "bluedart/server/engine.h"
#include "metrics.h"
#include "redis/redis_url.h"

namespace bluedart::server::detail {

/// What the workers of one process share with each other and with the store.
struct WorkerShared {
  ServerConfig config;
  RedisEndpoint endpoint;
  Engine engine;
  Metrics* metrics = nullptr;
  std::string consumer_prefix;          ///< "host:pid", each worker appends ":index"
  std::atomic<bool> draining{false};    ///< finish the running job, take no new one
  std::atomic<bool> stopping{false};    ///< leave the running job to another worker, now
  std::atomic<std::size_t> running{0};  ///< workers holding a delivered job
  std::atomic<int> active_loops{0};     ///< worker loops not yet returned
  std::atomic<std::uint64_t> claims{0};
  std::atomic<std::uint64_t> attempts_exhausted{0};
  std::atomic<std::uint64_t> reconnects{0};
};

/// One worker's loop, until `shared.draining` (after its running job) or `shared.stopping`.
/// The caller counts it in `shared.active_loops` before starting it; the loop counts itself
/// out when it returns.
void run_redis_worker(WorkerShared& shared, int index);

}  // namespace bluedart::server::detail
