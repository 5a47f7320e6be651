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
  // R at a vertex a sample moves to (moving samples have no cap), and each sample's own.
  auto radius_at = [&](std::uint32_t v) { return domain.radius_unit * domain.radius_factor[v]; };
  std::vector<double> own_radius(samples.size());
  std::vector<std::uint8_t> frozen(samples.size(), 0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::uint32_t v = samples[i];
    own_radius[i] = radius_at(v);
    const auto capped = std::lower_bound(domain.capped_radii.begin(), domain.capped_radii.end(),
                                         std::pair<std::uint32_t, float>{v, -1.0f});
    if (capped != domain.capped_radii.end() && capped->first == v) {
      own_radius[i] = capped->second;
      frozen[i] = 1;
    }
  }
  auto fixed_radius = [&](std::uint32_t k) {
    return domain.radius_unit * domain.fixed_radius_factor[k];
  };
  // The fixed samples by anchor vertex (compressed rows).
  const std::size_t fixed_count = domain.fixed_positions.size();
  std::vector<std::uint32_t> fixed_offsets(vertex_count + 1, 0);
  std::vector<std::uint32_t> fixed_at(fixed_count);
  for (std::size_t k = 0; k < fixed_count; ++k) ++fixed_offsets[domain.fixed_anchors[k] + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) fixed_offsets[v + 1] += fixed_offsets[v];
  {
    std::vector<std::uint32_t> next(fixed_offsets.begin(), fixed_offsets.end() - 1);
    for (std::uint32_t k = 0; k < fixed_count; ++k) fixed_at[next[domain.fixed_anchors[k]]++] = k;
  }
  std::vector<std::uint32_t> sample_at(vertex_count, kNone);
  // Every neighbour that can matter lies within 0.5 R + 1.5 (R(v) + R(j)) <= 3.5 R_max.
  PointGrid grid(3.5 * max_radius);   // sample indices
  PointGrid fixed(3.5 * max_radius);  // indices into fixed_positions
  for (std::uint32_t k = 0; k < fixed_count; ++k) fixed.insert(k, domain.fixed_positions[k]);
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

  ShortestPaths<StampedLabels> search(StampedLabels(domain.graph.vertex_count()));
  // The samples near a feature vertex: one search from all of them.
  if (domain.frozen_distance > 0) {
    std::vector<SearchSource> features;
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
      if (domain.classes[v] != VertexClass::kSmooth) features.push_back({v, 0.0f});
    }
    if (!features.empty()) {
      search.run(domain.graph, std::span<const SearchSource>(features), domain.frozen_distance,
                 [&](std::uint32_t v, float) {
                   if (sample_at[v] != kNone) frozen[sample_at[v]] = 1;
                   return true;
                 });
    }
  }
  // The disks near sample i on the surface (the header's reach): those within the reach in a
  // straight line are the candidates. One whose surface normal is within 60 degrees of the
  // sample's lies on the same sheet; the others (across a crease, a fold or a thin wall) are
  // kept only when one search from the sample's place finds them within the reach too.
  std::vector<std::uint32_t> near_samples;
  std::vector<std::uint32_t> near_fixed;
  std::vector<double> sample_reach(samples.size(), -1.0);  // per pending candidate; -1: none
  std::vector<double> fixed_reach(fixed_count, -1.0);
  std::vector<std::uint32_t> pending_samples;
  std::vector<std::uint32_t> pending_fixed;
  constexpr float kSameSheet = 0.5f;  // cos 60 degrees
  auto gather = [&](std::uint32_t i) {
    near_samples.clear();
    near_fixed.clear();
    pending_samples.clear();
    pending_fixed.clear();
    const std::uint32_t s = samples[i];
    const Eigen::Vector3d& at = domain.positions[s];
    const Eigen::Vector3f& normal = domain.normals[s];
    const double own = own_radius[i];
    double radius = 0;
    grid.around(at, [&](std::uint32_t j) {
      const std::uint32_t w = samples[j];
      const double reach = 0.5 * own + 1.5 * (own + own_radius[j]);
      if (j == i || (domain.positions[w] - at).norm() >= reach) return;
      if (normal.dot(domain.normals[w]) >= kSameSheet) {
        near_samples.push_back(j);
        return;
      }
      sample_reach[j] = reach;
      pending_samples.push_back(j);
      radius = std::max(radius, reach);
    });
    fixed.around(at, [&](std::uint32_t k) {
      const Eigen::Vector3d& p = domain.fixed_positions[k];
      const double reach = 0.5 * own + 1.5 * (own + fixed_radius(k));
      if ((p - at).norm() >= reach) return;
      if (normal.dot(domain.fixed_normals[k]) >= kSameSheet) {
        near_fixed.push_back(k);
        return;
      }
      // Found through its anchor, which lies up to `offset` from it.
      const double offset = (p - domain.positions[domain.fixed_anchors[k]]).norm();
      fixed_reach[k] = reach + offset;
      pending_fixed.push_back(k);
      radius = std::max(radius, reach + offset);
    });
    std::size_t remaining = pending_samples.size() + pending_fixed.size();
    if (remaining == 0) return;
    search.run(domain.graph, s, static_cast<float>(radius), [&](std::uint32_t w, float distance) {
      const std::uint32_t j = sample_at[w];
      if (j != kNone && sample_reach[j] >= 0 && distance <= sample_reach[j]) {
        near_samples.push_back(j);
        sample_reach[j] = -1.0;
        --remaining;
      }
      for (std::uint32_t e = fixed_offsets[w]; e < fixed_offsets[w + 1]; ++e) {
        const std::uint32_t k = fixed_at[e];
        if (fixed_reach[k] >= 0 && distance <= fixed_reach[k]) {
          near_fixed.push_back(k);
          fixed_reach[k] = -1.0;
          --remaining;
        }
      }
      return remaining > 0;
    });
    for (const std::uint32_t j : pending_samples) sample_reach[j] = -1.0;
    for (const std::uint32_t k : pending_fixed) fixed_reach[k] = -1.0;
  };
  // Straight-line gap of vertex v to the near fixed disks: min_k |v - p_k| - R(p_k) - R(v).
  auto fixed_gap = [&](std::uint32_t v) {
    double smallest = std::numeric_limits<double>::infinity();
    for (const std::uint32_t k : near_fixed) {
      smallest = std::min(
          smallest, (domain.positions[v] - domain.fixed_positions[k]).norm() - fixed_radius(k));
    }
    return smallest - radius_at(v);
  };
  // Straight-line gap of vertex v, standing for sample i, to the near disks:
  // min_j |v - j| - R(j) - R(v). Straight lines never exceed geodesics.
  auto gap_of = [&](std::uint32_t v) {
    double smallest = std::numeric_limits<double>::infinity();
    for (const std::uint32_t j : near_samples) {
      const std::uint32_t w = samples[j];
      smallest =
          std::min(smallest, (domain.positions[v] - domain.positions[w]).norm() - own_radius[j]);
    }
    return std::min(smallest - radius_at(v), fixed_gap(v));
  };
  // The graph agrees that v can hold sample i: no other sample j within R(v) + R(j), nor
  // closer than that in a straight line and within kChordNear (R(v) + R(j)) in the graph (the
  // dart thrower's chord test).
  constexpr double kChordNear = 1.5;
  auto graph_clear = [&](std::uint32_t i, std::uint32_t v) {
    bool clear = true;
    const double own = radius_at(v);
    search.run(domain.graph, v, static_cast<float>(kChordNear * (own + max_radius)),
               [&](std::uint32_t w, float distance) {
                 const std::uint32_t j = sample_at[w];
                 if (j == kNone || j == i) return true;
                 const double sum = own + own_radius[j];
                 if (distance < sum) clear = false;
                 if (distance <= kChordNear * sum &&
                     (domain.positions[w] - domain.positions[v]).squaredNorm() < sum * sum) {
                   clear = false;
                 }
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
    for (std::uint32_t i = 0; i < samples.size(); ++i) {
      gather(i);
      by_gap[i] = {gap_of(samples[i]), i};
    }
    std::sort(by_gap.begin(), by_gap.end());
    for (std::size_t rank = 0; rank < by_gap.size(); ++rank, ++visited) {
      const std::uint32_t i = by_gap[rank].second;
      if (visited % 1024 == 0 && keep_going && !keep_going(static_cast<double>(visited) / total)) {
        return false;
      }
      const std::uint32_t s = samples[i];
      const VertexClass own_class = domain.classes[s];
      if (own_class == VertexClass::kCorner || frozen[i]) continue;
      gather(i);
      const double current = gap_of(s);
      // The best place within half its radius.
      candidates.clear();
      search.run(domain.graph, s, static_cast<float>(0.5 * own_radius[i]),
                 [&](std::uint32_t v, float) {
                   if (v != s && domain.classes[v] == own_class && sample_at[v] == kNone) {
                     const double g = gap_of(v);
                     if (g > current) candidates.push_back({g, v});
                   }
                   return true;
                 });
      std::sort(candidates.begin(), candidates.end(), std::greater<>());
      for (std::size_t k = 0; k < std::min<std::size_t>(3, candidates.size()); ++k) {
        const std::uint32_t v = candidates[k].second;
        if (fixed_gap(v) < 0 || !graph_clear(i, v)) continue;
        move(i, v);
        own_radius[i] = radius_at(v);
        break;
      }
    }
  }
  return true;
}

}  // namespace bluedart::core::detail
