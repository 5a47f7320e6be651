#include "sampling/deferred_lowering.h"

#include <algorithm>

#include "common/parallel.h"  // chunk_count

namespace bluedart::core::detail {
namespace {
// Straight-line bounds are widened by this: the float sums along a path of a few dozen edges,
// and the lengths rounded to float, fall short of the real path by far less.
constexpr double kMargin = 1.01;
// Searches per task of a flush: a search settles a few hundred vertices, so small tasks keep
// the threads even.
constexpr std::size_t kSearchesPerTask = 4;
}  // namespace

DeferredLowering::DeferredLowering(const SurfaceGraph& graph,
                                   std::span<const Eigen::Vector3d> positions,
                                   std::span<float> clearance, std::span<std::uint32_t> owner,
                                   WorkerPool& pool)
    : graph_(graph), positions_(positions), clearance_(clearance), owner_(owner), pool_(pool) {
  searches_.reserve(pool.size());
  for (unsigned t = 0; t < pool.size(); ++t) searches_.emplace_back(clearance_);
}

void DeferredLowering::reset(float reach, float max_radius) {
  reach_ = reach;
  pending_.clear();
  // The largest bound asked (blocks_join of a sample at max_radius beside one at max_radius)
  // within one cell side: PointGrid::around visits all of it.
  cell_ = kMargin * (2.0 * max_radius + 2.0 * reach);
  grid_.reset(cell_);
  stats_ = {};
}

bool DeferredLowering::has_pending_within(const Eigen::Vector3d& p, float extra) const {
  bool found = false;
  grid_.around(p, [&](std::uint32_t index) {
    if (found) return;
    const auto& [vertex, radius] = pending_[index];
    const double bound = kMargin * (static_cast<double>(radius) + extra);
    found = (positions_[vertex] - p).squaredNorm() <= bound * bound;
  });
  return found;
}

void DeferredLowering::add(std::uint32_t vertex, float radius) {
  grid_.insert(static_cast<std::uint32_t>(pending_.size()), positions_[vertex]);
  pending_.push_back({vertex, radius});
}

std::size_t DeferredLowering::flush() {
  const std::size_t count = pending_.size();
  if (count == 0) return 0;
  settled_.assign(chunk_count(count, kSearchesPerTask), 0);
  // The regions are disjoint (blocks_join): each search writes only its own vertices' labels
  // and owners, so the tasks may run in any order and at once.
  pool_.run(count, kSearchesPerTask,
            [&](std::size_t worker, std::size_t chunk, std::size_t begin, std::size_t end) {
              ShortestPaths<FieldLabels>& search = searches_[worker].paths;
              std::size_t settled = 0;
              for (std::size_t k = begin; k < end; ++k) {
                const auto [sample, radius] = pending_[k];
                const SearchSource seed{sample, -radius};
                search.run(graph_, std::span<const SearchSource>(&seed, 1), reach_,
                           [&](std::uint32_t vertex, float) {
                             ++settled;
                             if (!owner_.empty()) owner_[vertex] = sample;
                             return true;
                           });
              }
              settled_[chunk] = settled;
            });
  std::size_t settled = 0;
  for (const std::size_t s : settled_) settled += s;
  ++stats_.flushes;
  stats_.searches += count;
  stats_.largest_flush = std::max(stats_.largest_flush, count);
  if (count >= 2) stats_.parallel_searches += count;
  pending_.clear();
  grid_.reset(cell_);
  return settled;
}

}  // namespace bluedart::core::detail
