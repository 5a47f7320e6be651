#pragma once
// Geodesic searches between located points over M_sub (paper section 4): the truncated
// search from one point, which yields the M_sub vertices and the other points within a
// radius; the unbounded nearest-point search for points with no neighbour within it; and the
// multi-source coverage search from every point. Point-to-point distances follow the
// piecewise-linear rule: the search is seeded at the corners c of i's face with |c - p_i|,
// and the distance to point j is the barycentric interpolation of the distances at the
// corners of j's face (the same field the vertex-area quadrature of the uniform term
// integrates); two points in the same M_sub face are joined by their segment. Private to
// core/src.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "analysis/analysis_domain.h"
#include "analysis/graph_search.h"
#include "analysis/point_location.h"
#include "bluedart/core/domain/surface_graph.h"

namespace bluedart::core::detail {

/// Searches from the points of one run; buffers are reused across points. `domain` and
/// `run` must outlive it.
class PointSearch {
 public:
  PointSearch(const AnalysisDomain& domain, const LocatedRun& run);

  /// Runs from point i; calls vertex(v, distance) for every M_sub vertex within `radius`
  /// (mesh units) and then point(j, distance) for every other point within `radius`.
  template <class VertexVisitor, class PointVisitor>
  void run(std::uint32_t i, double radius, VertexVisitor&& vertex, PointVisitor&& point) {
    start(i);
    // Corners beyond `radius` are bounded through a settled corner (resolved()); such points
    // lie within one face of the rim, where the window is near 0.
    buckets_.run(std::span<const SearchSource>(sources_.data(), sources_.size()),
                 static_cast<float>(radius));
    for (std::uint32_t v : buckets_.reached()) {
      const double distance = buckets_.distance(v);
      vertex(v, distance);
      reach(v, distance);
    }
    for (std::uint32_t j : touched_) {
      if (j == i) continue;
      const double distance = resolved(i, j);
      if (distance <= radius) point(j, distance);
    }
  }

  /// Geodesic distance from point i to its nearest other point (unbounded; +inf when none is
  /// reachable).
  double nearest(std::uint32_t i);

 private:
  void start(std::uint32_t i);
  void reach(std::uint32_t v, double distance);
  double resolved(std::uint32_t i, std::uint32_t j) const;

  const AnalysisDomain* domain_;
  const LocatedRun* run_;
  HeapSearch dijkstra_;   // nearest(): needs the settling order (the shared kernel)
  BucketSearch buckets_;  // run(): needs only the distances
  std::vector<SearchSource> sources_;
  std::vector<std::array<double, 3>> corner_distance_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint32_t> touched_;
  std::uint32_t generation_ = 0;
};

/// What the coverage search from every point of a run found.
struct Coverage {
  double farthest = 0;      ///< largest distance from an M_sub vertex to its nearest point
  std::size_t reached = 0;  ///< M_sub vertices reached (< vertex count: some component empty)
};

/// One multi-source search from every point of `run` over M_sub: bounded by `bound` (mesh
/// units) with buckets first, unbounded with the heap only when some vertex lies farther.
Coverage coverage(const AnalysisDomain& domain, const LocatedRun& run, double bound);

}  // namespace bluedart::core::detail
