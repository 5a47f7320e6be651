#include "embedded_store.h"

#include "translate.h"

#include <algorithm>

namespace bluedart::server::detail {
namespace {

constexpr std::size_t kMaxTombstones = 100'000;  // expired ids remembered for 410
constexpr auto kJanitorPeriod = std::chrono::milliseconds(200);

double elapsed_ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

std::string describe_ms(std::chrono::milliseconds value) {
  return std::to_string(value.count()) + " ms";
}

}  // namespace

EmbeddedStore::EmbeddedStore(StoreLimits limits, Engine engine, Metrics& metrics)
    : limits_(limits), engine_(std::move(engine)), metrics_(metrics) {
  for (int i = 0; i < limits_.workers; ++i) workers_.emplace_back([this] { worker_loop(); });
  janitor_ = std::thread([this] { janitor_loop(); });
}

EmbeddedStore::~EmbeddedStore() { shutdown(); }

std::expected<Submitted, SubmitError> EmbeddedStore::submit(SubmitRequest request) {
  auto job = std::make_shared<Job>();
  job->owner = request.owner;
  job->idempotency_key = request.idempotency_key;
  job->fingerprint = request.fingerprint;
  job->options = request.options;
  job->accepted = Clock::now();
  job->timings.decode_ms = request.input.decode_ms;
  job->input = std::make_shared<const DecodedInput>(std::move(request.input));
  {
    const std::lock_guard lock(mutex_);
    expire_due_locked(Clock::now());
    if (draining_ || stopping_) {
      return std::unexpected(SubmitError{SubmitRefusal::kDraining, "", 0});
    }
    const auto key = std::make_pair(job->owner, job->idempotency_key);
    if (!job->idempotency_key.empty()) {
      if (const auto it = idempotency_.find(key); it != idempotency_.end()) {
        if (it->second->fingerprint != job->fingerprint) {
          return std::unexpected(
              SubmitError{SubmitRefusal::kIdempotencyMismatch, it->second->id, 0});
        }
        return Submitted{status_of(*it->second), true};
      }
    }
    const std::size_t active = active_[job->owner];
    if (request.tenant_max_active > 0 && active >= request.tenant_max_active) {
      return std::unexpected(SubmitError{SubmitRefusal::kTenantLimit, "", active});
    }
    if (queue_.size() >= limits_.queue_capacity) {
      return std::unexpected(SubmitError{SubmitRefusal::kQueueFull, "", 0});
    }
    do {
      job->id = new_job_id();
    } while (jobs_.contains(job->id) || expired_.contains(job->id));
    job->sequence = next_sequence_++;
    jobs_.emplace(job->id, job);
    by_owner_[job->owner].emplace(job->sequence, job);
    if (!job->idempotency_key.empty()) idempotency_.emplace(key, job);
    ++active_[job->owner];
    queue_.push(job->owner, job);
  }
  work_ready_.notify_one();
  return Submitted{status_of(*job), false};
}

std::shared_ptr<Job> EmbeddedStore::owned_locked(const std::string& id, const std::string& owner,
                                                 bool& expired) const {
  expired = false;
  if (const auto it = jobs_.find(id); it != jobs_.end() && it->second->owner == owner) {
    return it->second;
  }
  const auto gone = expired_.find(id);
  expired = gone != expired_.end() && gone->second == owner;
  return nullptr;
}

Lookup EmbeddedStore::find(const std::string& id, const std::string& owner, bool with_output) {
  std::shared_ptr<Job> job;
  {
    const std::lock_guard lock(mutex_);
    expire_due_locked(Clock::now());
    bool expired = false;
    job = owned_locked(id, owner, expired);
    if (!job) return {expired ? LookupState::kExpired : LookupState::kUnknown, {}, nullptr};
  }
  Lookup lookup{LookupState::kFound, status_of(*job), nullptr};
  if (with_output && lookup.status.state == proto::JobState::kSucceeded) {
    const std::lock_guard lock(job->mutex);
    lookup.output = job->output;
  }
  return lookup;
}

CancelResult EmbeddedStore::cancel(const std::string& id, const std::string& owner) {
  std::shared_ptr<Job> job;
  {
    const std::lock_guard lock(mutex_);
    expire_due_locked(Clock::now());
    bool expired = false;
    job = owned_locked(id, owner, expired);
    if (!job) return {expired ? CancelOutcome::kExpired : CancelOutcome::kUnknown, {}};
    if (!queue_.erase(job->owner, job)) {
      bool finished = false;
      {
        const std::lock_guard job_lock(job->mutex);
        finished = proto::is_terminal(job->state);
        if (!finished) job->cancel_requested = true;
      }
      return {finished ? CancelOutcome::kAlreadyFinished : CancelOutcome::kCancelling,
              status_of(*job)};
    }
    job->cancel_requested = true;
  }
  // A queued job never ran: it is cancelled now, outside the store lock like every finish.
  finish(job, proto::JobState::kCancelled,
         proto::Error{std::string(proto::error_code::kCancelled),
                      "job " + id + " was cancelled (DELETE) before it ran"},
         nullptr);
  return {CancelOutcome::kCancelled, status_of(*job)};
}

void EmbeddedStore::notify_change() {
  {
    const std::lock_guard lock(mutex_);
    ++change_count_;
  }
  changed_.notify_all();
}

void EmbeddedStore::wait_change(const proto::JobStatus& seen, std::chrono::milliseconds timeout) {
  std::shared_ptr<Job> job;
  std::unique_lock lock(mutex_);
  if (const auto it = jobs_.find(seen.id); it != jobs_.end()) job = it->second;
  if (!job) return;
  // Every change bumps change_count_ under mutex_, so none slips in between a check and the wait.
  changed_.wait_for(lock, timeout, [&] {
    if (stopping_) return true;
    const std::lock_guard job_lock(job->mutex);
    return job->state != seen.state || job->stage != seen.stage || proto::is_terminal(job->state);
  });
}

ListPage EmbeddedStore::list(const ListQuery& query) {
  std::vector<std::shared_ptr<Job>> picked;
  ListPage page;
  {
    const std::lock_guard lock(mutex_);
    expire_due_locked(Clock::now());
    const auto owned = by_owner_.find(query.owner);
    if (owned == by_owner_.end()) return page;
    const auto& jobs = owned->second;
    auto it = query.before ? jobs.lower_bound(*query.before) : jobs.end();
    while (it != jobs.begin()) {
      --it;
      if (picked.size() == query.limit) {
        page.next = picked.back()->sequence;
        break;
      }
      if (query.state) {
        const std::lock_guard job_lock(it->second->mutex);
        if (it->second->state != *query.state) continue;
      }
      picked.push_back(it->second);
    }
  }
  for (const auto& job : picked) page.jobs.push_back(status_of(*job));
  return page;
}

proto::JobStatus EmbeddedStore::status_of(const Job& job) {
  const auto now = Clock::now();
  const std::lock_guard lock(job.mutex);
  proto::JobStatus status;
  status.id = job.id;
  status.state = job.state;
  status.stage = job.stage;
  status.progress = job.progress;
  status.options = job.options;
  status.timings = job.timings;
  const auto queue_end = job.started ? *job.started : (job.finished ? *job.finished : now);
  status.timings.queued_ms = elapsed_ms(job.accepted, queue_end);
  if (job.started) {
    status.timings.running_ms = elapsed_ms(*job.started, job.finished ? *job.finished : now);
  }
  if (job.output) status.result = job.output->summary;
  status.error = job.error;
  return status;
}

bool EmbeddedStore::is_queue_full() const {
  const std::lock_guard lock(mutex_);
  return queue_.size() >= limits_.queue_capacity;
}

std::optional<std::string> EmbeddedStore::unready_reason() const {
  if (is_queue_full()) return "saturated: the job queue is full";
  return std::nullopt;
}

StoreGauges EmbeddedStore::gauges() const {
  StoreGauges gauges;
  const std::lock_guard lock(mutex_);
  for (const auto& [id, job] : jobs_) {
    const std::lock_guard job_lock(job->mutex);
    ++gauges.jobs_by_state[static_cast<std::size_t>(job->state)];
  }
  gauges.queue_depth = queue_.size();
  gauges.running = running_;
  gauges.result_memory_bytes = result_bytes_;
  return gauges;
}

void EmbeddedStore::begin_drain() {
  const std::lock_guard lock(mutex_);
  draining_ = true;
}

bool EmbeddedStore::is_idle() const {
  const std::lock_guard lock(mutex_);
  return queue_.empty() && running_ == 0;
}

void EmbeddedStore::wait_idle() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return queue_.empty() && running_ == 0; });
}

