#include "bluedart/proto/spectrum.h"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace bluedart::proto {
namespace {

SpectrumRun sample_run(int grid, double rho) {
  SpectrumRun run;
  run.point_count = 1000;
  run.d_max = 0.03;
  run.min_distance = 0.023;
  run.rho = rho;
  run.mean_nn_distance = 0.9;
  run.low_frequency_energy = 0.1;
  run.peak_frequency = 1.1;
  run.peak_height = 1.9;
  run.anisotropy_mean_db = -9.5;
  run.coverage_ratio = std::nullopt;  // +inf on the core side
  run.isolated_points = 2;
  run.raps = {0.1, 1.8, std::nullopt};
  run.anisotropy = {-3, -9.5, -10};
  if (grid > 0) run.power = std::vector<Number>(static_cast<std::size_t>(grid * grid), 1.25);
  return run;
}

Spectrum sample_spectrum(int grid) {
  Spectrum spectrum;
  spectrum.grid_size = grid > 0 ? grid : 129;
  spectrum.max_frequency = 3;
  spectrum.frequencies = {0.5, 1.0, 1.5};
  spectrum.average = sample_run(grid, 0.77);
  spectrum.runs = {sample_run(grid, 0.76), sample_run(grid, 0.78)};
  spectrum.report.surface_area = 6;
  spectrum.report.subdivision_levels = 3;
  spectrum.report.sub_vertices = 1000;
  spectrum.report.sub_faces = 1996;
  spectrum.report.components = 1;
  spectrum.report.setup_ms = 12.5;
  return spectrum;
}

TEST(SpectrumJson, RoundTripsWithAndWithoutPowerAndNulls) {
  for (const int grid : {0, 3}) {
    const Spectrum spectrum = sample_spectrum(grid);
    const nlohmann::json json = to_json(spectrum);
    EXPECT_TRUE(json["average"]["coverage_ratio"].is_null());
    EXPECT_TRUE(json["average"]["raps"][2].is_null());
    EXPECT_EQ(json["frequency_unit"], "1/d_max");
    const auto parsed = parse_spectrum(to_text(json));
    ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
    EXPECT_EQ(*parsed, spectrum);
  }
}

TEST(SpectrumJson, NonFiniteNumbersTravelAsNull) {
  Spectrum spectrum = sample_spectrum(0);
  spectrum.average.coverage_ratio = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(to_json(spectrum)["average"]["coverage_ratio"].is_null());
}

TEST(SpectrumJson, MismatchedLengthsAreNamed) {
  nlohmann::json json = to_json(sample_spectrum(0));
  json["runs"][1]["raps"].push_back(2.0);
  auto parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'runs[1].raps'"), std::string::npos)
      << parsed.error().message;

  json = to_json(sample_spectrum(2));
  json["average"]["power"].push_back(1.0);
  parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'average.power'"), std::string::npos)
      << parsed.error().message;
}

TEST(SpectrumJson, WrongTypesAndUnknownFieldsAreNamed) {
  nlohmann::json json = to_json(sample_spectrum(0));
  json["average"]["anisotropy"][1] = "x";
  auto parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'average.anisotropy[1]'"), std::string::npos)
      << parsed.error().message;

  json = to_json(sample_spectrum(0));
  json["frequency_unit"] = "Hz";
  EXPECT_FALSE(spectrum_from_json(json).has_value());

  json = to_json(sample_spectrum(0));
  json["report"]["colour"] = "blue";
  parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'report.colour'"), std::string::npos);

  json = to_json(sample_spectrum(0));
  json["runs"] = 3;
  parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'runs'"), std::string::npos);

  json = to_json(sample_spectrum(0));
  json["runs"][0]["rho"] = true;
  parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'runs[0].rho'"), std::string::npos);
}

}  // namespace
}  // namespace bluedart::proto
