// The spectrum SVG: a well-formed document with the three panels of Figure 1, labelled axes,
// and an embedded PNG whose pixels are the power spectrum (decoded here and compared).
#include "bluedart/core/io/spectrum_svg.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace bluedart::core::io {
namespace {

// A synthetic spectrum: P = |f| / max_frequency * 2 on a 17 x 17 grid, two runs.
Spectrum synthetic() {
  Spectrum spectrum;
  spectrum.grid_size = 17;
  spectrum.max_frequency = 3.0;
  const int centre = 8;
  for (int k = 1; k <= centre; ++k) spectrum.frequencies.push_back(k * 3.0 / centre);
  RunSpectrum run;
  for (int y = 0; y < 17; ++y) {
    for (int x = 0; x < 17; ++x) {
      run.power.push_back(std::hypot(x - centre, y - centre) / centre * 2.0 +
                          (y > centre ? 0.25 : 0));
    }
  }
  for (double f : spectrum.frequencies) {
    run.raps.push_back(f / 1.5);
    run.anisotropy_db.push_back(-20 + f);
  }
  run.stats.point_count = 100;
  run.stats.rho = 0.75;
  spectrum.runs = {run, run};
  spectrum.average = run;
  return spectrum;
}

std::vector<std::uint8_t> decode_base64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) continue;
    buffer = (buffer << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(std::uint8_t(buffer >> bits));
    }
  }
  return out;
}

std::uint32_t read32(const std::vector<std::uint8_t>& data, std::size_t at) {
  return (std::uint32_t(data[at]) << 24) | (std::uint32_t(data[at + 1]) << 16) |
         (std::uint32_t(data[at + 2]) << 8) | data[at + 3];
}

TEST(SpectrumSvg, PanelsAxesAndCurves) {
  const Spectrum spectrum = synthetic();
  SpectrumSvgOptions options;
  options.title = "a <title> & more";
  const std::string svg = render_spectrum_svg(spectrum, options);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const char* label :
       {"Power spectrum", "Radially averaged power spectrum", "Anisotropy", "f_x (1/d_max)",
        "f_y (1/d_max)", "frequency (1/d_max)", "RAPS", "anisotropy (dB)", "rho = 0.750"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_NE(svg.find("a &lt;title&gt; &amp; more"), std::string::npos);
  // Average + 2 runs, for RAPS and anisotropy.
  std::size_t polylines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos;
       at = svg.find("<polyline", at + 1)) {
    ++polylines;
  }
  EXPECT_EQ(polylines, 6u);
}

TEST(SpectrumSvg, EmbeddedImageIsThePowerSpectrum) {
  const Spectrum spectrum = synthetic();
  SpectrumSvgOptions options;
  options.power_scale = 4.0;
  const std::string svg = render_spectrum_svg(spectrum, options);
  const std::string marker = "data:image/png;base64,";
  const std::size_t start = svg.find(marker);
  ASSERT_NE(start, std::string::npos);
  const std::size_t end = svg.find('"', start);
  const std::vector<std::uint8_t> png =
      decode_base64(svg.substr(start + marker.size(), end - start - marker.size()));
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(read32(png, 16), 17u);  // IHDR width
  EXPECT_EQ(read32(png, 20), 17u);  // IHDR height
  // IDAT: zlib header, stored blocks; rows = filter byte + 17 grey pixels, top row = +f_y.
  const std::size_t idat = 8 + 12 + 13;
  ASSERT_EQ(std::string(png.begin() + idat + 4, png.begin() + idat + 8), "IDAT");
  std::vector<std::uint8_t> raw;
  std::size_t at = idat + 8 + 2;
  for (;;) {
    const bool last = png[at] & 1;
    const std::size_t size = png[at + 1] | (png[at + 2] << 8);
    raw.insert(raw.end(), png.begin() + at + 5, png.begin() + at + 5 + size);
    at += 5 + size;
    if (last) break;
  }
  ASSERT_EQ(raw.size(), 17u * 18u);
  for (int row = 0; row < 17; ++row) {
    EXPECT_EQ(raw[row * 18], 0);
    for (int x = 0; x < 17; ++x) {
      const double power = spectrum.average.power[std::size_t(16 - row) * 17 + x];
      const int expected = int(std::lround(255.0 * std::clamp(power / 4.0, 0.0, 1.0)));
      EXPECT_EQ(raw[row * 18 + 1 + x], expected) << row << " " << x;
    }
  }
}

TEST(SpectrumSvg, EmptySpectrumStillRenders) {
  const std::string svg = render_spectrum_svg(Spectrum{});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(svg.find("data:image/png"), std::string::npos);
}

}  // namespace
}  // namespace bluedart::core::io
