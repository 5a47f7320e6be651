#pragma once
// Counters and the job duration histogram of GET /metrics (Prometheus text format 0.0.4).
// Private to server.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "bluedart/proto/job.h"
#include "connection_guard.h"
#include "job_store.h"

namespace bluedart::server::detail {

/// Values read from the job store at scrape time.
struct Gauges {
  StoreGauges store;
  std::size_t queue_capacity = 0;
  int workers = 0;
  bool draining = false;
  GuardCounters connections;  // the connection guard's
};

/// Thread-safe counters; render() writes the exposition text.
class Metrics {
 public:
  /// Upper bounds of the job duration histogram, seconds.
  static constexpr std::array<double, 14> kDurationBuckets = {
      0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300};

  void job_accepted();
  void job_rejected(int status);
  /// `run_seconds` is nullopt for a job cancelled before it ran (not in the histogram).
  void job_finished(proto::JobState state, std::optional<double> run_seconds);
  void request(int status, std::size_t bytes_in, std::size_t bytes_out);
  /// Per tenant (token name, never the token; --auth-token-file only): a job accepted, or a
  /// decoded submission the job store refused with `status`.
  void tenant_accepted(const std::string& tenant);
  void tenant_rejected(const std::string& tenant, int status);
  /// Long polls (GET /v1/jobs/{id}?wait=): one began waiting / one ended; one was answered at
  /// once because the waiters' bound was reached.
  void waiter_started();
  void waiter_ended();
  void waiter_refused();
  std::string render(const Gauges& gauges) const;

 private:
  mutable std::mutex mutex_;
  std::uint64_t accepted_ = 0;
  std::map<int, std::uint64_t> rejected_;    // by HTTP status
  std::array<std::uint64_t, 5> finished_{};  // by terminal state index
  std::array<std::uint64_t, kDurationBuckets.size()> buckets_{};
  std::uint64_t duration_count_ = 0;
  double duration_sum_ = 0;
  std::map<int, std::uint64_t> requests_;  // by HTTP status
  std::uint64_t bytes_in_ = 0;
  std::uint64_t bytes_out_ = 0;
  std::map<std::string, std::uint64_t> tenant_accepted_;
  std::map<std::pair<std::string, int>, std::uint64_t> tenant_rejected_;
  std::uint64_t waiters_ = 0;
  std::uint64_t waiters_refused_ = 0;
};

}  // namespace bluedart::server::detail
