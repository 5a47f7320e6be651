// The analysis's transform pieces against analytic values: the frequency grid, the separable
// direct Fourier sum of known histograms, the radial curves of known power grids, and the
// window and binning of the differential histogram.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "analysis/differential_histogram.h"
#include "analysis/direct_fourier.h"
#include "analysis/point_location.h"
#include "analysis/radial_curves.h"
#include "bluedart/core/analysis/spectrum.h"

namespace bluedart::core {
namespace {

constexpr int kGrid = 17;
constexpr double kMaxFrequency = 3.0;

double bin_centre(int b, int bins, double bin_width) {
  return (double(b) - bins / 2.0 + 0.5) * bin_width;
}

TEST(SpectrumFourier, GridFrequenciesSpanPlusMinusTheMaximum) {
  EXPECT_EQ(detail::grid_frequency(0, kGrid, kMaxFrequency), -kMaxFrequency);
  EXPECT_EQ(detail::grid_frequency((kGrid - 1) / 2, kGrid, kMaxFrequency), 0.0);
  EXPECT_EQ(detail::grid_frequency(kGrid - 1, kGrid, kMaxFrequency), kMaxFrequency);
  EXPECT_DOUBLE_EQ(detail::grid_frequency(9, kGrid, kMaxFrequency), kMaxFrequency / 8);
}

TEST(SpectrumFourier, EmptyHistogramIsFlatAtOne) {
  const int bins = 12;
  const std::vector<double> histogram(bins * bins, 0.0);
  const auto power =
      detail::direct_fourier_power(histogram, bins, 0.25, 10.0, kGrid, kMaxFrequency);
  ASSERT_EQ(power.size(), std::size_t(kGrid) * kGrid);
  for (double value : power) EXPECT_EQ(value, 1.0);
}

// H = h at bin (bx, by) and h2 at (bx2, by2): P = 1 + (1/n) sum h cos(2 pi (fx x + fy y)).
TEST(SpectrumFourier, TwoBinsGiveTheirCosines) {
  const int bins = 16;
  const double bin_width = 0.125;
  const double n = 7.0;
  std::vector<double> histogram(bins * bins, 0.0);
  const int bx = 3, by = 11, bx2 = 9, by2 = 0;
  const double h = 2.5, h2 = -0.75;
  histogram[bx * bins + by] = h;
  histogram[bx2 * bins + by2] = h2;
  const auto power =
      detail::direct_fourier_power(histogram, bins, bin_width, n, kGrid, kMaxFrequency);
  for (int ky = 0; ky < kGrid; ++ky) {
    for (int kx = 0; kx < kGrid; ++kx) {
      const double fx = detail::grid_frequency(kx, kGrid, kMaxFrequency);
      const double fy = detail::grid_frequency(ky, kGrid, kMaxFrequency);
      const auto term = [&](int x_bin, int y_bin, double weight) {
        return weight * std::cos(2.0 * std::numbers::pi *
                                 (fx * bin_centre(x_bin, bins, bin_width) +
                                  fy * bin_centre(y_bin, bins, bin_width)));
      };
      const double expected = 1.0 + (term(bx, by, h) + term(bx2, by2, h2)) / n;
      EXPECT_NEAR(power[std::size_t(ky) * kGrid + kx], expected, 1e-12)
          << "kx " << kx << " ky " << ky;
    }
  }
  // f = 0 sums the weights.
  const std::size_t centre = (kGrid - 1) / 2;
  EXPECT_NEAR(power[centre * kGrid + centre], 1.0 + (h + h2) / n, 1e-12);
}

TEST(SpectrumRadialCurves, ConstantPowerIsFlatAndIsotropic) {
  SpectrumOptions options;
  options.max_frequency = kMaxFrequency;
  std::vector<double> frequencies;
  for (int k = 1; k <= (kGrid - 1) / 2; ++k) {
    frequencies.push_back(detail::grid_frequency((kGrid - 1) / 2 + k, kGrid, kMaxFrequency));
  }
  const std::vector<double> power(kGrid * kGrid, 1.5);
  RunSpectrum out;
  detail::radial_curves(power, kGrid, frequencies, options, out);
  ASSERT_EQ(out.raps.size(), frequencies.size());
  for (double value : out.raps) EXPECT_DOUBLE_EQ(value, 1.5);
  for (double value : out.anisotropy_db) EXPECT_EQ(value, -100.0);  // zero variance
  EXPECT_DOUBLE_EQ(out.stats.low_frequency_energy, 1.5);
  EXPECT_DOUBLE_EQ(out.stats.peak_height, 1.5);
  EXPECT_EQ(out.stats.anisotropy_mean_db, -100.0);
}

TEST(SpectrumRadialCurves, RingGivesItsPeakAndAnisotropy) {
  SpectrumOptions options;
  options.max_frequency = kMaxFrequency;
  const int centre = (kGrid - 1) / 2;
  std::vector<double> frequencies;
  for (int k = 1; k <= centre; ++k) {
    frequencies.push_back(detail::grid_frequency(centre + k, kGrid, kMaxFrequency));
  }
  // P = 1 everywhere but 3 on the annulus of radius 5 and, on annulus 2, 2 on the +x axis only.
  std::vector<double> power(kGrid * kGrid, 1.0);
  std::size_t ring_cells = 0;
  std::size_t annulus2_cells = 0;
  for (int y = 0; y < kGrid; ++y) {
    for (int x = 0; x < kGrid; ++x) {
      const int ring = int(std::lround(std::hypot(double(x - centre), double(y - centre))));
      if (ring == 5) {
        power[y * kGrid + x] = 3.0;
        ++ring_cells;
      }
      if (ring == 2) ++annulus2_cells;
    }
  }
  power[centre * kGrid + centre + 2] = 2.0;
  RunSpectrum out;
  detail::radial_curves(power, kGrid, frequencies, options, out);
  EXPECT_GT(ring_cells, 0u);
  EXPECT_DOUBLE_EQ(out.raps[4], 3.0);
  EXPECT_DOUBLE_EQ(out.stats.peak_frequency, frequencies[4]);
  EXPECT_DOUBLE_EQ(out.stats.peak_height, 3.0);
  // Annulus 2: one cell at 2, the others at 1.
  const double m = double(annulus2_cells);
  const double mean = (m + 1.0) / m;
  const double variance = (m + 3.0) / m - mean * mean;
  EXPECT_NEAR(out.raps[1], mean, 1e-12);
  EXPECT_NEAR(out.anisotropy_db[1], 10.0 * std::log10(variance / (mean * mean)), 1e-9);
}

TEST(SpectrumDifferentialHistogram, WindowIsFlatThenRaisedCosine) {
  SpectrumOptions options;
  options.neighborhood_radius = 3.0;
  options.window_taper = 0.5;
  const double d_max = 2.0;
  const detail::DifferentialHistogram histogram(d_max, options);
  EXPECT_EQ(histogram.window(0.0), 1.0);
  EXPECT_EQ(histogram.window(1.5 * d_max), 1.0);  // end of the flat part
  EXPECT_EQ(histogram.window(3.0 * d_max), 0.0);  // r
  EXPECT_EQ(histogram.window(4.0 * d_max), 0.0);
  for (double t = 0.0; t <= 1.0; t += 0.0625) {
    const double d = (1.5 + 1.5 * t) * d_max;
    EXPECT_NEAR(histogram.window(d), 0.5 * (1.0 + std::cos(std::numbers::pi * t)), 2e-6) << t;
  }
}

TEST(SpectrumDifferentialHistogram, DifferentialLandsInItsBin) {
  SpectrumOptions options;
  options.neighborhood_radius = 2.0;
  options.bins_per_dmax = 8;
  const double d_max = 0.5;
  detail::DifferentialHistogram histogram(d_max, options);
  ASSERT_EQ(histogram.bins(), 32);
  EXPECT_DOUBLE_EQ(histogram.bin_width(), 0.125);
  detail::LocatedPoint from;
  from.position = Eigen::Vector3d(1, 1, 1);
  from.tangent_u = Eigen::Vector3d(1, 0, 0);
  from.tangent_v = Eigen::Vector3d(0, 1, 0);
  // Direction (3, 4) projected, geodesic length 0.6 = 1.2 d_max: (0.72, 0.96) d_max.
  histogram.add(from, Eigen::Vector3d(1.3, 1.4, 5.0), 0.6, 0.5);
  const int bx = int(std::floor(0.72 * 8)) + 16;
  const int by = int(std::floor(0.96 * 8)) + 16;
  double total = 0;
  for (double count : histogram.counts()) total += count;
  EXPECT_EQ(total, 0.5);
  EXPECT_EQ(histogram.counts()[std::size_t(bx) * 32 + by], 0.5);
  // A differential with no tangential part goes along u.
  histogram.add(from, Eigen::Vector3d(1, 1, 3), 0.25, -1.0);
  EXPECT_EQ(histogram.counts()[std::size_t(4 + 16) * 32 + 16], -1.0);
}

}  // namespace
}  // namespace bluedart::core
