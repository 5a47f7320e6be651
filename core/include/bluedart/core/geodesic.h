#pragma once
/// \file Geodesic distances along mesh edges: the graph of a mesh and a truncated Dijkstra
/// search with reusable buffers (paper section 3.2.2; also the analysis of section 4).

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "bluedart/core/mesh.h"

namespace bluedart::core {

/// Edge graph of a mesh in compressed rows: the neighbours of vertex v are
/// neighbors[offsets[v] .. offsets[v+1]) with the Euclidean edge lengths beside them.
struct SurfaceGraph {
  std::vector<std::uint32_t> offsets;  ///< vertex_count + 1 entries
  std::vector<std::uint32_t> neighbors;
  std::vector<float> lengths;          ///< mesh units
  std::size_t vertex_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t edge_count() const { return neighbors.size() / 2; }
};

/// Builds the edge graph of the faces of `mesh` (each undirected edge once per direction).
SurfaceGraph build_graph(const TriangleMesh& mesh);

/// The edge graph plus "unfolded" edges: each vertex v is also linked to the vertex d across
/// the opposite side of each of its faces when that side is a manifold interior edge and the
/// straight segment v-d over the two faces, unfolded into one plane, crosses it (its length is
/// that of a path on the surface, so graph distances stay upper bounds of geodesics). About
/// twice the edges of build_graph; on a regular grid the largest overestimate of the geodesic
/// drops from about 40% (along the missing diagonal) to a few percent.
SurfaceGraph build_unfolded_graph(const TriangleMesh& mesh);

/// One seed of a multi-source search: a vertex and its starting distance.
struct SearchSource {
  std::uint32_t vertex = 0;
  float distance = 0.0f;
};

/// Truncated Dijkstra over a SurfaceGraph. Holds the distance, stamp and heap buffers, so
/// repeated searches cost only what they visit. Not thread-safe: one per thread.
class DijkstraSearch {
 public:
  explicit DijkstraSearch(const SurfaceGraph& graph)
      : graph_(&graph), distance_(graph.vertex_count()), stamp_(graph.vertex_count(), 0) {}

  /// Settles vertices in increasing distance from `sources`, up to `max_distance` (inclusive),
  /// calling `visit(vertex, distance)` once per settled vertex. `visit` returns false to stop
  /// the search early. Returns true when the search ran to its radius, false when stopped.
  template <class Visitor>
  bool run(std::span<const SearchSource> sources, float max_distance, Visitor&& visit);

  /// Single-source shorthand.
  template <class Visitor>
  bool run(std::uint32_t source, float max_distance, Visitor&& visit) {
    const SearchSource one{source, 0.0f};
    return run(std::span<const SearchSource>(&one, 1), max_distance, visit);
  }

  /// Distance found by the last run, or +inf when the vertex was not reached by it.
  float distance(std::uint32_t vertex) const {
    return stamp_[vertex] == generation_ ? distance_[vertex]
                                         : std::numeric_limits<float>::infinity();
  }

 private:
  struct HeapEntry {
    float distance;
    std::uint32_t vertex;
    bool operator<(const HeapEntry& other) const { return distance > other.distance; }
  };

  void next_generation() {
    if (++generation_ == 0) {  // wrapped: reset stamps once every 2^32 searches
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      generation_ = 1;
    }
  }

  const SurfaceGraph* graph_;
  std::vector<float> distance_;
  std::vector<std::uint32_t> stamp_;  // stamp_[v] == generation_: distance_[v] is tentative
                                      // or final for this run
  std::vector<HeapEntry> heap_;
  std::uint32_t generation_ = 0;
};

template <class Visitor>
bool DijkstraSearch::run(std::span<const SearchSource> sources, float max_distance,
                         Visitor&& visit) {
  next_generation();
  heap_.clear();
  for (const SearchSource& source : sources) {
    if (source.distance > max_distance) continue;
    if (stamp_[source.vertex] != generation_ || source.distance < distance_[source.vertex]) {
      stamp_[source.vertex] = generation_;
      distance_[source.vertex] = source.distance;
      heap_.push_back({source.distance, source.vertex});
      std::push_heap(heap_.begin(), heap_.end());
    }
  }
  const std::uint32_t* offsets = graph_->offsets.data();
  const std::uint32_t* neighbors = graph_->neighbors.data();
  const float* lengths = graph_->lengths.data();
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end());
    const HeapEntry top = heap_.back();
    heap_.pop_back();
    if (top.distance > distance_[top.vertex]) continue;  // stale entry
    if (!visit(top.vertex, top.distance)) return false;
    for (std::uint32_t e = offsets[top.vertex]; e < offsets[top.vertex + 1]; ++e) {
      const std::uint32_t next = neighbors[e];
      const float candidate = top.distance + lengths[e];
      if (candidate > max_distance) continue;
      if (stamp_[next] != generation_ || candidate < distance_[next]) {
        stamp_[next] = generation_;
        distance_[next] = candidate;
        heap_.push_back({candidate, next});
        std::push_heap(heap_.begin(), heap_.end());
      }
    }
  }
  return true;
}

}  // namespace bluedart::core
