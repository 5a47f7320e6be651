#include "redis/redis_store.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"
#include "metrics.h"
#include "redis/output_codec.h"
#include "redis/redis_connection.h"
#include "redis/redis_schema.h"
#include "redis/redis_worker.h"

namespace bluedart::server::detail {
namespace {

namespace schema = redis_schema;
using std::chrono::milliseconds;

constexpr milliseconds kCommandTimeout{2000};
constexpr milliseconds kPingPeriod{200};
constexpr milliseconds kConsumerSweepPeriod{5000};
// A consumer of the group with nothing pending and silent this long is removed from the group
// (redis_schema.h, kSweepConsumersScript).
constexpr milliseconds kLeastConsumerSilence{2000};
constexpr int kConsumerSilenceClaims = 10;    // ... and at least 10 x --claim-after
constexpr milliseconds kWaitPoll{1000};       // long polls read the state at least this often
constexpr std::size_t kRecentChanged = 1024;  // change notices remembered for the waiters

std::int64_t to_int(const std::string& text) {
  std::int64_t value = 0;
  std::from_chars(text.data(), text.data() + text.size(), value);
  return value;
}

std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "host";
  return name;
}

class RedisStore final : public JobStore {
 public:
  RedisStore(const ServerConfig& config, RedisEndpoint endpoint, const Engine& engine,
             Metrics& metrics)
      : config_(config),
        pool_(endpoint, kCommandTimeout),
        pinger_connection_(endpoint, kCommandTimeout),
        endpoint_(endpoint) {
    shared_.config = config;
    shared_.endpoint = endpoint;
    shared_.engine = engine;
    shared_.metrics = &metrics;
    shared_.consumer_prefix = host_name() + ":" + std::to_string(getpid());
    ping();  // so that readiness is right from the first request
    if (!reachable_) {
      std::fprintf(stderr, "bluedart-server: %s; retrying in the background\n",
                   unreachable_reason().c_str());
    }
    pinger_ = std::thread([this] { pinger_loop(); });
    if (config.role != ServerRole::kWorker) {
      subscriber_ = std::thread([this] { subscriber_loop(); });
    }
    if (config.role != ServerRole::kApi) {
      shared_.active_loops = config.resolved_workers();
      for (int i = 0; i < config.resolved_workers(); ++i) {
        workers_.emplace_back([this, i] { run_redis_worker(shared_, i); });
      }
    }
  }

  ~RedisStore() override { shutdown(); }

