#include "analysis/point_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace bluedart::core::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

PointSearch::PointSearch(const AnalysisDomain& domain, const LocatedRun& run)
    : domain_(&domain),
      run_(&run),
      dijkstra_(make_heap_search(domain.graph)),
      buckets_(domain.graph, domain.shortest_edge),
      corner_distance_(run.points.size()),
      stamp_(run.points.size(), 0) {}

double PointSearch::nearest(std::uint32_t i) {
  start(i);
  double best = kInf;
  const double slack = run_->longest_edge;
  dijkstra_.run(domain_->graph, std::span<const SearchSource>(sources_.data(), sources_.size()),
                std::numeric_limits<float>::infinity(), [&](std::uint32_t v, float distance) {
                  if (double(distance) > best + slack) return false;
                  reach(v, double(distance));
                  for (std::uint32_t k = run_->corner_offset[v]; k < run_->corner_offset[v + 1];
                       ++k) {
                    const std::uint32_t j = run_->corner_points[k];
                    if (j != i) best = std::min(best, resolved(i, j));
                  }
                  return true;
                });
  return best;
}

void PointSearch::start(std::uint32_t i) {
  if (++generation_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    generation_ = 1;
  }
  touched_.clear();
  sources_.clear();
  const LocatedPoint& point = run_->points[i];
  for (std::uint32_t c : point.corners) {
    sources_.push_back(
        {c, static_cast<float>((domain_->sub.mesh.positions[c] - point.position).norm())});
  }
}

void PointSearch::reach(std::uint32_t v, double distance) {
  for (std::uint32_t k = run_->corner_offset[v]; k < run_->corner_offset[v + 1]; ++k) {
    const std::uint32_t j = run_->corner_points[k];
    if (stamp_[j] != generation_) {
      stamp_[j] = generation_;
      corner_distance_[j] = {kInf, kInf, kInf};
      touched_.push_back(j);
    }
    const auto& corners = run_->points[j].corners;
    for (int c = 0; c < 3; ++c) {
      if (corners[c] == v) corner_distance_[j][c] = distance;
    }
  }
}

double PointSearch::resolved(std::uint32_t i, std::uint32_t j) const {
  const LocatedPoint& a = run_->points[i];
  const LocatedPoint& b = run_->points[j];
  if (a.sub_face == b.sub_face) return (a.position - b.position).norm();
  std::array<double, 3> d = corner_distance_[j];
  const auto& positions = domain_->sub.mesh.positions;
  // A corner not settled yet: bound it through a settled corner along the face edge.
  for (int c = 0; c < 3; ++c) {
    if (std::isfinite(d[c])) continue;
    for (int o = 0; o < 3; ++o) {
      if (o == c || !std::isfinite(corner_distance_[j][o])) continue;
      d[c] = std::min(d[c], corner_distance_[j][o] +
                                (positions[b.corners[c]] - positions[b.corners[o]]).norm());
    }
  }
  return b.weights[0] * d[0] + b.weights[1] * d[1] + b.weights[2] * d[2];
}

Coverage coverage(const AnalysisDomain& domain, const LocatedRun& run, double bound) {
  const auto& positions = domain.sub.mesh.positions;
  std::vector<SearchSource> sources;
  sources.reserve(3 * run.points.size());
  for (const LocatedPoint& point : run.points) {
    for (std::uint32_t c : point.corners) {
      sources.push_back({c, static_cast<float>((positions[c] - point.position).norm())});
    }
  }
  Coverage found;
  {
    BucketSearch bounded(domain.graph, domain.shortest_edge);
    bounded.run(std::span<const SearchSource>(sources), static_cast<float>(bound));
    found.reached = bounded.reached().size();
    for (std::uint32_t v : bounded.reached()) {
      found.farthest = std::max(found.farthest, double(bounded.distance(v)));
    }
  }
  if (found.reached < domain.graph.vertex_count()) {
    HeapSearch unbounded = make_heap_search(domain.graph);
    found = {};
    unbounded.run(domain.graph, std::span<const SearchSource>(sources),
                  std::numeric_limits<float>::infinity(), [&](std::uint32_t, float distance) {
                    found.farthest = std::max(found.farthest, double(distance));
                    ++found.reached;
                    return true;
                  });
  }
  return found;
}

}  // namespace bluedart::core::detail
