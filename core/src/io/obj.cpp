// Wavefront OBJ: `v x y z [w | r g b]`, `vt u [v [w]]` and `f a b c ...` with `a`, `a/t`,
// `a//n`, `a/t/n` corners and negative (relative) indices. Polygons are fan-triangulated (a
// polygon of k corners gives k - 2 consecutive triangles). Vertex colours are display (sRGB)
// values in [0, 1] and are kept linear; `vt` is kept with glTF's axis (v' = 1 - v, origin at
// the top left) on the corners that name it. Every other statement (vn, g, o, s, usemtl,
// mtllib, l, p, ...) is ignored.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"

#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {

namespace {

constexpr std::string_view kFormat = "OBJ";

// Parses OBJ text; faces are skipped when `want_faces` is false (point reading).
Result<LoadedMesh> parse_obj(std::string_view bytes, const ReadOptions& options, bool want_faces) {
  LoadedMesh loaded;
  loaded.report.format = Format::kObj;
  TriangleMesh& mesh = loaded.mesh;
  LineReader lines(bytes);
  std::string_view line;
  std::vector<VertexIndex> polygon;
  std::vector<std::uint32_t> polygon_uv;  // per corner: vt index, or kNoUv
  constexpr std::uint32_t kNoUv = 0xFFFFFFFFu;
  const bool attributes = options.read_attributes && want_faces;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::array<std::uint32_t, 3>> uv_corners;
  bool any_uv_corner = false;
  std::vector<Eigen::Vector4f> colours;  // per vertex, linear; NaN where a `v` has none
  bool any_colour = false;
  std::size_t bad_uv_corners = 0;
  std::string first_bad_uv;
  // Positive indices may refer to vertices defined later; they are range-checked at the end
  // against the line that used them.
  std::int64_t max_index_seen = 0;
  std::size_t max_index_line = 0;
  while (lines.next(line)) {
    std::string_view rest = line;
    const std::string_view keyword = next_token(rest);
    if (keyword == "v") {
      Eigen::Vector3d p;
      for (int axis = 0; axis < 3; ++axis) {
        const std::string_view token = next_token(rest);
        if (token.empty()) {
          return line_error(kFormat, lines.line_number(),
                            "vertex needs 3 coordinates, got " + quote(line));
        }
        if (!parse_double(token, p[axis])) {
          return line_error(kFormat, lines.line_number(), "bad vertex coordinate " + quote(token));
        }
      }
      if (mesh.positions.size() >= options.max_vertices) {
        return limit_error("max_vertices", options.max_vertices,
                           "OBJ vertex count at line " + std::to_string(lines.line_number()));
      }
      mesh.positions.push_back(p);
      if (attributes) {
        // `v x y z r g b`: exactly three more numbers are a colour (one is w).
        double extra[4];
        int extras = 0;
        for (std::string_view token = next_token(rest); !token.empty() && extras < 4;
             token = next_token(rest)) {
          if (!parse_double(token, extra[extras])) {
            extras = 0;  // not numbers: no colour, as before colours were read
            break;
          }
          ++extras;
        }
        Eigen::Vector4f colour = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
        if (extras == 3) {
          for (int c = 0; c < 3; ++c) {
            if (!(extra[c] >= 0.0 && extra[c] <= 1.0)) {
              return line_error(
                  kFormat, lines.line_number(),
                  "vertex colour component " + std::to_string(extra[c]) + " is outside [0, 1]");
            }
            colour[c] = srgb_to_linear(static_cast<float>(extra[c]));
          }
          colour[3] = 1.0f;
          any_colour = true;
        }
        colours.push_back(colour);
      }
    } else if (keyword == "vt" && attributes) {
      double u = 0, v = 0;
      const std::string_view first = next_token(rest);
      const std::string_view second = next_token(rest);
      if (!parse_double(first, u) || (!second.empty() && !parse_double(second, v)) ||
          !std::isfinite(u) || !std::isfinite(v)) {
        return line_error(kFormat, lines.line_number(), "bad texture coordinate " + quote(line));
      }
      if (uvs.size() >= options.max_vertices) {
        return limit_error("max_vertices", options.max_vertices,
                           "OBJ vt count at line " + std::to_string(lines.line_number()));
      }
      uvs.emplace_back(static_cast<float>(u), static_cast<float>(1.0 - v));
    } else if (keyword == "f" && want_faces) {
      polygon.clear();
      polygon_uv.clear();
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        const std::string_view index_text = token.substr(0, token.find('/'));
        if (attributes) {
          std::uint32_t uv = kNoUv;
          if (const auto slash = token.find('/'); slash != std::string_view::npos) {
            const std::string_view after = token.substr(slash + 1);
            const std::string_view uv_text = after.substr(0, after.find('/'));
            if (!uv_text.empty()) {
              std::int64_t t = 0;
              const auto defined = static_cast<std::int64_t>(uvs.size());
              if (!parse_int64(uv_text, t) || t == 0 || t > defined || -t > defined) {
                // The geometry stands; only this corner loses its UV, and the report says so.
                if (bad_uv_corners++ == 0) {
                  first_bad_uv = "OBJ line " + std::to_string(lines.line_number()) +
                                 ": texture index " + quote(token) + " is out of range (" +
                                 std::to_string(defined) + " vt defined so far)";
                }
              } else {
                uv = static_cast<std::uint32_t>(t < 0 ? defined + t : t - 1);
                any_uv_corner = true;
              }
            }
          }
          polygon_uv.push_back(uv);
        }
        std::int64_t index = 0;
        if (!parse_int64(index_text, index) || index == 0) {
          return line_error(kFormat, lines.line_number(), "bad face index " + quote(token));
        }
        const std::int64_t count = static_cast<std::int64_t>(mesh.positions.size());
        if (index < 0) {
          if (-index > count) {
            return line_error(kFormat, lines.line_number(),
                              "relative face index " + quote(token) + " reaches before the " +
                                  std::to_string(count) + " vertices defined so far");
          }
          index = count + index;  // -1 is the last vertex defined
        } else {
          if (index > 0xfffffffeLL) {
            return line_error(kFormat, lines.line_number(),
                              "face index " + quote(token) + " is too large");
          }
          if (index > max_index_seen) {
            max_index_seen = index;
            max_index_line = lines.line_number();
          }
          index -= 1;
        }
        polygon.push_back(static_cast<VertexIndex>(index));
      }
      if (polygon.size() < 3) {
        return line_error(kFormat, lines.line_number(),
                          "face needs at least 3 vertices, got " + quote(line));
      }
      if (polygon.size() > 3) ++loaded.report.polygons_triangulated;
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        if (mesh.faces.size() >= options.max_faces) {
          return limit_error("max_faces", options.max_faces,
                             "OBJ triangle count at line " + std::to_string(lines.line_number()));
        }
        mesh.faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
        if (attributes) uv_corners.push_back({polygon_uv[0], polygon_uv[k], polygon_uv[k + 1]});
      }
    }
  }
  if (max_index_seen > static_cast<std::int64_t>(mesh.positions.size())) {
    return line_error(kFormat, max_index_line,
                      "face index " + std::to_string(max_index_seen) + " is out of range (" +
                          std::to_string(mesh.positions.size()) + " vertices in the file)");
  }
  if (mesh.positions.empty()) {
    return make_error(ErrorCode::kBadInput, "OBJ has no vertices ('v' lines)");
  }
  if (any_uv_corner) {
    // Corners without `vt` point at one missing (NaN) entry.
    const auto missing = static_cast<std::uint32_t>(uvs.size());
    uvs.emplace_back(std::numeric_limits<float>::quiet_NaN(),
                     std::numeric_limits<float>::quiet_NaN());
    for (auto& corners : uv_corners) {
      for (auto& corner : corners) {
        if (corner == kNoUv) corner = missing;
      }
    }
    loaded.attributes.texcoords.push_back({std::move(uvs), std::move(uv_corners)});
  }
  if (any_colour) loaded.attributes.colors.values = std::move(colours);
  if (bad_uv_corners > 0) {
    loaded.attributes.warnings.push_back(first_bad_uv + "; " + std::to_string(bad_uv_corners) +
                                         " corner(s) with such an index have no UV");
  }
  return loaded;
}

}  // namespace

