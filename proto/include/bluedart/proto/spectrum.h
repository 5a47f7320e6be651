#pragma once
/// \file The spectrum document of `GET /v1/jobs/{id}/spectrum`: Wei & Wang differential domain
/// analysis of the produced points (paper section 4), averaged over `runs` runs. Frequencies are
/// in units of 1/d_max, d_max = sqrt(2|M| / (sqrt(3) n)); white noise has a flat RAPS of 1.

#include <cstdint>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::proto {

/// Power spectrum, RAPS and anisotropy of one point set.
struct Spectrum {
  std::uint64_t points = 0;            ///< n, points analysed
  int runs = 0;                        ///< independent runs averaged (K)
  double d_max = 0;                    ///< mesh units
  double rho = 0;                      ///< relative radius d_min / d_max
  std::vector<double> frequency;       ///< radial bin centres, units of 1/d_max, increasing
  std::vector<double> raps;            ///< radially averaged power per bin (same length)
  std::vector<double> anisotropy_db;   ///< radial variance / mean^2 per bin, dB (same length)
  int grid_size = 0;                   ///< side of the 2-D power grid (0: grid not included)
  double grid_max_frequency = 0;       ///< grid spans [-max, max]^2 in 1/d_max
  std::vector<double> power;           ///< grid_size^2 values, row-major, y outer

  friend bool operator==(const Spectrum&, const Spectrum&) = default;
};

/// JSON of a spectrum: `{"points","runs","d_max","rho","frequency_unit":"1/d_max",
/// "radial":{"frequency":[...],"raps":[...],"anisotropy_db":[...]},
/// "grid":{"size","max_frequency","power":[...]}}` (grid null when size is 0).
nlohmann::json to_json(const Spectrum& spectrum);
/// Reads a spectrum document strictly; array lengths must agree (errors name the field).
Result<Spectrum> spectrum_from_json(const nlohmann::json& json);
/// Parses a spectrum body text.
Result<Spectrum> parse_spectrum(std::string_view body);

}  // namespace bluedart::proto
