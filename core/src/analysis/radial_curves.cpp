#include "analysis/radial_curves.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace bluedart::core::detail {

void radial_curves(const std::vector<double>& power, int grid_size,
                   const std::vector<double>& frequencies, const SpectrumOptions& options,
                   RunSpectrum& out) {
  const int centre = (grid_size - 1) / 2;
  std::vector<double> sum(centre + 1, 0.0);
  std::vector<double> sum_squares(centre + 1, 0.0);
  std::vector<int> count(centre + 1, 0);
  for (int y = 0; y < grid_size; ++y) {
    for (int x = 0; x < grid_size; ++x) {
      const double radius = std::hypot(double(x - centre), double(y - centre));
      const int bin = int(std::lround(radius));
      if (bin < 1 || bin > centre) continue;
      const double value = power[std::size_t(y) * grid_size + x];
      sum[bin] += value;
      sum_squares[bin] += value * value;
      ++count[bin];
    }
  }
  out.raps.assign(centre, 0.0);
  out.anisotropy_db.assign(centre, 0.0);
  for (int bin = 1; bin <= centre; ++bin) {
    const double mean = sum[bin] / count[bin];
    const double variance = std::max(0.0, sum_squares[bin] / count[bin] - mean * mean);
    out.raps[bin - 1] = mean;
    double ratio = variance / (mean * mean);
    double db = ratio > 0 ? 10.0 * std::log10(ratio) : -100.0;
    if (!std::isfinite(db)) db = db > 0 ? 100.0 : -100.0;
    out.anisotropy_db[bin - 1] = std::clamp(db, -100.0, 100.0);
  }
  SpectrumStats& stats = out.stats;
  double low_sum = 0;
  int low_count = 0;
  double anisotropy_sum = 0;
  int anisotropy_count = 0;
  int peak = -1;
  for (std::size_t k = 0; k < frequencies.size(); ++k) {
    if (frequencies[k] < options.low_frequency_limit) {
      low_sum += out.raps[k];
      ++low_count;
    }
    if (frequencies[k] >= options.anisotropy_min_frequency) {
      anisotropy_sum += out.anisotropy_db[k];
      ++anisotropy_count;
    }
    if (frequencies[k] >= options.peak_min_frequency &&
        (peak < 0 || out.raps[k] > out.raps[std::size_t(peak)])) {
      peak = int(k);
    }
  }
  if (low_count == 0) {
    low_sum = out.raps.front();
    low_count = 1;
  }
  if (peak < 0) peak = int(frequencies.size()) - 1;
  stats.low_frequency_energy = low_sum / low_count;
  stats.anisotropy_mean_db = anisotropy_count > 0 ? anisotropy_sum / anisotropy_count : 0.0;
  stats.peak_frequency = frequencies[std::size_t(peak)];
  stats.peak_height = out.raps[std::size_t(peak)];
}

}  // namespace bluedart::core::detail
