// XYZ point text: one point per line, `x y z` or `x y z nx ny nz`, separated by spaces, tabs
// or commas. Blank lines and lines starting with `#` or `//` are skipped. Every point line
// must have the same number of values (3 or 6).
//
// PTS (Leica; Open3D's `.pts` writer): the same lines after a line holding only the point
// count, `x y z [intensity] [r g b]`: 3, 4, 6 or 7 values, of which only x y z are kept (six
// values are x y z r g b here, not normals). A file may hold several such blocks, each after
// its own count line; every block must hold exactly the points its count announces.

#include <charconv>
#include <cmath>
#include <string>

#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {

namespace {

constexpr std::string_view kFormat = "XYZ";

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 9);
  out.append(buffer, result.ptr);
}

}  // namespace

Result<PointSet> read_xyz_points(std::string_view bytes, const ReadOptions& options) {
  PointSet points;
  LineReader lines(bytes);
  std::string_view line;
  std::string cleaned;
  int values_per_line = 0;
  bool pts = false;            // the first data line was a point count
  std::size_t block_left = 0;  // PTS: points still due in the current block
  std::size_t block_line = 0;  // PTS: line of the current block's count
  const auto block_short = [&]() {
    return line_error(kFormat, block_line,
                      "PTS count announces " + std::to_string(block_left) +
                          " more point(s) than the block holds");
  };
  while (lines.next(line)) {
    cleaned.assign(line);
    for (char& c : cleaned) {
      if (c == ',' || c == ';') c = ' ';
    }
    std::string_view rest = cleaned;
    std::string_view probe = rest;
    const std::string_view first = next_token(probe);
    if (first.empty() || first.starts_with("#") || first.starts_with("//")) continue;
    double values[7];
    int count = 0;
    for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
      if (count == 7) {
        return line_error(kFormat, lines.line_number(),
                          std::string("more than ") + (pts ? "7" : "6") +
                              " values on a point line: " + quote(line));
      }
      if (!parse_double(token, values[count])) {
        return line_error(kFormat, lines.line_number(), "bad number " + quote(token));
      }
      ++count;
    }
    if (count == 1) {  // a PTS count line
      const double announced = values[0];
      if ((!pts && !points.empty()) || !(announced >= 0) || announced != std::floor(announced) ||
          announced > 1e15) {
        return line_error(kFormat, lines.line_number(),
                          "expected 3 (x y z) or 6 (x y z nx ny nz) values, got 1");
      }
      if (block_left > 0) return block_short();
      pts = true;
      block_left = static_cast<std::size_t>(announced);
      block_line = lines.line_number();
      if (points.positions.size() + block_left > options.max_vertices) {
        return limit_error("max_vertices", options.max_vertices,
                           "PTS point count at line " + std::to_string(block_line));
      }
      continue;
    }
    if (pts) {
      if (count != 3 && count != 4 && count != 6 && count != 7) {
        return line_error(kFormat, lines.line_number(),
                          "expected 3, 4, 6 or 7 values (x y z [intensity] [r g b]), got " +
                              std::to_string(count));
      }
      if (block_left == 0) {
        return line_error(
            kFormat, lines.line_number(),
            "more points than the PTS count at line " + std::to_string(block_line) + " announces");
      }
      --block_left;
    } else if (count != 3 && count != 6) {
      return line_error(
          kFormat, lines.line_number(),
          "expected 3 (x y z) or 6 (x y z nx ny nz) values, got " + std::to_string(count));
    }
    if (values_per_line == 0) values_per_line = count;
    if (count != values_per_line) {
      return line_error(kFormat, lines.line_number(),
                        std::to_string(count) + " values where earlier lines have " +
                            std::to_string(values_per_line));
    }
    if (points.positions.size() >= options.max_vertices) {
      return limit_error("max_vertices", options.max_vertices,
                         "XYZ point count at line " + std::to_string(lines.line_number()));
    }
    points.positions.emplace_back(values[0], values[1], values[2]);
    if (!pts && count == 6) points.normals.emplace_back(values[3], values[4], values[5]);
  }
  if (block_left > 0) return block_short();
  if (points.empty()) {
    return make_error(ErrorCode::kBadInput,
                      pts ? "PTS input holds no points" : "XYZ input holds no points");
  }
  return points;
}

Result<std::string> write_xyz_points(const PointSet& points) {
  std::string out;
  const bool has_normals = !points.normals.empty();
  out.reserve(points.size() * (has_normals ? 72 : 36));
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      if (axis > 0) out += ' ';
      append_number(out, points.positions[i][axis]);
    }
    if (has_normals) {
      for (int axis = 0; axis < 3; ++axis) {
        out += ' ';
        append_number(out, points.normals[i][axis]);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace bluedart::core::io::detail
