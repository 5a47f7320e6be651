#pragma once
// JSON form of a spectral analysis (core::Spectrum), shared by `bluedart analyze`,
// `bluedart sample --spectrum` and, later, the service's /spectrum resource.

#include <nlohmann/json.hpp>

#include "bluedart/core/spectrum.h"

namespace bluedart::cli {

/// The spectrum as one JSON object:
/// { "grid_size", "max_frequency", "frequency_unit": "1/d_max", "frequencies": [...],
///   "average": RUN, "runs": [RUN, ...], "report": {...} }
/// where RUN = { "point_count", "d_max", "min_distance", "rho", "mean_nn_distance",
///   "low_frequency_energy", "peak_frequency", "peak_height", "anisotropy_mean_db",
///   "coverage_ratio", "isolated_points", "raps": [...], "anisotropy": [...] (dB) }
/// and, when `include_power`, "power": the grid_size^2 spectrum row-major (f_y rows) in each
/// RUN. Non-finite numbers (coverage_ratio of a component without points) are null.
nlohmann::json spectrum_to_json(const core::Spectrum& spectrum, bool include_power = false);

}  // namespace bluedart::cli
