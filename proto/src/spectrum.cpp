#include "bluedart/proto/spectrum.h"

#include <nlohmann/json.hpp>

#include "json_reader.h"

namespace bluedart::proto {

nlohmann::json to_json(const Spectrum& spectrum) {
  nlohmann::json grid = nullptr;
  if (spectrum.grid_size > 0) {
    grid = {{"size", spectrum.grid_size},
            {"max_frequency", spectrum.grid_max_frequency},
            {"power", spectrum.power}};
  }
  return nlohmann::json{
      {"points", spectrum.points},
      {"runs", spectrum.runs},
      {"d_max", spectrum.d_max},
      {"rho", spectrum.rho},
      {"frequency_unit", "1/d_max"},
      {"radial",
       {{"frequency", spectrum.frequency},
        {"raps", spectrum.raps},
        {"anisotropy_db", spectrum.anisotropy_db}}},
      {"grid", grid},
  };
}

Result<Spectrum> spectrum_from_json(const nlohmann::json& json) {
  detail::ObjectReader reader(json, "");
  Spectrum spectrum;
  spectrum.points = reader.get_uint("points", true).value_or(0);
  spectrum.runs = static_cast<int>(reader.get_int("runs", true, 0, 1'000'000).value_or(0));
  spectrum.d_max = reader.get_number("d_max", true, 0).value_or(0);
  spectrum.rho = reader.get_number("rho", true, 0).value_or(0);
  const auto unit = reader.get_string("frequency_unit", true);
  if (unit && *unit != "1/d_max") {
    reader.fail("frequency_unit", "expected \"1/d_max\", got \"" + *unit + "\"");
  }
  const nlohmann::json* radial = reader.get_object("radial", true);
  const nlohmann::json* grid = reader.get_object("grid", true, true);
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());

  detail::ObjectReader radial_reader(*radial, "radial");
  spectrum.frequency = radial_reader.get_numbers("frequency", true).value_or(std::vector<double>{});
  spectrum.raps = radial_reader.get_numbers("raps", true).value_or(std::vector<double>{});
  spectrum.anisotropy_db =
      radial_reader.get_numbers("anisotropy_db", true).value_or(std::vector<double>{});
  if (radial_reader.ok() && spectrum.raps.size() != spectrum.frequency.size()) {
    radial_reader.fail("raps", "has " + std::to_string(spectrum.raps.size()) +
                                   " values, radial.frequency has " +
                                   std::to_string(spectrum.frequency.size()));
  }
  if (radial_reader.ok() && spectrum.anisotropy_db.size() != spectrum.frequency.size()) {
    radial_reader.fail("anisotropy_db", "has " + std::to_string(spectrum.anisotropy_db.size()) +
                                            " values, radial.frequency has " +
                                            std::to_string(spectrum.frequency.size()));
  }
  if (auto done = radial_reader.finish(); !done) return std::unexpected(done.error());

  if (grid != nullptr) {
    detail::ObjectReader grid_reader(*grid, "grid");
    spectrum.grid_size = static_cast<int>(grid_reader.get_int("size", true, 1, 4096).value_or(0));
    spectrum.grid_max_frequency = grid_reader.get_number("max_frequency", true, 0).value_or(0);
    spectrum.power = grid_reader.get_numbers("power", true).value_or(std::vector<double>{});
    const auto cells = static_cast<std::size_t>(spectrum.grid_size) * spectrum.grid_size;
    if (grid_reader.ok() && spectrum.power.size() != cells) {
      grid_reader.fail("power", "has " + std::to_string(spectrum.power.size()) +
                                    " values, expected size^2 = " + std::to_string(cells));
    }
    if (auto done = grid_reader.finish(); !done) return std::unexpected(done.error());
  }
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
