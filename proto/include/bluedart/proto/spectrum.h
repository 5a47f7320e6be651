#pragma once
/// \file The spectrum document of `GET /v1/jobs/{id}/spectrum`: Wei & Wang differential domain
/// analysis of the job's points (paper section 4), `runs` runs averaged. The same JSON as
/// `bluedart analyze --json` and `bluedart sample --spectrum` write locally. Frequencies are in
/// units of 1/d_max, d_max = sqrt(2|M| / (sqrt(3) n)); white noise has a flat RAPS of 1.
/// Numbers that are not finite (a coverage ratio of +inf) travel as null (nullopt here).

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::proto {

/// A number that may be null on the wire.
using Number = std::optional<double>;

/// Figures and curves of one run, or of the average of the runs. Lengths in units of d_max
/// unless said otherwise.
struct SpectrumRun {
  std::uint64_t point_count = 0;
  Number d_max;                 ///< mesh units
  Number min_distance;          ///< geodesic d_min, mesh units
  Number rho;                   ///< d_min / d_max
  Number mean_nn_distance;      ///< mean geodesic nearest-neighbour distance / d_max
  Number low_frequency_energy;  ///< mean RAPS at low frequencies (white noise: 1)
  Number peak_frequency;        ///< frequency of the RAPS maximum, 1/d_max
  Number peak_height;           ///< RAPS at the peak
  Number anisotropy_mean_db;    ///< mean anisotropy, dB
  Number coverage_ratio;        ///< largest distance to the nearest point over d_min
  std::uint64_t isolated_points = 0;
  std::vector<Number> raps;                  ///< per radial bin (Spectrum::frequencies)
  std::vector<Number> anisotropy;            ///< per radial bin, dB
  std::optional<std::vector<Number>> power;  ///< grid_size^2 values, row-major, when included

  friend bool operator==(const SpectrumRun&, const SpectrumRun&) = default;
};

/// What the analysis ran on.
struct SpectrumReport {
  double surface_area = 0;
  int subdivision_levels = 0;
  bool subdivision_budget_limited = false;
  std::uint64_t sub_vertices = 0;
  std::uint64_t sub_faces = 0;
  std::uint64_t components = 0;
  double max_surface_distance = 0;  ///< mesh units
  double setup_ms = 0;
  double analysis_ms = 0;

  friend bool operator==(const SpectrumReport&, const SpectrumReport&) = default;
};

/// The spectrum document.
struct Spectrum {
  int grid_size = 0;                ///< frequency samples per axis of the 2-D grid
  double max_frequency = 0;         ///< 1/d_max
  std::vector<Number> frequencies;  ///< radial bin centres, 1/d_max
  SpectrumRun average;              ///< the runs averaged
  std::vector<SpectrumRun> runs;    ///< one per run, run 0 = the job's points
  SpectrumReport report;

  friend bool operator==(const Spectrum&, const Spectrum&) = default;
};

/// JSON of a spectrum: `{"grid_size", "max_frequency", "frequency_unit": "1/d_max",
/// "frequencies": [...], "average": RUN, "runs": [RUN...], "report": {...}}`.
nlohmann::json to_json(const Spectrum& spectrum);
/// Reads a spectrum document strictly: curve lengths must match `frequencies`, `power` must
/// have grid_size^2 values; errors name the field path ("runs[2].raps").
Result<Spectrum> spectrum_from_json(const nlohmann::json& json);
/// Parses a spectrum body text.
Result<Spectrum> parse_spectrum(std::string_view body);

}  // namespace bluedart::proto
