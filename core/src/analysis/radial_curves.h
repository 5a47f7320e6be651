#pragma once
// Radial curves of a 2-D power spectrum (paper section 4): RAPS(f) = mean of P over the
// annulus |f|, anisotropy(f) = 10 log10(variance / mean^2) over it, and the scalar figures
// read off them. Private to core/src.

#include <vector>

#include "bluedart/core/analysis/spectrum.h"

namespace bluedart::core::detail {

/// Fills out.raps, out.anisotropy_db (clamped to [-100, 100] dB) and the spectral scalars of
/// out.stats (low_frequency_energy, peak_frequency, peak_height, anisotropy_mean_db) from
/// `power` (grid_size^2, row-major). Annulus k holds the grid cells whose distance to the
/// centre rounds to k, k = 1..(grid_size-1)/2; `frequencies` are their centres (1/d_max).
void radial_curves(const std::vector<double>& power, int grid_size,
                   const std::vector<double>& frequencies, const SpectrumOptions& options,
                   RunSpectrum& out);

}  // namespace bluedart::core::detail
