#pragma once
// The job queue, worker pool and result retention of the service. Private to server.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <expected>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "bluedart/proto/job.h"
#include "bluedart/server/engine.h"
#include "metrics.h"

namespace bluedart::server::detail {

using Clock = std::chrono::steady_clock;

/// Limits of the store (from ServerConfig).
struct StoreLimits {
  int workers = 1;
  std::size_t queue_capacity = 64;
  std::chrono::milliseconds job_timeout{300'000};
  std::chrono::milliseconds result_ttl{900'000};
  std::size_t result_memory_bytes = std::size_t{1} << 30;
};

/// One job. Fields under `mutex` change as the job runs; the rest are fixed at creation.
struct Job {
  std::string id;
  proto::SampleOptions options;
  Clock::time_point accepted;
  std::atomic<bool> cancel_requested{false};

  mutable std::mutex mutex;
  std::shared_ptr<const DecodedInput> input;  // dropped once the run starts or is cancelled
  proto::JobState state = proto::JobState::kQueued;
  std::string stage = "queued";
  double progress = 0;
  std::optional<Clock::time_point> started;
  std::optional<Clock::time_point> finished;
  proto::JobTimings timings;
  std::optional<proto::Error> error;
  std::shared_ptr<const JobOutput> output;
  std::size_t memory_bytes = 0;
};

/// Why a submit was refused.
enum class SubmitRefusal { kQueueFull, kDraining };

/// Result of looking a job up.
enum class LookupState { kFound, kExpired, kUnknown };
struct Lookup {
  LookupState state = LookupState::kUnknown;
  std::shared_ptr<Job> job;
};

/// What DELETE did.
enum class CancelOutcome { kCancelled, kCancelling, kAlreadyFinished, kExpired, kUnknown };

/// The queue, the workers and the finished jobs.
class JobStore {
 public:
  JobStore(StoreLimits limits, Engine engine, Metrics& metrics);
  ~JobStore();

  /// Queues a decoded job. Refused when the queue is full or the store drains.
  std::expected<std::shared_ptr<Job>, SubmitRefusal> submit(DecodedInput input,
                                                            const proto::SampleOptions& options);
  /// Finds a job; finished jobs past their time to live are expired on the way.
  Lookup find(const std::string& id);
  /// Requests cancellation; a queued job is cancelled at once, a running one at its next
  /// progress report.
  std::pair<CancelOutcome, std::shared_ptr<Job>> cancel(const std::string& id);
  /// Blocks until the job is succeeded, failed or cancelled, the store stops, or `timeout`
  /// passes (long polling of GET /v1/jobs/{id}?wait_ms=).
  void wait_finished(const std::shared_ptr<Job>& job, std::chrono::milliseconds timeout);
  /// Status document of a job (timings up to now).
  static proto::JobStatus status_of(const Job& job);

  bool is_queue_full() const;
  std::size_t queue_depth() const;
  std::size_t running() const;
  /// Jobs currently held, per state (queued, running, succeeded, failed, cancelled).
  std::array<std::size_t, 5> count_by_state() const;
  std::size_t result_memory_bytes() const;

  /// Refuse new jobs from now on.
  void begin_drain();
  bool is_draining() const;
  /// Blocks until nothing is queued or running.
  void wait_idle();
  /// Cancels what is left and joins the workers and the janitor.
  void shutdown();

 private:
  void worker_loop();
  void janitor_loop();
  void run_one(const std::shared_ptr<Job>& job);
  void finish(const std::shared_ptr<Job>& job, proto::JobState state,
              std::optional<proto::Error> error, std::shared_ptr<const JobOutput> output);
  // Both expect `mutex_` held.
  void expire_locked(std::string id);
  void enforce_budget_locked();
  void expire_due_locked(Clock::time_point now);

  StoreLimits limits_;
  Engine engine_;
  Metrics& metrics_;

  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable idle_;  // a job finished, or the queue/running counts dropped
  std::condition_variable janitor_wake_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::deque<std::string> finished_order_;  // finished ids, oldest first
  std::set<std::string> expired_;
  std::deque<std::string> expired_order_;
  std::size_t running_ = 0;
  std::size_t result_bytes_ = 0;
  bool draining_ = false;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
  std::thread janitor_;
};

/// A new random job id (32 lower-case hex digits).
std::string new_job_id();

}  // namespace bluedart::server::detail
