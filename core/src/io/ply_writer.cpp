// Point sets out as Stanford PLY, binary little-endian: per vertex x y z (float), then when
// the set has them nx ny nz (float), class (uchar) and radius (float); the metadata as
// `comment key value` lines.

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>

#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {
namespace {

void append_float(std::string& out, float value) {
  char raw[4];
  std::memcpy(raw, &value, 4);
  if constexpr (std::endian::native == std::endian::big) {
    std::swap(raw[0], raw[3]);
    std::swap(raw[1], raw[2]);
  }
  out.append(raw, 4);
}

bool has_line_break(std::string_view text) {
  return text.find_first_of("\r\n") != std::string_view::npos;
}

}  // namespace

Result<std::string> write_ply_points(const PointSet& points, const Metadata& metadata) {
  const bool has_normals = !points.normals.empty();
  const bool has_classes = !points.classes.empty();
  const bool has_radii = !points.radii.empty();
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& [key, value] : metadata) {
    if (key.empty() || key.find_first_of(" \t\r\n") != std::string::npos || has_line_break(value)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "metadata key " + quote(key) +
                            " must be one word and its value one line for a PLY comment");
    }
    out += "comment " + key + " " + value + "\n";
  }
  out += "element vertex " + std::to_string(points.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (has_normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (has_classes) out += "property uchar class\n";
  if (has_radii) out += "property float radius\n";
  out += "end_header\n";
  const std::size_t stride =
      12 + (has_normals ? 12 : 0) + (has_classes ? 1 : 0) + (has_radii ? 4 : 0);
  out.reserve(out.size() + stride * points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis)
      append_float(out, static_cast<float>(points.positions[i][axis]));
    if (has_normals) {
      for (int axis = 0; axis < 3; ++axis)
        append_float(out, static_cast<float>(points.normals[i][axis]));
    }
    if (has_classes) out += static_cast<char>(static_cast<std::uint8_t>(points.classes[i]));
    if (has_radii) append_float(out, points.radii[i]);
  }
  return out;
}

}  // namespace bluedart::core::io::detail
