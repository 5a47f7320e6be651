#include "redis/redis_worker.h"

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"
#include "job_memory.h"
#include "job_store.h"
#include "redis/output_codec.h"
#include "redis/redis_connection.h"
#include "redis/redis_schema.h"
#include "translate.h"

namespace bluedart::server::detail {
namespace {

namespace schema = redis_schema;
using std::chrono::milliseconds;

constexpr milliseconds kCommandTimeout{2000};
constexpr milliseconds kReadBlock{500};          // BLPOP of a wake token: also the drain latency
constexpr milliseconds kLongestKeepPeriod{250};  // claim refresh, progress write, cancel read
constexpr milliseconds kFinishRetry{200};

// A stream entry delivered to this worker.
struct Entry {
  std::string entry_id;
  std::string job_id;
};

// The first {job: ID} entry of an XREADGROUP / XAUTOCLAIM entry list; entries deleted while
// pending come back as nil and are skipped (the claim drops them from the pending list).
std::optional<Entry> first_entry(const RedisValue& entries) {
  for (const RedisValue& entry : entries.elements) {
    if (!entry.is_array() || entry.elements.size() < 2 || !entry.elements[1].is_array()) continue;
    const auto& fields = entry.elements[1].elements;
    for (std::size_t i = 0; i + 1 < fields.size(); i += 2) {
      if (fields[i].text == "job") return Entry{entry.elements[0].text, fields[i + 1].text};
    }
  }
  return std::nullopt;
}

// Stage and progress reported by the engine, read by the keeper.
struct Progress {
  std::mutex mutex;
  std::string stage = "check";
  std::string published_stage = "check";  // the start script announced "check"
  double fraction = 0;
  bool changed = true;
};

class Worker {
 public:
  Worker(WorkerShared& shared, int index)
      : shared_(shared),
        consumer_(shared.consumer_prefix + ":" + std::to_string(index)),
        connection_(shared.endpoint, kCommandTimeout),
        keeper_connection_(shared.endpoint, kCommandTimeout),
        keep_period_(std::min(kLongestKeepPeriod, shared.config.claim_after / 3)),
        claim_scan_period_(
            std::clamp(shared.config.claim_after / 4, milliseconds(100), milliseconds(5000))) {}

  void run() {
    auto last_scan = Clock::now() - claim_scan_period_;
    while (!shared_.stopping && !shared_.draining) {
      std::optional<Entry> entry;
      if (Clock::now() - last_scan >= claim_scan_period_) {
        last_scan = Clock::now();
        entry = claim_abandoned();
      }
      if (!entry) entry = read_new();
      if (entry) {
        ++shared_.running;
        process(*entry);
        --shared_.running;
      }
      publish_reconnects();
    }
    publish_reconnects();
    --shared_.active_loops;
  }

 private:
  void publish_reconnects() {
    const std::uint64_t total = connection_.reconnects() + keeper_connection_.reconnects();
    shared_.reconnects += total - reported_reconnects_;
    reported_reconnects_ = total;
  }

  void ensure_group() {
    connection_.command({"XGROUP", "CREATE", schema::kQueue, schema::kGroup, "0", "MKSTREAM"});
  }

  // Transport trouble: the connection's backoff makes the next call fail fast, so pause here.
  void pause_after_failure() { std::this_thread::sleep_for(milliseconds(100)); }

  // The next job, round-robin across owners (kTakeScript); when there is none, waits up to
  // kReadBlock for a submit's wake token and returns nullopt (the loop asks again).
  std::optional<Entry> read_new() {
    auto reply =
        connection_.command({"EVAL", schema::kTakeScript, "4", schema::kQueue, schema::kTenants,
                             schema::kQueued, schema::kLastServed, schema::kGroup, consumer_});
    if (!reply) {
      pause_after_failure();
      return std::nullopt;
    }
    if (reply->is_error()) {
      if (reply->text.find("NOGROUP") != std::string::npos)
        ensure_group();
      else
        pause_after_failure();
      return std::nullopt;
    }
    if (!reply->is_array() || reply->elements.empty()) {
      // Nothing queued: sleep until a submit leaves a wake token (or the block ends).
      const std::string block_s = std::to_string(kReadBlock.count() / 1000.0);
      if (!connection_.command({"BLPOP", schema::kWake, block_s})) pause_after_failure();
      return std::nullopt;
    }
    const RedisValue& stream = reply->elements.front();
    if (!stream.is_array() || stream.elements.size() < 2) return std::nullopt;
    return first_entry(stream.elements[1]);
  }

