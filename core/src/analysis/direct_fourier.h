#pragma once
// The power spectrum of a differential histogram on the analysis's frequency grid, by a
// separable direct Fourier sum (paper appendix A): exact at every grid frequency, with no
// periodicity or zero-padding assumption of an FFT. Private to core/src.

#include <span>
#include <vector>

namespace bluedart::core::detail {

/// Frequency of grid index k in [0, grid_size) (units 1/d_max): (k - centre) * max_frequency /
/// centre, centre = (grid_size - 1) / 2. Precondition: grid_size odd, >= 3.
double grid_frequency(int k, int grid_size, double max_frequency);

/// P(fx, fy) = 1 + (1/n) sum_b H_b cos(2 pi (fx x_b + fy y_b)) on the grid_size^2 grid,
/// row-major (power[ky * grid_size + kx]), for the `bins` x `bins` histogram H
/// (H[bx * bins + by]) whose bin b has its centre at x_b = (b - bins / 2 + 0.5) * bin_width
/// (d_max units) on each axis. `n` is the run's point count (> 0).
std::vector<double> direct_fourier_power(std::span<const double> histogram, int bins,
                                         double bin_width, double n, int grid_size,
                                         double max_frequency);

}  // namespace bluedart::core::detail
