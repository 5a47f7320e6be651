// Wavefront OBJ: `v x y z [w | r g b]`, `vt u [v [w]]` and `f a b c ...` with `a`, `a/t`,
// `a//n`, `a/t/n` corners and negative (relative) indices. Polygons are fan-triangulated (a
// polygon of k corners gives k - 2 consecutive triangles). Vertex colours are display (sRGB)
// values in [0, 1] and are kept linear; `vt` is kept with glTF's axis (v' = 1 - v, origin at
// the top left) on the corners that name it. Every other statement (vn, g, o, s, usemtl,
// mtllib, l, p, ...) is ignored.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "common/parallel.h"

#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {

namespace {

constexpr std::string_view kFormat = "OBJ";
constexpr std::uint32_t kNoUv = 0xFFFFFFFFu;  // a corner without `vt`

// What a stretch of OBJ lines holds. A chunk of a file parsed on its own cannot judge what
// depends on the lines before it (relative indices, the `vt` a corner names, the limits): it
// keeps what the merge needs to judge them, and the merge sends anything doubtful to the
// whole-file parse, which judges every line as it comes.
struct ObjLines {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector4f> colours;  // per vertex, linear; NaN where a `v` has none
  bool any_colour = false;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::array<VertexIndex, 3>> faces;
  std::vector<std::array<std::uint32_t, 3>> uv_corners;  // per triangle: vt index, or kNoUv
  bool any_uv_corner = false;
  std::size_t polygons_triangulated = 0;
  // Positive indices may refer to vertices defined later; they are range-checked at the end
  // against the line that used them.
  std::int64_t max_index_seen = 0;
  std::size_t max_index_line = 0;
  // Whole file: corners whose vt index is out of range (their UV dropped, the first named).
  std::size_t bad_uv_corners = 0;
  std::string first_bad_uv;
  // A chunk: relative indices as (3 * triangle + corner, the index counted from the chunk's
  // first vertex or vt), the largest positive vt index less the vt defined before it in the
  // chunk, and whether a vt index was malformed (the whole-file parse then names it).
  struct Relative {
    std::size_t slot;
    std::int64_t local;
  };
  std::vector<Relative> relative_vertices, relative_uvs;
  std::int64_t max_uv_ahead = std::numeric_limits<std::int64_t>::min();
  bool needs_whole = false;
};

// Parses the lines of `text`. `whole`: text is the whole file, and every check is made here,
// exactly, with its line; otherwise (a chunk) the checks that depend on earlier lines are left
// to the merge and line numbers are not kept (any error sends the merge to the whole parse).
Result<ObjLines> parse_obj_lines(std::string_view text, const ReadOptions& options, bool want_faces,
                                 bool whole) {
  ObjLines out;
  LineReader lines(text);
  std::string_view line;
  std::vector<VertexIndex> polygon;
  std::vector<std::uint32_t> polygon_uv;  // per corner: vt index, or kNoUv
  // A chunk's relative corners: the index counted from the chunk's first vertex (or vt);
  // kAbsolute for the others.
  constexpr std::int64_t kAbsolute = std::numeric_limits<std::int64_t>::min();
  std::vector<std::int64_t> polygon_local, polygon_uv_local;
  const bool attributes = options.read_attributes && want_faces;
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
      if (whole && out.positions.size() >= options.max_vertices) {
        return limit_error("max_vertices", options.max_vertices,
                           "OBJ vertex count at line " + std::to_string(lines.line_number()));
      }
      out.positions.push_back(p);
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
          out.any_colour = true;
        }
        out.colours.push_back(colour);
      }
    } else if (keyword == "vt" && attributes) {
      double u = 0, v = 0;
      const std::string_view first = next_token(rest);
      const std::string_view second = next_token(rest);
      if (!parse_double(first, u) || (!second.empty() && !parse_double(second, v)) ||
          !std::isfinite(u) || !std::isfinite(v)) {
        return line_error(kFormat, lines.line_number(), "bad texture coordinate " + quote(line));
      }
      if (whole && out.uvs.size() >= options.max_vertices) {
        return limit_error("max_vertices", options.max_vertices,
                           "OBJ vt count at line " + std::to_string(lines.line_number()));
      }
      out.uvs.emplace_back(static_cast<float>(u), static_cast<float>(1.0 - v));
    } else if (keyword == "f" && want_faces) {
      polygon.clear();
      polygon_uv.clear();
      polygon_local.clear();
      polygon_uv_local.clear();
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        const std::string_view index_text = token.substr(0, token.find('/'));
        if (attributes) {
          std::uint32_t uv = kNoUv;
          std::int64_t uv_local = kAbsolute;
          if (const auto slash = token.find('/'); slash != std::string_view::npos) {
            const std::string_view after = token.substr(slash + 1);
            const std::string_view uv_text = after.substr(0, after.find('/'));
            if (!uv_text.empty()) {
              std::int64_t t = 0;
              const auto defined = static_cast<std::int64_t>(out.uvs.size());
              const bool parsed = parse_int64(uv_text, t) && t != 0;
              if (!whole) {
                if (!parsed || t > 0xfffffffeLL || t < -0xfffffffeLL) {
                  out.needs_whole = true;
                } else if (t > 0) {
                  uv = static_cast<std::uint32_t>(t - 1);
                  out.max_uv_ahead = std::max(out.max_uv_ahead, t - defined);
                  out.any_uv_corner = true;
                } else {
                  uv_local = defined + t;
                  uv = 0;
                  out.any_uv_corner = true;
                }
              } else if (!parsed || t > defined || -t > defined) {
                // The geometry stands; only this corner loses its UV, and the report says so.
                if (out.bad_uv_corners++ == 0) {
                  out.first_bad_uv = "OBJ line " + std::to_string(lines.line_number()) +
                                     ": texture index " + quote(token) + " is out of range (" +
                                     std::to_string(defined) + " vt defined so far)";
                }
              } else {
                uv = static_cast<std::uint32_t>(t < 0 ? defined + t : t - 1);
                out.any_uv_corner = true;
              }
            }
          }
          polygon_uv.push_back(uv);
          polygon_uv_local.push_back(uv_local);
        }
        std::int64_t index = 0;
        if (!parse_int64(index_text, index) || index == 0) {
          return line_error(kFormat, lines.line_number(), "bad face index " + quote(token));
        }
        const std::int64_t count = static_cast<std::int64_t>(out.positions.size());
        if (index < 0) {
          if (!whole) {
            if (index < -0xfffffffeLL) return line_error(kFormat, 0, "relative face index");
            polygon_local.push_back(count + index);
            polygon.push_back(0);
            continue;
          }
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
          if (index > out.max_index_seen) {
            out.max_index_seen = index;
            out.max_index_line = lines.line_number();
          }
          index -= 1;
        }
        polygon_local.push_back(kAbsolute);
        polygon.push_back(static_cast<VertexIndex>(index));
      }
      if (polygon.size() < 3) {
        return line_error(kFormat, lines.line_number(),
                          "face needs at least 3 vertices, got " + quote(line));
      }
      if (polygon.size() > 3) ++out.polygons_triangulated;
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        if (whole && out.faces.size() >= options.max_faces) {
          return limit_error("max_faces", options.max_faces,
                             "OBJ triangle count at line " + std::to_string(lines.line_number()));
        }
        const std::size_t corners[3] = {0, k, k + 1};
        std::array<VertexIndex, 3> face{};
        std::array<std::uint32_t, 3> uv_face{};
        for (int c = 0; c < 3; ++c) {
          const std::size_t slot = 3 * out.faces.size() + c;
          face[c] = polygon[corners[c]];
          if (polygon_local[corners[c]] != kAbsolute) {
            out.relative_vertices.push_back({slot, polygon_local[corners[c]]});
          }
          if (attributes) {
            uv_face[c] = polygon_uv[corners[c]];
            if (polygon_uv_local[corners[c]] != kAbsolute) {
              out.relative_uvs.push_back({slot, polygon_uv_local[corners[c]]});
            }
          }
        }
        out.faces.push_back(face);
        if (attributes) out.uv_corners.push_back(uv_face);
      }
    }
  }
  return out;
}

