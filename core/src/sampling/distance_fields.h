#pragma once
// Graph distance fields from a few M_sub vertices, built where the searches of the chord test
// (dart_thrower.h) and the gap fill's far-side test (gap_fill.h) prove expensive, bounded in
// memory. Private to core/src.
//
// Both tests ask TargetSearch::any_within whether a kept sample, close in a straight line, is
// also within a bound in the graph. Where the answer is no and the straight line prunes little
// (few samples: the bounds span much of the surface, and the sample lies across a hole or a
// fold), each such search settles much of M_sub. After a search that expanded at least
// expensive_search() vertices, the caller builds the field of each of its targets: one
// Dijkstra from the target, to the pass's reach (at least the largest bound a test asks, by
// the margin). A later test reads a target's field where it is clear by the relative margin
// kMargin: below bound (1 - kMargin) from some source is a yes, above bound (1 + kMargin) from
// every source (or beyond the reach) a no. Near the bound the search runs as before. The
// field's float sums run along its paths the other way than the search's, so the two differ
// by rounding only (both directions of an edge carry the same length bits, unfolded_graph.h),
// far below kMargin: every answer is the search's.
//
// At most capacity() fields (the byte budget over 4 B per vertex, at most kMaxFields); when
// full, no more are built until reset(). Builds happen in the callers' decision order only, so
// the fields held at each test are the same for any thread count.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "domain/shortest_paths.h"

namespace bluedart::core::detail {

class DistanceFields {
 public:
  // A field decides only this far (relative) from the bound.
  static constexpr double kMargin = 1e-2;
  static constexpr std::size_t kMaxFields = 64;
  // The default budget of the sampler's throw (ThrowDomain::distance_field_bytes).
  static constexpr std::size_t kDefaultBytes = std::size_t{64} << 20;
  enum class Verdict : std::uint8_t { kWithin, kBeyond, kUnknown };

  // Fields over `vertex_count` vertices within `budget_bytes` (0: none, every test searches).
  DistanceFields(std::size_t vertex_count, std::size_t budget_bytes)
      : vertex_count_(vertex_count),
        capacity_(vertex_count == 0
                      ? 0
                      : std::min(kMaxFields, budget_bytes / (sizeof(float) * vertex_count))),
        expensive_(std::max<std::size_t>(kMinExpensive, vertex_count / kExpensiveShare)) {}

  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return slot_of_.size(); }

  // Drops every field; the next ones reach `reach` (mesh units).
  void reset(float reach) {
    slot_of_.clear();
    reach_ = reach;
  }

  // Whether a search that expanded `expanded` vertices should leave fields behind.
  bool expensive_search(std::size_t expanded) const {
    return capacity_ > 0 && expanded >= expensive_;
  }

  // Whether the graph reaches `target` from `sources` (each at its starting distance) within
  // `bound`, when its field says so clearly.
  Verdict decide(std::uint32_t target, float bound, std::span<const SearchSource> sources) const {
    const auto found = slot_of_.find(target);
    if (found == slot_of_.end()) return Verdict::kUnknown;
    const std::vector<float>& field = fields_[found->second];
    double lowest = std::numeric_limits<double>::infinity();
    for (const SearchSource& source : sources) {
      const float distance = field[source.vertex];
      if (distance <= reach_ &&
          static_cast<double>(source.distance) + distance < (1.0 - kMargin) * bound) {
        return Verdict::kWithin;
      }
      // Beyond the reach the distance is more than the reach.
      lowest = std::min(lowest, static_cast<double>(source.distance) + std::min(distance, reach_));
    }
    return lowest > (1.0 + kMargin) * bound ? Verdict::kBeyond : Verdict::kUnknown;
  }

  bool has(std::uint32_t vertex) const { return slot_of_.contains(vertex); }
  // The graph distance from `target` (which has a field) to `vertex`, +inf beyond reach().
  float distance(std::uint32_t target, std::uint32_t vertex) const {
    return fields_[slot_of_.at(target)][vertex];
  }
  float reach() const { return reach_; }

  // Builds, while there is room, the field (to the reach) of each target vertex that has
  // none, calling built(vertex) after each; returns the vertices settled.
  template <class Graph, class Built>
  std::size_t build_missing(const Graph& graph,
                            std::span<const std::pair<std::uint32_t, float>> targets,
                            Built&& built) {
    std::size_t settled = 0;
    for (const auto& [vertex, bound] : targets) {
      if (slot_of_.size() >= capacity_) break;
      if (slot_of_.contains(vertex)) continue;
      const auto slot = static_cast<std::uint32_t>(slot_of_.size());
      if (fields_.size() <= slot) fields_.emplace_back(vertex_count_);
      std::vector<float>& field = fields_[slot];
      std::fill(field.begin(), field.end(), std::numeric_limits<float>::infinity());
      ShortestPaths<FieldLabels> search{FieldLabels(std::span<float>(field))};
      search.run(graph, vertex, reach_, [&](std::uint32_t, float) {
        ++settled;
        return true;
      });
      slot_of_.emplace(vertex, slot);
      built(vertex);
    }
    return settled;
  }

 private:
  // A search is expensive from this share of the vertices on (and at least kMinExpensive):
  // a field costs at most one pass over them.
  static constexpr std::size_t kExpensiveShare = 64;
  static constexpr std::size_t kMinExpensive = 256;

  std::size_t vertex_count_ = 0;
  std::size_t capacity_ = 0;
  std::size_t expensive_ = 0;
  float reach_ = 0;
  std::vector<std::vector<float>> fields_;  // slots, kept allocated between passes
  std::unordered_map<std::uint32_t, std::uint32_t> slot_of_;  // vertex -> slot
};

}  // namespace bluedart::core::detail
