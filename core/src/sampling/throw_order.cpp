#include "sampling/throw_order.h"

#include "common/random.h"

namespace bluedart::core::detail {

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
    result.order.insert(result.order.end(), list.begin(), list.end());
  }
  return result;
}

}  // namespace bluedart::core::detail
