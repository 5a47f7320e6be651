#pragma once
// The embedded job store: one process holds the queue, the worker threads and the finished
// jobs in memory (the default, with no --redis). Private to server.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "job_store.h"
#include "metrics.h"

namespace bluedart::server::detail {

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

/// The queue, the workers and the finished jobs, in this process. Finished jobs past their
/// time to live, or beyond the result memory budget (oldest first), expire (410).
class EmbeddedStore final : public JobStore {
 public:
  EmbeddedStore(StoreLimits limits, Engine engine, Metrics& metrics);
  ~EmbeddedStore() override;

  std::expected<proto::JobStatus, SubmitError> submit(
      std::string_view upload, DecodedInput input, const proto::SampleOptions& options) override;
  Lookup find(const std::string& id, bool with_output) override;
  CancelResult cancel(const std::string& id) override;
  void wait_finished(const std::string& id, std::chrono::milliseconds timeout) override;
  bool is_queue_full() const override;
  std::optional<std::string> unready_reason() const override;
  bool is_reachable() const override { return true; }
  StoreGauges gauges() const override;
  void begin_drain() override;
  bool is_idle() const override;
  void wait_idle() override;
  /// Cancels what is left and joins the workers and the janitor.
  void shutdown() override;

  /// Status document of a job (timings up to now).
  static proto::JobStatus status_of(const Job& job);

 private:
  std::shared_ptr<Job> find_job(const std::string& id);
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

}  // namespace bluedart::server::detail
