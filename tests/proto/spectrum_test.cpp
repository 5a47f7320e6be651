#include "bluedart/proto/spectrum.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace bluedart::proto {
namespace {

Spectrum sample_spectrum(int grid) {
  Spectrum spectrum;
  spectrum.points = 1000;
  spectrum.runs = 8;
  spectrum.d_max = 0.03;
  spectrum.rho = 0.77;
  spectrum.frequency = {0.5, 1.0, 1.5};
  spectrum.raps = {0.1, 1.8, 1.0};
  spectrum.anisotropy_db = {-3, -9.5, -10};
  spectrum.grid_size = grid;
  spectrum.grid_max_frequency = grid > 0 ? 4 : 0;
  spectrum.power.assign(static_cast<std::size_t>(grid * grid), 1.25);
  return spectrum;
}

TEST(SpectrumJson, RoundTripsWithAndWithoutGrid) {
  for (const int grid : {0, 3}) {
    const Spectrum spectrum = sample_spectrum(grid);
    const auto parsed = parse_spectrum(to_text(to_json(spectrum)));
    ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
    EXPECT_EQ(*parsed, spectrum);
  }
}

TEST(SpectrumJson, MismatchedLengthsAreNamed) {
  nlohmann::json json = to_json(sample_spectrum(0));
  json["radial"]["raps"].push_back(2.0);
  auto parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'radial.raps'"), std::string::npos);

  json = to_json(sample_spectrum(2));
  json["grid"]["power"].push_back(1.0);
  parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'grid.power'"), std::string::npos);
}

TEST(SpectrumJson, WrongTypesAndUnknownFieldsAreNamed) {
  nlohmann::json json = to_json(sample_spectrum(0));
  json["radial"]["frequency"][1] = "x";
  auto parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'radial.frequency[1]'"), std::string::npos)
      << parsed.error().message;

  json = to_json(sample_spectrum(0));
  json["frequency_unit"] = "Hz";
  EXPECT_FALSE(spectrum_from_json(json).has_value());

  json = to_json(sample_spectrum(0));
  json["colour"] = "blue";
  parsed = spectrum_from_json(json);
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'colour'"), std::string::npos);
}

}  // namespace
}  // namespace bluedart::proto
