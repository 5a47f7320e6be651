#pragma once
// The seam between the HTTP handlers and where jobs live: the embedded store (one process holds
// queue, workers and results in memory, embedded_store.h) or the Redis store (queue, uploads and
// results in Redis, shared by API and worker nodes, redis/redis_store.h). Private to server.
//
// Contract of every implementation: handlers call it from many HTTP threads at once; gauges(),
// unready_reason() and is_queue_full() never block on the network (cached values), the other
// calls may do round trips to the backing store but are bounded by its timeouts.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bluedart/proto/job.h"
#include "bluedart/server/config.h"
#include "bluedart/server/engine.h"

namespace bluedart::server::detail {

using Clock = std::chrono::steady_clock;

/// Why a submit was refused: kQueueFull 429, kTenantLimit 429 (the owner has
/// --tenant-max-active jobs queued or running; `active` says how many), kIdempotencyMismatch
/// 422 (the key was used with another body or options), kDraining 503, kUnavailable 503 (the
/// backing store cannot be reached; `message` says why).
enum class SubmitRefusal {
  kQueueFull,
  kTenantLimit,
  kIdempotencyMismatch,
  kDraining,
  kUnavailable
};
struct SubmitError {
  SubmitRefusal refusal = SubmitRefusal::kQueueFull;
  std::string message;
  std::size_t active = 0;  ///< kTenantLimit: the owner's queued + running jobs
};

/// What POST /v1/jobs hands the store.
struct SubmitRequest {
  std::string_view upload;  ///< the request body as received
  DecodedInput input;       ///< its decoded mesh
  proto::SampleOptions options;
  std::string owner;                  ///< tenant name ("" without --auth-token-file)
  std::string idempotency_key;        ///< Idempotency-Key header, "" without
  std::string fingerprint;            ///< of body and options, compared on a repeated key
  std::size_t tenant_max_active = 0;  ///< --tenant-max-active; 0: no per-tenant limit
};

/// An accepted submit: the new job, or (is_replay) the job a repeated Idempotency-Key made.
struct Submitted {
  proto::JobStatus status;
  bool is_replay = false;
};

/// GET /v1/jobs: the owner's jobs, newest first, from below `before` (exclusive).
struct ListQuery {
  std::string owner;
  std::optional<proto::JobState> state;  ///< only jobs in this state
  std::size_t limit = 20;                ///< [1, 100]
  std::optional<std::uint64_t> before;   ///< the cursor: a submission sequence number
};
struct ListPage {
  bool is_unavailable = false;  ///< the backing store could not be asked (503)
  std::vector<proto::JobStatus> jobs;
  std::optional<std::uint64_t> next;  ///< cursor of the next page; nullopt at the end
};

/// Result of looking a job up. kUnavailable: the backing store could not be asked (503).
enum class LookupState { kFound, kExpired, kUnknown, kUnavailable };
struct Lookup {
  LookupState state = LookupState::kUnknown;
  proto::JobStatus status;                  ///< when found: the status at the time of the call
  std::shared_ptr<const JobOutput> output;  ///< when found, succeeded and asked for
};

/// What DELETE did.
enum class CancelOutcome {
  kCancelled,
  kCancelling,
  kAlreadyFinished,
  kExpired,
  kUnknown,
  kUnavailable
};
struct CancelResult {
  CancelOutcome outcome = CancelOutcome::kUnknown;
  proto::JobStatus status;  ///< for kCancelled, kCancelling, kAlreadyFinished
};

/// Figures of the store for /metrics, read without blocking.
struct StoreGauges {
  std::array<std::size_t, 5> jobs_by_state{};  ///< queued, running, succeeded, failed, cancelled
  std::size_t queue_depth = 0;                 ///< jobs waiting for a worker
  std::size_t running = 0;                     ///< jobs running in this process
  std::size_t result_memory_bytes = 0;         ///< bytes of kept results held in this process
  bool is_shared = false;                      ///< Redis mode: the fields below are meaningful
  bool is_reachable = true;                    ///< last ping of the backing store succeeded
  std::size_t pending = 0;                     ///< delivered to a worker, not yet acknowledged
  double oldest_pending_age_s = 0;             ///< age of the oldest unacknowledged job
  std::uint64_t claims = 0;                    ///< abandoned jobs this node's workers claimed
  std::uint64_t attempts_exhausted = 0;        ///< jobs this node failed at --max-attempts
  std::uint64_t reconnects = 0;                ///< connections to the backing store re-made
};

/// Where jobs live. See the file comment for the threading contract.
class JobStore {
 public:
  virtual ~JobStore() = default;

  /// Queues a job for `request.owner` (the embedded store keeps the decoded mesh, the Redis
  /// store the bytes, decoded again by the worker). With an idempotency key already used by
  /// the same owner for a job still kept: that job (is_replay) when the fingerprint matches,
  /// else kIdempotencyMismatch; checked and stored in one step with the job.
  virtual std::expected<Submitted, SubmitError> submit(SubmitRequest request) = 0;
  /// Finds a job of `owner`; a job of another owner is kUnknown, as an id that never existed.
  /// With `with_output`, a succeeded job's output is loaded too.
  virtual Lookup find(const std::string& id, const std::string& owner, bool with_output) = 0;
  /// Requests cancellation of a job of `owner` (another owner's: kUnknown): a queued job is
  /// cancelled at once, a running one within a second.
  virtual CancelResult cancel(const std::string& id, const std::string& owner) = 0;
  /// Blocks until the job's state or stage differs from `seen`'s, the job is terminal, the
  /// store stops, or `timeout` passes (long polling).
  virtual void wait_change(const proto::JobStatus& seen, std::chrono::milliseconds timeout) = 0;
  /// One page of the owner's jobs.
  virtual ListPage list(const ListQuery& query) = 0;

  /// True when a POST would be answered 429 (may lag the truth by the ping period).
  virtual bool is_queue_full() const = 0;
  /// Why the node is not ready ("redis unreachable: ..."), nullopt when ready. Never blocks.
  virtual std::optional<std::string> unready_reason() const = 0;
  /// False while the backing store cannot be reached (POST then answers 503). Never blocks.
  virtual bool is_reachable() const = 0;
  virtual StoreGauges gauges() const = 0;

  /// Refuse new jobs (and, in a worker, take no new ones) from now on.
  virtual void begin_drain() = 0;
  /// True when nothing this process is responsible for is queued or running.
  virtual bool is_idle() const = 0;
  /// Blocks until is_idle().
  virtual void wait_idle() = 0;
  /// Stops the workers (running jobs are cancelled in the embedded store; in the Redis store
  /// they stay unacknowledged and are claimed by another worker) and joins every thread.
  virtual void shutdown() = 0;
};

class Metrics;

/// The store the configuration asks for: embedded without --redis, else the Redis store with
/// workers when the role runs them. Errors: the Redis store cannot start (named by flag).
std::expected<std::unique_ptr<JobStore>, std::string> make_store(const ServerConfig& config,
                                                                 const Engine& engine,
                                                                 Metrics& metrics);

/// A new random job id: 128 bits from the OS generator (getrandom), as 32 lower-case hex
/// digits. Aborts if the OS cannot give randomness (never on Linux >= 3.17 once booted).
std::string new_job_id();

/// Unix time in milliseconds (job records shared between machines carry wall-clock times).
std::int64_t unix_ms();

}  // namespace bluedart::server::detail
