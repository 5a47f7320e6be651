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

#include "fair_queue.h"
#include "job_store.h"
#include "metrics.h"

namespace bluedart::server::detail {

/// Limits of the store (from ServerConfig).
struct StoreLimits {
  int workers = 1;
  JobResources job;  // threads and memory budget of each job (job_resources)
  std::size_t queue_capacity = 64;
  std::chrono::milliseconds job_timeout{300'000};
  std::chrono::milliseconds result_ttl{900'000};
  std::size_t result_memory_bytes = std::size_t{1} << 30;
};

/// One job. Fields under `mutex` change as the job runs; the rest are fixed at creation.
struct Job {
  std::string id;
  std::string owner;            // tenant that submitted it ("" without auth)
  std::uint64_t sequence = 0;   // submission order in this store (the listing cursor)
  std::string idempotency_key;  // "" without
  std::string fingerprint;      // of body and options, with an idempotency key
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

/// The queue, the workers and the finished jobs, in this process. Workers take jobs
/// round-robin across owners (FairQueue). Finished jobs past their time to live, or beyond
/// the result memory budget (oldest first), expire (410).
class EmbeddedStore final : public JobStore {
 public:
  EmbeddedStore(StoreLimits limits, Engine engine, Metrics& metrics);
  ~EmbeddedStore() override;

  std::expected<Submitted, SubmitError> submit(SubmitRequest request) override;
  Lookup find(const std::string& id, const std::string& owner, bool with_output) override;
  CancelResult cancel(const std::string& id, const std::string& owner) override;
  void wait_change(const proto::JobStatus& seen, std::chrono::milliseconds timeout) override;
  ListPage list(const ListQuery& query) override;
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
  // The job when it exists and belongs to `owner`; else whether it expired for this owner.
  // Expects `mutex_` held.
  std::shared_ptr<Job> owned_locked(const std::string& id, const std::string& owner,
                                    bool& expired) const;
  // A job's state or stage changed: wakes the long polls.
  void notify_change();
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
  std::condition_variable changed_;  // some job's state or stage changed (change_count_)
  std::uint64_t change_count_ = 0;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  FairQueue<std::shared_ptr<Job>> queue_;
  std::map<std::string, std::size_t> active_;  // owner -> jobs queued or running
  // owner -> sequence -> job: the listing, newest last.
  std::map<std::string, std::map<std::uint64_t, std::shared_ptr<Job>>> by_owner_;
  // (owner, Idempotency-Key) -> the job it made, while the job is kept.
  std::map<std::pair<std::string, std::string>, std::shared_ptr<Job>> idempotency_;
  std::uint64_t next_sequence_ = 1;
  std::deque<std::string> finished_order_;      // finished ids, oldest first
  std::map<std::string, std::string> expired_;  // expired id -> owner (410 for it alone)
  std::deque<std::string> expired_order_;
  std::size_t running_ = 0;
  std::size_t result_bytes_ = 0;
  bool draining_ = false;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
  std::thread janitor_;
};

}  // namespace bluedart::server::detail
