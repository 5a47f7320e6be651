#pragma once
// The analysis graph (M_sub's edges and unfolded edges, neighbours and lengths side by side)
// and the two truncated shortest-path searches the analysis runs on it hundreds of thousands
// of times: the core's shared Dijkstra kernel (domain/shortest_paths.h), for the searches that
// need the settling order, and a bucket queue, for those that need only the distances.
// Private to core/src.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/mesh.h"
#include "domain/shortest_paths.h"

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

/// Calls fn(to, length) for each edge out of `vertex`: the graph interface of the shared
/// shortest-path kernel (domain/shortest_paths.h), which runs the analysis's Dijkstra searches.
template <class Fn>
inline void for_each_out_edge(const CompactGraph& graph, std::uint32_t vertex, Fn&& fn) {
  const std::uint32_t end = graph.offsets[vertex + 1];
  for (std::uint32_t e = graph.offsets[vertex]; e < end; ++e) {
    fn(graph.edges[e].to, graph.edges[e].length);
  }
}

/// The Dijkstra search of the analysis (settling order needed): the shared kernel over
/// labels reset at every run.
using HeapSearch = ShortestPaths<StampedLabels>;

/// A HeapSearch sized for `graph`.
inline HeapSearch make_heap_search(const CompactGraph& graph) {
  return HeapSearch(StampedLabels(graph.vertex_count()));
}

/// Exact graph distances from a few sources to every vertex within a bound, without a heap:
/// tentative distances are kept in buckets of width `width` and the buckets are emptied in
/// order. A vertex whose distance drops again after it was expanded is expanded again, so the
/// result is the exact shortest-path distance (label correcting; with a width no longer than
/// the shortest edge every vertex would be expanded once, as in Dinitz's algorithm). Labels
/// never drop below the bucket being emptied, so no emptied bucket is refilled. Compared with
/// the 4-ary heap of HeapSearch this removes the sift-downs that dominated the per-point
/// searches. Its labels are those of a Dijkstra (the same float sums along the same shortest
/// paths); only the order in which reached() lists the vertices differs.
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
