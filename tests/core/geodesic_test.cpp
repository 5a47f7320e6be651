// The sampler's and the analysis's graphs: build_graph and build_unfolded_graph.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <utility>
#include <vector>

#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "sampling_checks.h"

namespace bluedart::core {
namespace {

TriangleMesh shape(const char* name, int resolution) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value());
  return *mesh;
}

// All edges as (from, to) -> length.
std::map<std::pair<std::uint32_t, std::uint32_t>, float> edge_map(const SurfaceGraph& graph) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, float> edges;
  for (std::uint32_t v = 0; v + 1 < graph.offsets.size(); ++v) {
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const auto key = std::make_pair(v, graph.neighbors[e]);
      const auto [it, inserted] = edges.emplace(key, graph.lengths[e]);
      if (!inserted) it->second = std::min(it->second, graph.lengths[e]);
    }
  }
  return edges;
}

std::vector<double> distances(const SurfaceGraph& graph, std::uint32_t source) {
  return testing::graph_distances(graph, source);
}

TEST(UnfoldedGraph, ContainsTheMeshEdgesIsSymmetricAndNeverShorterThanTheChord) {
  for (const char* name : {"sphere", "holed_box", "cylinder", "torus"}) {
    const TriangleMesh mesh = check_mesh(shape(name, 6))->mesh;
    const auto plain = edge_map(build_graph(mesh));
    const SurfaceGraph graph = build_unfolded_graph(mesh);
    const auto unfolded = edge_map(graph);
    EXPECT_GT(unfolded.size(), plain.size() * 3 / 2) << name;  // about twice the edges
    for (const auto& [key, length] : plain) {
      const auto it = unfolded.find(key);
      ASSERT_NE(it, unfolded.end()) << name;
      EXPECT_EQ(it->second, length);
    }
    for (const auto& [key, length] : unfolded) {
      const auto back = unfolded.find({key.second, key.first});
      ASSERT_NE(back, unfolded.end()) << name;
      EXPECT_EQ(back->second, length) << name << ": both directions carry the same bits";
      const double chord = (mesh.positions[key.first] - mesh.positions[key.second]).norm();
      EXPECT_GE(length, chord * (1 - 1e-6)) << name;
    }
  }
}

TEST(UnfoldedGraph, DistancesOnAPlaneComeCloseToEuclidean) {
  // A regular grid with one diagonal per square: the plain graph overestimates the distance
  // along the other diagonal by sqrt(2) - 1 = 41%.
  const TriangleMesh mesh = shape("plane", 24);
  std::uint32_t centre = 0;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    if (mesh.positions[v].norm() < mesh.positions[centre].norm()) centre = v;
  }
  const auto worst = [&](const SurfaceGraph& graph) {
    const auto dist = distances(graph, centre);
    double error = 0;
    for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
      const double euclidean = (mesh.positions[v] - mesh.positions[centre]).norm();
      if (euclidean < 0.1) continue;
      EXPECT_GE(dist[v], euclidean * (1 - 1e-6));  // graph distances are paths on the surface
      error = std::max(error, dist[v] / euclidean - 1);
    }
    return error;
  };
  const double plain = worst(build_graph(mesh));
  const double unfolded = worst(build_unfolded_graph(mesh));
  EXPECT_GT(plain, 0.35);
  EXPECT_LT(unfolded, 0.09);
}

TEST(UnfoldedGraph, NoEdgeAcrossBoundaryOrNonManifoldSides) {
  // Two triangles forming a unit square: one unfolded edge, the diagonal they do not share.
  TriangleMesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  auto edges = edge_map(build_unfolded_graph(square));
  ASSERT_TRUE(edges.contains({1, 3}));
  EXPECT_NEAR(edges.at({1, 3}), std::sqrt(2.0), 1e-6);
  EXPECT_EQ(edges.size(), 2u * 6u);  // 5 mesh edges and the unfolded one, both directions

  // A third face on the shared side 0-2: that side is non-manifold, nothing crosses it.
  TriangleMesh fin = square;
  fin.positions.push_back({0.5, 0.5, 1});
  fin.faces.push_back({0, 2, 4});
  edges = edge_map(build_unfolded_graph(fin));
  EXPECT_FALSE(edges.contains({1, 3}));
  EXPECT_FALSE(edges.contains({1, 4}));
  EXPECT_FALSE(edges.contains({3, 4}));

  // A fold whose unfolded segment misses the shared side (a thin wedge): no edge either.
  TriangleMesh wedge;
  wedge.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0.1, 0}, {2, -0.1, 0}};
  wedge.faces = {{0, 1, 2}, {1, 0, 3}};
  edges = edge_map(build_unfolded_graph(wedge));
  EXPECT_FALSE(edges.contains({2, 3}));
}

}  // namespace
}  // namespace bluedart::core
