#include "redis/redis_connection.h"

#include <hiredis/hiredis.h>
#include <poll.h>

#include <algorithm>

namespace bluedart::server::detail {
namespace {

constexpr std::chrono::milliseconds kFirstBackoff{100};
constexpr std::chrono::milliseconds kLongestBackoff{2000};
constexpr std::size_t kMostIdle = 32;  // pooled connections kept beyond that are closed

timeval to_timeval(std::chrono::milliseconds value) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(value.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((value.count() % 1000) * 1000);
  return tv;
}

RedisValue copy_reply(const redisReply* reply) {
  RedisValue value;
  switch (reply->type) {
    case REDIS_REPLY_STRING: value.type = RedisValue::Type::kString; break;
    case REDIS_REPLY_STATUS: value.type = RedisValue::Type::kStatus; break;
    case REDIS_REPLY_ERROR: value.type = RedisValue::Type::kError; break;
    case REDIS_REPLY_INTEGER: value.type = RedisValue::Type::kInteger; break;
    case REDIS_REPLY_ARRAY: value.type = RedisValue::Type::kArray; break;
    default: value.type = RedisValue::Type::kNil; break;
  }
  if (reply->type == REDIS_REPLY_INTEGER) value.integer = reply->integer;
  if (reply->type == REDIS_REPLY_STRING || reply->type == REDIS_REPLY_STATUS ||
      reply->type == REDIS_REPLY_ERROR) {
    value.text.assign(reply->str, reply->len);
  }
  if (reply->type == REDIS_REPLY_ARRAY) {
    value.elements.reserve(reply->elements);
    for (std::size_t i = 0; i < reply->elements; ++i) {
      value.elements.push_back(copy_reply(reply->element[i]));
    }
  }
  return value;
}

void append(redisContext* context, const std::vector<std::string>& args) {
  std::vector<const char*> argv;
  std::vector<std::size_t> lengths;
  argv.reserve(args.size());
  lengths.reserve(args.size());
  for (const std::string& arg : args) {
    argv.push_back(arg.data());
    lengths.push_back(arg.size());
  }
  redisAppendCommandArgv(context, static_cast<int>(args.size()), argv.data(), lengths.data());
}

}  // namespace

RedisConnection::RedisConnection(RedisEndpoint endpoint, std::chrono::milliseconds timeout)
    : endpoint_(std::move(endpoint)), timeout_(timeout) {}

RedisConnection::~RedisConnection() {
  if (context_ != nullptr) redisFree(context_);
}

std::string RedisConnection::address() const {
  return endpoint_.host + ":" + std::to_string(endpoint_.port);
}

std::string RedisConnection::fail(const std::string& what) {
  is_subscribed_ = false;
  if (context_ != nullptr) {
    redisFree(context_);
    context_ = nullptr;
  }
  backoff_ = backoff_.count() == 0 ? kFirstBackoff : std::min(backoff_ * 2, kLongestBackoff);
  next_attempt_ = std::chrono::steady_clock::now() + backoff_;
  return "redis at " + address() + ": " + what;
}

std::expected<void, std::string> RedisConnection::ensure_connected() {
  if (context_ != nullptr) return {};
  if (std::chrono::steady_clock::now() < next_attempt_) {
    return std::unexpected("redis at " + address() + " unreachable (next attempt in " +
                           std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                              next_attempt_ - std::chrono::steady_clock::now())
                                              .count()) +
                           " ms)");
  }
  context_ = redisConnectWithTimeout(endpoint_.host.c_str(), endpoint_.port, to_timeval(timeout_));
  if (context_ == nullptr) return std::unexpected(fail("cannot allocate a connection"));
  if (context_->err != 0) return std::unexpected(fail(context_->errstr));
  redisSetTimeout(context_, to_timeval(timeout_));
  redisEnableKeepAlive(context_);
  std::vector<std::vector<std::string>> setup;
  if (!endpoint_.password.empty()) {
    if (endpoint_.user.empty())
      setup.push_back({"AUTH", endpoint_.password});
    else
      setup.push_back({"AUTH", endpoint_.user, endpoint_.password});
  }
  if (endpoint_.db != 0) setup.push_back({"SELECT", std::to_string(endpoint_.db)});
  for (const auto& args : setup) {
    append(context_, args);
    void* raw = nullptr;
    if (redisGetReply(context_, &raw) != REDIS_OK || raw == nullptr) {
      return std::unexpected(fail(context_->errstr));
    }
    const RedisValue reply = copy_reply(static_cast<redisReply*>(raw));
    freeReplyObject(raw);
    if (reply.is_error()) {
      // Wrong password or database: say which step, never the password.
      return std::unexpected(fail(args[0] + " refused: " + reply.text));
    }
  }
  if (connects_++ > 0) ++reconnects_;
  backoff_ = std::chrono::milliseconds(0);
  return {};
}

