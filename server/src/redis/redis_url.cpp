#include "redis/redis_url.h"

#include <charconv>

namespace bluedart::server::detail {
namespace {

constexpr const char* kForm = "redis://[user:password@]host[:port][/db]";

std::expected<int, std::string> parse_number(const std::string& text, int min, int max,
                                             const std::string& what) {
  int value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc() || end != text.data() + text.size() || value < min ||
      value > max) {
    return std::unexpected(what + " '" + text + "' is not in [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
  }
  return value;
}

}  // namespace

std::expected<RedisEndpoint, std::string> parse_redis_url(const std::string& url) {
  constexpr std::string_view kScheme = "redis://";
  if (!url.starts_with(kScheme)) {
    // The URL may carry a password: show only its scheme part.
    const auto colon = url.find(':');
    return std::unexpected(std::string("expected ") + kForm + ", got '" +
                           (colon == std::string::npos ? url : url.substr(0, colon) + ":...") +
                           "'");
  }
  std::string rest = url.substr(kScheme.size());
  RedisEndpoint endpoint;
  if (const auto at = rest.rfind('@'); at != std::string::npos) {
    const std::string credentials = rest.substr(0, at);
    rest = rest.substr(at + 1);
    const auto colon = credentials.find(':');
    if (colon == std::string::npos) {
      endpoint.password = credentials;
    } else {
      endpoint.user = credentials.substr(0, colon);
      endpoint.password = credentials.substr(colon + 1);
    }
  }
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    const std::string db = rest.substr(slash + 1);
    rest = rest.substr(0, slash);
    if (!db.empty()) {
      auto number = parse_number(db, 0, 15, "database");
      if (!number) return std::unexpected(number.error());
      endpoint.db = *number;
    }
  }
  if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    auto number = parse_number(rest.substr(colon + 1), 1, 65535, "port");
    if (!number) return std::unexpected(number.error());
    endpoint.port = *number;
    rest = rest.substr(0, colon);
  }
  if (rest.empty() || rest.find_first_of(" \t?#") != std::string::npos) {
    return std::unexpected(std::string("expected ") + kForm + ": the host is missing or invalid");
  }
  endpoint.host = rest;
  return endpoint;
}

}  // namespace bluedart::server::detail