  std::optional<Entry> claim_abandoned() {
    // Each call scans a bounded stretch of the pending list from the cursor, which walks the
    // whole list over successive scans (back to 0-0 at its end).
    auto reply = connection_.command({"XAUTOCLAIM", schema::kQueue, schema::kGroup, consumer_,
                                      std::to_string(shared_.config.claim_after.count()),
                                      claim_cursor_, "COUNT", "1"});
    if (!reply || !reply->is_array() || reply->elements.size() < 2) {
      if (reply && reply->is_error() && reply->text.starts_with("NOGROUP")) ensure_group();
      claim_cursor_ = "0-0";
      return std::nullopt;
    }
    claim_cursor_ = reply->elements[0].text.empty() ? "0-0" : reply->elements[0].text;
    auto entry = first_entry(reply->elements[1]);
    if (entry) {
      ++shared_.claims;
      std::fprintf(stderr, "bluedart-server: worker %s claimed job %s from a silent worker\n",
                   consumer_.c_str(), entry->job_id.c_str());
    }
    return entry;
  }

  // How often the entry was delivered, from the XPENDING reply of that one entry; nullopt
  // when unknown.
  static std::optional<long long> deliveries(const RedisValue& reply) {
    if (!reply.is_array() || reply.elements.empty()) return std::nullopt;
    const RedisValue& row = reply.elements.front();
    if (!row.is_array() || row.elements.size() < 4) return std::nullopt;
    return row.elements[3].integer;
  }

  // Stores the end of the job and acknowledges its entry; retried while Redis is away (the
  // result is kept in memory meanwhile). False when stopping made it give up: the entry stays
  // pending and another worker runs the job again.
  bool finish(const Entry& entry, proto::JobStatus status, const std::string& output_bytes) {
    const std::string error =
        status.error ? proto::to_text(proto::to_json(*status.error)) : std::string();
    const std::string doc = proto::to_text(proto::to_json(status));
    const auto ttl = shared_.config.result_ttl;
    const std::vector<std::string> args = {"EVAL",
                                           schema::kFinishScript,
                                           "5",
                                           schema::job_key(entry.job_id),
                                           schema::output_key(entry.job_id),
                                           schema::upload_key(entry.job_id),
                                           schema::gone_key(entry.job_id),
                                           schema::kQueue,
                                           std::string(proto::to_string(status.state)),
                                           std::to_string(unix_ms()),
                                           error,
                                           doc,
                                           status.stage,
                                           proto::to_text(nlohmann::json(status.progress)),
                                           std::to_string(ttl.count()),
                                           std::to_string((ttl + schema::kTombstoneExtra).count()),
                                           schema::kGroup,
                                           entry.entry_id,
                                           output_bytes,
                                           entry.job_id};
    for (;;) {
      auto reply = connection_.command(args);
      if (reply && !reply->is_error()) return true;
      // A Redis loading its append-only file after a restart, or a failover, is a pause too.
      const bool is_transient =
          !reply || reply->text.starts_with("LOADING") || reply->text.starts_with("BUSY") ||
          reply->text.starts_with("TRYAGAIN") || reply->text.starts_with("MASTERDOWN");
      if (!is_transient) {
        std::fprintf(stderr, "bluedart-server: storing the end of job %s: %s\n",
                     entry.job_id.c_str(), reply->text.c_str());
        if (reply->text.starts_with("OOM") && !output_bytes.empty()) {
          // maxmemory reached: the result does not fit, but the (small) failure may.
          status.state = proto::JobState::kFailed;
          status.result.reset();
          status.error =
              proto::Error{std::string(proto::error_code::kLimitExceeded),
                           "the result (" + std::to_string(output_bytes.size()) +
                               " bytes) could not be stored: Redis is at its maxmemory limit"};
          return finish(entry, std::move(status), "");
        }
        return false;
      }
      if (shared_.stopping) return false;
      std::this_thread::sleep_for(kFinishRetry);
    }
  }

  void acknowledge(const Entry& entry) {
    connection_.pipeline({{"XACK", schema::kQueue, schema::kGroup, entry.entry_id},
                          {"XDEL", schema::kQueue, entry.entry_id}});
  }

  void end_without_running(const Entry& entry, proto::JobStatus status, proto::JobState state,
                           std::string_view code, const std::string& message) {
    status.state = state;
    status.error = proto::Error{std::string(code), message};
    finish(entry, std::move(status), "");
    shared_.metrics->job_finished(state, std::nullopt);
  }

