#pragma once
// One synchronous hiredis connection with timeouts, reconnect and backoff, and a small guarded
// pool of them for the HTTP threads. Private to server.
//
// A command that fails in transport (refused, timed out, reset) drops the connection; the next
// command connects again, but not before the backoff (100 ms, doubling to 2 s) has passed, so
// a Redis that is down costs each caller one quick error, not a connect timeout per request.

#include <chrono>
#include <cstdint>
#include <expected>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "redis/redis_url.h"

struct redisContext;

namespace bluedart::server::detail {

/// A Redis reply, copied out of hiredis.
struct RedisValue {
  enum class Type { kNil, kInteger, kString, kStatus, kError, kArray };
  Type type = Type::kNil;
  long long integer = 0;
  std::string text;                  ///< kString, kStatus, kError
  std::vector<RedisValue> elements;  ///< kArray

  bool is_nil() const { return type == Type::kNil; }
  bool is_error() const { return type == Type::kError; }
  bool is_array() const { return type == Type::kArray; }
};

/// One connection. Not thread-safe: one per thread, or leased from a RedisPool.
class RedisConnection {
 public:
  /// `timeout`: connect and per-command socket timeout (a blocking command's own wait must be
  /// shorter).
  RedisConnection(RedisEndpoint endpoint, std::chrono::milliseconds timeout);
  ~RedisConnection();
  RedisConnection(const RedisConnection&) = delete;
  RedisConnection& operator=(const RedisConnection&) = delete;

  /// Runs one command. Errors: the transport failed or the backoff is still running (message
  /// names host:port); an error reply of Redis is a value (is_error()).
  std::expected<RedisValue, std::string> command(const std::vector<std::string>& args);
  /// Sends every command, then reads every reply (one round trip; MULTI ... EXEC goes here).
  std::expected<std::vector<RedisValue>, std::string> pipeline(
      const std::vector<std::vector<std::string>>& commands);
  /// Subscriber mode: SUBSCRIBE to `channel` (again after a reconnect), then wait up to `wait`
  /// for one published message. Returns its payload, or nullopt when none came in time.
  /// Errors: the transport failed (the next call reconnects and subscribes again). Once this
  /// is called the connection is a subscriber: use it for nothing else.
  std::expected<std::optional<std::string>, std::string> next_message(
      const std::string& channel, std::chrono::milliseconds wait);
  /// Connections made after the first one (reconnects).
  std::uint64_t reconnects() const { return reconnects_; }
  /// "host:port" for messages.
  std::string address() const;

 private:
  std::expected<void, std::string> ensure_connected();
  std::string fail(const std::string& what);

  RedisEndpoint endpoint_;
  std::chrono::milliseconds timeout_;
  redisContext* context_ = nullptr;
  std::uint64_t connects_ = 0;
  std::uint64_t reconnects_ = 0;
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point next_attempt_{};
  bool is_subscribed_ = false;
};

/// Connections shared by many threads: lease() hands out an idle one or makes a new one.
class RedisPool {
 public:
  RedisPool(RedisEndpoint endpoint, std::chrono::milliseconds timeout);

  /// A connection for the caller's exclusive use, returned to the pool on destruction.
  class Lease {
   public:
    Lease(RedisPool& pool, std::unique_ptr<RedisConnection> connection);
    ~Lease();
    Lease(Lease&&) = default;
    RedisConnection* operator->() const { return connection_.get(); }
    RedisConnection& operator*() const { return *connection_; }

   private:
    RedisPool* pool_;
    std::unique_ptr<RedisConnection> connection_;
  };
  Lease lease();
  /// Reconnects made by the pool's connections, so far.
  std::uint64_t reconnects() const;

 private:
  RedisEndpoint endpoint_;
  std::chrono::milliseconds timeout_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<RedisConnection>> idle_;
  std::uint64_t retired_reconnects_ = 0;
};

}  // namespace bluedart::server::detail
