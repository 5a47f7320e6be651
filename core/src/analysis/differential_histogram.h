#pragma once
// The differential histogram of one run (paper section 4, Wei & Wang's DDA): for a point i
// and a point or surface sample y within the truncation radius r, the 2-D vector of geodesic
// length d along the projection of y - p_i onto i's tangent plane, weighted by the window
// w(d) (1 up to (1 - window_taper) r, raised cosine to 0 at r), added into a fine square
// histogram of bins_per_dmax bins per d_max. Weights are added into float bins (half the
// cache footprint of the hot adds); flush() moves them into fixed-point sums (multiples of
// 2^-32, wrapping 64-bit integers), where adding is exact and associative. Callers flush after
// fixed groups of points (the analysis's tasks), so histograms filled by several threads in
// any order and merged give the same bits as one filled alone. Private to core/src.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "analysis/point_location.h"
#include "bluedart/core/analysis/spectrum.h"

namespace bluedart::core::detail {

class DifferentialHistogram {
 public:
  /// Histogram for a run with spacing `d_max` (mesh units); the radius, taper and bins come
  /// from `options` (validated).
  DifferentialHistogram(double d_max, const SpectrumOptions& options);

  /// Window w at geodesic distance `distance` (mesh units): 1 inside the flat part, the
  /// raised cosine (tabulated, linearly interpolated) over the taper, 0 from r on.
  double window(double distance) const {
    const double d = distance * inverse_dmax_;
    if (d <= flat_) return 1.0;
    if (d >= radius_) return 0.0;
    const double t = (d - flat_) * taper_scale_;
    const int k = int(t);
    return taper_[k] + (t - k) * (taper_[k + 1] - taper_[k]);
  }

  /// Adds `weight` at the differential from `from` to `to` with geodesic length `length`
  /// (mesh units): direction projected onto from's tangent frame, length kept; a zero
  /// projection goes along the first tangent.
  void add(const LocatedPoint& from, const Eigen::Vector3d& to, double length, double weight) {
    const Eigen::Vector3d delta = to - from.position;
    const double x = delta.dot(from.tangent_u);
    const double y = delta.dot(from.tangent_v);
    const double norm_squared = x * x + y * y;
    const double scaled = length * inverse_dmax_;
    if (norm_squared > 0) {
      const double factor = scaled / std::sqrt(norm_squared);
      add_at(x * factor, y * factor, weight);
    } else {
      add_at(scaled, 0.0, weight);
    }
  }

  /// Moves the float bins into the exact sums (each rounded to a multiple of 2^-32) and
  /// clears them.
  void flush();

  /// Adds the exact sums of `other` (same d_max and options) to this one's, exactly.
  void merge(const DifferentialHistogram& other);

  /// bins x bins sums (exact sums plus the float bins not flushed yet), bin (bx, by) at
  /// [bx * bins + by]; bin b's centre is at (b - bins / 2 + 0.5) * bin_width() (d_max units)
  /// on its axis.
  std::vector<double> counts() const;
  int bins() const { return bins_; }
  double bin_width() const { return bin_width_; }  ///< d_max units

 private:
  static constexpr int kTaperSamples = 1024;
  static constexpr double kFixedScale = 4294967296.0;  // 2^32 units per weight 1
  void add_at(double x, double y, double weight) {     // x, y in d_max units
    const int bx = std::clamp(int(std::floor(x * bins_per_unit_)) + half_bins_, 0, bins_ - 1);
    const int by = std::clamp(int(std::floor(y * bins_per_unit_)) + half_bins_, 0, bins_ - 1);
    partial_[std::size_t(bx) * bins_ + by] += static_cast<float>(weight);
  }
  // Rounds half away from zero; sums wrap (unsigned), which keeps them associative.
  static std::uint64_t fixed(double value) {
    const double scaled = value * kFixedScale;
    return static_cast<std::uint64_t>(
        static_cast<std::int64_t>(scaled + (scaled < 0 ? -0.5 : 0.5)));
  }

  double inverse_dmax_;
  double radius_;       // r, d_max units
  double flat_;         // (1 - window_taper) r
  double taper_scale_;  // taper samples per d_max unit
  std::vector<double> taper_;
  double bin_width_;  // d_max units
  double bins_per_unit_;
  int half_bins_;
  int bins_;
  std::vector<float> partial_;
  std::vector<std::uint64_t> sums_;
};

}  // namespace bluedart::core::detail