  void process(const Entry& entry) {
    const std::string job_key = schema::job_key(entry.job_id);
    // Two round trips before the run: the record and the delivery count, then the start and
    // the upload.
    auto looked_up = connection_.pipeline(
        {{"HGET", job_key, "doc"},
         {"XPENDING", schema::kQueue, schema::kGroup, entry.entry_id, entry.entry_id, "1"}});
    if (!looked_up) return;  // Redis went away: the entry stays pending and comes back
    const RedisValue& doc = (*looked_up)[0];
    if (doc.is_nil()) return acknowledge(entry);  // the job record expired or was removed
    const nlohmann::json doc_json = nlohmann::json::parse(doc.text, nullptr, false);
    auto parsed = proto::job_status_from_json(doc_json);
    if (!parsed) {
      std::fprintf(stderr, "bluedart-server: job %s has an unreadable record: %s\n",
                   entry.job_id.c_str(), parsed.error().message.c_str());
      return acknowledge(entry);
    }
    proto::JobStatus status = std::move(*parsed);

    const std::optional<long long> delivered = deliveries((*looked_up)[1]);
    const int max_attempts = shared_.config.max_attempts;
    if (delivered && *delivered > max_attempts) {
      ++shared_.attempts_exhausted;
      return end_without_running(
          entry, std::move(status), proto::JobState::kFailed, proto::error_code::kAttemptsExhausted,
          "job " + entry.job_id + " was delivered " + std::to_string(*delivered) +
              " times and no worker finished it (--max-attempts " + std::to_string(max_attempts) +
              "): each worker that ran it stopped or crashed, so the mesh is not retried");
    }
    const std::string attempt = std::to_string(delivered.value_or(1));
    auto start_replies =
        connection_.pipeline({{"EVAL", schema::kStartScript, "1", job_key,
                               std::to_string(unix_ms()), consumer_, attempt, entry.job_id},
                              {"GET", schema::upload_key(entry.job_id)}});
    if (!start_replies) return;
    const RedisValue* started = &(*start_replies)[0];
    const RedisValue* upload = &(*start_replies)[1];
    if (started->is_error()) return;
    if (started->text == "cancel") {
      return end_without_running(entry, std::move(status), proto::JobState::kCancelled,
                                 proto::error_code::kCancelled,
                                 "job " + entry.job_id + " was cancelled (DELETE) while running");
    }
    if (started->text != "run") return acknowledge(entry);  // ended already, or gone

    if (upload->is_nil()) {
      return end_without_running(entry, std::move(status), proto::JobState::kFailed,
                                 proto::error_code::kInternal,
                                 "the upload of job " + entry.job_id + " is missing from Redis");
    }
    run_job(entry, std::move(status), upload->text);
  }

