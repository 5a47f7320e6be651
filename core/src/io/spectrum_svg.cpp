#include "bluedart/core/io/spectrum_svg.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace bluedart::core::io {
namespace {

// --- A minimal PNG writer: 8-bit greyscale, zlib "stored" blocks (no compression library).

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(std::uint8_t(value >> shift));
}

void chunk(std::vector<std::uint8_t>& png, const char* type,
           const std::vector<std::uint8_t>& data) {
  put32(png, std::uint32_t(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png.insert(png.end(), body.begin(), body.end());
  put32(png, crc32(body.data(), body.size()));
}

// Greyscale image, row-major from the top row.
std::vector<std::uint8_t> encode_png(const std::vector<std::uint8_t>& pixels, int width,
                                     int height) {
  std::vector<std::uint8_t> raw;
  raw.reserve(std::size_t(width + 1) * height);
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    raw.insert(raw.end(), pixels.begin() + std::size_t(y) * width,
               pixels.begin() + std::size_t(y + 1) * width);
  }
  std::vector<std::uint8_t> zlib{0x78, 0x01};
  for (std::size_t offset = 0; offset < raw.size() || offset == 0;) {
    const std::size_t size = std::min<std::size_t>(65535, raw.size() - offset);
    const bool last = offset + size >= raw.size();
    zlib.push_back(last ? 1 : 0);
    zlib.push_back(std::uint8_t(size & 0xff));
    zlib.push_back(std::uint8_t(size >> 8));
    zlib.push_back(std::uint8_t(~size & 0xff));
    zlib.push_back(std::uint8_t((~size >> 8) & 0xff));
    zlib.insert(zlib.end(), raw.begin() + offset, raw.begin() + offset + size);
    offset += size;
    if (last) break;
  }
  std::uint32_t a = 1, b = 0;  // Adler-32
  for (std::uint8_t byte : raw) {
    a = (a + byte) % 65521;
    b = (b + a) % 65521;
  }
  put32(zlib, (b << 16) | a);

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> header;
  put32(header, std::uint32_t(width));
  put32(header, std::uint32_t(height));
  header.insert(header.end(), {8, 0, 0, 0, 0});  // 8-bit greyscale, no interlace
  chunk(png, "IHDR", header);
  chunk(png, "IDAT", zlib);
  chunk(png, "IEND", {});
  return png;
}

std::string base64(const std::vector<std::uint8_t>& data) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t(data[i]) << 16) |
                            (i + 1 < data.size() ? std::uint32_t(data[i + 1]) << 8 : 0) |
                            (i + 2 < data.size() ? std::uint32_t(data[i + 2]) : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < data.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

// --- SVG helpers.

std::string number(double value, int digits = 2) {
  if (!std::isfinite(value)) return value > 0 ? "inf" : (value < 0 ? "-inf" : "nan");
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

struct Panel {
  double left, top, width, height;  // plot area, SVG units
  double x0, x1, y0, y1;            // data range
  double x(double value) const { return left + (value - x0) / (x1 - x0) * width; }
  double y(double value) const { return top + height - (value - y0) / (y1 - y0) * height; }
};

std::string text(double x, double y, const std::string& content, const char* anchor = "middle",
                 int size = 13, const char* extra = "") {
  return "<text x=\"" + number(x, 1) + "\" y=\"" + number(y, 1) + "\" font-size=\"" +
         std::to_string(size) + "\" text-anchor=\"" + anchor + "\"" + extra + ">" +
         escape(content) + "</text>\n";
}

// Ticks at multiples of `step` within [low, high].
std::vector<double> ticks(double low, double high, double step) {
  std::vector<double> out;
  for (double t = std::ceil(low / step - 1e-9) * step; t <= high + 1e-9; t += step) {
    out.push_back(std::abs(t) < 1e-12 ? 0.0 : t);
  }
  return out;
}

double nice_step(double span, int wanted) {
  const double raw = span / std::max(1, wanted);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double factor : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (factor * magnitude >= raw) return factor * magnitude;
  }
  return 10 * magnitude;
}

std::string axes(const Panel& panel, const std::string& x_label, const std::string& y_label,
                 double x_step, double y_step, bool grid) {
  std::string svg;
  svg += "<rect x=\"" + number(panel.left, 1) + "\" y=\"" + number(panel.top, 1) + "\" width=\"" +
         number(panel.width, 1) + "\" height=\"" + number(panel.height, 1) +
         "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (double t : ticks(panel.x0, panel.x1, x_step)) {
    const double x = panel.x(t);
    if (grid) {
      svg += "<line x1=\"" + number(x, 1) + "\" y1=\"" + number(panel.top, 1) + "\" x2=\"" +
             number(x, 1) + "\" y2=\"" + number(panel.top + panel.height, 1) +
             "\" stroke=\"#ddd\"/>\n";
    }
    svg += "<line x1=\"" + number(x, 1) + "\" y1=\"" + number(panel.top + panel.height, 1) +
           "\" x2=\"" + number(x, 1) + "\" y2=\"" + number(panel.top + panel.height + 5, 1) +
           "\" stroke=\"#333\"/>\n";
    svg += text(x, panel.top + panel.height + 18, number(t, x_step < 1 ? 1 : 0), "middle", 11);
  }
  for (double t : ticks(panel.y0, panel.y1, y_step)) {
    const double y = panel.y(t);
    if (grid) {
      svg += "<line x1=\"" + number(panel.left, 1) + "\" y1=\"" + number(y, 1) + "\" x2=\"" +
             number(panel.left + panel.width, 1) + "\" y2=\"" + number(y, 1) +
             "\" stroke=\"#ddd\"/>\n";
    }
    svg += "<line x1=\"" + number(panel.left - 5, 1) + "\" y1=\"" + number(y, 1) + "\" x2=\"" +
           number(panel.left, 1) + "\" y2=\"" + number(y, 1) + "\" stroke=\"#333\"/>\n";
    svg += text(panel.left - 8, y + 4, number(t, y_step < 1 ? 1 : 0), "end", 11);
  }
  svg += text(panel.left + panel.width / 2, panel.top + panel.height + 36, x_label);
  const double label_x = panel.left - 42;
  const double label_y = panel.top + panel.height / 2;
  svg += "<text x=\"" + number(label_x, 1) + "\" y=\"" + number(label_y, 1) +
         "\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 " + number(label_x, 1) +
         " " + number(label_y, 1) + ")\">" + escape(y_label) + "</text>\n";
  return svg;
}

