#include "spectrum_json.h"

#include <cmath>

namespace bluedart::cli {
namespace {

nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json curve(const std::vector<double>& values) {
  nlohmann::json array = nlohmann::json::array();
  for (double value : values) array.push_back(finite_or_null(value));
  return array;
}

nlohmann::json run_to_json(const core::RunSpectrum& run, bool include_power) {
  const core::SpectrumStats& stats = run.stats;
  nlohmann::json json = {
      {"point_count", stats.point_count},
      {"d_max", finite_or_null(stats.d_max)},
      {"min_distance", finite_or_null(stats.min_distance)},
      {"rho", finite_or_null(stats.rho)},
      {"mean_nn_distance", finite_or_null(stats.mean_nn_distance)},
      {"low_frequency_energy", finite_or_null(stats.low_frequency_energy)},
      {"peak_frequency", finite_or_null(stats.peak_frequency)},
      {"peak_height", finite_or_null(stats.peak_height)},
      {"anisotropy_mean_db", finite_or_null(stats.anisotropy_mean_db)},
      {"coverage_ratio", finite_or_null(stats.coverage_ratio)},
      {"isolated_points", stats.isolated_points},
      {"raps", curve(run.raps)},
      {"anisotropy", curve(run.anisotropy_db)},
  };
  if (include_power) json["power"] = curve(run.power);
  return json;
}

}  // namespace

nlohmann::json spectrum_to_json(const core::Spectrum& spectrum, bool include_power) {
  nlohmann::json runs = nlohmann::json::array();
  for (const core::RunSpectrum& run : spectrum.runs) runs.push_back(run_to_json(run, include_power));
  const core::SpectrumReport& report = spectrum.report;
  return {
      {"grid_size", spectrum.grid_size},
      {"max_frequency", spectrum.max_frequency},
      {"frequency_unit", "1/d_max"},
      {"frequencies", curve(spectrum.frequencies)},
      {"average", run_to_json(spectrum.average, include_power)},
      {"runs", std::move(runs)},
      {"report",
       {{"surface_area", report.surface_area},
        {"subdivision_levels", report.subdivision_levels},
        {"subdivision_budget_limited", report.subdivision_budget_limited},
        {"sub_vertices", report.sub_vertices},
        {"sub_faces", report.sub_faces},
        {"components", report.components},
        {"max_surface_distance", report.max_surface_distance},
        {"setup_ms", report.setup_ms},
        {"analysis_ms", report.analysis_ms}}},
  };
}

}  // namespace bluedart::cli
