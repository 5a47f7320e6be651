#include "analysis/direct_fourier.h"

#include <complex>
#include <cstddef>
#include <numbers>

namespace bluedart::core::detail {

double grid_frequency(int k, int grid_size, double max_frequency) {
  const int centre = (grid_size - 1) / 2;
  return double(k - centre) * max_frequency / double(centre);
}

std::vector<double> direct_fourier_power(std::span<const double> histogram, int bins,
                                         double bin_width, double n, int grid_size,
                                         double max_frequency) {
  using Complex = std::complex<double>;
  // phase[b * grid + k] = exp(2 pi i f_k x_b), x_b the centre of bin b (d_max units).
  std::vector<Complex> phase(std::size_t(bins) * grid_size);
  for (int b = 0; b < bins; ++b) {
    const double x = (double(b) - bins / 2.0 + 0.5) * bin_width;
    for (int k = 0; k < grid_size; ++k) {
      const double angle = 2.0 * std::numbers::pi * grid_frequency(k, grid_size, max_frequency) * x;
      phase[std::size_t(b) * grid_size + k] = Complex(std::cos(angle), std::sin(angle));
    }
  }
  // Row transform: T[bx][ky] = sum_by H[bx][by] phase[by][ky].
  std::vector<Complex> row(std::size_t(bins) * grid_size, Complex(0, 0));
  for (int bx = 0; bx < bins; ++bx) {
    Complex* out = row.data() + std::size_t(bx) * grid_size;
    for (int by = 0; by < bins; ++by) {
      const double h = histogram[std::size_t(bx) * bins + by];
      if (h == 0) continue;
      const Complex* p = phase.data() + std::size_t(by) * grid_size;
      for (int k = 0; k < grid_size; ++k) out[k] += h * p[k];
    }
  }
  // Column transform, real part: P[ky][kx] = 1 + Re(sum_bx phase[bx][kx] T[bx][ky]) / n.
  std::vector<double> power(std::size_t(grid_size) * grid_size, 0.0);
  for (int bx = 0; bx < bins; ++bx) {
    const Complex* t = row.data() + std::size_t(bx) * grid_size;
    const Complex* p = phase.data() + std::size_t(bx) * grid_size;
    for (int ky = 0; ky < grid_size; ++ky) {
      double* out = power.data() + std::size_t(ky) * grid_size;
      const double tr = t[ky].real();
      const double ti = t[ky].imag();
      for (int kx = 0; kx < grid_size; ++kx) out[kx] += p[kx].real() * tr - p[kx].imag() * ti;
    }
  }
  for (double& value : power) value = 1.0 + value / n;
  return power;
}

}  // namespace bluedart::core::detail
