#pragma once
// Count control (paper section 3.3, "the number of samples"): dart-throwing passes at scaled
// radius fields until a pass's count is within the tolerance of N, or in exact mode a pass of
// N..N + allowed samples can be cut back to exactly N. Private to core/src.
//
// control_count is generic over the pass: `throw_pass(scale, pass)` returns the pass's result
// (anything with size(), the sample count) or nullopt when cancelled, so tests drive it with a
// fake thrower whose count follows a known law of the scale.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/error.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core::detail {

struct CountControlOptions {
  std::size_t target_count = 1000;  // N, >= 1
  bool exact_count = false;         // keep exactly N samples, cut from a pass above N
  double count_tolerance = 0.01;    // |n - N| <= tolerance * N is accepted, [0, 0.5]
  int max_passes = 10;              // >= 1
};

// One pass: the radius scale it ran at and its count.
struct PassCount {
  double scale = 1;
  std::size_t count = 0;
};

// Accepted excess over N: floor(tolerance N), at least 1 in exact mode.
std::size_t allowed_excess(const CountControlOptions& options);

// Next radius scale from the passes so far, aiming at `target` samples: log-log interpolation
// inside a bracketing pair, power-law extrapolation outside one. \pre history not empty.
double next_scale(std::span<const PassCount> history, double target);

// First guess of the radius scale, so that count control often ends after one pass, from a
// model of the count over the domain's vertices (the refined domain's vertex areas and crease
// lengths; the paper's levels, the mean squared radius factor). `min_radius` is eq. 3's R_min.
double first_scale(const SamplingDomain& domain, std::span<const VertexClass> classes,
                   std::span<const float> radius_factor, std::span<const std::uint32_t> order,
                   std::size_t target_count, double alpha, double min_radius, bool gap_fill);

template <class PassResult>
struct CountControlled {
  PassResult chosen;  // the pass kept (not cut back yet)
  double scale = 1;   // its radius scale
  int passes = 0;     // passes run
  std::vector<PassCount> history;
};

// Runs passes from `scale` on. Errors: kCancelled (a pass returned nullopt), kLimitExceeded (no
// pass reached N within max_passes).
template <class PassResult, class ThrowPass>
Result<CountControlled<PassResult>> control_count(const CountControlOptions& options, double scale,
                                                  ThrowPass&& throw_pass) {
  const std::size_t target_count = options.target_count;
  const double target = static_cast<double>(target_count);
  const std::size_t allowed = allowed_excess(options);
  CountControlled<PassResult> result;
  std::vector<PassCount>& history = result.history;
  std::optional<PassResult> best_over;  // fewest samples with n >= N
  double best_over_scale = 1;
  bool done = false;
  for (int pass = 1; pass <= options.max_passes && !done; ++pass) {
    std::optional<PassResult> accepted = throw_pass(scale, pass);
    if (!accepted) {
      return make_error(ErrorCode::kCancelled, "sampling cancelled by the caller");
    }
    result.passes = pass;
    const std::size_t count = accepted->size();
    history.push_back({scale, count});
    if (count >= target_count && (!best_over || count < best_over->size())) {
      best_over = std::move(*accepted);
      best_over_scale = scale;
      if (best_over->size() - target_count <= allowed) {
        result.chosen = *best_over;
        result.scale = scale;
        done = true;
      }
    } else if (!options.exact_count && count < target_count && target_count - count <= allowed) {
      result.chosen = std::move(*accepted);
      result.scale = scale;
      done = true;
    }
    if (!done && best_over) {
      // A bracket narrower than 0.3% in scale will not find a better count: n(scale) jumps
      // there. Keep the smallest set above N and cut it back.
      double above_scale = 0;
      double below_scale = 1e300;
      for (const PassCount& entry : history) {
        if (entry.count >= target_count)
          above_scale = std::max(above_scale, entry.scale);
        else
          below_scale = std::min(below_scale, entry.scale);
      }
      if (below_scale < 1e300 && below_scale / above_scale < 1.003) break;
      // On regular grids n(scale) has plateaus and jumps (patch vertex sets change all at
      // once). Once passes stop making progress, cut back a set at most 3% above N.
      const bool stalled = history.size() >= 2 &&
                           history[history.size() - 1].count == history[history.size() - 2].count;
      const std::size_t cut_allowed =
          std::max(allowed, static_cast<std::size_t>(std::ceil(0.03 * target)));
      if ((stalled || pass >= 4) && best_over->size() - target_count <= cut_allowed) break;
    }
    if (!done) {
      // Exact mode aims a little above N so the pass can be cut back to exactly N.
      const double aim =
          options.exact_count ? target * (1.0 + 0.5 * options.count_tolerance) + 1 : target;
      scale = next_scale(history, aim);
      if (pass + 1 == options.max_passes && !best_over) {
        // Last chance: make sure some pass reaches N.
        double smallest = history.front().scale;
        for (const PassCount& entry : history) smallest = std::min(smallest, entry.scale);
        scale = std::min(scale, smallest * 0.7);
      }
    }
  }
  if (!done) {
    if (!best_over) {
      return make_error(ErrorCode::kLimitExceeded,
                        "could not place " + std::to_string(target_count) + " samples in " +
                            std::to_string(result.passes) + " passes (largest maximal set: " +
                            std::to_string(history.empty() ? 0 : history.back().count) +
                            "); raise max_passes or the subdivision budget");
    }
    result.chosen = std::move(*best_over);
    result.scale = best_over_scale;
  }
  return result;
}

}  // namespace bluedart::core::detail