  std::expected<Submitted, SubmitError> submit(SubmitRequest request) override {
    if (shared_.draining) return std::unexpected(SubmitError{SubmitRefusal::kDraining, "", 0});
    // A full queue refuses new jobs, but a repeated Idempotency-Key still finds its job (the
    // script checks the key first).
    const bool is_full = is_queue_full();
    if (is_full && request.idempotency_key.empty()) {
      return std::unexpected(SubmitError{SubmitRefusal::kQueueFull, "", 0});
    }
    proto::JobStatus status;
    status.id = new_job_id();
    status.options = request.options;
    status.timings.decode_ms = request.input.decode_ms;
    const std::string& owner = request.owner;
    auto lease = pool_.lease();
    auto reply =
        lease->command({"EVAL",
                        schema::kSubmitScript,
                        "10",
                        schema::job_key(status.id),
                        schema::upload_key(status.id),
                        schema::tenant_queue_key(owner),
                        schema::kTenants,
                        schema::kQueued,
                        schema::active_key(owner),
                        schema::listing_key(owner),
                        schema::kSequence,
                        schema::idempotency_key(owner, request.idempotency_key),
                        schema::kWake,
                        status.id,
                        std::string(request.upload),
                        proto::to_text(proto::to_json(status)),
                        std::to_string(unix_ms()),
                        owner,
                        std::to_string(request.tenant_max_active),
                        request.idempotency_key.empty() ? std::string() : request.fingerprint,
                        std::to_string(schema::kListingCap),
                        std::to_string(schema::kWakeTokens),
                        is_full ? "1" : "0"});
    if (!reply) {
      return std::unexpected(SubmitError{SubmitRefusal::kUnavailable,
                                         "the job could not be stored: " + reply.error(), 0});
    }
    if (reply->is_error() || !reply->is_array() || reply->elements.size() != 2) {
      // OOM (maxmemory reached) or a misconfigured server: the script stops at its first
      // write, so nothing of the job was stored.
      return std::unexpected(
          SubmitError{SubmitRefusal::kUnavailable,
                      "redis at " + lease->address() + " refused the job: " +
                          (reply->is_error() ? reply->text : std::string("unexpected reply")),
                      0});
    }
    const std::string outcome = reply->elements[0].text;
    const std::string value = reply->elements[1].text;
    if (outcome == "full") return std::unexpected(SubmitError{SubmitRefusal::kQueueFull, "", 0});
    if (outcome == "limit") {
      return std::unexpected(
          SubmitError{SubmitRefusal::kTenantLimit, "", static_cast<std::size_t>(to_int(value))});
    }
    if (outcome == "mismatch") {
      return std::unexpected(SubmitError{SubmitRefusal::kIdempotencyMismatch, value, 0});
    }
    if (outcome == "replay") {
      Lookup prior = find_with(*lease, value, owner, false);
      if (prior.state != LookupState::kFound) {
        return std::unexpected(SubmitError{SubmitRefusal::kUnavailable,
                                           "the job of this Idempotency-Key could not be read", 0});
      }
      return Submitted{std::move(prior.status), true};
    }
    return Submitted{std::move(status), false};
  }

  Lookup find(const std::string& id, const std::string& owner, bool with_output) override {
    auto lease = pool_.lease();
    return find_with(*lease, id, owner, with_output);
  }

  ListPage list(const ListQuery& query) override {
    // Pages of the owner's sorted set below the cursor, each id's hash read in one pipeline;
    // ids whose hash expired leave the set. Bounded: at most kListRounds batches per call
    // (then `next` resumes where the scan stopped).
    constexpr int kListRounds = 8;
    ListPage page;
    auto lease = pool_.lease();
    const std::string key = schema::listing_key(query.owner);
    std::string below = query.before ? "(" + std::to_string(*query.before) : "+inf";
    const std::size_t batch = query.limit + 1;
    std::optional<std::uint64_t> last_returned;
    for (int round = 0; round < kListRounds; ++round) {
      auto ids = lease->command({"ZRANGE", key, below, "-inf", "BYSCORE", "REV", "LIMIT", "0",
                                 std::to_string(batch), "WITHSCORES"});
      if (!ids || ids->is_error()) return {true, {}, std::nullopt};
      if (ids->elements.empty()) return page;
      std::vector<std::vector<std::string>> reads;
      for (std::size_t i = 0; i + 1 < ids->elements.size(); i += 2) {
        reads.push_back({"HGETALL", schema::job_key(ids->elements[i].text)});
      }
      auto records = lease->pipeline(reads);
      if (!records) return {true, {}, std::nullopt};
      for (std::size_t i = 0; i < reads.size(); ++i) {
        const std::string& id = ids->elements[2 * i].text;
        const auto sequence = static_cast<std::uint64_t>(to_int(ids->elements[2 * i + 1].text));
        if (page.jobs.size() == query.limit) {
          page.next = *last_returned;  // there is at least one more job: this one
          return page;
        }
        below = "(" + std::to_string(sequence);
        const RedisValue& fields = (*records)[i];
        if (fields.is_error()) return {true, {}, std::nullopt};
        if (fields.elements.empty()) {
          lease->command({"ZREM", key, id});  // expired
          continue;
        }
        auto status = status_from_fields(id, fields);
        if (!status || field_of(fields, "owner") != query.owner) continue;
        if (query.state && status->state != *query.state) continue;
        page.jobs.push_back(std::move(*status));
        last_returned = sequence;
      }
      if (ids->elements.size() / 2 < batch) return page;  // the set ended
    }
    page.next = static_cast<std::uint64_t>(to_int(below.substr(1)));
    return page;
  }