// Bytes per chunk of the threaded parse: a fixed size (the chunks depend on the text alone),
// each chunk starting after the first line break at or past its nominal start.
constexpr std::size_t kObjChunkBytes = std::size_t{1} << 20;

// The threaded parse: chunks of lines on ReadOptions::threads threads, merged in order with
// their indices made absolute. Returns nothing when the whole-file parse must decide (an
// error, a bad vt index, a relative index reaching before the file's vertices, a limit, a
// positive index past the last vertex), so that errors and warnings are its own.
std::optional<ObjLines> parse_obj_chunks(std::string_view bytes, const ReadOptions& options,
                                         bool want_faces, unsigned threads) {
  std::vector<std::size_t> starts = {0};
  for (std::size_t nominal = kObjChunkBytes; nominal < bytes.size(); nominal += kObjChunkBytes) {
    const std::size_t newline = bytes.find('\n', std::max(nominal, starts.back()));
    if (newline == std::string_view::npos || newline + 1 >= bytes.size()) break;
    if (newline + 1 > starts.back()) starts.push_back(newline + 1);
  }
  starts.push_back(bytes.size());
  const std::size_t chunks = starts.size() - 1;
  std::vector<std::optional<ObjLines>> parsed(chunks);
  core::detail::parallel_for(chunks, 1, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      auto lines = parse_obj_lines(bytes.substr(starts[c], starts[c + 1] - starts[c]), options,
                                   want_faces, false);
      if (lines && !lines->needs_whole) parsed[c] = std::move(*lines);
    }
  });
  std::vector<std::size_t> vertex_base(chunks + 1, 0), uv_base(chunks + 1, 0),
      face_base(chunks + 1, 0);
  std::int64_t max_index = 0;
  std::size_t polygons_triangulated = 0;
  bool any_colour = false, any_uv_corner = false;
  for (std::size_t c = 0; c < chunks; ++c) {
    if (!parsed[c]) return std::nullopt;
    const ObjLines& part = *parsed[c];
    vertex_base[c + 1] = vertex_base[c] + part.positions.size();
    uv_base[c + 1] = uv_base[c] + part.uvs.size();
    face_base[c + 1] = face_base[c] + part.faces.size();
    if (part.max_uv_ahead > static_cast<std::int64_t>(uv_base[c])) return std::nullopt;
    for (const auto& relative : part.relative_vertices) {
      if (static_cast<std::int64_t>(vertex_base[c]) + relative.local < 0) return std::nullopt;
    }
    for (const auto& relative : part.relative_uvs) {
      if (static_cast<std::int64_t>(uv_base[c]) + relative.local < 0) return std::nullopt;
    }
    max_index = std::max(max_index, part.max_index_seen);
    polygons_triangulated += part.polygons_triangulated;
    any_colour |= part.any_colour;
    any_uv_corner |= part.any_uv_corner;
  }
  if (vertex_base[chunks] > options.max_vertices || uv_base[chunks] > options.max_vertices ||
      face_base[chunks] > options.max_faces ||
      max_index > static_cast<std::int64_t>(vertex_base[chunks])) {
    return std::nullopt;
  }
  ObjLines all;
  all.positions.resize(vertex_base[chunks]);
  all.uvs.resize(uv_base[chunks]);
  all.faces.resize(face_base[chunks]);
  const bool attributes = options.read_attributes && want_faces;
  if (attributes) {
    all.colours.resize(vertex_base[chunks]);
    all.uv_corners.resize(face_base[chunks]);
  }
  all.polygons_triangulated = polygons_triangulated;
  all.any_colour = any_colour;
  all.any_uv_corner = any_uv_corner;
  all.max_index_seen = max_index;
  core::detail::parallel_for(chunks, 1, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      ObjLines& part = *parsed[c];
      std::copy(part.positions.begin(), part.positions.end(),
                all.positions.begin() + vertex_base[c]);
      std::copy(part.uvs.begin(), part.uvs.end(), all.uvs.begin() + uv_base[c]);
      std::copy(part.faces.begin(), part.faces.end(), all.faces.begin() + face_base[c]);
      for (const auto& relative : part.relative_vertices) {
        all.faces[face_base[c] + relative.slot / 3][relative.slot % 3] =
            static_cast<VertexIndex>(static_cast<std::int64_t>(vertex_base[c]) + relative.local);
      }
      if (attributes) {
        std::copy(part.colours.begin(), part.colours.end(), all.colours.begin() + vertex_base[c]);
        std::copy(part.uv_corners.begin(), part.uv_corners.end(),
                  all.uv_corners.begin() + face_base[c]);
        for (const auto& relative : part.relative_uvs) {
          all.uv_corners[face_base[c] + relative.slot / 3][relative.slot % 3] =
              static_cast<std::uint32_t>(static_cast<std::int64_t>(uv_base[c]) + relative.local);
        }
      }
      part = ObjLines{};  // its memory back before the next chunk's copy
    }
  });
  return all;
}

