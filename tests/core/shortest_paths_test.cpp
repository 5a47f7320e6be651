// The shortest-path kernel (core/src/domain/shortest_paths.h) against Bellman-Ford on small
// random graphs: multi-source seeds with their own (also negative) distances, a bound, a
// visitor that sees vertices in increasing distance and may stop, buffers reused across runs,
// and the caller-owned field that runs only lower.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
#include "domain/shortest_paths.h"

namespace bluedart::core::detail {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A random connected-ish undirected graph: a path through all vertices plus random chords.
SurfaceGraph random_graph(std::uint32_t vertex_count, int extra_edges, std::uint32_t seed) {
  std::mt19937 random(seed);  // test data only
  std::uniform_real_distribution<float> length(0.1f, 2.0f);
  std::uniform_int_distribution<std::uint32_t> vertex(0, vertex_count - 1);
  std::vector<std::vector<std::pair<std::uint32_t, float>>> rows(vertex_count);
  auto add = [&](std::uint32_t a, std::uint32_t b, float l) {
    rows[a].push_back({b, l});
    rows[b].push_back({a, l});
  };
  for (std::uint32_t v = 0; v + 1 < vertex_count; ++v) add(v, v + 1, length(random));
  for (int e = 0; e < extra_edges; ++e) {
    const std::uint32_t a = vertex(random);
    const std::uint32_t b = vertex(random);
    if (a != b) add(a, b, length(random));
  }
  SurfaceGraph graph;
  graph.offsets.push_back(0);
  for (const auto& row : rows) {
    for (const auto& [to, l] : row) {
      graph.neighbors.push_back(to);
      graph.lengths.push_back(l);
    }
    graph.offsets.push_back(static_cast<std::uint32_t>(graph.neighbors.size()));
  }
  return graph;
}

// Bellman-Ford in double from the seeds; then the bound. Exact up to float rounding.
std::vector<double> bellman_ford(const SurfaceGraph& graph,
                                 const std::vector<SearchSource>& seeds) {
  std::vector<double> distance(graph.vertex_count(), std::numeric_limits<double>::infinity());
  for (const auto& seed : seeds)
    distance[seed.vertex] = std::min<double>(distance[seed.vertex], seed.distance);
  for (std::size_t round = 0; round < graph.vertex_count(); ++round) {
    bool changed = false;
    for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
      for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
        const double candidate = distance[v] + graph.lengths[e];
        if (candidate < distance[graph.neighbors[e]]) {
          distance[graph.neighbors[e]] = candidate;
          changed = true;
        }
      }
    }
    if (!changed) break;
  }
  return distance;
}

TEST(ShortestPaths, MatchesBellmanFordWithSeedsAndBound) {
  for (std::uint32_t trial = 0; trial < 30; ++trial) {
    const std::uint32_t n = 5 + trial * 3;
    const SurfaceGraph graph = random_graph(n, static_cast<int>(n), 100 + trial);
    ShortestPaths<StampedLabels> paths(StampedLabels(graph.vertex_count()));
    std::mt19937 random(trial);
    for (int run = 0; run < 4; ++run) {  // the same buffers, run after run
      std::vector<SearchSource> seeds;
      for (int s = 0; s < 1 + run; ++s) {
        seeds.push_back({static_cast<std::uint32_t>(random() % n),
                         static_cast<float>(random() % 100) / 50.0f - 1.0f});
      }
      const float bound = run == 3 ? kInf : 1.0f + static_cast<float>(run);
      const std::vector<double> reference = bellman_ford(graph, seeds);
      std::vector<float> settled(n, kInf);
      float last = -kInf;
      int settle_count = 0;
      const bool complete = paths.run(graph, seeds, bound, [&](std::uint32_t v, float d) {
        EXPECT_GE(d, last) << "settled out of order";
        last = d;
        EXPECT_EQ(settled[v], kInf) << "vertex " << v << " settled twice";
        settled[v] = d;
        ++settle_count;
        return true;
      });
      EXPECT_TRUE(complete);
      for (std::uint32_t v = 0; v < n; ++v) {
        if (reference[v] <= bound - 1e-4) {
          ASSERT_NEAR(settled[v], reference[v], 1e-4) << "trial " << trial << " vertex " << v;
          EXPECT_EQ(paths.labels().get(v), settled[v]);
        } else if (reference[v] > bound + 1e-4) {
          EXPECT_EQ(settled[v], kInf) << "beyond the bound";
          EXPECT_EQ(paths.labels().get(v), kInf) << "a label left from an earlier run";
        }
      }
    }
  }
}