  CancelResult cancel(const std::string& id, const std::string& owner) override {
    const auto ttl = config_.result_ttl;
    std::string outcome;
    {
      auto lease = pool_.lease();
      auto reply = lease->command(
          {"EVAL", schema::kCancelScript, "4", schema::job_key(id), schema::upload_key(id),
           schema::gone_key(id), schema::kQueued, std::to_string(unix_ms()),
           proto::to_text(
               proto::to_json(proto::Error{std::string(proto::error_code::kCancelled),
                                           "job " + id + " was cancelled (DELETE) before it ran"})),
           std::to_string(ttl.count()), std::to_string((ttl + schema::kTombstoneExtra).count()), id,
           owner});
      if (!reply || reply->is_error()) return {CancelOutcome::kUnavailable, {}};
      outcome = reply->text;
      if (outcome == "missing") {
        const LookupState missing = missing_state(*lease, id, owner);
        if (missing == LookupState::kUnavailable) return {CancelOutcome::kUnavailable, {}};
        return {
            missing == LookupState::kExpired ? CancelOutcome::kExpired : CancelOutcome::kUnknown,
            {}};
      }
    }
    Lookup lookup = find(id, owner, false);
    if (lookup.state == LookupState::kUnavailable) return {CancelOutcome::kUnavailable, {}};
    if (lookup.state != LookupState::kFound) {
      return {
          lookup.state == LookupState::kExpired ? CancelOutcome::kExpired : CancelOutcome::kUnknown,
          {}};
    }
    if (outcome == "cancelled") return {CancelOutcome::kCancelled, std::move(lookup.status)};
    if (outcome == "cancelling") return {CancelOutcome::kCancelling, std::move(lookup.status)};
    return {CancelOutcome::kAlreadyFinished, std::move(lookup.status)};
  }

  // Woken by the change notices the subscriber receives; the state is read again on each
  // notice for this id and every kWaitPoll anyway (a notice published while the subscriber
  // reconnected is missed).
  void wait_change(const proto::JobStatus& seen, milliseconds timeout) override {
    const std::string& id = seen.id;
    const auto end = Clock::now() + timeout;
    std::unique_lock lock(changed_mutex_);
    std::uint64_t count_seen = changed_count_;
    while (Clock::now() < end && !shared_.stopping) {
      lock.unlock();
      {
        auto lease = pool_.lease();
        auto now = lease->command({"HMGET", schema::job_key(id), "state", "stage"});
        if (!now || now->is_error() || now->elements.size() != 2 || now->elements[0].is_nil()) {
          return;
        }
        const auto state = proto::job_state_from_string(now->elements[0].text);
        if (!state || proto::is_terminal(*state) || *state != seen.state ||
            now->elements[1].text != seen.stage) {
          return;
        }
      }
      lock.lock();
      const auto poll_end = std::min(end, Clock::now() + kWaitPoll);
      while (!shared_.stopping && Clock::now() < poll_end) {
        changed_wake_.wait_until(lock, poll_end);
        const std::uint64_t missed = changed_count_ - count_seen;
        const bool changed =
            std::find(changed_recent_.end() - static_cast<std::ptrdiff_t>(std::min<std::uint64_t>(
                                                  missed, changed_recent_.size())),
                      changed_recent_.end(), id) != changed_recent_.end();
        count_seen = changed_count_;
        if (changed || missed > changed_recent_.size()) break;
      }
    }
  }

  bool is_queue_full() const override { return queue_depth_ >= config_.queue_capacity; }

  std::optional<std::string> unready_reason() const override {
    if (!reachable_) return unreachable_reason();
    if (config_.role != ServerRole::kWorker && is_queue_full()) {
      return "saturated: the job queue is full";
    }
    return std::nullopt;
  }

  bool is_reachable() const override { return reachable_; }

