#include "sampling/throw_order.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

#include "common/random.h"

namespace bluedart::core::detail {
namespace {

// The sharp vertices in walking order along their creases. The sharp vertices joined by
// graph edges form the crease pieces (corners, thrown before, split them). In each piece, in
// `shuffled` order of first appearance: the vertex farthest along the piece from its first
// vertex (one end of its longest path, e1), then the vertex farthest from e1 (the other end,
// e2), then a depth-first walk from e1, nearest neighbour first. Thrown in this order, each
// crease is sampled as a walk: a vertex is kept when it is clear of the sample before it, so
// consecutive samples lie just over the conflict distance apart, and both ends of a crease
// that fades out in a smooth region hold a sample. In random order the gaps of a 1-D maximal
// set reach twice that, and the middle of such a gap lies a whole radius farther from every
// sample.
std::vector<std::uint32_t> walk_creases(std::span<const VertexClass> classes,
                                        const SurfaceGraph& graph,
                                        std::span<const std::uint32_t> shuffled) {
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  std::vector<std::uint8_t> visited(classes.size(), 0);
  std::vector<float> distance(classes.size(), kInfinity);
  std::vector<std::uint32_t> reached;
  using Entry = std::pair<float, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  // The piece's vertex farthest from `from` along sharp-to-sharp edges (ties: lower index).
  auto farthest = [&](std::uint32_t from) {
    for (const std::uint32_t v : reached) distance[v] = kInfinity;
    reached.clear();
    distance[from] = 0;
    reached.push_back(from);
    queue.push({0.0f, from});
    std::uint32_t best = from;
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > distance[v]) continue;
      if (d > distance[best] || (d == distance[best] && v < best)) best = v;
      for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
        const std::uint32_t w = graph.neighbors[e];
        if (classes[w] != VertexClass::kSharp) continue;
        const float through = d + graph.lengths[e];
        if (through < distance[w]) {
          if (distance[w] == kInfinity) reached.push_back(w);
          distance[w] = through;
          queue.push({through, w});
        }
      }
    }
    return best;
  };
  std::vector<std::uint32_t> walk;
  walk.reserve(shuffled.size());
  std::vector<std::uint32_t> stack;
  std::vector<std::pair<float, std::uint32_t>> next;
  auto visit = [&](std::uint32_t v) {
    visited[v] = 1;
    walk.push_back(v);
  };
  // Pushes v's unvisited sharp neighbours, farthest first, so the nearest is walked next
  // (ties by index: same bytes).
  auto expand = [&](std::uint32_t v) {
    next.clear();
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const std::uint32_t w = graph.neighbors[e];
      if (classes[w] == VertexClass::kSharp && !visited[w]) next.push_back({graph.lengths[e], w});
    }
    std::sort(next.begin(), next.end(), std::greater<>());
    for (const auto& [length, w] : next) stack.push_back(w);
  };
  // Walks from the vertices beside a corner first (each crease that leaves a corner starts
  // there), then the pieces left, each from its far ends.
  for (const std::uint32_t v : shuffled) {
    bool beside_corner = false;
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1] && !beside_corner; ++e) {
      beside_corner = classes[graph.neighbors[e]] == VertexClass::kCorner;
    }
    if (!beside_corner || visited[v]) continue;
    visit(v);
    stack.clear();
    expand(v);
    while (!stack.empty()) {
      const std::uint32_t w = stack.back();
      stack.pop_back();
      if (visited[w]) continue;
      visit(w);
      expand(w);
    }
  }
  for (const std::uint32_t first : shuffled) {
    if (visited[first]) continue;
    const std::uint32_t end1 = farthest(first);
    const std::uint32_t end2 = farthest(end1);
    visit(end1);
    if (end2 != end1) visit(end2);
    stack.clear();
    expand(end1);
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      if (visited[v]) continue;
      visit(v);
      expand(v);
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
