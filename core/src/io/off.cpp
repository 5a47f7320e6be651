// Object File Format (ASCII): an `[ST][C][N]OFF` header (counts on the same line or the next),
// `vertex_count face_count edge_count`, then one vertex per line (x y z, then normal, colour or
// texture values, which are ignored) and one face per line (`n i1 ... in [colour]`).
// `#` starts a comment anywhere. 4OFF/nOFF and binary OFF are not supported. The writer gives
// plain `OFF` with 17 significant digits (positions read back bit-identical) and the metadata
// as `# key value` lines after the header.

#include <cstdint>
#include <string>
#include <vector>

#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {

namespace {

constexpr std::string_view kFormat = "OFF";

// Returns the next line with content (comments removed), or false at the end.
bool next_content_line(LineReader& lines, std::string_view& line) {
  while (lines.next(line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    std::string_view probe = line;
    if (!next_token(probe).empty()) return true;
  }
  return false;
}

bool is_off_keyword(std::string_view token) {
  if (token.size() < 3 || token.substr(token.size() - 3) != "OFF") return false;
  std::string_view prefix = token.substr(0, token.size() - 3);
  if (prefix.starts_with("ST")) prefix.remove_prefix(2);
  if (prefix.starts_with("C")) prefix.remove_prefix(1);
  if (prefix.starts_with("N")) prefix.remove_prefix(1);
  if (prefix.starts_with("C")) prefix.remove_prefix(1);  // "NCOFF" spelling
  if (prefix.starts_with("4")) prefix.remove_prefix(1);
  if (prefix.starts_with("n")) prefix.remove_prefix(1);
  return prefix.empty();
}

struct OffData {
  TriangleMesh mesh;
  std::size_t polygons_triangulated = 0;
};

Result<OffData> parse_off(std::string_view bytes, const ReadOptions& options, bool want_faces) {
  LineReader lines(bytes);
  std::string_view line;
  if (!next_content_line(lines, line)) {
    return make_error(ErrorCode::kBadInput, "OFF input has no header");
  }
  std::string_view rest = line;
  const std::string_view keyword = next_token(rest);
  if (!is_off_keyword(keyword)) {
    return line_error(kFormat, lines.line_number(),
                      "expected an OFF header, got " + quote(keyword));
  }
  if (keyword.find('4') != std::string_view::npos || keyword.find('n') != std::string_view::npos) {
    return make_error(ErrorCode::kUnsupported,
                      "OFF variant " + quote(keyword) + " (not 3-D) is not supported");
  }
  std::string_view counts_text = rest;
  {
    std::string_view probe = rest;
    const std::string_view token = next_token(probe);
    if (token == "BINARY") {
      return make_error(ErrorCode::kUnsupported, "binary OFF is not supported");
    }
    if (token.empty()) {
      if (!next_content_line(lines, line)) {
        return make_error(ErrorCode::kBadInput, "OFF input ends before the vertex/face counts");
      }
      counts_text = line;
    }
  }
  std::int64_t counts[2] = {0, 0};
  for (std::int64_t& count : counts) {
    const std::string_view token = next_token(counts_text);
    if (!parse_int64(token, count) || count < 0) {
      return line_error(kFormat, lines.line_number(), "bad vertex/face count " + quote(token));
    }
  }
  const std::size_t vertex_count = static_cast<std::size_t>(counts[0]);
  const std::size_t face_count = static_cast<std::size_t>(counts[1]);
  if (vertex_count > options.max_vertices) {
    return limit_error("max_vertices", options.max_vertices,
                       "OFF vertex count " + std::to_string(vertex_count));
  }
  if (want_faces && face_count > options.max_faces) {
    return limit_error("max_faces", options.max_faces,
                       "OFF face count " + std::to_string(face_count));
  }
  // Each vertex needs at least 6 bytes ("0 0 0\n"); refuse counts the input cannot hold
  // before reserving memory for them.
  const std::size_t remaining = bytes.size() - lines.position();
  if (vertex_count > remaining / 6 + 1) {
    return line_error(kFormat, lines.line_number(),
                      "vertex count " + std::to_string(vertex_count) + " does not fit in the " +
                          std::to_string(remaining) + " bytes that follow");
  }

  OffData data;
  TriangleMesh& mesh = data.mesh;
  mesh.positions.reserve(vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (!next_content_line(lines, line)) {
      return make_error(ErrorCode::kBadInput, "OFF input ends after " + std::to_string(v) + " of " +
                                                  std::to_string(vertex_count) + " vertices");
    }
    Eigen::Vector3d p;
    rest = line;
    for (int axis = 0; axis < 3; ++axis) {
      const std::string_view token = next_token(rest);
      if (!parse_double(token, p[axis])) {
        return line_error(kFormat, lines.line_number(),
                          "bad coordinate " + quote(token) + " of vertex " + std::to_string(v));
      }
    }
    mesh.positions.push_back(p);
  }
  if (!want_faces) return data;

  std::vector<VertexIndex> polygon;
  for (std::size_t f = 0; f < face_count; ++f) {
    if (!next_content_line(lines, line)) {
      return make_error(ErrorCode::kBadInput, "OFF input ends after " + std::to_string(f) + " of " +
                                                  std::to_string(face_count) + " faces");
    }
    rest = line;
    std::int64_t corner_count = 0;
    const std::string_view count_token = next_token(rest);
    if (!parse_int64(count_token, corner_count) || corner_count < 0) {
      return line_error(kFormat, lines.line_number(),
                        "bad corner count " + quote(count_token) + " of face " + std::to_string(f));
    }
    if (corner_count < 3) {
      return line_error(kFormat, lines.line_number(),
                        "face " + std::to_string(f) + " has " + std::to_string(corner_count) +
                            " corners (needs at least 3)");
    }
    if (static_cast<std::size_t>(corner_count) > line.size()) {
      return line_error(kFormat, lines.line_number(),
                        "face " + std::to_string(f) + " claims " + std::to_string(corner_count) +
                            " corners on a line of " + std::to_string(line.size()) + " bytes");
    }
    polygon.clear();
    for (std::int64_t k = 0; k < corner_count; ++k) {
      std::int64_t index = 0;
      const std::string_view token = next_token(rest);
      if (!parse_int64(token, index)) {
        return line_error(kFormat, lines.line_number(),
                          "bad vertex index " + quote(token) + " in face " + std::to_string(f));
      }
      if (index < 0 || static_cast<std::size_t>(index) >= vertex_count) {
        return line_error(kFormat, lines.line_number(),
                          "vertex index " + std::to_string(index) + " in face " +
                              std::to_string(f) + " is out of range (" +
                              std::to_string(vertex_count) + " vertices)");
      }
      polygon.push_back(static_cast<VertexIndex>(index));
    }
    if (polygon.size() > 3) ++data.polygons_triangulated;
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      if (mesh.faces.size() >= options.max_faces) {
        return limit_error("max_faces", options.max_faces,
                           "OFF triangle count at line " + std::to_string(lines.line_number()));
      }
      mesh.faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
  }
  return data;
}

}  // namespace

Result<LoadedMesh> read_off(std::string_view bytes, const ReadOptions& options) {
  auto data = parse_off(bytes, options, true);
  if (!data) return std::unexpected(data.error());
  if (data->mesh.faces.empty()) {
    return make_error(ErrorCode::kBadInput, "OFF has no faces");
  }
  LoadedMesh loaded;
  loaded.mesh = std::move(data->mesh);
  loaded.report.format = Format::kOff;
  loaded.report.polygons_triangulated = data->polygons_triangulated;
  return loaded;
}

// OFF has no point-only variant: a mesh's vertices are its points.
Result<PointSet> read_off_points(std::string_view bytes, const ReadOptions& options) {
  auto data = parse_off(bytes, options, false);
  if (!data) return std::unexpected(data.error());
  PointSet points;
  points.positions = std::move(data->mesh.positions);
  return points;
}

Result<std::string> write_off_mesh(const AttributedMesh& mesh, const Metadata& metadata) {
  if (auto checked = check_mesh_for_writing(mesh); !checked) {
    return std::unexpected(checked.error());
  }
  const auto& positions = mesh.vertices.positions;
  auto comments = comment_lines(metadata, "#");
  if (!comments) return std::unexpected(comments.error());
  std::string text = "OFF\n" + *comments + std::to_string(positions.size()) + " " +
                     std::to_string(mesh.faces.size()) + " 0\n";
  text.reserve(text.size() + positions.size() * 64 + mesh.faces.size() * 24);
  for (std::size_t index = 0; index < positions.size(); ++index) {
    const Eigen::Vector3d& p = positions[index];
    if (!p.allFinite()) {
      return make_error(ErrorCode::kInvalidArgument,
                        "vertices.positions[" + std::to_string(index) + "] is not finite");
    }
    append_number_line(text, "", {p.x(), p.y(), p.z()});
  }
  for (const auto& face : mesh.faces) {
    text += "3 " + std::to_string(face[0]) + " " + std::to_string(face[1]) + " " +
            std::to_string(face[2]) + "\n";
  }
  return text;
}

}  // namespace bluedart::core::io::detail
