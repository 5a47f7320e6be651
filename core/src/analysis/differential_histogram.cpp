#include "analysis/differential_histogram.h"

#include <cassert>
#include <numbers>

namespace bluedart::core::detail {

DifferentialHistogram::DifferentialHistogram(double d_max, const SpectrumOptions& options)
    : inverse_dmax_(1.0 / d_max),
      radius_(options.neighborhood_radius),
      flat_(radius_ * (1.0 - options.window_taper)),
      taper_scale_(radius_ > flat_ ? kTaperSamples / (radius_ - flat_) : 0.0),
      taper_(kTaperSamples + 2),
      bin_width_(1.0 / options.bins_per_dmax),
      bins_per_unit_(1.0 / bin_width_),
      half_bins_(int(std::ceil(radius_ * options.bins_per_dmax))),
      bins_(2 * half_bins_),
      partial_(std::size_t(bins_) * bins_, 0.0f),
      sums_(std::size_t(bins_) * bins_, 0) {
  for (int k = 0; k <= kTaperSamples + 1; ++k) {
    const double t = std::min(1.0, double(k) / kTaperSamples);
    taper_[k] = 0.5 * (1.0 + std::cos(std::numbers::pi * t));
  }
}

void DifferentialHistogram::flush() {
  for (std::size_t k = 0; k < sums_.size(); ++k) {
    if (partial_[k] != 0.0f) {
      sums_[k] += fixed(double(partial_[k]));
      partial_[k] = 0.0f;
    }
  }
}

void DifferentialHistogram::merge(const DifferentialHistogram& other) {
  assert(other.sums_.size() == sums_.size());
  for (std::size_t k = 0; k < sums_.size(); ++k) sums_[k] += other.sums_[k];
}

std::vector<double> DifferentialHistogram::counts() const {
  std::vector<double> out(sums_.size());
  for (std::size_t k = 0; k < sums_.size(); ++k) {
    out[k] = double(static_cast<std::int64_t>(sums_[k] + fixed(double(partial_[k])))) / kFixedScale;
  }
  return out;
}

}  // namespace bluedart::core::detail