void EmbeddedStore::shutdown() {
  std::deque<std::shared_ptr<Job>> left;
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
    left = queue_.take_all();
    for (const auto& [id, job] : jobs_) job->cancel_requested = true;
  }
  for (const auto& job : left) {
    finish(job, proto::JobState::kCancelled,
           proto::Error{std::string(proto::error_code::kCancelled),
                        "the server stopped before job " + job->id + " ran"},
           nullptr);
  }
  work_ready_.notify_all();
  janitor_wake_.notify_all();
  idle_.notify_all();
  changed_.notify_all();
  for (auto& worker : workers_) worker.join();
  workers_.clear();
  if (janitor_.joinable()) janitor_.join();
}

void EmbeddedStore::worker_loop() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      work_ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping
      job = queue_.pop();
      ++running_;
    }
    run_one(job);
    {
      const std::lock_guard lock(mutex_);
      --running_;
    }
    idle_.notify_all();
  }
}

void EmbeddedStore::run_one(const std::shared_ptr<Job>& job) {
  std::shared_ptr<const DecodedInput> input;
  Clock::time_point started;
  {
    const std::lock_guard lock(job->mutex);
    started = Clock::now();
    job->started = started;
    job->state = proto::JobState::kRunning;
    job->stage = "check";
    input = std::move(job->input);
  }
  notify_change();
  const auto deadline = started + limits_.job_timeout;
  std::atomic<bool> timed_out{false};
  const ProgressSink sink = [&](std::string_view stage, double fraction) {
    bool is_new_stage = false;
    {
      const std::lock_guard lock(job->mutex);
      is_new_stage = job->stage != stage;
      job->stage = std::string(stage);
      job->progress = std::clamp(std::max(job->progress, fraction), 0.0, 1.0);
    }
    if (is_new_stage) notify_change();
    if (job->cancel_requested) return false;
    if (Clock::now() > deadline) {
      timed_out = true;
      return false;
    }
    return true;
  };

  core::Result<JobOutput> result = run_guarded(engine_, *input, job->options, limits_.job, sink);
  input.reset();

  const std::string timeout_message = "job ran longer than the per-job time limit of " +
                                      describe_ms(limits_.job_timeout) +
                                      " (--job-timeout, BLUEDART_JOB_TIMEOUT)";
  if (timed_out || Clock::now() > deadline) {
    finish(job, proto::JobState::kFailed,
           proto::Error{std::string(proto::error_code::kTimeout), timeout_message}, nullptr);
  } else if (job->cancel_requested) {
    finish(job, proto::JobState::kCancelled,
           proto::Error{std::string(proto::error_code::kCancelled),
                        "job " + job->id + " was cancelled (DELETE) while running"},
           nullptr);
  } else if (!result) {
    finish(job, proto::JobState::kFailed, to_proto(result.error()), nullptr);
  } else if (result->memory_bytes() > limits_.result_memory_bytes) {
    finish(job, proto::JobState::kFailed,
           proto::Error{std::string(proto::error_code::kLimitExceeded),
                        "result of " + std::to_string(result->memory_bytes()) +
                            " bytes exceeds the result memory budget of " +
                            std::to_string(limits_.result_memory_bytes) +
                            " bytes (--result-memory, BLUEDART_RESULT_MEMORY)"},
           nullptr);
  } else {
    finish(job, proto::JobState::kSucceeded, std::nullopt,
           std::make_shared<const JobOutput>(std::move(*result)));
  }
}

