#pragma once
// The dart thrower's smooth-phase clearance searches, deferred and run on every thread, with
// the bytes of the serial throw (issue 19). Private to core/src.
//
// Accepting a sample s lowers the clearance field (dart_thrower.cpp) with one search seeded at
// -R(s) and bounded at `reach`: it reads and writes only vertices v with d(s, v) <= R(s) +
// reach, d the graph distance. Here the accepted samples wait ("pending") and their searches
// run later, together, on up to `threads` threads. The result is the serial one when the
// thrower keeps two rules, with straight-line distances (a graph path is a path on the
// surface, never shorter than the chord) and a margin for the float sums:
//  - a candidate c is tested only when no pending search can reach it (blocks_test: no
//    pending s within R(s) + reach), so its clearance and owner are already final;
//  - c joins only when no pending search region meets its own (blocks_join: no pending s
//    within R(s) + R(c) + 2 reach), so the pending regions are disjoint.
// When a rule fails, the thrower flushes first. Each search then touches what it would have
// touched in acceptance order and nothing another one touches: the field, the owners and the
// settled-vertex count are those of the serial throw for any thread count.

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_graph.h"
#include "common/worker_pool.h"
#include "domain/shortest_paths.h"
#include "sampling/point_grid.h"

namespace bluedart::core::detail {

// Statistics of the flushes since the last reset (tests and benchmarks read them).
struct DeferredStats {
  std::size_t flushes = 0;            // flushes that ran at least one search
  std::size_t searches = 0;           // searches run
  std::size_t largest_flush = 0;      // most searches in one flush
  std::size_t parallel_searches = 0;  // searches run in flushes of two or more
};

class DeferredLowering {
 public:
  // `clearance` and, when not empty, `owner` (the sample that set each value) are the
  // thrower's per-vertex fields; the flushes run on `pool`'s threads. All must outlive this.
  DeferredLowering(const SurfaceGraph& graph, std::span<const Eigen::Vector3d> positions,
                   std::span<float> clearance, std::span<std::uint32_t> owner, WorkerPool& pool);

  // Empties the pending set, for searches bounded at `reach` from samples of radius at most
  // `max_radius` (mesh units, > 0), and clears the statistics.
  void reset(float reach, float max_radius);

  // Whether a pending search may reach a candidate at `p`.
  bool blocks_test(const Eigen::Vector3d& p) const { return has_pending_within(p, reach_); }
  // Whether a pending search region meets that of a sample at `p` of radius `radius`.
  bool blocks_join(const Eigen::Vector3d& p, float radius) const {
    return has_pending_within(p, radius + 2 * reach_);
  }

  // Adds sample `vertex` of radius `radius` (<= max_radius), which must not be blocked
  // (blocks_join).
  void add(std::uint32_t vertex, float radius);

  std::size_t size() const { return pending_.size(); }

  // Runs the pending searches (on the pool's threads) and empties the set; returns the
  // vertices they settled.
  std::size_t flush();

  const DeferredStats& stats() const { return stats_; }

 private:
  // A pending s within (R(s) + extra) of p, with the margin.
  bool has_pending_within(const Eigen::Vector3d& p, float extra) const;

  const SurfaceGraph& graph_;
  std::span<const Eigen::Vector3d> positions_;
  std::span<float> clearance_;
  std::span<std::uint32_t> owner_;
  WorkerPool& pool_;
  float reach_ = 0;
  double cell_ = 1.0;                                     // the grid's cell side
  std::vector<std::pair<std::uint32_t, float>> pending_;  // (vertex, radius), acceptance order
  PointGrid grid_;                                        // pending_ indices by position
  // One per worker, a cache line each: the heap's end changes on every push and pop.
  struct alignas(64) Search {
    explicit Search(std::span<float> field) : paths(FieldLabels(field)) {}
    ShortestPaths<FieldLabels> paths;
  };
  std::vector<Search> searches_;
  std::vector<std::size_t> settled_;  // per chunk of a flush
  DeferredStats stats_;
};

}  // namespace bluedart::core::detail