  StoreGauges gauges() const override {
    StoreGauges gauges;
    gauges.is_shared = true;
    gauges.is_reachable = reachable_;
    gauges.queue_depth = queue_depth_;
    gauges.running = shared_.running;
    gauges.jobs_by_state[0] = gauges.queue_depth;
    gauges.jobs_by_state[1] = gauges.running;
    gauges.pending = pending_;
    gauges.oldest_pending_age_s = oldest_age_ms_ / 1000.0;
    gauges.claims = shared_.claims;
    gauges.attempts_exhausted = shared_.attempts_exhausted;
    gauges.reconnects = shared_.reconnects + pool_.reconnects() + pinger_reconnects_;
    return gauges;
  }

  void begin_drain() override { shared_.draining = true; }
  // After begin_drain, idle once every worker loop returned: a loop between reading an entry
  // and counting it as running must not be taken for idle.
  bool is_idle() const override {
    return shared_.running == 0 && (!shared_.draining || shared_.active_loops == 0);
  }
  void wait_idle() override {
    while (!is_idle()) std::this_thread::sleep_for(milliseconds(20));
  }

  void shutdown() override {
    {
      const std::lock_guard lock(stop_mutex_);
      if (shared_.stopping && workers_.empty() && !pinger_.joinable()) return;
      shared_.stopping = true;
    }
    stop_wake_.notify_all();
    { const std::lock_guard lock(changed_mutex_); }
    changed_wake_.notify_all();
    for (auto& worker : workers_) worker.join();
    workers_.clear();
    if (pinger_.joinable()) pinger_.join();
    if (subscriber_.joinable()) subscriber_.join();
  }

 private:
  std::string unreachable_reason() const {
    const std::lock_guard lock(reason_mutex_);
    return "redis unreachable: " + last_error_;
  }

  // find() on a leased connection: another owner's job is kUnknown, as one never stored.
  static Lookup find_with(RedisConnection& connection, const std::string& id,
                          const std::string& owner, bool with_output) {
    auto fields = connection.command({"HGETALL", schema::job_key(id)});
    if (!fields || fields->is_error()) return {LookupState::kUnavailable, {}, nullptr};
    if (fields->elements.empty()) return {missing_state(connection, id, owner), {}, nullptr};
    if (field_of(*fields, "owner") != owner) return {LookupState::kUnknown, {}, nullptr};
    auto status = status_from_fields(id, *fields);
    if (!status) {
      std::fprintf(stderr, "bluedart-server: job %s: %s\n", id.c_str(), status.error().c_str());
      return {LookupState::kUnavailable, {}, nullptr};
    }
    Lookup lookup{LookupState::kFound, std::move(*status), nullptr};
    if (with_output && lookup.status.state == proto::JobState::kSucceeded) {
      auto bytes = connection.command({"GET", schema::output_key(id)});
      if (!bytes || bytes->is_error()) return {LookupState::kUnavailable, {}, nullptr};
      if (!bytes->is_nil()) {
        auto output = decode_output(bytes->text);
        if (!output) {
          std::fprintf(stderr, "bluedart-server: job %s: %s\n", id.c_str(), output.error().c_str());
        } else {
          lookup.output = std::make_shared<const JobOutput>(std::move(*output));
        }
      }
    }
    return lookup;
  }

  // A job hash that is not there: expired (tombstone holding its owner) or never existed, or
  // another owner's.
  static LookupState missing_state(RedisConnection& connection, const std::string& id,
                                   const std::string& owner) {
    auto gone = connection.command({"GET", schema::gone_key(id)});
    if (!gone || gone->is_error()) return LookupState::kUnavailable;
    if (gone->is_nil()) return LookupState::kUnknown;
    // Tombstones written before owners existed hold "1": expired for the ownerless only.
    const bool is_owner = gone->text == owner || (gone->text == "1" && owner.empty());
    return is_owner ? LookupState::kExpired : LookupState::kUnknown;
  }

