#include "job_requests.h"

#include <charconv>
#include <cstdio>

#include "auth.h"
#include "bluedart/proto/job.h"

namespace bluedart::server::detail {
namespace {

// An unsigned integer that is the whole of `text`.
template <class Integer>
std::optional<Integer> whole_integer(const std::string& text) {
  Integer value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc() || end != text.data() + text.size()) {
    return std::nullopt;
  }
  return value;
}

// "parameter 'NAME': unknown (known: ...)" or "... given more than once", when it is so.
std::optional<std::string> unknown_or_repeated(const proto::QueryParams& params,
                                               const std::string& name, bool is_known,
                                               const char* known) {
  if (!is_known) return "parameter '" + name + "': unknown (known: " + known + ")";
  if (params.count(name) > 1) return "parameter '" + name + "': given more than once";
  return std::nullopt;
}

}  // namespace

std::expected<ListQuery, std::string> parse_list_query(const proto::QueryParams& params) {
  ListQuery query;
  query.limit = kDefaultListLimit;
  for (const auto& [name, value] : params) {
    const bool is_known = name == "state" || name == "limit" || name == "cursor";
    if (auto problem = unknown_or_repeated(params, name, is_known, "state, limit, cursor")) {
      return std::unexpected(*problem);
    }
    if (name == "state") {
      query.state = proto::job_state_from_string(value);
      if (!query.state) {
        return std::unexpected(
            "parameter 'state': expected queued, running, succeeded, failed "
            "or cancelled, got '" +
            value + "'");
      }
    } else if (name == "limit") {
      const auto limit = whole_integer<std::size_t>(value);
      if (!limit || *limit < 1 || *limit > kMaxListLimit) {
        return std::unexpected("parameter 'limit': expected an integer in [1, " +
                               std::to_string(kMaxListLimit) + "], got '" + value + "'");
      }
      query.limit = *limit;
    } else {
      // Opaque to clients; here the submission sequence number of the last job returned.
      const auto before = value.size() <= 20 ? whole_integer<std::uint64_t>(value) : std::nullopt;
      if (!before || *before == 0) {
        return std::unexpected(
            std::string("parameter 'cursor': not a cursor this server gave "
                        "(use the 'next' of the previous page)"));
      }
      query.before = *before;
    }
  }
  return query;
}

std::string cursor_text(std::uint64_t before) { return std::to_string(before); }

std::expected<std::optional<std::chrono::milliseconds>, std::string> parse_status_query(
    const proto::QueryParams& params) {
  std::optional<std::chrono::milliseconds> wait;
  for (const auto& [name, value] : params) {
    const bool is_known = name == "wait" || name == "wait_ms";
    if (auto problem = unknown_or_repeated(params, name, is_known, "wait")) {
      return std::unexpected(*problem);
    }
    if (wait) return std::unexpected("parameter '" + name + "': not together with the other wait");
    // wait_ms (milliseconds) is the older spelling, kept for clients of before ?wait=.
    wait = name == "wait" ? proto::parse_wait(value) : proto::parse_wait(value + "ms");
    if (!wait) {
      return std::unexpected(
          "parameter '" + name + "': " +
          (name == "wait"
               ? "expected a duration of at most 30 s, as 10s, 500ms or seconds (10), got '"
               : "expected an integer in [0, 30000], got '") +
          value + "'");
    }
  }
  return wait;
}

std::optional<std::string> idempotency_key_problem(std::string_view key) {
  if (key.empty() || key.size() > kMaxIdempotencyKey) {
    return "must be 1 to " + std::to_string(kMaxIdempotencyKey) + " characters, got " +
           std::to_string(key.size());
  }
  for (const char c : key) {
    if (c < 0x21 || c > 0x7e) {
      return std::string("must be visible ASCII (no blanks or control characters)");
    }
  }
  return std::nullopt;
}

std::string submit_fingerprint(const proto::SampleOptions& options, std::string_view body) {
  char text[64];
  std::snprintf(text, sizeof text, "%016llx%016llx.%zu",
                static_cast<unsigned long long>(fnv1a64(proto::to_query_string(options))),
                static_cast<unsigned long long>(fnv1a64(body)), body.size());
  return text;
}

}  // namespace bluedart::server::detail
