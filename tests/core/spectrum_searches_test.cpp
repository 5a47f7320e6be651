// The analysis's shortest-path searches against a plain double-precision Dijkstra: the heap
// search (the shared kernel over the analysis graph) settles in order, the bucket search
// reaches exactly the vertices within the bound, both with the reference distances (to float
// rounding) and with the same float labels as each other.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "analysis/graph_search.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"

namespace bluedart::core {
namespace {

std::vector<double> reference_distances(const detail::CompactGraph& graph,
                                        const std::vector<SearchSource>& sources) {
  std::vector<double> distance(graph.vertex_count(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (const SearchSource& source : sources) {
    if (source.distance < distance[source.vertex]) {
      distance[source.vertex] = source.distance;
      queue.push({source.distance, source.vertex});
    }
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[v]) continue;
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const double next = d + graph.edges[e].length;
      if (next < distance[graph.edges[e].to]) {
        distance[graph.edges[e].to] = next;
        queue.push({next, graph.edges[e].to});
      }
    }
  }
  return distance;
}

TEST(SpectrumSearches, HeapAndBucketSearchesMatchDijkstra) {
  for (const char* name : {"sphere", "holed_box", "cad_cylinder"}) {
    for (bool unfolded : {false, true}) {
      auto made = make_shape(name, 12);
      ASSERT_TRUE(made.has_value()) << name;
      const TriangleMesh mesh = check_mesh(*made)->mesh;
      const detail::CompactGraph graph = detail::analysis_graph(mesh, unfolded);
      ASSERT_EQ(graph.vertex_count(), mesh.positions.size());
      float shortest = std::numeric_limits<float>::infinity();
      for (const auto& edge : graph.edges) shortest = std::min(shortest, edge.length);
      const BoundingBox box = bounding_box(mesh);
      const float bound = static_cast<float>(0.3 * box.diagonal());
      detail::HeapSearch heap = detail::make_heap_search(graph);
      detail::BucketSearch buckets(graph, shortest);
      for (std::uint32_t start = 0; start < mesh.positions.size(); start += 37) {
        const std::uint32_t other = (start * 7 + 3) % std::uint32_t(mesh.positions.size());
        const std::vector<SearchSource> sources = {{start, 0.0f}, {other, 0.01f}};
        const std::vector<double> expected = reference_distances(graph, sources);
        const auto close = [&](double found, double reference) {
          return std::abs(found - reference) <= 1e-5 * (1.0 + reference);
        };

        std::vector<char> settled(graph.vertex_count(), 0);
        std::vector<float> heap_distance(graph.vertex_count(), -1.0f);
        float previous = 0;
        std::size_t settled_count = 0;
        heap.run(graph, sources, bound, [&](std::uint32_t v, float distance) {
          EXPECT_GE(distance, previous) << name << ": settled out of order";
          previous = distance;
          EXPECT_FALSE(settled[v]) << name << ": settled twice";
          settled[v] = 1;
          heap_distance[v] = distance;
          ++settled_count;
          EXPECT_TRUE(close(distance, expected[v])) << name << " vertex " << v;
          return true;
        });

        buckets.run(sources, bound);
        std::vector<char> reached(graph.vertex_count(), 0);
        for (std::uint32_t v : buckets.reached()) {
          EXPECT_FALSE(reached[v]) << name << ": listed twice";
          reached[v] = 1;
          EXPECT_LE(buckets.distance(v), bound);
          EXPECT_TRUE(close(buckets.distance(v), expected[v])) << name << " vertex " << v;
          // The same float labels as the Dijkstra: only the listing order differs.
          EXPECT_EQ(buckets.distance(v), heap_distance[v]) << name << " vertex " << v;
        }
        for (std::uint32_t v = 0; v < graph.vertex_count(); ++v) {
          // Away from the bound (float rounding), inside means reached by both.
          if (expected[v] < bound * (1 - 1e-5)) {
            EXPECT_TRUE(reached[v]) << name << " vertex " << v;
            EXPECT_TRUE(settled[v]) << name << " vertex " << v;
          } else if (expected[v] > bound * (1 + 1e-5)) {
            EXPECT_FALSE(reached[v]) << name << " vertex " << v;
            EXPECT_FALSE(settled[v]) << name << " vertex " << v;
          }
        }
        EXPECT_GT(settled_count, 1u);
      }
    }
  }
}

TEST(SpectrumSearches, HeapSearchStopsWhenTheVisitorSaysSo) {
  auto made = make_shape("sphere", 8);
  ASSERT_TRUE(made.has_value());
  const TriangleMesh mesh = check_mesh(*made)->mesh;
  const detail::CompactGraph graph = detail::analysis_graph(mesh, true);
  detail::HeapSearch heap = detail::make_heap_search(graph);
  const std::vector<SearchSource> sources = {{0, 0.0f}};
  int visits = 0;
  heap.run(graph, sources, std::numeric_limits<float>::infinity(),
           [&](std::uint32_t, float) { return ++visits < 5; });
  EXPECT_EQ(visits, 5);
}

}  // namespace
}  // namespace bluedart::core
