#include "bluedart/proto/spectrum.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "json_reader.h"

namespace bluedart::proto {
namespace {

nlohmann::json number(const Number& value) {
  return value && std::isfinite(*value) ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json numbers(const std::vector<Number>& values) {
  nlohmann::json array = nlohmann::json::array();
  for (const Number& value : values) array.push_back(number(value));
  return array;
}

nlohmann::json run_json(const SpectrumRun& run) {
  nlohmann::json json = {
      {"point_count", run.point_count},
      {"d_max", number(run.d_max)},
      {"min_distance", number(run.min_distance)},
      {"rho", number(run.rho)},
      {"mean_nn_distance", number(run.mean_nn_distance)},
      {"low_frequency_energy", number(run.low_frequency_energy)},
      {"peak_frequency", number(run.peak_frequency)},
      {"peak_height", number(run.peak_height)},
      {"anisotropy_mean_db", number(run.anisotropy_mean_db)},
      {"coverage_ratio", number(run.coverage_ratio)},
      {"isolated_points", run.isolated_points},
      {"raps", numbers(run.raps)},
      {"anisotropy", numbers(run.anisotropy)},
  };
  if (run.power) json["power"] = numbers(*run.power);
  return json;
}

// A nullable number field.
Number read_number(const nlohmann::json& object, detail::ObjectReader& reader,
                   std::string_view name) {
  if (object.is_object()) {
    const auto it = object.find(std::string(name));
    if (it != object.end() && it->is_null()) {
      reader.mark_seen(name);
      return std::nullopt;
    }
  }
  return reader.get_number(name, true);
}

// An array of nullable numbers.
std::optional<std::vector<Number>> read_numbers(const nlohmann::json& object,
                                                detail::ObjectReader& reader, std::string_view name,
                                                bool required) {
  if (!reader.ok()) return std::nullopt;
  const auto it = object.find(std::string(name));
  if (it == object.end()) {
    if (required) reader.fail(name, "missing");
    return std::nullopt;
  }
  reader.mark_seen(name);
  if (!it->is_array()) {
    reader.fail(name, "expected an array of numbers, got " + detail::describe(*it));
    return std::nullopt;
  }
  std::vector<Number> values;
  values.reserve(it->size());
  for (std::size_t i = 0; i < it->size(); ++i) {
    const nlohmann::json& item = (*it)[i];
    if (item.is_null()) {
      values.emplace_back();
    } else if (item.is_number() && std::isfinite(item.get<double>())) {
      values.emplace_back(item.get<double>());
    } else {
      reader.fail(std::string(name) + "[" + std::to_string(i) + "]",
                  "expected a number or null, got " + detail::describe(item));
      return std::nullopt;
    }
  }
  return values;
}

Result<SpectrumRun> read_run(const nlohmann::json& json, const std::string& path, std::size_t bins,
                             std::size_t cells) {
  detail::ObjectReader reader(json, path);
  SpectrumRun run;
  run.point_count = reader.get_uint("point_count", true).value_or(0);
  run.d_max = read_number(json, reader, "d_max");
  run.min_distance = read_number(json, reader, "min_distance");
  run.rho = read_number(json, reader, "rho");
  run.mean_nn_distance = read_number(json, reader, "mean_nn_distance");
  run.low_frequency_energy = read_number(json, reader, "low_frequency_energy");
  run.peak_frequency = read_number(json, reader, "peak_frequency");
  run.peak_height = read_number(json, reader, "peak_height");
  run.anisotropy_mean_db = read_number(json, reader, "anisotropy_mean_db");
  run.coverage_ratio = read_number(json, reader, "coverage_ratio");
  run.isolated_points = reader.get_uint("isolated_points", true).value_or(0);
  run.raps = read_numbers(json, reader, "raps", true).value_or(std::vector<Number>{});
  run.anisotropy = read_numbers(json, reader, "anisotropy", true).value_or(std::vector<Number>{});
  run.power = read_numbers(json, reader, "power", false);
  if (reader.ok() && run.raps.size() != bins) {
    reader.fail("raps", "has " + std::to_string(run.raps.size()) + " values, frequencies has " +
                            std::to_string(bins));
  }
  if (reader.ok() && run.anisotropy.size() != bins) {
    reader.fail("anisotropy", "has " + std::to_string(run.anisotropy.size()) +
                                  " values, frequencies has " + std::to_string(bins));
  }
  if (reader.ok() && run.power && run.power->size() != cells) {
    reader.fail("power", "has " + std::to_string(run.power->size()) +
                             " values, expected grid_size^2 = " + std::to_string(cells));
  }
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  return run;
}

}  // namespace

nlohmann::json to_json(const Spectrum& spectrum) {
  nlohmann::json runs = nlohmann::json::array();
  for (const SpectrumRun& run : spectrum.runs) runs.push_back(run_json(run));
  const SpectrumReport& report = spectrum.report;
  return nlohmann::json{
      {"grid_size", spectrum.grid_size},
      {"max_frequency", spectrum.max_frequency},
      {"frequency_unit", "1/d_max"},
      {"frequencies", numbers(spectrum.frequencies)},
      {"average", run_json(spectrum.average)},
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

Result<Spectrum> spectrum_from_json(const nlohmann::json& json) {
  detail::ObjectReader reader(json, "");
  Spectrum spectrum;
  spectrum.grid_size = static_cast<int>(reader.get_int("grid_size", true, 0, 4097).value_or(0));
  spectrum.max_frequency = reader.get_number("max_frequency", true, 0).value_or(0);
  const auto unit = reader.get_string("frequency_unit", true);
  if (unit && *unit != "1/d_max") {
    reader.fail("frequency_unit", "expected \"1/d_max\", got \"" + *unit + "\"");
  }
  spectrum.frequencies =
      read_numbers(json, reader, "frequencies", true).value_or(std::vector<Number>{});
  const nlohmann::json* average = reader.get_object("average", true);
  const nlohmann::json* report = reader.get_object("report", true);
  const bool runs_ok = reader.ok() && json.contains("runs") && json["runs"].is_array();
  if (reader.ok() && !runs_ok) {
    reader.fail("runs", json.contains("runs")
                            ? "expected an array of runs, got " + detail::describe(json["runs"])
                            : "missing");
  }
  reader.mark_seen("runs");
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());

  const std::size_t bins = spectrum.frequencies.size();
  const std::size_t cells = static_cast<std::size_t>(spectrum.grid_size) * spectrum.grid_size;
  auto averaged = read_run(*average, "average", bins, cells);
  if (!averaged) return std::unexpected(averaged.error());
  spectrum.average = std::move(*averaged);
  const nlohmann::json& runs = json["runs"];
  for (std::size_t i = 0; i < runs.size(); ++i) {
    auto run = read_run(runs[i], "runs[" + std::to_string(i) + "]", bins, cells);
    if (!run) return std::unexpected(run.error());
    spectrum.runs.push_back(std::move(*run));
  }

  detail::ObjectReader report_reader(*report, "report");
  SpectrumReport& r = spectrum.report;
  r.surface_area = report_reader.get_number("surface_area", true, 0).value_or(0);
  r.subdivision_levels =
      static_cast<int>(report_reader.get_int("subdivision_levels", true, 0, 64).value_or(0));
  r.subdivision_budget_limited =
      report_reader.get_bool("subdivision_budget_limited", true).value_or(false);
  r.sub_vertices = report_reader.get_uint("sub_vertices", true).value_or(0);
  r.sub_faces = report_reader.get_uint("sub_faces", true).value_or(0);
  r.components = report_reader.get_uint("components", true).value_or(0);
  r.max_surface_distance = report_reader.get_number("max_surface_distance", true, 0).value_or(0);
  r.setup_ms = report_reader.get_number("setup_ms", true, 0).value_or(0);
  r.analysis_ms = report_reader.get_number("analysis_ms", true, 0).value_or(0);
  if (auto done = report_reader.finish(); !done) return std::unexpected(done.error());
  return spectrum;
}

Result<Spectrum> parse_spectrum(std::string_view body) {
  const nlohmann::json json = nlohmann::json::parse(body, nullptr, false);
  if (json.is_discarded()) {
    return make_error(error_code::kInvalidArgument, "spectrum is not valid JSON");
  }
  return spectrum_from_json(json);
}

}  // namespace bluedart::proto
