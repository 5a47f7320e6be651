#pragma once
/// \file The one shortest-path kernel of the core: Dijkstra with a 4-ary heap over a graph with
/// non-negative edge lengths, multi-source (each seed with its own starting distance, which may
/// be negative), truncated at a bound, reporting each settled vertex to a visitor that may stop
/// the search, with buffers reused from run to run. Private to core/src.
///
/// Two kinds of labels (the tentative distances) cover the searches of the core:
/// - StampedLabels: every run starts from +inf everywhere, in the time the last run took (its
///   labelled vertices are listed); the plain search (DijkstraSearch, the chord test, the
///   relaxation, the analysis).
/// - FieldLabels: a caller-owned field that runs only lower and never reset, so a run settles
///   only the vertices whose value it lowers (the dart thrower's clearance to the nearest disk:
///   a run from a new sample s seeded at -R(s) sets field[v] = min(field[v], d(s, v) - R(s))).
///
/// The graph is any type for which `for_each_out_edge(graph, v, fn)` calls fn(to, length) for
/// each edge out of v (overloads for SurfaceGraph below; others by argument-dependent lookup).
/// Distances are float sums along paths, settled in increasing order: the labels that come out
/// do not depend on the order ties are settled in.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"

namespace bluedart::core::detail {

/// Calls fn(to, length) for each edge out of `vertex` of a SurfaceGraph.
template <class Fn>
inline void for_each_out_edge(const SurfaceGraph& graph, std::uint32_t vertex, Fn&& fn) {
  const std::uint32_t end = graph.offsets[vertex + 1];
  for (std::uint32_t e = graph.offsets[vertex]; e < end; ++e)
    fn(graph.neighbors[e], graph.lengths[e]);
}

/// Labels that start at +inf at every run: 4 B per vertex, and a list of the vertices the
/// last run labelled, reset when the next one begins (in the time that run took). A run that
/// labels more than a sixteenth of the vertices stops listing them; every label is then reset.
class StampedLabels {
 public:
  explicit StampedLabels(std::size_t vertex_count)
      : distance_(vertex_count, std::numeric_limits<float>::infinity()),
        max_listed_(std::max<std::size_t>(kMinListed, vertex_count / 16)) {}
  void begin_run() {
    constexpr float kUnset = std::numeric_limits<float>::infinity();
    if (is_overflowed_) {
      std::fill(distance_.begin(), distance_.end(), kUnset);
      is_overflowed_ = false;
    } else {
      for (const std::uint32_t vertex : labelled_) distance_[vertex] = kUnset;
    }
    labelled_.clear();
  }
  float get(std::uint32_t vertex) const { return distance_[vertex]; }
  /// \pre `distance` is finite.
  void set(std::uint32_t vertex, float distance) {
    if (!is_overflowed_ && distance_[vertex] == std::numeric_limits<float>::infinity()) {
      if (labelled_.size() < max_listed_) {
        labelled_.push_back(vertex);
      } else {
        is_overflowed_ = true;
      }
    }
    distance_[vertex] = distance;
  }

 private:
  static constexpr std::size_t kMinListed = 4096;
  std::vector<float> distance_;
  std::vector<std::uint32_t> labelled_;  // the vertices this run labelled, unless overflowed
  std::size_t max_listed_ = 0;
  bool is_overflowed_ = false;
};

/// Labels held by the caller in a field that runs only lower (see the file comment).
class FieldLabels {
 public:
  explicit FieldLabels(std::span<float> field) : field_(field) {}
  void begin_run() {}
  float get(std::uint32_t vertex) const { return field_[vertex]; }
  void set(std::uint32_t vertex, float distance) { field_[vertex] = distance; }

 private:
  std::span<float> field_;
};

/// Dijkstra over `Labels` (StampedLabels or FieldLabels) with a reusable heap. Not
/// thread-safe: one per thread.
template <class Labels>
class ShortestPaths {
 public:
  explicit ShortestPaths(Labels labels) : labels_(std::move(labels)) {}

  /// Settles, in increasing distance, every vertex whose label the run lowers to at most
  /// `max_distance` (inclusive), starting from `sources` (a source is settled only when its
  /// distance is below its current label), calling `settled(vertex, distance)` once per
  /// settled vertex; `settled` returns false to stop the run at once. Returns true when the
  /// run went to its bound, false when stopped. \pre edge lengths >= 0, vertices in range.
  template <class Graph, class Settled>
  bool run(const Graph& graph, std::span<const SearchSource> sources, float max_distance,
           Settled&& settled) {
    labels_.begin_run();
    heap_.clear();
    for (const SearchSource& source : sources) relax(source.vertex, source.distance, max_distance);
    while (!heap_.empty()) {
      const Entry top = pop();
      if (top.distance > labels_.get(top.vertex)) continue;  // stale entry
      if (!settled(top.vertex, top.distance)) return false;
      for_each_out_edge(graph, top.vertex, [&](std::uint32_t to, float length) {
        relax(to, top.distance + length, max_distance);
      });
    }
    return true;
  }

  /// Single-source shorthand.
  template <class Graph, class Settled>
  bool run(const Graph& graph, std::uint32_t source, float max_distance, Settled&& settled) {
    const SearchSource one{source, 0.0f};
    return run(graph, std::span<const SearchSource>(&one, 1), max_distance, settled);
  }

  /// The labels after the last run (StampedLabels: +inf where that run did not reach).
  const Labels& labels() const { return labels_; }
  /// The same, for a search of another kind to run on between this one's runs.
  Labels& labels() { return labels_; }

 private:
  struct Entry {
    float distance;
    std::uint32_t vertex;
  };

  void relax(std::uint32_t vertex, float distance, float max_distance) {
    if (!(distance <= max_distance) || !(distance < labels_.get(vertex))) return;
    labels_.set(vertex, distance);
    push({distance, vertex});
  }

  // 4-ary min-heap on distance: shallower than a binary heap, so cheaper sift-downs on the
  // many small searches of the sampler and the analysis.
  void push(Entry entry) {
    std::size_t i = heap_.size();
    heap_.push_back(entry);
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (heap_[parent].distance <= entry.distance) break;
      heap_[i] = heap_[parent];
      i = parent;
    }
    heap_[i] = entry;
  }
  Entry pop() {
    const Entry top = heap_.front();
    const Entry last = heap_.back();
    heap_.pop_back();
    const std::size_t size = heap_.size();
    if (size == 0) return top;
    std::size_t i = 0;
    for (;;) {
      const std::size_t first = 4 * i + 1;
      if (first >= size) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, size);
      for (std::size_t c = first + 1; c < end; ++c) {
        if (heap_[c].distance < heap_[best].distance) best = c;
      }
      if (!(heap_[best].distance < last.distance)) break;
      heap_[i] = heap_[best];
      i = best;
    }
    heap_[i] = last;
    return top;
  }

  Labels labels_;
  std::vector<Entry> heap_;
};

}  // namespace bluedart::core::detail
