#include "sampling/relaxation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "domain/shortest_paths.h"
#include "sampling/point_grid.h"

namespace bluedart::core::detail {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

}  // namespace

bool relax_samples(const RelaxationDomain& domain, std::vector<std::uint32_t>& samples, int sweeps,
                   const std::function<bool(double)>& keep_going, std::size_t& moves) {
  moves = 0;
  if (samples.empty() || sweeps <= 0) return true;
  const std::size_t vertex_count = domain.graph.vertex_count();
  float max_factor = 0;
  for (const float f : domain.radius_factor) max_factor = std::max(max_factor, f);
  for (const float f : domain.fixed_radius_factor) max_factor = std::max(max_factor, f);
  const double max_radius = domain.radius_unit * max_factor;
  auto radius_of = [&](std::uint32_t v) { return domain.radius_unit * domain.radius_factor[v]; };
  // Every neighbour that can matter lies within 0.5 R + R(v) + R(j) <= 3 R_max.
  PointGrid grid(3.0 * max_radius);   // sample indices
  PointGrid fixed(3.0 * max_radius);  // indices into fixed_positions
  for (std::uint32_t k = 0; k < domain.fixed_positions.size(); ++k) {
    fixed.insert(k, domain.fixed_positions[k]);
  }
  // Straight-line gap of vertex v to the fixed disks: min_k |v - p_k| - R(p_k) - R(v).
  auto fixed_gap = [&](std::uint32_t v) {
    double smallest = std::numeric_limits<double>::infinity();
    fixed.around(domain.positions[v], [&](std::uint32_t k) {
      smallest = std::min(smallest, (domain.positions[v] - domain.fixed_positions[k]).norm() -
                                        domain.radius_unit * domain.fixed_radius_factor[k]);
    });
    return smallest - radius_of(v);
  };
  std::vector<std::uint32_t> sample_at(vertex_count, kNone);
  for (std::uint32_t i = 0; i < samples.size(); ++i) {
    grid.insert(i, domain.positions[samples[i]]);
    sample_at[samples[i]] = i;
  }
  auto move = [&](std::uint32_t i, std::uint32_t to) {
    grid.erase(i, domain.positions[samples[i]]);
    sample_at[samples[i]] = kNone;
    samples[i] = to;
    sample_at[to] = i;
    grid.insert(i, domain.positions[to]);
    ++moves;
  };
  // Straight-line gap of vertex v, standing for sample i, to the other disks:
  // min_j |v - j| - R(j) - R(v). Straight lines never exceed geodesics.
  auto gap_of = [&](std::uint32_t i, std::uint32_t v) {
    double smallest = std::numeric_limits<double>::infinity();
    grid.around(domain.positions[v], [&](std::uint32_t j) {
      if (j == i) return;
      const std::uint32_t w = samples[j];
      smallest =
          std::min(smallest, (domain.positions[v] - domain.positions[w]).norm() - radius_of(w));
    });
    return std::min(smallest - radius_of(v), fixed_gap(v));
  };
  ShortestPaths<StampedLabels> search(StampedLabels(domain.graph.vertex_count()));
  // The graph agrees that v can hold sample i: no other sample j within R(v) + R(j).
  auto graph_clear = [&](std::uint32_t i, std::uint32_t v) {
    bool clear = true;
    search.run(domain.graph, v, static_cast<float>(radius_of(v) + max_radius),
               [&](std::uint32_t w, float distance) {
                 const std::uint32_t j = sample_at[w];
                 if (j != kNone && j != i && distance < radius_of(v) + radius_of(w)) clear = false;
                 return clear;
               });
    return clear;
  };

  std::vector<std::pair<double, std::uint32_t>> candidates;
  std::vector<std::pair<double, std::uint32_t>> by_gap(samples.size());
  const std::size_t total = samples.size() * static_cast<std::size_t>(sweeps);
  std::size_t visited = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    // Tightest samples first: they decide rho, and they move before their neighbours settle.
    for (std::uint32_t i = 0; i < samples.size(); ++i) by_gap[i] = {gap_of(i, samples[i]), i};
    std::sort(by_gap.begin(), by_gap.end());
    for (std::size_t rank = 0; rank < by_gap.size(); ++rank, ++visited) {
      const std::uint32_t i = by_gap[rank].second;
      if (visited % 1024 == 0 && keep_going && !keep_going(static_cast<double>(visited) / total)) {
        return false;
      }
      const std::uint32_t s = samples[i];
      const VertexClass own_class = domain.classes[s];
      if (own_class == VertexClass::kCorner) continue;
      const double current = gap_of(i, s);
      // The best place within half its radius.
      candidates.clear();
      search.run(domain.graph, s, static_cast<float>(0.5 * radius_of(s)),
                 [&](std::uint32_t v, float) {
                   if (v != s && domain.classes[v] == own_class && sample_at[v] == kNone) {
                     const double g = gap_of(i, v);
                     if (g > current) candidates.push_back({g, v});
                   }
                   return true;
                 });
      std::sort(candidates.begin(), candidates.end(), std::greater<>());
      for (std::size_t k = 0; k < std::min<std::size_t>(3, candidates.size()); ++k) {
        const std::uint32_t v = candidates[k].second;
        if (fixed_gap(v) < 0 || !graph_clear(i, v)) continue;
        move(i, v);
        break;
      }
    }
  }
  return true;
}

}  // namespace bluedart::core::detail
