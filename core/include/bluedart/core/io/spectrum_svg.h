#pragma once
/// \file A self-contained SVG picture of a Spectrum, laid out as Figure 1 of the paper: the 2-D
/// power spectrum as an image, the radially averaged power spectrum (RAPS) and the anisotropy,
/// with labelled axes and the scalar figures underneath. Opens in any browser.

#include <string>

#include "bluedart/core/analysis/spectrum.h"

namespace bluedart::core::io {

/// Options of render_spectrum_svg.
struct SpectrumSvgOptions {
  /// Title shown above the panels (escaped); empty: none.
  std::string title;
  /// Draw each run's RAPS and anisotropy faintly under the averaged curves.
  bool show_runs = true;
  /// Power mapped to white in the image (0 is black, white noise mid-grey). Range (0, 1e6].
  double power_scale = 2.0;
};

/// Renders `spectrum` (its average, and its runs when asked) as one SVG document. The image
/// is embedded as a PNG data URI, so the file stands alone. Frequencies are in 1/d_max; the
/// RAPS panel marks 1 (white noise) and f = 1/d_max. Never fails: empty curves draw empty
/// panels.
std::string render_spectrum_svg(const Spectrum& spectrum, const SpectrumSvgOptions& options = {});

}  // namespace bluedart::core::io
