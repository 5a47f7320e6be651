#include "metrics.h"

#include <cstdio>

namespace bluedart::server::detail {
namespace {

constexpr std::array<proto::JobState, 5> kStates = {
    proto::JobState::kQueued, proto::JobState::kRunning, proto::JobState::kSucceeded,
    proto::JobState::kFailed, proto::JobState::kCancelled};

std::string number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

void header(std::string& out, const char* name, const char* type, const char* help) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

// The Redis store's figures (--redis): the queue is the cluster's, claims and exhausted
// attempts are this node's.
void render_shared(std::string& out, const StoreGauges& store) {
  header(out, "bluedart_redis_up", "gauge", "1 when the last ping of Redis succeeded.");
  out += std::string("bluedart_redis_up ") + (store.is_reachable ? "1" : "0") + "\n";
  header(out, "bluedart_queue_pending", "gauge",
         "Jobs delivered to a worker and not yet acknowledged (the whole cluster).");
  out += "bluedart_queue_pending " + std::to_string(store.pending) + "\n";
  header(out, "bluedart_queue_oldest_pending_age_seconds", "gauge",
         "Age of the oldest job not yet acknowledged (queued or running; the whole cluster).");
  out += "bluedart_queue_oldest_pending_age_seconds " + number(store.oldest_pending_age_s) + "\n";
  header(out, "bluedart_claims_total", "counter",
         "Abandoned jobs this node's workers claimed from a silent worker.");
  out += "bluedart_claims_total " + std::to_string(store.claims) + "\n";
  header(out, "bluedart_attempts_exhausted_total", "counter",
         "Jobs this node failed because they were delivered more than --max-attempts times.");
  out += "bluedart_attempts_exhausted_total " + std::to_string(store.attempts_exhausted) + "\n";
  header(out, "bluedart_redis_reconnects_total", "counter",
         "Connections to Redis this node made again after a failure.");
  out += "bluedart_redis_reconnects_total " + std::to_string(store.reconnects) + "\n";
}

}  // namespace

void Metrics::job_accepted() {
  const std::lock_guard lock(mutex_);
  ++accepted_;
}

void Metrics::job_rejected(int status) {
  const std::lock_guard lock(mutex_);
  ++rejected_[status];
}

void Metrics::job_finished(proto::JobState state, std::optional<double> run_seconds) {
  const std::lock_guard lock(mutex_);
  ++finished_[static_cast<std::size_t>(state)];
  if (!run_seconds) return;
  for (std::size_t i = 0; i < kDurationBuckets.size(); ++i) {
    if (*run_seconds <= kDurationBuckets[i]) ++buckets_[i];
  }
  ++duration_count_;
  duration_sum_ += *run_seconds;
}

void Metrics::request(int status, std::size_t bytes_in, std::size_t bytes_out) {
  const std::lock_guard lock(mutex_);
  ++requests_[status];
  bytes_in_ += bytes_in;
  bytes_out_ += bytes_out;
}

void Metrics::tenant_accepted(const std::string& tenant) {
  const std::lock_guard lock(mutex_);
  ++tenant_accepted_[tenant];
}

void Metrics::tenant_rejected(const std::string& tenant, int status) {
  const std::lock_guard lock(mutex_);
  ++tenant_rejected_[{tenant, status}];
}

void Metrics::waiter_started() {
  const std::lock_guard lock(mutex_);
  ++waiters_;
}

void Metrics::waiter_ended() {
  const std::lock_guard lock(mutex_);
  if (waiters_ > 0) --waiters_;
}

void Metrics::waiter_refused() {
  const std::lock_guard lock(mutex_);
  ++waiters_refused_;
}

std::string Metrics::render(const Gauges& gauges) const {
  const std::lock_guard lock(mutex_);
  std::string out;
  header(out, "bluedart_jobs", "gauge", "Jobs currently held by the service, by state.");
  for (std::size_t i = 0; i < kStates.size(); ++i) {
    out += "bluedart_jobs{state=\"" + std::string(proto::to_string(kStates[i])) + "\"} " +
           std::to_string(gauges.store.jobs_by_state[i]) + "\n";
  }
  header(out, "bluedart_jobs_accepted_total", "counter", "Jobs accepted (202).");
  out += "bluedart_jobs_accepted_total " + std::to_string(accepted_) + "\n";
  header(out, "bluedart_jobs_rejected_total", "counter", "Job submissions refused, by status.");
  for (const auto& [status, count] : rejected_) {
    out += "bluedart_jobs_rejected_total{status=\"" + std::to_string(status) + "\"} " +
           std::to_string(count) + "\n";
  }
  header(out, "bluedart_jobs_finished_total", "counter", "Jobs finished, by final state.");
  for (std::size_t i = 2; i < kStates.size(); ++i) {
    out += "bluedart_jobs_finished_total{state=\"" + std::string(proto::to_string(kStates[i])) +
           "\"} " + std::to_string(finished_[i]) + "\n";
  }
  header(out, "bluedart_queue_depth", "gauge", "Jobs waiting for a worker.");
  out += "bluedart_queue_depth " + std::to_string(gauges.store.queue_depth) + "\n";
  header(out, "bluedart_queue_capacity", "gauge", "Jobs that may wait before POST answers 429.");
  out += "bluedart_queue_capacity " + std::to_string(gauges.queue_capacity) + "\n";
  header(out, "bluedart_running_jobs", "gauge", "Jobs running on a worker.");
  out += "bluedart_running_jobs " + std::to_string(gauges.store.running) + "\n";
  header(out, "bluedart_workers", "gauge", "Sampling worker threads.");
  out += "bluedart_workers " + std::to_string(gauges.workers) + "\n";
  header(out, "bluedart_result_memory_bytes", "gauge", "Bytes held by kept results.");
  out += "bluedart_result_memory_bytes " + std::to_string(gauges.store.result_memory_bytes) + "\n";
  header(out, "bluedart_draining", "gauge", "1 while the service drains after SIGTERM.");
  out += std::string("bluedart_draining ") + (gauges.draining ? "1" : "0") + "\n";
  if (gauges.store.is_shared) render_shared(out, gauges.store);
  header(out, "bluedart_job_duration_seconds", "histogram",
         "Running time of finished jobs (worker time, not queueing).");
  for (std::size_t i = 0; i < kDurationBuckets.size(); ++i) {
    out += "bluedart_job_duration_seconds_bucket{le=\"" + number(kDurationBuckets[i]) + "\"} " +
           std::to_string(buckets_[i]) + "\n";
  }
  out +=
      "bluedart_job_duration_seconds_bucket{le=\"+Inf\"} " + std::to_string(duration_count_) + "\n";
  out += "bluedart_job_duration_seconds_sum " + number(duration_sum_) + "\n";
  out += "bluedart_job_duration_seconds_count " + std::to_string(duration_count_) + "\n";
  header(out, "bluedart_http_requests_total", "counter", "HTTP requests answered, by status.");
  for (const auto& [status, count] : requests_) {
    out += "bluedart_http_requests_total{status=\"" + std::to_string(status) + "\"} " +
           std::to_string(count) + "\n";
  }
  // Tenant names are [A-Za-z0-9._-] (auth.h): nothing to escape in the label.
  header(out, "bluedart_tenant_jobs_accepted_total", "counter",
         "Jobs accepted, by tenant (token name; --auth-token-file).");
  for (const auto& [tenant, count] : tenant_accepted_) {
    out += "bluedart_tenant_jobs_accepted_total{tenant=\"" + tenant + "\"} " +
           std::to_string(count) + "\n";
  }
  header(
      out, "bluedart_tenant_jobs_rejected_total", "counter",
      "Decoded job submissions the job store refused, by tenant and status (--auth-token-file).");
  for (const auto& [key, count] : tenant_rejected_) {
    out += "bluedart_tenant_jobs_rejected_total{tenant=\"" + key.first + "\",status=\"" +
           std::to_string(key.second) + "\"} " + std::to_string(count) + "\n";
  }
  header(out, "bluedart_long_polls_waiting", "gauge",
         "Status requests holding an HTTP thread while they wait for a change (?wait=).");
  out += "bluedart_long_polls_waiting " + std::to_string(waiters_) + "\n";
  header(
      out, "bluedart_long_polls_refused_total", "counter",
      "Long polls answered at once because the waiters' bound (half the HTTP threads) was reached.");
  out += "bluedart_long_polls_refused_total " + std::to_string(waiters_refused_) + "\n";
  header(out, "bluedart_http_request_bytes_total", "counter", "Request body bytes received.");
  out += "bluedart_http_request_bytes_total " + std::to_string(bytes_in_) + "\n";
  header(out, "bluedart_http_response_bytes_total", "counter", "Response body bytes sent.");
  out += "bluedart_http_response_bytes_total " + std::to_string(bytes_out_) + "\n";
  // The connection guard's.
  const GuardCounters& connections = gauges.connections;
  header(out, "bluedart_http_connections_open", "gauge", "HTTP connections open.");
  out += "bluedart_http_connections_open " + std::to_string(connections.open) + "\n";
  header(out, "bluedart_http_connections_serving", "gauge",
         "HTTP connections with a request on an HTTP thread.");
  out += "bluedart_http_connections_serving " + std::to_string(connections.serving) + "\n";
  header(out, "bluedart_http_connections_accepted_total", "counter", "HTTP connections accepted.");
  out += "bluedart_http_connections_accepted_total " + std::to_string(connections.accepted) + "\n";
  header(out, "bluedart_http_connections_refused_total", "counter",
         "Connections refused with 503, by the limit that refused them.");
  out += "bluedart_http_connections_refused_total{limit=\"max_connections\"} " +
         std::to_string(connections.refused_total) + "\n";
  out += "bluedart_http_connections_refused_total{limit=\"per_client\"} " +
         std::to_string(connections.refused_per_client) + "\n";
  header(out, "bluedart_http_deadline_closes_total", "counter",
         "Connections answered 408 and closed, by the phase that missed its deadline.");
  out += "bluedart_http_deadline_closes_total{phase=\"header\"} " +
         std::to_string(connections.header_timeouts) + "\n";
  out += "bluedart_http_deadline_closes_total{phase=\"body\"} " +
         std::to_string(connections.body_timeouts) + "\n";
  return out;
}

}  // namespace bluedart::server::detail