  // A field of an HGETALL reply ("" when absent).
  static std::string field_of(const RedisValue& fields, std::string_view name) {
    for (std::size_t i = 0; i + 1 < fields.elements.size(); i += 2) {
      if (fields.elements[i].text == name) return fields.elements[i + 1].text;
    }
    return "";
  }

  static std::expected<proto::JobStatus, std::string> status_from_fields(const std::string& id,
                                                                         const RedisValue& fields) {
    std::map<std::string, std::string> map;
    for (std::size_t i = 0; i + 1 < fields.elements.size(); i += 2) {
      map[fields.elements[i].text] = fields.elements[i + 1].text;
    }
    auto status = proto::job_status_from_json(nlohmann::json::parse(map["doc"], nullptr, false));
    if (!status) return std::unexpected("unreadable job record: " + status.error().message);
    status->id = id;
    const auto state = proto::job_state_from_string(map["state"]);
    if (!state) return std::unexpected("unknown job state '" + map["state"] + "'");
    status->state = *state;
    status->stage = map["stage"];
    status->progress = std::clamp(std::strtod(map["progress"].c_str(), nullptr), 0.0, 1.0);
    if (!map["error"].empty()) {
      auto error = proto::error_from_json(nlohmann::json::parse(map["error"], nullptr, false));
      if (error) status->error = std::move(*error);
    }
    // Wall-clock times from whichever machines touched the job.
    const std::int64_t now = unix_ms();
    const std::int64_t accepted = to_int(map["accepted_ms"]);
    const std::int64_t started = to_int(map["started_ms"]);
    const std::int64_t finished = to_int(map["finished_ms"]);
    const std::int64_t queue_end = started > 0 ? started : (finished > 0 ? finished : now);
    status->timings.queued_ms =
        static_cast<double>(std::max<std::int64_t>(0, queue_end - accepted));
    status->timings.running_ms = started > 0 ? static_cast<double>(std::max<std::int64_t>(
                                                   0, (finished > 0 ? finished : now) - started))
                                             : 0.0;
    return *status;
  }

  void ping() {
    auto replies = pinger_connection_.pipeline({
        {"PING"},
        {"XLEN", schema::kQueue},
        {"XPENDING", schema::kQueue, schema::kGroup},
        {"XRANGE", schema::kQueue, "-", "+", "COUNT", "1"},
        {"EVAL", schema::kQueueFiguresScript, "2", schema::kTenants, schema::kQueued},
    });
    pinger_reconnects_ = pinger_connection_.reconnects();
    if (!replies) {
      {
        const std::lock_guard lock(reason_mutex_);
        last_error_ = replies.error();
      }
      reachable_ = false;
      return;
    }
    const RedisValue& pong = (*replies)[0];
    if (pong.is_error()) {
      // LOADING (a restart reading its AOF), NOAUTH, ...: up, but not usable yet.
      {
        const std::lock_guard lock(reason_mutex_);
        last_error_ = pong.text;
      }
      reachable_ = false;
      return;
    }
    const RedisValue& pending = (*replies)[2];
    if (pending.is_error() && pending.text.starts_with("NOGROUP")) {
      pinger_connection_.command(
          {"XGROUP", "CREATE", schema::kQueue, schema::kGroup, "0", "MKSTREAM"});
    }
    const std::size_t length = static_cast<std::size_t>(std::max(0LL, (*replies)[1].integer));
    const std::size_t pending_count =
        pending.is_array() && !pending.elements.empty()
            ? static_cast<std::size_t>(std::max(0LL, pending.elements[0].integer))
            : 0;
    pending_ = pending_count;
    // Queued: in the owners' queues, plus entries in the stream not yet delivered.
    const RedisValue& figures = (*replies)[4];
    const bool has_figures = figures.is_array() && figures.elements.size() == 2;
    const std::int64_t queued =
        has_figures ? std::max<long long>(0, figures.elements[0].integer) : 0;
    queue_depth_ =
        static_cast<std::size_t>(queued) + (length > pending_count ? length - pending_count : 0);
    const RedisValue& first = (*replies)[3];
    std::int64_t age = 0;
    if (first.is_array() && !first.elements.empty() && first.elements[0].is_array() &&
        !first.elements[0].elements.empty()) {
      const std::string& entry_id = first.elements[0].elements[0].text;
      age = std::max<std::int64_t>(0, unix_ms() - to_int(entry_id.substr(0, entry_id.find('-'))));
    }
    if (has_figures && figures.elements[1].integer > 0) {
      age = std::max<std::int64_t>(age, unix_ms() - figures.elements[1].integer);
    }
    oldest_age_ms_ = age;
    reachable_ = true;
  }