Result<LoadedMesh> read_obj(std::string_view bytes, const ReadOptions& options) {
  auto loaded = parse_obj(bytes, options, true);
  if (loaded && loaded->mesh.faces.empty()) {
    return make_error(ErrorCode::kBadInput, "OBJ has no faces ('f' lines)");
  }
  return loaded;
}

Result<PointSet> read_obj_points(std::string_view bytes, const ReadOptions& options) {
  auto loaded = parse_obj(bytes, options, false);
  if (!loaded) return std::unexpected(loaded.error());
  PointSet points;
  points.positions = std::move(loaded->mesh.positions);
  return points;
}

namespace {

// OBJ text of the triangles: `v`, then `vn` and `vt` when given (one per vertex), then faces
// whose corners name the same index in each (`a`, `a/t`, `a//n`, `a/t/n`; 1-based). `vt`
// goes with OBJ's bottom-left origin (v' = 1 - v), as the reader takes it back.
std::string encode_obj(const std::vector<Eigen::Vector3d>& positions,
                       const std::vector<Eigen::Vector3d>& normals,
                       const std::vector<Eigen::Vector2f>& texcoords,
                       const std::vector<std::array<VertexIndex, 3>>& faces,
                       std::string_view comments) {
  std::string text(comments);
  text.reserve(text.size() +
               positions.size() * (64 + (normals.empty() ? 0 : 64) + (texcoords.empty() ? 0 : 48)) +
               faces.size() * 24);
  for (const auto& p : positions) append_number_line(text, "v", {p.x(), p.y(), p.z()});
  for (const auto& n : normals) append_number_line(text, "vn", {n.x(), n.y(), n.z()});
  for (const auto& uv : texcoords) {
    append_number_line(text, "vt", {double{uv.x()}, 1.0 - double{uv.y()}});
  }
  const bool has_normals = !normals.empty();
  const bool has_texcoords = !texcoords.empty();
  for (const auto& face : faces) {
    text += 'f';
    for (const VertexIndex vertex : face) {
      const std::string index = std::to_string(vertex + 1);
      text += ' ';
      text += index;
      if (has_texcoords || has_normals) text += '/';
      if (has_texcoords) text += index;
      if (has_normals) text += '/' + index;
    }
    text += '\n';
  }
  return text;
}

}  // namespace

