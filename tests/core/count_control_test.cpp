// Count control (core/src/sampling/count_control.h) against fake throwers whose count follows a
// known law of the radius scale: convergence within the tolerance in a few passes, exact mode,
// plateaus, cancellation, a thrower that never reaches N, and next_scale on bad histories.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "sampling/count_control.h"

namespace bluedart::core::detail {
namespace {

struct FakePass {
  std::size_t count = 0;
  double scale = 0;
  std::size_t size() const { return count; }
};

// n(scale) = k / scale^power, rounded: discs in the plane have power 2.
struct PowerLawThrower {
  double k = 1000;
  double power = 2;
  int calls = 0;
  std::optional<FakePass> operator()(double scale, int pass) {
    ++calls;
    EXPECT_EQ(pass, calls);
    return FakePass{static_cast<std::size_t>(std::llround(k / std::pow(scale, power))), scale};
  }
};

TEST(CountControl, ConvergesWithinTheToleranceInFewPasses) {
  for (const double power : {1.5, 2.0, 3.0}) {
    for (const double first : {0.4, 0.9, 1.0, 1.7, 3.0}) {
      PowerLawThrower thrower{5000, power};
      const CountControlOptions options{.target_count = 2000, .count_tolerance = 0.01};
      auto result = control_count<FakePass>(options, first, thrower);
      ASSERT_TRUE(result.has_value()) << result.error().message;
      const auto n = static_cast<double>(result->chosen.count);
      EXPECT_LE(std::abs(n - 2000), 20) << "power " << power << " first " << first;
      EXPECT_LE(result->passes, 5) << "power " << power << " first " << first;
      EXPECT_EQ(result->scale, result->chosen.scale);
      EXPECT_EQ(result->history.size(), static_cast<std::size_t>(result->passes));
    }
  }
}

TEST(CountControl, FirstGuessRightIsOnePass) {
  PowerLawThrower thrower{1000, 2};
  auto result = control_count<FakePass>(CountControlOptions{.target_count = 1000}, 1.0, thrower);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->passes, 1);
  EXPECT_EQ(result->chosen.count, 1000u);
}

TEST(CountControl, ExactModeKeepsAPassAtOrAboveN) {
  for (const double first : {0.5, 1.0, 2.0}) {
    PowerLawThrower thrower{3000, 2};
    const CountControlOptions options{
        .target_count = 1000, .exact_count = true, .count_tolerance = 0.01};
    auto result = control_count<FakePass>(options, first, thrower);
    ASSERT_TRUE(result.has_value());
    EXPECT_GE(result->chosen.count, 1000u) << first;  // the sampler cuts it back to N
    EXPECT_LE(result->chosen.count, 1000u + allowed_excess(options)) << first;
  }
}

TEST(CountControl, PlateausEndWithTheSmallestSetAboveN) {
  // n(scale) jumps by 100: no pass lands within 1% of 1050; the smallest set above N is kept
  // (within 3% of N once passes stall), never one below N.
  auto thrower = [](double scale, int) -> std::optional<FakePass> {
    const double smooth = 2000 / (scale * scale);
    return FakePass{static_cast<std::size_t>(std::floor(smooth / 100) * 100), scale};
  };
  const CountControlOptions options{.target_count = 1050, .count_tolerance = 0.01};
  auto result = control_count<FakePass>(options, 1.0, thrower);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->chosen.count, 1100u);
  EXPECT_LE(result->passes, options.max_passes);
}

TEST(CountControl, NeverReachingNIsLimitExceeded) {
  int passes = 0;
  auto thrower = [&](double scale, int) -> std::optional<FakePass> {
    ++passes;
    return FakePass{std::min<std::size_t>(500, static_cast<std::size_t>(1000 / scale)), scale};
  };
  const CountControlOptions options{.target_count = 1000, .max_passes = 6};
  auto result = control_count<FakePass>(options, 1.0, thrower);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(result.error().message.find("1000"), std::string::npos);
  EXPECT_EQ(passes, 6);
}

TEST(CountControl, CancelledPassStopsAtOnce) {
  int passes = 0;
  auto thrower = [&](double scale, int pass) -> std::optional<FakePass> {
    ++passes;
    if (pass == 2) return std::nullopt;
    return FakePass{10, scale};
  };
  auto result = control_count<FakePass>(CountControlOptions{.target_count = 1000}, 1.0, thrower);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kCancelled);
  EXPECT_EQ(passes, 2);
}

TEST(CountControl, NextScaleOnBadHistories) {
  // An empty pass: the power law would ask for an infinite step; the step is at most 4x.
  const std::vector<PassCount> empty = {{1.0, 0}};
  EXPECT_DOUBLE_EQ(next_scale(empty, 1000), 0.25);
  // Far too many: at most 4x larger.
  const std::vector<PassCount> many = {{1.0, 1'000'000}};
  EXPECT_DOUBLE_EQ(next_scale(many, 10), 4.0);
  // Two passes with the same count (a plateau): the default slope -2 is kept.
  const std::vector<PassCount> flat = {{1.0, 400}, {1.1, 400}};
  EXPECT_NEAR(next_scale(flat, 1600), 1.1 * 0.5, 1e-12);
  // A count that grows with the scale (noise): the slope is clamped negative, the step goes
  // the right way (fewer samples wanted: larger scale).
  const std::vector<PassCount> wrong = {{1.0, 1000}, {1.2, 1100}};
  EXPECT_GT(next_scale(wrong, 500), 1.2);
  // A bracket: the next scale stays inside it, away from its ends.
  const std::vector<PassCount> bracket = {{1.0, 1200}, {1.3, 800}};
  const double inside = next_scale(bracket, 1000);
  EXPECT_GT(inside, 1.0);
  EXPECT_LT(inside, 1.3);
}

TEST(CountControl, AllowedExcess) {
  EXPECT_EQ(allowed_excess({.target_count = 1000, .count_tolerance = 0.01}), 10u);
  EXPECT_EQ(allowed_excess({.target_count = 50, .count_tolerance = 0.01}), 0u);
  EXPECT_EQ(allowed_excess({.target_count = 50, .exact_count = true, .count_tolerance = 0.01}), 1u);
}

}  // namespace
}  // namespace bluedart::core::detail