std::string polyline(const Panel& panel, const std::vector<double>& xs,
                     const std::vector<double>& ys, const char* style) {
  std::string points;
  for (std::size_t k = 0; k < xs.size() && k < ys.size(); ++k) {
    if (!std::isfinite(ys[k])) continue;
    const double y = std::clamp(ys[k], panel.y0, panel.y1);
    points += number(panel.x(xs[k]), 1) + "," + number(panel.y(y), 1) + " ";
  }
  return "<polyline fill=\"none\" " + std::string(style) + " points=\"" + points + "\"/>\n";
}

std::string dashed(const Panel& panel, double x0, double y0, double x1, double y1,
                   const char* colour) {
  return "<line x1=\"" + number(panel.x(x0), 1) + "\" y1=\"" + number(panel.y(y0), 1) + "\" x2=\"" +
         number(panel.x(x1), 1) + "\" y2=\"" + number(panel.y(y1), 1) + "\" stroke=\"" + colour +
         "\" stroke-dasharray=\"5,4\"/>\n";
}

}  // namespace

std::string render_spectrum_svg(const Spectrum& spectrum, const SpectrumSvgOptions& options) {
  constexpr double kWidth = 1260;
  constexpr double kHeight = 470;
  const double scale = options.power_scale > 0 ? options.power_scale : 2.0;
  const RunSpectrum& average = spectrum.average;
  const double f_max = spectrum.max_frequency > 0 ? spectrum.max_frequency : 1.0;
  const double top = options.title.empty() ? 30 : 55;

  std::string svg;
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(kWidth, 0) + "\" height=\"" +
         number(kHeight, 0) + "\" viewBox=\"0 0 " + number(kWidth, 0) + " " + number(kHeight, 0) +
         "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!options.title.empty()) svg += text(kWidth / 2, 30, options.title, "middle", 17);

  // Panel 1: the power spectrum image, f = 0 in the centre, fy up.
  const Panel image{70, top, 320, 320, -f_max, f_max, -f_max, f_max};
  const int grid = spectrum.grid_size;
  if (grid > 0 && average.power.size() == std::size_t(grid) * grid) {
    std::vector<std::uint8_t> pixels(std::size_t(grid) * grid);
    for (int row = 0; row < grid; ++row) {
      const int iy = grid - 1 - row;
      for (int ix = 0; ix < grid; ++ix) {
        const double value = average.power[std::size_t(iy) * grid + ix] / scale;
        pixels[std::size_t(row) * grid + ix] =
            std::uint8_t(std::lround(255.0 * std::clamp(value, 0.0, 1.0)));
      }
    }
    svg += "<image x=\"" + number(image.left, 1) + "\" y=\"" + number(image.top, 1) +
           "\" width=\"" + number(image.width, 1) + "\" height=\"" + number(image.height, 1) +
           "\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" "
           "href=\"data:image/png;base64," +
           base64(encode_png(pixels, grid, grid)) + "\"/>\n";
  }
  const double tick = nice_step(2 * f_max, 6);
  svg += axes(image, "f_x (1/d_max)", "f_y (1/d_max)", tick, tick, false);
  svg += text(image.left + image.width / 2, top - 10, "Power spectrum", "middle", 14,
              " font-weight=\"bold\"");
  // Grey bar: 0 .. power_scale.
  {
    const double bar_left = image.left + image.width + 8;
    svg +=
        "<defs><linearGradient id=\"grey\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">"
        "<stop offset=\"0\" stop-color=\"black\"/><stop offset=\"1\" stop-color=\"white\"/>"
        "</linearGradient></defs>\n";
    svg += "<rect x=\"" + number(bar_left, 1) + "\" y=\"" + number(image.top, 1) +
           "\" width=\"10\" height=\"" + number(image.height, 1) +
           "\" fill=\"url(#grey)\" stroke=\"#333\"/>\n";
    svg += text(bar_left + 5, image.top + image.height + 14, "0", "middle", 10);
    svg += text(bar_left + 5, image.top - 3, number(scale, 1), "middle", 10);
  }

  // Curves: per-run (faint) and average.
  const std::vector<double>& frequencies = spectrum.frequencies;
  double raps_top = 2.0;
  for (double value : average.raps) {
    if (std::isfinite(value)) raps_top = std::max(raps_top, value * 1.1);
  }
  if (options.show_runs) {
    for (const RunSpectrum& run : spectrum.runs) {
      for (double value : run.raps) {
        if (std::isfinite(value))
          raps_top = std::max(raps_top, std::min(value * 1.05, 4 * raps_top));
      }
    }
  }
  raps_top = std::ceil(raps_top * 2) / 2;
  const Panel raps{510, top, 320, 320, 0, f_max, 0, raps_top};
  svg +=
      axes(raps, "frequency (1/d_max)", "RAPS", nice_step(f_max, 6), nice_step(raps_top, 6), true);
  svg += text(raps.left + raps.width / 2, top - 10, "Radially averaged power spectrum", "middle",
              14, " font-weight=\"bold\"");
  svg += dashed(raps, 0, 1, f_max, 1, "#888");
  if (f_max >= 1) svg += dashed(raps, 1, 0, 1, raps_top, "#c66");
  if (options.show_runs && spectrum.runs.size() > 1) {
    for (const RunSpectrum& run : spectrum.runs) {
      svg += polyline(raps, frequencies, run.raps,
                      "stroke=\"#1f5fbf\" stroke-opacity=\"0.25\" stroke-width=\"1\"");
    }
  }
  svg += polyline(raps, frequencies, average.raps, "stroke=\"#1f5fbf\" stroke-width=\"2\"");

  // Anisotropy, dB; range from the data above the first bins, rounded to 5 dB.
  double low = 1e300, high = -1e300;
  auto extend = [&](const std::vector<double>& curve) {
    for (std::size_t k = 0; k < curve.size() && k < frequencies.size(); ++k) {
      if (frequencies[k] < 0.1 * f_max || !std::isfinite(curve[k])) continue;
      low = std::min(low, curve[k]);
      high = std::max(high, curve[k]);
    }
  };
  extend(average.anisotropy_db);
  if (options.show_runs) {
    for (const RunSpectrum& run : spectrum.runs) extend(run.anisotropy_db);
  }
  if (!(low <= high)) {
    low = -20;
    high = 0;
  }
  low = std::floor(low / 5 - 0.2) * 5;
  high = std::ceil(high / 5 + 0.2) * 5;
  const Panel anisotropy{930, top, 300, 320, 0, f_max, low, high};
  svg += axes(anisotropy, "frequency (1/d_max)", "anisotropy (dB)", nice_step(f_max, 6),
              nice_step(high - low, 6), true);
  svg += text(anisotropy.left + anisotropy.width / 2, top - 10, "Anisotropy", "middle", 14,
              " font-weight=\"bold\"");
  if (low < 0 && high > 0) svg += dashed(anisotropy, 0, 0, f_max, 0, "#888");
  if (options.show_runs && spectrum.runs.size() > 1) {
    for (const RunSpectrum& run : spectrum.runs) {
      svg += polyline(anisotropy, frequencies, run.anisotropy_db,
                      "stroke=\"#bf3f1f\" stroke-opacity=\"0.25\" stroke-width=\"1\"");
    }
  }
  svg += polyline(anisotropy, frequencies, average.anisotropy_db,
                  "stroke=\"#bf3f1f\" stroke-width=\"2\"");

  // Figures.
  const SpectrumStats& stats = average.stats;
  const double caption = top + 320 + 70;
  svg += text(
      kWidth / 2, caption,
      std::to_string(spectrum.runs.size()) + " run(s), " + std::to_string(stats.point_count) +
          " points" + (spectrum.runs.size() > 1 ? " (mean)" : "") +
          ", d_max = " + number(stats.d_max, 5) + "   |   rho = " + number(stats.rho, 3) +
          "   mean NN = " + number(stats.mean_nn_distance, 3) +
          " d_max   low-frequency energy = " + number(stats.low_frequency_energy, 3) + "   peak " +
          number(stats.peak_height, 2) + " at " + number(stats.peak_frequency, 2) +
          "/d_max   anisotropy " + number(stats.anisotropy_mean_db, 1) +
          " dB   coverage = " + number(stats.coverage_ratio, 2),
      "middle", 13);
  svg += text(kWidth / 2, caption + 20,
              "Differential domain analysis with geodesics on a dithered subdivision "
              "(M_sub: " +
                  std::to_string(spectrum.report.sub_vertices) + " vertices, " +
                  std::to_string(spectrum.report.subdivision_levels) +
                  " level(s)); white noise is 1 at every frequency.",
              "middle", 11, " fill=\"#555\"");
  svg += "</svg>\n";
  return svg;
}

}  // namespace bluedart::core::io
