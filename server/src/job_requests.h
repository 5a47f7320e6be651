#pragma once
// The query parameters and headers of the tenant-facing job requests, read into the store's
// terms: GET /v1/jobs (state, limit, cursor), GET /v1/jobs/{id} (wait, the older wait_ms),
// and POST /v1/jobs's Idempotency-Key with the fingerprint a repeated key is compared by.
// Every error message names the parameter or header. Private to server.

#include <chrono>
#include <cstdint>
#include <expected>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "bluedart/proto/options.h"
#include "job_store.h"

namespace bluedart::server::detail {

/// Jobs per page of GET /v1/jobs: the default and the largest.
inline constexpr std::size_t kDefaultListLimit = 20;
inline constexpr std::size_t kMaxListLimit = 100;
/// Longest Idempotency-Key, characters.
inline constexpr std::size_t kMaxIdempotencyKey = 255;

/// GET /v1/jobs's query: `state` (a job state), `limit` [1, kMaxListLimit], `cursor` (the
/// `next` of an earlier page). Each at most once; anything else is an error. The owner is
/// left empty for the caller to fill in.
std::expected<ListQuery, std::string> parse_list_query(const proto::QueryParams& params);

/// The cursor text of a page's `next` (parse_list_query reads it back).
std::string cursor_text(std::uint64_t before);

/// GET /v1/jobs/{id}'s query: `wait` (proto::parse_wait) or `wait_ms` (milliseconds, the
/// older spelling), not both. nullopt: no long poll.
std::expected<std::optional<std::chrono::milliseconds>, std::string> parse_status_query(
    const proto::QueryParams& params);

/// Why an Idempotency-Key value is refused (1 to kMaxIdempotencyKey visible ASCII
/// characters), or nullopt when it is fine.
std::optional<std::string> idempotency_key_problem(std::string_view key);

/// What a repeated Idempotency-Key is compared by: the options as the server read them and the
/// body (two 64-bit FNV-1a hashes and the length). The key is one tenant's, so this is a
/// consistency check, not a security boundary.
std::string submit_fingerprint(const proto::SampleOptions& options, std::string_view body);

}  // namespace bluedart::server::detail
