// The refinement's graph assembly in steps (core/src/domain/graph_assembly.h): rows of slot
// numbers, their lengths, then their far ends found from the rows, is the graph that
// graph_from_edges makes from the same edges, for any thread count.

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "domain/graph_assembly.h"

namespace bluedart::core::detail {
namespace {

struct Slot {
  SlotEnds ends;
  float length = 0;
};

// Random slots over `vertex_count` vertices, a fifth of them absent and a few loops.
std::vector<Slot> random_slots(std::uint32_t vertex_count, std::size_t count, std::uint32_t seed) {
  std::mt19937 random(seed);  // test data only
  std::uniform_int_distribution<std::uint32_t> vertex(0, vertex_count - 1);
  std::uniform_real_distribution<float> length(0.1f, 2.0f);
  std::vector<Slot> slots(count);
  for (std::size_t s = 0; s < count; ++s) {
    if (s % 5 == 3) continue;
    const std::uint32_t a = vertex(random);
    const std::uint32_t b = s % 97 == 0 ? a : vertex(random);
    slots[s] = {{a, b, true}, length(random)};
  }
  return slots;
}

TEST(GraphAssembly, SlotRowsLengthsAndFarEndsAreTheEdgesGraph) {
  constexpr std::uint32_t kVertices = 3000;
  const std::vector<Slot> slots = random_slots(kVertices, 200000, 5);
  const SurfaceGraph expected = graph_from_edges(kVertices, [&](const auto& emit) {
    for (const Slot& slot : slots) {
      if (slot.ends.present) emit(slot.ends.a, slot.ends.b, slot.length);
    }
  });
  for (const unsigned threads : {1u, 2u, 3u}) {
    SurfaceGraph graph =
        slot_rows(kVertices, slots.size(), threads, [&](std::size_t s) { return slots[s].ends; });
    fill_slot_lengths(graph, threads, [&](std::uint32_t s) { return slots[s].length; });
    resolve_slot_ends(graph, slots.size(), threads);
    EXPECT_EQ(graph.offsets, expected.offsets) << threads;
    EXPECT_EQ(graph.neighbors, expected.neighbors) << threads;
    EXPECT_EQ(graph.lengths, expected.lengths) << threads;
  }
}

}  // namespace
}  // namespace bluedart::core::detail
