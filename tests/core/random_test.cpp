// The portable random toolkit (core/src/common/random.h): fixed outputs for a seed (the
// engine's output is fixed by the standard and our draws are defined on it, so these values
// hold on every standard library), ranges, an unbiased index draw, and a shuffle that is a
// permutation, the same for the same seed.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "common/random.h"

namespace bluedart::core::detail {
namespace {

TEST(Random, FixedOutputsForASeed) {
  RandomEngine raw(42);
  EXPECT_EQ(raw(), 13930160852258120406ULL);
  RandomEngine random(42);
  EXPECT_EQ(unit_draw(random), 0.75515553295453897);
  EXPECT_EQ(unit_draw(random), 0.63903139385469743);
  EXPECT_EQ(unit_draw(random), 0.7521452007480266);
  RandomEngine indices(42);
  const std::array<std::uint64_t, 5> expected = {6, 4, 0, 2, 1};
  for (const std::uint64_t value : expected) EXPECT_EQ(index_draw(indices, 10), value);
  RandomEngine shuffled(7);
  std::vector<int> items = {0, 1, 2, 3, 4, 5, 6, 7};
  shuffle(std::span<int>(items), shuffled);
  EXPECT_EQ(items, (std::vector<int>{2, 3, 5, 6, 1, 0, 4, 7}));
}

TEST(Random, UnitDrawIsInTheHalfOpenIntervalOn53Bits) {
  RandomEngine random(1);
  for (int i = 0; i < 100000; ++i) {
    const double u = unit_draw(random);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_EQ(u * 0x1.0p53, std::floor(u * 0x1.0p53));  // a multiple of 2^-53
  }
  RandomEngine symmetric(2);
  for (int i = 0; i < 10000; ++i) {
    const double s = symmetric_draw(symmetric, 0.25);
    ASSERT_GE(s, -0.25);
    ASSERT_LT(s, 0.25);
  }
}

TEST(Random, IndexDrawIsUnbiasedOnSmallRanges) {
  // Counts per value over many draws: every value within 5 standard deviations of its mean.
  for (const std::uint64_t n : {1u, 2u, 3u, 5u, 7u, 10u}) {
    RandomEngine random(100 + n);
    constexpr int kDraws = 70000;
    std::vector<int> counts(n, 0);
    for (int i = 0; i < kDraws; ++i) {
      const std::uint64_t value = index_draw(random, n);
      ASSERT_LT(value, n);
      ++counts[value];
    }
    const double mean = static_cast<double>(kDraws) / static_cast<double>(n);
    const double sigma = std::sqrt(mean * (1.0 - 1.0 / static_cast<double>(n)));
    for (std::uint64_t v = 0; v < n; ++v) {
      EXPECT_LE(std::abs(counts[v] - mean), 5 * sigma + 1e-9) << "n " << n << " value " << v;
    }
  }
}

TEST(Random, IndexDrawCoversAHugeRange) {
  // A range just above 2^63 rejects almost half the raw draws: still in range.
  RandomEngine random(3);
  const std::uint64_t n = (std::uint64_t{1} << 63) + 12345;
  for (int i = 0; i < 1000; ++i) ASSERT_LT(index_draw(random, n), n);
}

TEST(Random, ShuffleIsAPermutationSameSeedSameOrder) {
  std::vector<int> items(1000);
  std::iota(items.begin(), items.end(), 0);
  std::vector<int> a = items;
  std::vector<int> b = items;
  std::vector<int> c = items;
  RandomEngine ra(9);
  RandomEngine rb(9);
  RandomEngine rc(10);
  shuffle(std::span<int>(a), ra);
  shuffle(std::span<int>(b), rb);
  shuffle(std::span<int>(c), rc);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a, items);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, items);
}

TEST(Random, ShuffleOfThreeGivesEveryOrderEquallyOften) {
  std::array<int, 6> counts{};
  RandomEngine random(5);
  constexpr int kRuns = 60000;
  for (int run = 0; run < kRuns; ++run) {
    std::array<int, 3> items = {0, 1, 2};
    shuffle(std::span<int>(items), random);
    int rank = 0;  // index of the permutation among the 6
    std::array<int, 3> order = {0, 1, 2};
    do {
      if (order == items) break;
      ++rank;
    } while (std::next_permutation(order.begin(), order.end()));
    ASSERT_LT(rank, 6);
    ++counts[rank];
  }
  const double mean = kRuns / 6.0;
  for (const int count : counts) EXPECT_LE(std::abs(count - mean), 5 * std::sqrt(mean));
}

}  // namespace
}  // namespace bluedart::core::detail