TEST(ShortestPaths, VisitorStopsTheRun) {
  const SurfaceGraph graph = random_graph(50, 50, 7);
  ShortestPaths<StampedLabels> paths(StampedLabels(graph.vertex_count()));
  int visits = 0;
  const bool complete =
      paths.run(graph, 0u, kInf, [&](std::uint32_t, float) { return ++visits < 5; });
  EXPECT_FALSE(complete);
  EXPECT_EQ(visits, 5);
}

TEST(ShortestPaths, EveryRunStartsFromInfinityAfterSmallAndWholeRuns) {
  // Runs that label a few vertices (their list resets them) and runs over the whole graph
  // (past the list: every label reset) in turn, each exact and +inf beyond its bound.
  const SurfaceGraph graph = random_graph(9000, 9000, 21);
  ShortestPaths<StampedLabels> paths(StampedLabels(graph.vertex_count()));
  const std::vector<std::pair<std::uint32_t, float>> runs = {
      {10, 1.5f}, {4000, kInf}, {7000, 2.0f}, {123, kInf}, {8999, 0.5f}, {50, 3.0f}};
  for (const auto& [source, bound] : runs) {
    const std::vector<double> reference = bellman_ford(graph, {{source, 0.0f}});
    paths.run(graph, source, bound, [](std::uint32_t, float) { return true; });
    for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
      if (reference[v] <= bound - 1e-3) {
        EXPECT_NEAR(paths.labels().get(v), reference[v], 1e-3) << source << " " << v;
      } else if (reference[v] > bound + 1e-3) {
        EXPECT_EQ(paths.labels().get(v), kInf) << source << " " << v;
      }
    }
  }
}

TEST(ShortestPaths, FieldLabelsOnlyLowerAndSettleWhatTheyLower) {
  // The dart thrower's use: field = min over runs of (d(s, v) - r_s), each run bounded.
  const SurfaceGraph graph = random_graph(60, 60, 9);
  std::vector<float> field(graph.vertex_count(), kInf);
  ShortestPaths<FieldLabels> paths{FieldLabels(field)};
  const std::vector<SearchSource> runs = {{3, -0.5f}, {40, -0.2f}, {20, -1.0f}};
  std::vector<double> expected(graph.vertex_count(), std::numeric_limits<double>::infinity());
  const float bound = 2.0f;
  for (const SearchSource& seed : runs) {
    const std::vector<double> from = bellman_ford(graph, {seed});
    std::vector<float> before = field;
    int settled = 0;
    paths.run(graph, std::span<const SearchSource>(&seed, 1), bound, [&](std::uint32_t v, float d) {
      EXPECT_LT(d, before[v]) << "settled a vertex it did not lower";
      ++settled;
      return true;
    });
    EXPECT_GT(settled, 0);
    for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
      if (from[v] <= bound) expected[v] = std::min(expected[v], from[v]);
      EXPECT_LE(field[v], before[v]) << "a label went up";
    }
  }
  for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
    // Within the bound the field is the exact minimum; a vertex whose current value a run
    // cannot lower stops that run there, which is exact for such fields (README, dart thrower).
    if (std::isfinite(expected[v]) && expected[v] < bound - 1e-4) {
      EXPECT_NEAR(field[v], expected[v], 1e-4) << v;
    }
  }
}

TEST(ShortestPaths, PublicDijkstraSearchAgrees) {
  const SurfaceGraph graph = random_graph(40, 40, 13);
  DijkstraSearch search(graph);
  const std::vector<double> reference = bellman_ford(graph, {{5, 0.0f}});
  search.run(5u, kInf, [](std::uint32_t, float) { return true; });
  for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
    EXPECT_NEAR(search.distance(v), reference[v], 1e-4);
  }
}

}  // namespace
}  // namespace bluedart::core::detail
