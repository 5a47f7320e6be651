#pragma once
/// \file The core's one random toolkit: every seeded draw of the library goes through it, so
/// that the same seed gives the same bytes on every standard library. Private to core/src.
///
/// The generator is std::mt19937_64, whose output sequence the C++ standard fixes exactly
/// ([rand.eng.mers]; its 10000th output from the default seed is specified). The standard's
/// distributions (std::uniform_real_distribution, std::shuffle, ...) are not: their algorithms
/// differ between libraries, so none of them is used in a seeded path. The draws here are
/// defined on the engine's raw 64-bit output:
/// - unit_draw: the top 53 bits as a double in [0, 1), every value a multiple of 2^-53;
/// - symmetric_draw: (2 unit - 1) amount, in [-amount, amount);
/// - index_draw: uniform in [0, n) by rejection (x % n for raw x below the largest multiple of
///   n that fits 64 bits; a rejection has probability below n / 2^64);
/// - shuffle: Fisher-Yates from the back, element i - 1 swapped with index_draw(i).

#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <utility>

namespace bluedart::core::detail {

using RandomEngine = std::mt19937_64;

/// Uniform in [0, 1) from 53 bits of one raw draw.
inline double unit_draw(RandomEngine& random) {
  return static_cast<double>(random() >> 11) * 0x1.0p-53;
}

/// Uniform in [-amount, amount) (the dithering's shift of a split point).
inline double symmetric_draw(RandomEngine& random, double amount) {
  return (2.0 * unit_draw(random) - 1.0) * amount;
}

/// Uniform in [0, count), unbiased. \pre count >= 1.
inline std::uint64_t index_draw(RandomEngine& random, std::uint64_t count) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() / count * count;
  for (;;) {
    const std::uint64_t raw = random();
    if (raw < limit) return raw % count;
  }
}

/// Fisher-Yates shuffle of `items` in place: each permutation equally likely.
template <class T>
void shuffle(std::span<T> items, RandomEngine& random) {
  for (std::size_t i = items.size(); i > 1; --i) {
    std::swap(items[i - 1], items[index_draw(random, i)]);
  }
}

}  // namespace bluedart::core::detail
