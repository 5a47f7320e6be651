#pragma once
// The Redis job store (--redis): jobs, uploads and results live in Redis (layout in
// redis_schema.h), so any API node answers for any job and workers on other machines run them.
// POST is answered 202 only after the upload and the job record are stored in one MULTI/EXEC.
// A background pinger keeps the "reachable" flag and the queue figures that /readyz, /metrics
// and the 429 check read without a round trip. Private to server.

#include <expected>
#include <memory>
#include <string>

#include "bluedart/server/config.h"
#include "bluedart/server/engine.h"
#include "job_store.h"

namespace bluedart::server::detail {

class Metrics;

/// The Redis store of `config` (--redis URL, --role: workers run unless the role is api).
/// Starts even when Redis is down (then not ready, and recovering by itself). Errors: the URL
/// does not parse (naming --redis).
std::expected<std::unique_ptr<JobStore>, std::string> make_redis_store(const ServerConfig& config,
                                                                       const Engine& engine,
                                                                       Metrics& metrics);

}  // namespace bluedart::server::detail