  // Receives the ids of changed jobs (kChangedChannel) and wakes the long polls.
  void subscriber_loop() {
    RedisConnection connection(endpoint_, kCommandTimeout);
    while (!shared_.stopping) {
      auto message = connection.next_message(schema::kChangedChannel, milliseconds(200));
      if (!message) {
        std::this_thread::sleep_for(milliseconds(100));  // the backoff makes retries cheap
        continue;
      }
      if (!*message) continue;
      {
        const std::lock_guard lock(changed_mutex_);
        changed_recent_.push_back(std::move(**message));
        if (changed_recent_.size() > kRecentChanged) changed_recent_.pop_front();
        ++changed_count_;
      }
      changed_wake_.notify_all();
    }
  }

  // Removes the consumers of stopped workers (each process start adds its own), so that the
  // group's consumer list stays short; entries pending for a consumer keep it.
  void sweep_consumers() {
    const milliseconds silence =
        std::max(kLeastConsumerSilence, config_.claim_after * kConsumerSilenceClaims);
    pinger_connection_.command({"EVAL", schema::kSweepConsumersScript, "1", schema::kQueue,
                                std::to_string(silence.count()), schema::kGroup});
  }

  void pinger_loop() {
    std::unique_lock lock(stop_mutex_);
    auto last_sweep = Clock::now();
    while (!shared_.stopping) {
      stop_wake_.wait_for(lock, kPingPeriod);
      if (shared_.stopping) break;
      lock.unlock();
      const bool was_reachable = reachable_;
      ping();
      if (reachable_ && Clock::now() - last_sweep >= kConsumerSweepPeriod) {
        last_sweep = Clock::now();
        sweep_consumers();
      }
      if (was_reachable != reachable_) {
        std::fprintf(stderr, "bluedart-server: %s\n",
                     reachable_ ? "redis reachable again" : unreachable_reason().c_str());
      }
      lock.lock();
    }
  }

  ServerConfig config_;
  mutable RedisPool pool_;
  RedisConnection pinger_connection_;  // used by the constructor, then by the pinger only
  WorkerShared shared_;
  std::atomic<bool> reachable_{false};
  std::atomic<std::size_t> queue_depth_{0};
  std::atomic<std::size_t> pending_{0};
  std::atomic<std::int64_t> oldest_age_ms_{0};
  std::atomic<std::uint64_t> pinger_reconnects_{0};
  mutable std::mutex reason_mutex_;
  std::string last_error_ = "not yet asked";
  std::mutex stop_mutex_;
  std::condition_variable stop_wake_;
  RedisEndpoint endpoint_;
  std::mutex changed_mutex_;
  std::condition_variable changed_wake_;
  std::deque<std::string> changed_recent_;  // the last kRecentChanged changed ids, oldest first
  std::uint64_t changed_count_ = 0;         // notices received so far
  std::thread subscriber_;
  std::thread pinger_;
  std::vector<std::thread> workers_;
};

}  // namespace

std::expected<std::unique_ptr<JobStore>, std::string> make_redis_store(const ServerConfig& config,
                                                                       const Engine& engine,
                                                                       Metrics& metrics) {
  auto endpoint = parse_redis_url(config.redis_url);
  if (!endpoint) return std::unexpected("--redis: " + endpoint.error());
  return std::make_unique<RedisStore>(config, std::move(*endpoint), engine, metrics);
}

}  // namespace bluedart::server::detail