// Parses OBJ text; faces are skipped when `want_faces` is false (point reading).
Result<LoadedMesh> parse_obj(std::string_view bytes, const ReadOptions& options, bool want_faces) {
  const unsigned threads = core::detail::resolve_threads(options.threads);
  std::optional<ObjLines> chunked;
  if (threads > 1 && bytes.size() >= 2 * kObjChunkBytes) {
    chunked = parse_obj_chunks(bytes, options, want_faces, threads);
  }
  Result<ObjLines> parsed = chunked ? Result<ObjLines>(std::move(*chunked))
                                    : parse_obj_lines(bytes, options, want_faces, true);
  if (!parsed) return std::unexpected(parsed.error());
  ObjLines& lines = *parsed;
  LoadedMesh loaded;
  loaded.report.format = Format::kObj;
  loaded.report.polygons_triangulated = lines.polygons_triangulated;
  if (lines.max_index_seen > static_cast<std::int64_t>(lines.positions.size())) {
    return line_error(kFormat, lines.max_index_line,
                      "face index " + std::to_string(lines.max_index_seen) + " is out of range (" +
                          std::to_string(lines.positions.size()) + " vertices in the file)");
  }
  if (lines.positions.empty()) {
    return make_error(ErrorCode::kBadInput, "OBJ has no vertices ('v' lines)");
  }
  if (lines.any_uv_corner) {
    // Corners without `vt` point at one missing (NaN) entry.
    const auto missing = static_cast<std::uint32_t>(lines.uvs.size());
    lines.uvs.emplace_back(std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::quiet_NaN());
    for (auto& corners : lines.uv_corners) {
      for (auto& corner : corners) {
        if (corner == kNoUv) corner = missing;
      }
    }
    loaded.attributes.texcoords.push_back({std::move(lines.uvs), std::move(lines.uv_corners)});
  }
  if (lines.any_colour) loaded.attributes.colors.values = std::move(lines.colours);
  if (lines.bad_uv_corners > 0) {
    loaded.attributes.warnings.push_back(lines.first_bad_uv + "; " +
                                         std::to_string(lines.bad_uv_corners) +
                                         " corner(s) with such an index have no UV");
  }
  loaded.mesh.positions = std::move(lines.positions);
  loaded.mesh.faces = std::move(lines.faces);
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
