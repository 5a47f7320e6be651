#include "analysis/graph_search.h"

#include <cmath>

#include "domain/unfolded_graph.h"

namespace bluedart::core::detail {

CompactGraph analysis_graph(const TriangleMesh& mesh, bool unfolded) {
  CompactGraph out;
  out.offsets.resize(mesh.positions.size() + 1);
  out.offsets[0] = 0;
  out.edges.reserve((unfolded ? 6 : 3) * mesh.faces.size() + 16);
  build_graph_rows(mesh, unfolded, [&](std::uint32_t v, std::span<const RowEdge> row) {
    for (const RowEdge& edge : row) out.edges.push_back({edge.to, edge.length});
    out.offsets[v + 1] = static_cast<std::uint32_t>(out.edges.size());
  });
  return out;
}

void BucketSearch::run(std::span<const SearchSource> sources, float max_distance) {
  if (++generation_ == 0) {
    for (State& state : state_) state.stamp = 0;
    generation_ = 1;
  }
  reached_.clear();
  max_distance_ = max_distance;
  const float count = std::floor(max_distance / width_) + 1.0f;
  bucket_count_ = std::isfinite(count) && count < float(kMaxBuckets)
                      ? static_cast<std::size_t>(count)
                      : kMaxBuckets;
  scale_ = float(bucket_count_) / std::max(max_distance, width_);
  if (buckets_.size() < bucket_count_) buckets_.resize(bucket_count_);
  for (const SearchSource& source : sources) relax(source.vertex, source.distance, 0);
  const std::uint32_t* offsets = graph_->offsets.data();
  const CompactGraph::Edge* edges = graph_->edges.data();
  for (std::size_t b = 0; b < bucket_count_; ++b) {
    std::vector<std::uint32_t>& bucket = buckets_[b];
    for (std::size_t k = 0; k < bucket.size(); ++k) {  // grows while it is emptied
      const std::uint32_t v = bucket[k];
      State& state = state_[v];
      if (state.expanded == state.distance) continue;  // stale or already done
      state.expanded = state.distance;
      const float base = state.distance;
      for (std::uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
        relax(edges[e].to, base + edges[e].length, b);
      }
    }
    bucket.clear();
  }
}

void BucketSearch::relax(std::uint32_t vertex, float distance, std::size_t current) {
  if (!(distance <= max_distance_)) return;
  State& state = state_[vertex];
  if (state.stamp != generation_) {
    state.stamp = generation_;
    state.expanded = std::numeric_limits<float>::infinity();
    reached_.push_back(vertex);
  } else if (!(distance < state.distance)) {
    return;
  }
  state.distance = distance;
  // Never below `current` (float rounding of the product aside).
  const std::size_t b =
      std::min(bucket_count_ - 1, std::max(current, static_cast<std::size_t>(distance * scale_)));
  buckets_[b].push_back(vertex);
}

}  // namespace bluedart::core::detail
