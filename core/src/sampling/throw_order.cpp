#include "sampling/throw_order.h"

#include <algorithm>
#include <utility>

#include "common/random.h"

namespace bluedart::core::detail {
namespace {

// The sharp vertices in walking order along their creases: a depth-first walk over the graph
// edges between feature vertices (sharp or corner), nearest neighbour first, from the sharp
// vertices beside a corner (the creases' ends) and then from the rest, in `shuffled` order.
// Thrown in this order, each crease is sampled as a walk: a vertex is kept when it is clear of
// the sample before it, so consecutive samples lie just over the conflict distance apart. In
// random order the gaps of a 1-D maximal set reach twice that, and the middle of such a gap
// lies a whole radius farther from every sample.
std::vector<std::uint32_t> walk_creases(std::span<const VertexClass> classes,
                                        const SurfaceGraph& graph,
                                        std::span<const std::uint32_t> shuffled) {
  std::vector<std::uint32_t> starts;
  starts.reserve(shuffled.size());
  for (const std::uint32_t v : shuffled) {
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      if (classes[graph.neighbors[e]] == VertexClass::kCorner) {
        starts.push_back(v);
        break;
      }
    }
  }
  starts.insert(starts.end(), shuffled.begin(), shuffled.end());
  std::vector<std::uint8_t> visited(classes.size(), 0);
  std::vector<std::uint32_t> walk;
  walk.reserve(shuffled.size());
  std::vector<std::uint32_t> stack;
  std::vector<std::pair<float, std::uint32_t>> next;
  for (const std::uint32_t start : starts) {
    if (visited[start]) continue;
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      if (visited[v]) continue;
      visited[v] = 1;
      walk.push_back(v);
      next.clear();
      for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
        const std::uint32_t w = graph.neighbors[e];
        if (classes[w] == VertexClass::kSharp && !visited[w]) next.push_back({graph.lengths[e], w});
      }
      // Farthest pushed first, so the nearest is walked next (ties by index: same bytes).
      std::sort(next.begin(), next.end(), std::greater<>());
      for (const auto& [length, w] : next) stack.push_back(w);
    }
  }
  return walk;
}

}  // namespace

ThrowOrder build_throw_order(std::span<const VertexClass> classes, const SurfaceGraph& graph,
                             std::uint64_t seed) {
  std::array<std::vector<std::uint32_t>, 3> by_class;
  for (std::uint32_t v = 0; v < classes.size(); ++v) {
    if (graph.offsets[v] == graph.offsets[v + 1]) continue;
    by_class[static_cast<int>(classes[v])].push_back(v);
  }
  RandomEngine random(seed);
  ThrowOrder result;
  for (const int c : {2, 1, 0}) {
    auto& list = by_class[c];
    result.per_class[c] = list.size();
    shuffle(std::span<std::uint32_t>(list), random);
    if (c == static_cast<int>(VertexClass::kSharp)) list = walk_creases(classes, graph, list);
    result.order.insert(result.order.end(), list.begin(), list.end());
  }
  return result;
}

}  // namespace bluedart::core::detail