std::expected<RedisValue, std::string> RedisConnection::command(
    const std::vector<std::string>& args) {
  auto replies = pipeline({args});
  if (!replies) return std::unexpected(replies.error());
  return std::move(replies->front());
}

std::expected<std::vector<RedisValue>, std::string> RedisConnection::pipeline(
    const std::vector<std::vector<std::string>>& commands) {
  if (auto connected = ensure_connected(); !connected) return std::unexpected(connected.error());
  for (const auto& args : commands) append(context_, args);
  std::vector<RedisValue> replies;
  replies.reserve(commands.size());
  for (std::size_t i = 0; i < commands.size(); ++i) {
    void* raw = nullptr;
    if (redisGetReply(context_, &raw) != REDIS_OK || raw == nullptr) {
      const std::string what = context_->errstr[0] != '\0' ? context_->errstr : "connection lost";
      return std::unexpected(fail(what));
    }
    replies.push_back(copy_reply(static_cast<redisReply*>(raw)));
    freeReplyObject(raw);
  }
  return replies;
}

std::expected<std::optional<std::string>, std::string> RedisConnection::next_message(
    const std::string& channel, std::chrono::milliseconds wait) {
  if (!is_subscribed_) {
    auto reply = command({"SUBSCRIBE", channel});
    if (!reply) return std::unexpected(reply.error());
    if (reply->is_error()) return std::unexpected(fail("SUBSCRIBE refused: " + reply->text));
    is_subscribed_ = true;
  }
  // Replies already buffered first; then wait on the socket ourselves, because a hiredis read
  // timeout would leave the context unusable.
  for (;;) {
    void* raw = nullptr;
    if (redisGetReplyFromReader(context_, &raw) != REDIS_OK) {
      return std::unexpected(fail("malformed reply"));
    }
    if (raw != nullptr) {
      const RedisValue message = copy_reply(static_cast<redisReply*>(raw));
      freeReplyObject(raw);
      // ["message", channel, payload]; subscribe confirmations are skipped.
      if (message.is_array() && message.elements.size() == 3 &&
          message.elements[0].text == "message") {
        return message.elements[2].text;
      }
      continue;
    }
    pollfd descriptor{context_->fd, POLLIN, 0};
    const int ready = ::poll(&descriptor, 1, static_cast<int>(wait.count()));
    if (ready == 0) return std::optional<std::string>();
    if (ready < 0) return std::unexpected(fail("poll failed"));
    if (redisBufferRead(context_) != REDIS_OK) {
      return std::unexpected(
          fail(context_->errstr[0] != '\0' ? context_->errstr : "connection lost"));
    }
  }
}

RedisPool::RedisPool(RedisEndpoint endpoint, std::chrono::milliseconds timeout)
    : endpoint_(std::move(endpoint)), timeout_(timeout) {}

RedisPool::Lease::Lease(RedisPool& pool, std::unique_ptr<RedisConnection> connection)
    : pool_(&pool), connection_(std::move(connection)) {}

RedisPool::Lease::~Lease() {
  if (!connection_) return;
  const std::lock_guard lock(pool_->mutex_);
  if (pool_->idle_.size() < kMostIdle) {
    pool_->idle_.push_back(std::move(connection_));
  } else {
    pool_->retired_reconnects_ += connection_->reconnects();
  }
}

RedisPool::Lease RedisPool::lease() {
  {
    const std::lock_guard lock(mutex_);
    if (!idle_.empty()) {
      auto connection = std::move(idle_.back());
      idle_.pop_back();
      return Lease(*this, std::move(connection));
    }
  }
  return Lease(*this, std::make_unique<RedisConnection>(endpoint_, timeout_));
}

std::uint64_t RedisPool::reconnects() const {
  const std::lock_guard lock(mutex_);
  std::uint64_t total = retired_reconnects_;
  for (const auto& connection : idle_) total += connection->reconnects();
  return total;
}

}  // namespace bluedart::server::detail
