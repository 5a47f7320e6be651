#include "bluedart/server/spectrum_wire.h"

#include <cmath>

namespace bluedart::server {
namespace {

proto::Number number(double value) {
  return std::isfinite(value) ? proto::Number(value) : std::nullopt;
}

std::vector<proto::Number> numbers(const std::vector<double>& values) {
  std::vector<proto::Number> out;
  out.reserve(values.size());
  for (const double value : values) out.push_back(number(value));
  return out;
}

proto::SpectrumRun run_to_wire(const core::RunSpectrum& run, bool include_power) {
  const core::SpectrumStats& stats = run.stats;
  proto::SpectrumRun out;
  out.point_count = stats.point_count;
  out.d_max = number(stats.d_max);
  out.min_distance = number(stats.min_distance);
  out.rho = number(stats.rho);
  out.mean_nn_distance = number(stats.mean_nn_distance);
  out.low_frequency_energy = number(stats.low_frequency_energy);
  out.peak_frequency = number(stats.peak_frequency);
  out.peak_height = number(stats.peak_height);
  out.anisotropy_mean_db = number(stats.anisotropy_mean_db);
  out.coverage_ratio = number(stats.coverage_ratio);
  out.isolated_points = stats.isolated_points;
  out.raps = numbers(run.raps);
  out.anisotropy = numbers(run.anisotropy_db);
  if (include_power) out.power = numbers(run.power);
  return out;
}

}  // namespace

proto::Spectrum to_wire(const core::Spectrum& spectrum, bool include_power) {
  proto::Spectrum out;
  out.grid_size = spectrum.grid_size;
  out.max_frequency = spectrum.max_frequency;
  out.frequencies = numbers(spectrum.frequencies);
  out.average = run_to_wire(spectrum.average, include_power);
  for (const core::RunSpectrum& run : spectrum.runs) {
    out.runs.push_back(run_to_wire(run, include_power));
  }
  const core::SpectrumReport& report = spectrum.report;
  out.report.surface_area = report.surface_area;
  out.report.subdivision_levels = report.subdivision_levels;
  out.report.subdivision_budget_limited = report.subdivision_budget_limited;
  out.report.sub_vertices = report.sub_vertices;
  out.report.sub_faces = report.sub_faces;
  out.report.components = report.components;
  out.report.max_surface_distance = report.max_surface_distance;
  out.report.setup_ms = report.setup_ms;
  out.report.analysis_ms = report.analysis_ms;
  return out;
}

}  // namespace bluedart::server
