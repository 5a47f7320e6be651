#pragma once
// The --redis URL: redis://[user:password@]host[:port][/db]. Private to server.

#include <expected>
#include <string>

namespace bluedart::server::detail {

/// Where the Redis server is and how to log in.
struct RedisEndpoint {
  std::string host;
  int port = 6379;       ///< [1, 65535]
  std::string user;      ///< empty: AUTH with the password only (or no AUTH)
  std::string password;  ///< empty: no AUTH
  int db = 0;            ///< SELECT index [0, 15]
};

/// Parses a redis:// URL. Errors name the part that is wrong, e.g. "expected
/// redis://[user:password@]host[:port][/db], got 'http://x'" or "port '70000' is not in [1,
/// 65535]". The password never appears in a message.
std::expected<RedisEndpoint, std::string> parse_redis_url(const std::string& url);

}  // namespace bluedart::server::detail
