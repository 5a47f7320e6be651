// Point sets and attributed meshes out as Stanford PLY, binary little-endian. One vertex
// element for both: per vertex x y z (float), then those the set has, in this order: nx ny nz
// (float), class (uchar), radius (float), red green blue alpha (uchar, sRGB-encoded as PLY
// viewers expect; alpha linear), texture_u texture_v (float, MeshLab's names, with PLY's
// bottom-left origin: texture_v = 1 - v of glTF's axis), face (uint: the source triangle)
// with bary0 bary1 bary2 (float, on its corners), material (uint, 4294967295 = none). A mesh
// adds a `face` element with a `uchar uint vertex_indices` list. The metadata as
// `comment key value` lines.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {
namespace {

// Four bytes as little-endian.
void append_word(std::string& out, const void* value) {
  char raw[4];
  std::memcpy(raw, value, 4);
  if constexpr (std::endian::native == std::endian::big) {
    std::swap(raw[0], raw[3]);
    std::swap(raw[1], raw[2]);
  }
  out.append(raw, 4);
}

void append_float(std::string& out, float value) { append_word(out, &value); }
void append_uint(std::string& out, std::uint32_t value) { append_word(out, &value); }

// A channel in [0, 1] as a byte, rounded to nearest.
char to_byte(float fraction) {
  return static_cast<char>(
      static_cast<std::uint8_t>(std::lround(std::clamp(fraction, 0.0f, 1.0f) * 255.0f)));
}

// The PLY of `points` (named `owner` in errors) and, when `faces` is not null, its triangles;
// `require_finite`: positions and normals that are not finite (float32) are refused.
Result<std::string> encode_ply(const PointSet& points,
                               const std::vector<std::array<VertexIndex, 3>>* faces,
                               std::string_view owner, bool require_finite,
                               const Metadata& metadata) {
  const std::size_t count = points.size();
  if (auto checked = check_point_fields(points, owner); !checked) {
    return std::unexpected(checked.error());
  }
  const auto field = [&](const char* name, std::size_t index) {
    return std::string(owner) + "." + name + "[" + std::to_string(index) + "]";
  };
  const bool has_normals = !points.normals.empty();
  const bool has_classes = !points.classes.empty();
  const bool has_radii = !points.radii.empty();
  const bool has_colors = !points.colors.empty();
  const bool has_texcoords = !points.texcoords.empty();
  // The face and its barycentrics are written together or not at all: neither alone places
  // a point on the input (and a face alone is what sets sampled before issue 21 hold).
  const bool has_faces = !points.source_faces.empty() && !points.barycentrics.empty();
  const bool has_materials = !points.materials.empty();
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  auto comments = comment_lines(metadata, "comment");
  if (!comments) return std::unexpected(comments.error());
  out += *comments;
  out += "element vertex " + std::to_string(count) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (has_normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (has_classes) out += "property uchar class\n";
  if (has_radii) out += "property float radius\n";
  if (has_colors) {
    out += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  }
  if (has_texcoords) out += "property float texture_u\nproperty float texture_v\n";
  if (has_faces) {
    out += "property uint face\n";
    out += "property float bary0\nproperty float bary1\nproperty float bary2\n";
  }
  if (has_materials) out += "property uint material\n";
  if (faces != nullptr) {
    out += "element face " + std::to_string(faces->size()) + "\n";
    out += "property list uchar uint vertex_indices\n";
  }
  out += "end_header\n";
  const std::size_t stride = 12 + (has_normals ? 12 : 0) + (has_classes ? 1 : 0) +
                             (has_radii ? 4 : 0) + (has_colors ? 4 : 0) + (has_texcoords ? 8 : 0) +
                             (has_faces ? 16 : 0) + (has_materials ? 4 : 0);
  out.reserve(out.size() + stride * count + (faces != nullptr ? 13 * faces->size() : 0));
  for (std::size_t i = 0; i < count; ++i) {
    // A point set's geometry goes as it is, as before meshes (a set read from a PLY with NaN
    // positions writes back); a mesh's must be finite float32.
    const std::optional<Eigen::Vector3f> position = to_float32(points.positions[i]);
    if (require_finite && !position) {
      return make_error(ErrorCode::kInvalidArgument,
                        field("positions", i) + " is not finite as float32");
    }
    for (int axis = 0; axis < 3; ++axis) {
      append_float(out,
                   position ? (*position)[axis] : static_cast<float>(points.positions[i][axis]));
    }
    if (has_normals) {
      if (require_finite && !points.normals[i].allFinite()) {
        return make_error(ErrorCode::kInvalidArgument, field("normals", i) + " is not finite");
      }
      for (int axis = 0; axis < 3; ++axis)
        append_float(out, static_cast<float>(points.normals[i][axis]));
    }
    if (has_classes) out += static_cast<char>(static_cast<std::uint8_t>(points.classes[i]));
    if (has_radii) append_float(out, points.radii[i]);
    if (has_colors) {
      const Eigen::Vector4f& color = points.colors[i];
      if (!color.allFinite()) {
        return make_error(ErrorCode::kInvalidArgument, field("colors", i) + " is not finite");
      }
      for (int channel = 0; channel < 3; ++channel) out += to_byte(linear_to_srgb(color[channel]));
      out += to_byte(color[3]);
    }
    if (has_texcoords) {
      append_float(out, points.texcoords[i].x());
      append_float(out, 1.0f - points.texcoords[i].y());
    }
    if (has_faces) {
      append_uint(out, points.source_faces[i]);
      for (int corner = 0; corner < 3; ++corner) append_float(out, points.barycentrics[i][corner]);
    }
    if (has_materials) append_uint(out, points.materials[i]);
  }
  if (faces != nullptr) {
    for (const auto& face : *faces) {
      out += static_cast<char>(3);
      for (const VertexIndex corner : face) append_uint(out, corner);
    }
  }
  return out;
}

}  // namespace

Result<std::string> write_ply_points(const PointSet& points, const Metadata& metadata) {
  return encode_ply(points, nullptr, "points", /*require_finite=*/false, metadata);
}

Result<std::string> write_ply_mesh(const AttributedMesh& mesh, const Metadata& metadata) {
  if (auto checked = check_mesh_for_writing(mesh); !checked) {
    return std::unexpected(checked.error());
  }
  return encode_ply(mesh.vertices, &mesh.faces, "vertices", /*require_finite=*/true, metadata);
}

}  // namespace bluedart::core::io::detail