Result<std::string> write_obj_mesh(const AttributedMesh& mesh, const Metadata& metadata) {
  if (auto checked = check_mesh_for_writing(mesh); !checked) {
    return std::unexpected(checked.error());
  }
  const PointSet& vertices = mesh.vertices;
  for (std::size_t index = 0; index < vertices.size(); ++index) {
    const auto fail = [&](const char* field) {
      return make_error(ErrorCode::kInvalidArgument, std::string("vertices.") + field + "[" +
                                                         std::to_string(index) + "] is not finite");
    };
    if (!vertices.positions[index].allFinite()) return fail("positions");
    if (!vertices.normals.empty() && !vertices.normals[index].allFinite()) return fail("normals");
    if (!vertices.texcoords.empty() && !vertices.texcoords[index].allFinite()) {
      return fail("texcoords");
    }
  }
  auto comments = comment_lines(metadata, "#");
  if (!comments) return std::unexpected(comments.error());
  return encode_obj(vertices.positions, vertices.normals, vertices.texcoords, mesh.faces,
                    *comments);
}

}  // namespace bluedart::core::io::detail

namespace bluedart::core::io {

std::string write_mesh_obj(const TriangleMesh& mesh) {
  return detail::encode_obj(mesh.positions, {}, {}, mesh.faces, {});
}

}  // namespace bluedart::core::io
