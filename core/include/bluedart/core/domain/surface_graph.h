#pragma once
/// \file Geodesic distances along mesh edges: the graph of a mesh and a truncated Dijkstra
/// search with reusable buffers (paper section 3.2.2; also the analysis of section 4). The
/// search is the core's one shortest-path kernel, core/src/domain/shortest_paths.h.

#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core {

/// Edge graph of a mesh in compressed rows: the neighbours of vertex v are
/// neighbors[offsets[v] .. offsets[v+1]) with the Euclidean edge lengths beside them.
struct SurfaceGraph {
  std::vector<std::uint32_t> offsets;  ///< vertex_count + 1 entries
  std::vector<std::uint32_t> neighbors;
  std::vector<float> lengths;  ///< mesh units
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

/// Called once per settled vertex with (vertex, distance); returns false to stop the search.
/// A non-owning reference to a callable that outlives the call it is passed to.
class SettledVisitor {
 public:
  template <class Fn>
  requires(!std::is_same_v<std::remove_cvref_t<Fn>, SettledVisitor>)
      SettledVisitor(Fn&& fn)  // NOLINT: implicit, so that lambdas pass directly
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(fn)))),
        call_([](void* object, std::uint32_t vertex, float distance) {
          return static_cast<bool>(
              (*static_cast<std::remove_reference_t<Fn>*>(object))(vertex, distance));
        }) {}
  bool operator()(std::uint32_t vertex, float distance) const {
    return call_(object_, vertex, distance);
  }

 private:
  void* object_;
  bool (*call_)(void*, std::uint32_t, float);
};

/// Truncated Dijkstra over a SurfaceGraph (the core's shortest-path kernel behind a public
/// face). Holds its buffers, so repeated searches cost only what they visit. Not thread-safe:
/// one per thread. \pre the graph outlives the search.
class DijkstraSearch {
 public:
  explicit DijkstraSearch(const SurfaceGraph& graph);
  ~DijkstraSearch();
  DijkstraSearch(DijkstraSearch&&) noexcept;
  DijkstraSearch& operator=(DijkstraSearch&&) noexcept;

  /// Settles vertices in increasing distance from `sources`, up to `max_distance` (inclusive),
  /// calling `visit(vertex, distance)` once per settled vertex. `visit` returns false to stop
  /// the search early. Returns true when the search ran to its radius, false when stopped.
  bool run(std::span<const SearchSource> sources, float max_distance, SettledVisitor visit);

  /// Single-source shorthand.
  bool run(std::uint32_t source, float max_distance, SettledVisitor visit) {
    const SearchSource one{source, 0.0f};
    return run(std::span<const SearchSource>(&one, 1), max_distance, visit);
  }

  /// Distance found by the last run, or +inf when the vertex was not reached by it.
  float distance(std::uint32_t vertex) const;

 private:
  struct Kernel;
  const SurfaceGraph* graph_;
  std::unique_ptr<Kernel> kernel_;
};

}  // namespace bluedart::core
