// The spectrum's one wire mapping (CLI and service): the fields promised per run and averaged,
// non-finite numbers as null, power grids only on request, and the strict reader reads back
// exactly what was written.
#include "bluedart/server/spectrum_wire.h"

#include <gtest/gtest.h>

#include <limits>

#include <nlohmann/json.hpp>

namespace bluedart::server {
namespace {

core::Spectrum two_runs() {
  core::Spectrum spectrum;
  spectrum.grid_size = 17;
  spectrum.max_frequency = 3;
  spectrum.frequencies = {0.375, 0.75, 1.125};
  core::RunSpectrum run;
  run.power.assign(17 * 17, 1.0);
  run.raps = {0.1, 0.9, 1.6};
  run.anisotropy_db = {-20, -21, -22};
  run.stats.point_count = 10;
  run.stats.rho = 0.7;
  run.stats.coverage_ratio = std::numeric_limits<double>::infinity();
  spectrum.runs = {run, run};
  spectrum.runs[1].stats.rho = 0.8;
  spectrum.average = run;
  spectrum.average.stats.rho = 0.75;
  spectrum.report.sub_vertices = 1234;
  return spectrum;
}

TEST(SpectrumWire, FieldsPerRunAndAveraged) {
  const nlohmann::json json = proto::to_json(to_wire(two_runs()));
  ASSERT_EQ(json["frequencies"].size(), 3u);
  ASSERT_EQ(json["runs"].size(), 2u);
  for (const nlohmann::json& run : {json["average"], json["runs"][0], json["runs"][1]}) {
    for (const char* field :
         {"rho", "mean_nn_distance", "low_frequency_energy", "peak_frequency", "peak_height",
          "anisotropy_mean_db", "coverage_ratio", "raps", "anisotropy", "point_count"}) {
      EXPECT_TRUE(run.contains(field)) << field;
    }
    EXPECT_EQ(run["raps"].size(), 3u);
    EXPECT_EQ(run["anisotropy"].size(), 3u);
    EXPECT_TRUE(run["coverage_ratio"].is_null());
    EXPECT_FALSE(run.contains("power"));
  }
  EXPECT_DOUBLE_EQ(json["average"]["rho"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(json["runs"][1]["rho"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(json["runs"][0]["raps"][2].get<double>(), 1.6);
  EXPECT_EQ(json["frequency_unit"], "1/d_max");
  EXPECT_EQ(json["report"]["sub_vertices"], 1234);
}

TEST(SpectrumWire, PowerOnRequest) {
  const nlohmann::json json = proto::to_json(to_wire(two_runs(), true));
  EXPECT_EQ(json["average"]["power"].size(), 17u * 17u);
  EXPECT_EQ(json["runs"][0]["power"].size(), 17u * 17u);
}

TEST(SpectrumWire, ReadsBackAsWritten) {
  for (const bool power : {false, true}) {
    const proto::Spectrum wire = to_wire(two_runs(), power);
    const auto read = proto::spectrum_from_json(proto::to_json(wire));
    ASSERT_TRUE(read.has_value()) << read.error().message;
    EXPECT_EQ(*read, wire);
  }
}

}  // namespace
}  // namespace bluedart::server
