#pragma once
// Whether any of a few target vertices lies within its own bound of the sources in the graph:
// the dart thrower's chord test and the gap fill's far-side test (a kept sample close in a
// straight line, is it also close along the surface?). Private to core/src.
//
// An A* search toward the nearest target in a straight line: a vertex's estimate is its label
// plus the Euclidean distance to the nearest target, shrunk by kSlack (graph paths are never
// shorter than their chord, and the slack covers the float rounding), with labels that may drop
// after a vertex was expanded (it is expanded again). It answers exactly as a Dijkstra run to
// the largest bound would: a target's label is the length of a path, so a label within its
// bound is a yes; and every vertex on a shortest path to a target within its bound is expanded
// before the search stops (when the smallest label plus estimate exceeds the largest bound), so
// that target's label reaches the shortest path's length. Where a target lies beyond its bound
// a Dijkstra run settles the whole disk of that radius; this one mostly the band around the
// segment, which matters when the radius is large against the surface (few samples on a big
// mesh: every such test used to visit much of M_sub). With distance fields (distance_fields.h)
// the targets whose fields answer clearly are decided without a search; the search runs, as
// before, when one does not.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "domain/shortest_paths.h"
#include "sampling/distance_fields.h"

namespace bluedart::core::detail {

class TargetSearch {
 public:
  // True when some (vertex, bound) of `targets` lies within bound of `sources` (each at its
  // starting distance) in `graph` (edge lengths >= the Euclidean distance of their ends in
  // `positions`). Runs on `labels` (one per vertex), which another search may share between
  // runs. `expanded` grows by the vertices the search expanded. With `fields` (read only),
  // the answer comes from them when every target's field is clear, or one's is a clear yes.
  template <class Graph>
  bool any_within(StampedLabels& labels, const Graph& graph,
                  std::span<const Eigen::Vector3d> positions, std::span<const SearchSource> sources,
                  std::span<const std::pair<std::uint32_t, float>> targets, std::size_t& expanded,
                  const DistanceFields* fields = nullptr) {
    if (targets.empty()) return false;
    if (fields != nullptr && fields->size() > 0) {
      bool undecided = false;
      for (const auto& [vertex, bound] : targets) {
        const DistanceFields::Verdict verdict = fields->decide(vertex, bound, sources);
        if (verdict == DistanceFields::Verdict::kWithin) return true;
        undecided = undecided || verdict == DistanceFields::Verdict::kUnknown;
      }
      if (!undecided) return false;
    }
    float largest = 0;
    for (const auto& [vertex, bound] : targets) largest = std::max(largest, bound);
    labels_ = &labels;
    labels_->begin_run();
    heap_.clear();
    targets_ = targets;
    positions_ = positions;
    for (const SearchSource& source : sources) {
      if (reach(source.vertex, source.distance, largest)) return true;
    }
    while (!heap_.empty()) {
      const Entry top = heap_.front();
      std::pop_heap(heap_.begin(), heap_.end(), Later{});
      heap_.pop_back();
      if (top.estimate > largest) return false;               // no target within its bound is left
      if (top.distance > labels_->get(top.vertex)) continue;  // a shorter path came since
      ++expanded;
      bool found = false;
      for_each_out_edge(graph, top.vertex, [&](std::uint32_t to, float length) {
        if (!found) found = reach(to, top.distance + length, largest);
      });
      if (found) return true;
    }
    return false;
  }

 private:
  // The Euclidean estimate's shrink: far above the relative rounding of a float path length
  // of thousands of edges.
  static constexpr double kSlack = 1e-3;

  struct Entry {
    float estimate;  // distance + the straight-line estimate of what is left
    float distance;
    std::uint32_t vertex;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      if (a.estimate != b.estimate) return a.estimate > b.estimate;
      return a.vertex > b.vertex;
    }
  };

  // Lowers v's label to `distance` when shorter; true when v is a target within its bound.
  bool reach(std::uint32_t v, float distance, float largest) {
    if (!(distance <= largest) || !(distance < labels_->get(v))) return false;
    labels_->set(v, distance);
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& [vertex, bound] : targets_) {
      if (vertex == v && distance <= bound) return true;
      nearest = std::min(nearest, (positions_[vertex] - positions_[v]).norm());
    }
    // Shrunk as a whole: the slack covers the rounding of `distance` (a float sum along a
    // path) and of the estimate itself, however small the part left.
    const auto estimate = static_cast<float>((1.0 - kSlack) * (distance + nearest));
    if (estimate <= largest) {
      heap_.push_back({estimate, distance, v});
      std::push_heap(heap_.begin(), heap_.end(), Later{});
    }
    return false;
  }

  StampedLabels* labels_ = nullptr;
  std::vector<Entry> heap_;
  std::span<const std::pair<std::uint32_t, float>> targets_;
  std::span<const Eigen::Vector3d> positions_;
};

}  // namespace bluedart::core::detail