void EmbeddedStore::finish(const std::shared_ptr<Job>& job, proto::JobState state,
                           std::optional<proto::Error> error,
                           std::shared_ptr<const JobOutput> output) {
  std::optional<double> run_seconds;
  std::size_t memory = 0;
  {
    const std::lock_guard lock(job->mutex);
    const auto now = Clock::now();
    job->finished = now;
    job->state = state;
    job->error = std::move(error);
    job->input.reset();
    if (output) {
      job->timings.sample_ms = output->timings.sample_ms;
      job->timings.attributes_ms = output->timings.attributes_ms;
      job->timings.spectrum_ms = output->timings.spectrum_ms;
      job->timings.encode_ms = output->timings.encode_ms;
      memory = output->memory_bytes();
      job->progress = 1;
      job->stage = "done";
    }
    job->output = std::move(output);
    job->memory_bytes = memory;
    if (job->started) run_seconds = elapsed_ms(*job->started, now) / 1000.0;
  }
  metrics_.job_finished(state, run_seconds);
  {
    const std::lock_guard lock(mutex_);
    if (auto active = active_.find(job->owner); active != active_.end() && active->second > 0) {
      if (--active->second == 0) active_.erase(active);
    }
    ++change_count_;
    if (jobs_.contains(job->id)) {
      finished_order_.push_back(job->id);
      result_bytes_ += memory;
      enforce_budget_locked();
    }
  }
  idle_.notify_all();
  changed_.notify_all();
}

