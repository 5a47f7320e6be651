#pragma once
// Independent checks of a sample set, shared by the sampler suites: distances to the surface,
// and the test's own graph and Dijkstra (not core's) for the spacing and maximality checks.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <queue>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/sampler.h"

namespace bluedart::testing {

using core::SampleSet;
using core::SubdividedMesh;
using core::TriangleMesh;

// Distance from p to triangle abc (Ericson's closest-point regions, written out).
inline double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

inline double distance_to_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const auto& f : mesh.faces) {
    best = std::min(best, point_triangle_distance(p, mesh.positions[f[0]], mesh.positions[f[1]],
                                                  mesh.positions[f[2]]));
  }
  return best;
}

// The test's own graph and Dijkstra (std::priority_queue, adjacency lists), independent of
// core's SurfaceGraph/DijkstraSearch.
struct TestGraph {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::vector<std::pair<int, double>>> adjacent;
  double max_edge = 0;

  explicit TestGraph(const TriangleMesh& mesh) : positions(mesh.positions) {
    adjacent.resize(positions.size());
    std::set<std::pair<int, int>> seen;
    for (const auto& f : mesh.faces) {
      for (int k = 0; k < 3; ++k) {
        int a = static_cast<int>(f[k]), b = static_cast<int>(f[(k + 1) % 3]);
        if (a > b) std::swap(a, b);
        if (!seen.insert({a, b}).second) continue;
        const double length = (positions[a] - positions[b]).norm();
        max_edge = std::max(max_edge, length);
        adjacent[a].push_back({b, length});
        adjacent[b].push_back({a, length});
      }
    }
  }

  std::vector<double> distances(int source, double limit) const {
    std::vector<double> dist(positions.size(), INFINITY);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[source] = 0;
    queue.push({0, source});
    while (!queue.empty()) {
      auto [d, v] = queue.top();
      queue.pop();
      if (d > dist[v]) continue;
      for (auto [w, length] : adjacent[v]) {
        const double candidate = d + length;
        if (candidate <= limit && candidate < dist[w]) {
          dist[w] = candidate;
          queue.push({candidate, w});
        }
      }
    }
    return dist;
  }
};

// Exact distances from `source` on one of core's graphs, by the test's own Dijkstra (not
// DijkstraSearch); +inf beyond `limit`.
inline std::vector<double> graph_distances(const core::SurfaceGraph& graph, std::uint32_t source,
                                           double limit = INFINITY) {
  std::vector<double> dist(graph.vertex_count(), INFINITY);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[source] = 0;
  queue.push({0, source});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const double next = d + graph.lengths[e];
      if (next <= limit && next < dist[graph.neighbors[e]]) {
        dist[graph.neighbors[e]] = next;
        queue.push({next, graph.neighbors[e]});
      }
    }
  }
  return dist;
}

// M_sub as the sampler built it (same levels and dither), and the index of each sample in it.
struct SampledGraph {
  TestGraph graph;
  std::vector<int> sample_vertex;
};

inline SampledGraph locate_samples(const TriangleMesh& input, const SampleSet& set,
                                   const core::SampleOptions& options) {
  auto checked = core::check_mesh(input);
  EXPECT_TRUE(checked.has_value());
  core::SubdivisionOptions subdivision = core::subdivision_options(options.domain);
  subdivision.seed ^= options.seed;  // as sample() seeds it
  const SubdividedMesh sub = core::subdivide(checked->mesh, set.report.domain.levels, subdivision);
  SampledGraph result{TestGraph(sub.mesh), {}};
  std::map<std::array<double, 3>, int> by_position;
  for (std::size_t v = 0; v < sub.mesh.positions.size(); ++v) {
    const auto& p = sub.mesh.positions[v];
    by_position[{p.x(), p.y(), p.z()}] = static_cast<int>(v);
  }
  for (const auto& p : set.points.positions) {
    auto it = by_position.find({p.x(), p.y(), p.z()});
    EXPECT_NE(it, by_position.end()) << "sample is not a vertex of M_sub";
    result.sample_vertex.push_back(it == by_position.end() ? 0 : it->second);
  }
  return result;
}

// Disks do not meet: along M_sub's graph, two samples are more than R(a) + R(b) apart (the
// sampler compares disks by their centres' distance). `distances(source, limit)` gives graph
// distances from a vertex, +inf beyond `limit`. The sampler sums float lengths, the test
// doubles: a relative 1e-5 covers the difference.
template <class Distances>
int spacing_violations(const SampleSet& set, const std::vector<int>& sample_vertex,
                       Distances&& distances) {
  float max_radius = 0;
  for (float r : set.points.radii) max_radius = std::max(max_radius, r);
  int violations = 0;
  for (std::size_t a = 0; a < set.points.size(); ++a) {
    const auto dist = distances(sample_vertex[a], set.points.radii[a] + max_radius);
    for (std::size_t b = 0; b < set.points.size(); ++b) {
      if (a == b) continue;
      const double required = set.points.radii[a] + set.points.radii[b];
      if (dist[sample_vertex[b]] <= required * (1 - 1e-5)) ++violations;
    }
  }
  return violations;
}

inline void expect_patch_spacing(const TriangleMesh& mesh, const SampleSet& set,
                                 const core::SampleOptions& options) {
  const SampledGraph located = locate_samples(mesh, set, options);
  EXPECT_EQ(spacing_violations(
                set, located.sample_vertex,
                [&](int source, double limit) { return located.graph.distances(source, limit); }),
            0);
}

// Maximal with one radius R: no vertex of M_sub could take one more sample, i.e. every vertex
// (every `stride`-th, checked) lies within 2R of some sample, up to a relative 1e-5.
template <class Distances>
int free_vertices(const SampleSet& set, const std::vector<int>& sample_vertex,
                  std::size_t vertex_count, std::size_t stride, Distances&& distances) {
  const double radius = set.points.radii.at(0);
  std::vector<bool> reached(vertex_count, false);
  for (std::size_t s = 0; s < set.points.size(); ++s) {
    const auto dist = distances(sample_vertex[s], 2 * radius * (1 + 1e-5));
    for (std::size_t v = 0; v < vertex_count; ++v)
      reached[v] = reached[v] || std::isfinite(dist[v]);
  }
  int free = 0;
  for (std::size_t v = 0; v < vertex_count; v += stride) free += reached[v] ? 0 : 1;
  return free;
}

}  // namespace bluedart::testing
