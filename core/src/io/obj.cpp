// Wavefront OBJ: `v x y z [w | r g b]` and `f a b c ...` with `a`, `a/t`, `a//n`, `a/t/n`
// corners and negative (relative) indices. Polygons are fan-triangulated; every other
// statement (vn, vt, g, o, s, usemtl, mtllib, l, p, ...) is ignored.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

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
    } else if (keyword == "f" && want_faces) {
      polygon.clear();
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        const std::string_view index_text = token.substr(0, token.find('/'));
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

}  // namespace bluedart::core::io::detail

namespace bluedart::core::io {

std::string write_mesh_obj(const TriangleMesh& mesh) {
  std::string text;
  text.reserve(mesh.positions.size() * 64 + mesh.faces.size() * 24);
  char line[128];
  for (const auto& p : mesh.positions) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    text += line;
  }
  for (const auto& f : mesh.faces) {
    std::snprintf(line, sizeof line, "f %u %u %u\n", f[0] + 1, f[1] + 1, f[2] + 1);
    text += line;
  }
  return text;
}

}  // namespace bluedart::core::io
