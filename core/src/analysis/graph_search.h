#pragma once
// The analysis graph (M_sub's edges and unfolded edges, neighbours and lengths side by side)
// and the two truncated shortest-path searches the analysis runs on it hundreds of thousands
// of times: a Dijkstra with a 4-ary heap, for the searches that need the settling order, and
// a bucket queue, for those that need only the distances. Private to core/src.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "bluedart/core/geodesic.h"
#include "bluedart/core/mesh.h"

namespace bluedart::core::detail {

/// Compressed rows of a weighted graph: the edges of vertex v are
/// edges[offsets[v] .. offsets[v + 1]).
struct CompactGraph {
  struct Edge {
    std::uint32_t to;
    float length;
  };
  std::vector<std::uint32_t> offsets;
  std::vector<Edge> edges;
  std::size_t vertex_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

/// The graph of `mesh`: its mesh edges and, with `unfolded`, the unfolded edges
/// (unfolded_graph.h), in the row order of detail::build_graph_rows.
CompactGraph analysis_graph(const TriangleMesh& mesh, bool unfolded);

/// Truncated Dijkstra with a 4-ary heap: the same search as DijkstraSearch (geodesic.h), laid
/// out for many small searches. Buffers are reused across runs.
class HeapSearch {
 public:
  explicit HeapSearch(const CompactGraph& graph)
      : graph_(&graph), state_(graph.vertex_count()) {}

  /// Settles vertices in increasing distance from `sources` up to `max_distance`, calling
  /// visit(vertex, distance); visit returns false to stop.
  template <class Visitor>
  void run(std::span<const SearchSource> sources, float max_distance, Visitor&& visit) {
    if (++generation_ == 0) {
      for (State& state : state_) state.stamp = 0;
      generation_ = 1;
    }
    heap_.clear();
    for (const SearchSource& source : sources) relax(source.vertex, source.distance, max_distance);
    const std::uint32_t* offsets = graph_->offsets.data();
    const CompactGraph::Edge* edges = graph_->edges.data();
    while (!heap_.empty()) {
      const Entry top = pop();
      if (top.distance > state_[top.vertex].distance) continue;  // stale
      if (!visit(top.vertex, top.distance)) return;
      for (std::uint32_t e = offsets[top.vertex]; e < offsets[top.vertex + 1]; ++e) {
        relax(edges[e].to, top.distance + edges[e].length, max_distance);
      }
    }
  }

 private:
  struct State {
    float distance = 0;
    std::uint32_t stamp = 0;
  };
  struct Entry {
    float distance;
    std::uint32_t vertex;
  };
  void relax(std::uint32_t vertex, float distance, float max_distance) {
    if (distance > max_distance) return;
    State& state = state_[vertex];
    if (state.stamp == generation_ && !(distance < state.distance)) return;
    state.stamp = generation_;
    state.distance = distance;
    push({distance, vertex});
  }
  void push(Entry entry);
  Entry pop();

  const CompactGraph* graph_;
  std::vector<State> state_;
  std::vector<Entry> heap_;
  std::uint32_t generation_ = 0;
};

/// Exact graph distances from a few sources to every vertex within a bound, without a heap:
/// tentative distances are kept in buckets of width `width` and the buckets are emptied in
/// order. A vertex whose distance drops again after it was expanded is expanded again, so the
/// result is the exact shortest-path distance (label correcting; with a width no longer than
/// the shortest edge every vertex would be expanded once, as in Dinitz's algorithm). Labels
/// never drop below the bucket being emptied, so no emptied bucket is refilled. Compared with
/// the 4-ary heap of HeapSearch this removes the sift-downs that dominated the per-point
/// searches.
class BucketSearch {
 public:
  BucketSearch(const CompactGraph& graph, float width)
      : graph_(&graph), state_(graph.vertex_count()), width_(width) {}

  /// Distances up to `max_distance` (inclusive); reached() lists the vertices within it.
  void run(std::span<const SearchSource> sources, float max_distance);
  const std::vector<std::uint32_t>& reached() const { return reached_; }
  /// Distance of a vertex listed by reached() in the last run.
  float distance(std::uint32_t v) const { return state_[v].distance; }

 private:
  static constexpr std::size_t kMaxBuckets = 4096;
  struct State {
    float distance = 0;
    float expanded = 0;
    std::uint32_t stamp = 0;
  };
  void relax(std::uint32_t vertex, float distance, std::size_t current);

  const CompactGraph* graph_;
  std::vector<State> state_;
  std::vector<std::vector<std::uint32_t>> buckets_;
  std::vector<std::uint32_t> reached_;
  float width_;
  float max_distance_ = 0;
  float scale_ = 1;
  std::size_t bucket_count_ = 0;
  std::uint32_t generation_ = 0;
};

}  // namespace bluedart::core::detail