void EmbeddedStore::expire_locked(std::string id) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  {
    const std::lock_guard job_lock(it->second->mutex);
    result_bytes_ -= std::min(result_bytes_, it->second->memory_bytes);
  }
  const std::shared_ptr<Job> job = it->second;
  if (const auto owned = by_owner_.find(job->owner); owned != by_owner_.end()) {
    owned->second.erase(job->sequence);
    if (owned->second.empty()) by_owner_.erase(owned);
  }
  if (!job->idempotency_key.empty()) {
    const auto key = std::make_pair(job->owner, job->idempotency_key);
    if (const auto made = idempotency_.find(key);
        made != idempotency_.end() && made->second == job) {
      idempotency_.erase(made);
    }
  }
  jobs_.erase(it);
  expired_[id] = job->owner;
  expired_order_.push_back(id);
  while (expired_order_.size() > kMaxTombstones) {
    expired_.erase(expired_order_.front());
    expired_order_.pop_front();
  }
}

void EmbeddedStore::enforce_budget_locked() {
  while (result_bytes_ > limits_.result_memory_bytes && !finished_order_.empty()) {
    expire_locked(finished_order_.front());
    finished_order_.pop_front();
  }
}

void EmbeddedStore::expire_due_locked(Clock::time_point now) {
  while (!finished_order_.empty()) {
    const auto it = jobs_.find(finished_order_.front());
    if (it != jobs_.end()) {
      std::optional<Clock::time_point> finished;
      {
        const std::lock_guard job_lock(it->second->mutex);
        finished = it->second->finished;
      }
      if (finished && now - *finished < limits_.result_ttl) return;
      expire_locked(it->first);
    }
    finished_order_.pop_front();
  }
}

void EmbeddedStore::janitor_loop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    janitor_wake_.wait_for(lock, kJanitorPeriod);
    expire_due_locked(Clock::now());
  }
}

}  // namespace bluedart::server::detail