  void run_job(const Entry& entry, proto::JobStatus status, const std::string& upload) {
    const Clock::time_point started = Clock::now();
    // The keeper: claim refresh, progress write and cancel read, one round trip per period,
    // from before the decode (a large upload takes a while) to the end of the run.
    Progress progress;
    std::atomic<bool> cancel_requested{false};
    std::atomic<bool> keeper_done{false};
    std::mutex keeper_mutex;
    std::condition_variable keeper_wake;
    std::thread keeper([&] {
      const std::string job_key = schema::job_key(entry.job_id);
      std::unique_lock lock(keeper_mutex);
      while (!keeper_done) {
        keeper_wake.wait_for(lock, keep_period_);
        if (keeper_done) break;
        std::vector<std::vector<std::string>> commands = {
            {"XCLAIM", schema::kQueue, schema::kGroup, consumer_, "0", entry.entry_id, "JUSTID"},
            {"HGET", job_key, "cancel"}};
        {
          const std::lock_guard progress_lock(progress.mutex);
          if (progress.changed) {
            commands.push_back({"HSET", job_key, "stage", progress.stage, "progress",
                                proto::to_text(nlohmann::json(progress.fraction))});
            progress.changed = false;
          }
          if (progress.stage != progress.published_stage) {
            // A new stage wakes the long polls of this job (progress alone does not).
            commands.push_back({"PUBLISH", schema::kChangedChannel, entry.job_id});
            progress.published_stage = progress.stage;
          }
        }
        lock.unlock();
        auto replies = keeper_connection_.pipeline(commands);
        if (replies && replies->size() >= 2 && (*replies)[1].text == "1") cancel_requested = true;
        lock.lock();
      }
    });
    const auto stop_keeper = [&] {
      {
        const std::lock_guard lock(keeper_mutex);
        keeper_done = true;
      }
      keeper_wake.notify_all();
      keeper.join();
    };

    DecodeLimits limits;
    limits.max_bytes = shared_.config.max_body_bytes;
    limits.max_faces = shared_.config.resolved_max_faces();
    limits.max_image_pixels = shared_.config.max_image_pixels;
    limits.threads = static_cast<unsigned>(shared_.config.resolved_job_threads());
    core::Result<DecodedInput> input = core::make_error(core::ErrorCode::kInternal, "no decoder");
    try {
      input = shared_.engine.decode(upload, limits);
    } catch (const std::exception&) {
      input = core::make_error(core::ErrorCode::kInternal, "decoding failed with an exception");
    }
    // The API node checked the job against its budget; this worker checks it against its own.
    if (input) {
      if (auto fits = detail::check_job_memory(input->mesh, status.options,
                                               detail::job_resources(shared_.config));
          !fits) {
        input = std::unexpected(fits.error());
      }
    }
    if (!input) {
      const proto::Error error = to_proto(input.error());
      status.state = proto::JobState::kFailed;
      status.error = error;
      stop_keeper();
      finish(entry, std::move(status), "");
      shared_.metrics->job_finished(proto::JobState::kFailed, 0.0);
      return;
    }

    const auto deadline = started + shared_.config.job_timeout;
    std::atomic<bool> timed_out{false};
    std::atomic<bool> abandoned{false};
    const ProgressSink sink = [&](std::string_view stage, double fraction) {
      {
        const std::lock_guard lock(progress.mutex);
        progress.stage = std::string(stage);
        progress.fraction = std::clamp(std::max(progress.fraction, fraction), 0.0, 1.0);
        progress.changed = true;
      }
      if (shared_.stopping) {
        abandoned = true;
        return false;
      }
      if (cancel_requested) return false;
      if (Clock::now() > deadline) {
        timed_out = true;
        return false;
      }
      return true;
    };
    core::Result<JobOutput> result = run_guarded(shared_.engine, *input, status.options,
                                                 detail::job_resources(shared_.config), sink);
    stop_keeper();
    if (abandoned || (shared_.stopping && !result)) return;  // left for another worker

    const double run_seconds = std::chrono::duration<double>(Clock::now() - started).count();
    std::string output_bytes;
    {
      const std::lock_guard lock(progress.mutex);
      status.stage = progress.stage;
      status.progress = progress.fraction;
    }
    if (timed_out || Clock::now() > deadline) {
      status.state = proto::JobState::kFailed;
      status.error = proto::Error{std::string(proto::error_code::kTimeout),
                                  "job ran longer than the per-job time limit of " +
                                      std::to_string(shared_.config.job_timeout.count()) +
                                      " ms (--job-timeout, BLUEDART_JOB_TIMEOUT)"};
    } else if (cancel_requested) {
      status.state = proto::JobState::kCancelled;
      status.error = proto::Error{std::string(proto::error_code::kCancelled),
                                  "job " + entry.job_id + " was cancelled (DELETE) while running"};
    } else if (!result) {
      status.state = proto::JobState::kFailed;
      status.error = to_proto(result.error());
    } else {
      status.state = proto::JobState::kSucceeded;
      status.stage = "done";
      status.progress = 1;
      status.result = result->summary;
      status.timings.sample_ms = result->timings.sample_ms;
      status.timings.attributes_ms = result->timings.attributes_ms;
      status.timings.spectrum_ms = result->timings.spectrum_ms;
      status.timings.encode_ms = result->timings.encode_ms;
      output_bytes = encode_output(*result);
    }
    const proto::JobState state = status.state;
    if (finish(entry, std::move(status), output_bytes)) {
      shared_.metrics->job_finished(state, run_seconds);
    }
  }

  WorkerShared& shared_;
  std::string consumer_;
  RedisConnection connection_;
  RedisConnection keeper_connection_;
  milliseconds keep_period_;
  milliseconds claim_scan_period_;
  std::uint64_t reported_reconnects_ = 0;
  std::string claim_cursor_ = "0-0";  // XAUTOCLAIM start of the next scan
};

}  // namespace

void run_redis_worker(WorkerShared& shared, int index) {
  Worker worker(shared, index);
  worker.run();
}

}  // namespace bluedart::server::detail
