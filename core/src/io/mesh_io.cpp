// The I/O facade: format names and sniffing, size limits, file access, and dispatch to the
// per-format readers and writers of io/formats.h.

#include "bluedart/core/io/mesh_io.h"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io {

namespace {

// A UTF-8 byte order mark some editors put before OBJ/OFF/XYZ text.
std::string_view skip_bom(std::string_view bytes) {
  if (bytes.starts_with("\xEF\xBB\xBF")) bytes.remove_prefix(3);
  return bytes;
}

std::string_view skip_bom_and_space(std::string_view bytes) {
  bytes = skip_bom(bytes);
  while (!bytes.empty() && (detail::is_space(bytes.front()) || bytes.front() == '\n')) {
    bytes.remove_prefix(1);
  }
  return bytes;
}

// True when the first kilobyte looks like text: no NUL and few control bytes.
bool looks_like_text(std::string_view bytes) {
  const std::size_t probe = bytes.size() < 1024 ? bytes.size() : 1024;
  std::size_t control = 0;
  for (std::size_t i = 0; i < probe; ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (c == 0) return false;
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v') ++control;
  }
  return control * 20 <= probe;
}

// First token of the first line that is neither blank nor a '#' or '//' comment.
std::string_view first_content_token(std::string_view bytes) {
  detail::LineReader lines(bytes);
  std::string_view line;
  while (lines.next(line)) {
    std::string_view rest = line;
    const std::string_view token = detail::next_token(rest);
    if (token.empty() || token.starts_with("#") || token.starts_with("//")) continue;
    return token;
  }
  return {};
}

bool is_off_header_token(std::string_view token) {
  if (token.size() < 3 || token.size() > 8 || !token.ends_with("OFF")) return false;
  for (char c : token) {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == 'n')) return false;
  }
  return true;
}

std::string with_path(const std::string& path, const std::string& message) {
  return "'" + path + "': " + message;
}

template <class T>
Result<T> prefix_error(Result<T> result, const std::string& path) {
  if (!result) result.error().message = with_path(path, result.error().message);
  return result;
}

Result<void> check_input_size(std::string_view bytes, const ReadOptions& options) {
  if (bytes.size() > options.max_input_bytes) {
    return make_error(ErrorCode::kLimitExceeded, "input of " + std::to_string(bytes.size()) +
                                                     " bytes exceeds max_input_bytes = " +
                                                     std::to_string(options.max_input_bytes));
  }
  if (bytes.empty()) return make_error(ErrorCode::kBadInput, "input is empty (0 bytes)");
  return {};
}

// The sniffed format, or the caller's hint when the bytes carry no magic of their own.
Format resolve_format(std::string_view bytes, const ReadOptions& options) {
  const Format sniffed = sniff_format(bytes);
  const bool is_guess =
      sniffed == Format::kUnknown || sniffed == Format::kObj || sniffed == Format::kXyz;
  if (is_guess && options.format_hint != Format::kUnknown) return options.format_hint;
  return sniffed;
}

std::unexpected<Error> unknown_format(std::string_view bytes) {
  return make_error(ErrorCode::kUnsupported, "unrecognised input format (first bytes " +
                                                 detail::quote(bytes.substr(0, 16)) +
                                                 "); expected glTF, Draco, OBJ, PLY, OFF or XYZ");
}

std::string errno_message() { return std::generic_category().message(errno); }

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

}  // namespace

std::string_view to_string(Format format) {
  switch (format) {
    case Format::kUnknown: return "unknown";
    case Format::kObj: return "obj";
    case Format::kPly: return "ply";
    case Format::kOff: return "off";
    case Format::kGlb: return "glb";
    case Format::kGltf: return "gltf";
    case Format::kDraco: return "draco";
    case Format::kXyz: return "xyz";
  }
  return "unknown";
}

Format format_from_extension(std::string_view extension) {
  if (extension.starts_with(".")) extension.remove_prefix(1);
  std::string lower(extension);
  for (char& c : lower) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  if (lower == "obj") return Format::kObj;
  if (lower == "ply") return Format::kPly;
  if (lower == "off") return Format::kOff;
  if (lower == "glb") return Format::kGlb;
  if (lower == "gltf") return Format::kGltf;
  if (lower == "drc" || lower == "draco") return Format::kDraco;
  if (lower == "xyz" || lower == "pts" || lower == "xyzn") return Format::kXyz;
  return Format::kUnknown;
}

Format sniff_format(std::string_view bytes) {
  if (bytes.starts_with("glTF")) return Format::kGlb;
  if (bytes.starts_with("DRACO")) return Format::kDraco;
  // A binary PLY is text only up to end_header.
  if (bytes.starts_with("ply\n") || bytes.starts_with("ply\r") || bytes == "ply") {
    return Format::kPly;
  }
  if (!looks_like_text(bytes)) return Format::kUnknown;
  const std::string_view text = skip_bom_and_space(bytes);
  if (text.empty()) return Format::kUnknown;
  if (text.starts_with("ply") && (text.size() == 3 || text[3] == '\n' || text[3] == '\r')) {
    return Format::kPly;
  }
  if (text.front() == '{') {
    return text.find("\"asset\"") != std::string_view::npos ? Format::kGltf : Format::kUnknown;
  }
  const std::string_view token = first_content_token(text);
  if (token.empty()) return Format::kUnknown;
  if (is_off_header_token(token)) return Format::kOff;
  double number = 0;
  const std::string_view number_text = token.substr(0, token.find_first_of(",;"));
  if (detail::parse_double(number_text, number)) return Format::kXyz;
  return Format::kObj;
}

Result<LoadedMesh> read_mesh(std::string_view bytes, const ReadOptions& options) {
  if (auto status = check_input_size(bytes, options); !status) {
    return std::unexpected(status.error());
  }
  bytes = skip_bom(bytes);
  switch (resolve_format(bytes, options)) {
    case Format::kObj: return detail::read_obj(bytes, options);
    case Format::kPly: return detail::read_ply(bytes, options);
    case Format::kOff: return detail::read_off(bytes, options);
    case Format::kGlb:
    case Format::kGltf: return detail::read_gltf(bytes, options);
    case Format::kDraco: return detail::read_draco(bytes, options);
    case Format::kXyz:
      return make_error(ErrorCode::kBadInput, "input is an XYZ point list, not a mesh (no faces)");
    case Format::kUnknown: break;
  }
  return unknown_format(bytes);
}

namespace {

// The bytes of an input file, and `options` completed from its path: its folder as the
// base directory and its extension as the format hint, unless the caller set them.
Result<std::string> read_input_file(const std::string& path, ReadOptions& options) {
  auto bytes = read_file_bytes(path, options.max_input_bytes);
  if (!bytes) return std::unexpected(bytes.error());
  const std::filesystem::path file(path);
  if (options.base_directory.empty()) {
    options.base_directory = file.has_parent_path() ? file.parent_path().string() : ".";
  }
  if (options.format_hint == Format::kUnknown) {
    options.format_hint = format_from_extension(file.extension().string());
  }
  return bytes;
}

}  // namespace

Result<LoadedMesh> read_mesh_file(const std::string& path, ReadOptions options) {
  auto bytes = read_input_file(path, options);
  if (!bytes) return std::unexpected(bytes.error());
  return prefix_error(read_mesh(*bytes, options), path);
}

Result<PointSet> read_points(std::string_view bytes, const ReadOptions& options) {
  if (auto status = check_input_size(bytes, options); !status) {
    return std::unexpected(status.error());
  }
  bytes = skip_bom(bytes);
  Result<PointSet> points = unknown_format(bytes);
  switch (resolve_format(bytes, options)) {
    case Format::kObj: points = detail::read_obj_points(bytes, options); break;
    case Format::kPly: points = detail::read_ply_points(bytes, options); break;
    case Format::kOff: points = detail::read_off_points(bytes, options); break;
    case Format::kXyz: points = detail::read_xyz_points(bytes, options); break;
    case Format::kGlb:
    case Format::kGltf: points = detail::read_gltf_points(bytes, options); break;
    case Format::kDraco: points = detail::read_draco_points(bytes, options); break;
    case Format::kUnknown: break;
  }
  if (points && points->empty()) {
    return make_error(ErrorCode::kBadInput, "input holds no points");
  }
  return points;
}

Result<PointSet> read_points_file(const std::string& path, ReadOptions options) {
  auto bytes = read_input_file(path, options);
  if (!bytes) return std::unexpected(bytes.error());
  return prefix_error(read_points(*bytes, options), path);
}

Result<std::string> write_points(const PointSet& points, Format format, const Metadata& metadata) {
  if (auto status = detail::check_point_fields(points); !status) {
    return std::unexpected(status.error());
  }
  switch (format) {
    case Format::kPly: return detail::write_ply_points(points, metadata);
    case Format::kXyz: return detail::write_xyz_points(points);
    case Format::kGlb: return detail::write_glb_points(points, metadata);
    case Format::kDraco: return detail::write_draco_points(points);
    default: break;
  }
  return make_error(ErrorCode::kUnsupported, "cannot write point sets as '" +
                                                 std::string(to_string(format)) +
                                                 "' (supported: ply, glb, draco, xyz)");
}

namespace {

Result<void> write_bytes_file(const std::string& bytes, const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) {
    return make_error(ErrorCode::kIoError,
                      with_path(path, "cannot open for writing: " + errno_message()));
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size()) {
    return make_error(ErrorCode::kIoError, with_path(path, "write failed: " + errno_message()));
  }
  if (std::fclose(file.release()) != 0) {
    return make_error(ErrorCode::kIoError, with_path(path, "close failed: " + errno_message()));
  }
  return {};
}

}  // namespace

Result<void> write_points_file(const PointSet& points, const std::string& path, Format format,
                               const Metadata& metadata) {
  auto encoded = write_points(points, format, metadata);
  if (!encoded) return std::unexpected(encoded.error());
  return write_bytes_file(*encoded, path);
}

Result<std::string> write_mesh(const AttributedMesh& mesh, Format format,
                               const Metadata& metadata) {
  switch (format) {
    case Format::kGlb: return detail::write_glb_mesh(mesh, metadata);
    case Format::kPly: return detail::write_ply_mesh(mesh, metadata);
    case Format::kObj: return detail::write_obj_mesh(mesh, metadata);
    case Format::kOff: return detail::write_off_mesh(mesh, metadata);
    default: break;
  }
  return make_error(ErrorCode::kUnsupported, "cannot write meshes as '" +
                                                 std::string(to_string(format)) +
                                                 "' (supported: glb, ply, obj, off)");
}

Result<void> write_mesh_file(const AttributedMesh& mesh, const std::string& path, Format format,
                             const Metadata& metadata) {
  auto encoded = write_mesh(mesh, format, metadata);
  if (!encoded) return std::unexpected(encoded.error());
  return write_bytes_file(*encoded, path);
}

Result<std::string> read_file_bytes(const std::string& path, std::size_t max_bytes) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) {
    return make_error(ErrorCode::kIoError, with_path(path, "cannot read: no such file"));
  }
  if (std::filesystem::is_directory(status)) {
    return make_error(ErrorCode::kIoError, with_path(path, "cannot read: is a directory"));
  }
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    return make_error(ErrorCode::kIoError, with_path(path, "cannot open: " + errno_message()));
  }
  std::string bytes;
  if (std::filesystem::is_regular_file(status)) {
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (!error) {
      if (size > max_bytes) {
        return make_error(
            ErrorCode::kLimitExceeded,
            with_path(path, "file of " + std::to_string(size) + " bytes exceeds the limit of " +
                                std::to_string(max_bytes) + " bytes"));
      }
      bytes.reserve(static_cast<std::size_t>(size));
    }
  }
  // Read in chunks so pipes and files that grow while read still obey the limit.
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  auto buffer = std::make_unique<char[]>(kChunk);
  while (true) {
    const std::size_t got = std::fread(buffer.get(), 1, kChunk, file.get());
    if (got > 0) {
      if (bytes.size() + got > max_bytes) {
        return make_error(
            ErrorCode::kLimitExceeded,
            with_path(path, "input exceeds the limit of " + std::to_string(max_bytes) + " bytes"));
      }
      bytes.append(buffer.get(), got);
    }
    if (got < kChunk) break;
  }
  if (std::ferror(file.get())) {
    return make_error(ErrorCode::kIoError, with_path(path, "read failed: " + errno_message()));
  }
  return bytes;
}

}  // namespace bluedart::core::io

namespace bluedart::core::io::detail {

Result<void> check_point_fields(const PointSet& points, std::string_view owner) {
  const std::size_t count = points.size();
  for (const auto& [size, field] :
       {std::pair{points.normals.size(), "normals"}, std::pair{points.classes.size(), "classes"},
        std::pair{points.radii.size(), "radii"},
        std::pair{points.source_faces.size(), "source_faces"},
        std::pair{points.barycentrics.size(), "barycentrics"},
        std::pair{points.texcoords.size(), "texcoords"}, std::pair{points.colors.size(), "colors"},
        std::pair{points.materials.size(), "materials"}}) {
    if (size != 0 && size != count) {
      return make_error(ErrorCode::kInvalidArgument,
                        std::string(owner) + "." + field + ": " + std::to_string(size) +
                            " values for " + std::to_string(count) + " " + std::string(owner));
    }
  }
  return {};
}

Result<void> check_mesh_for_writing(const AttributedMesh& mesh) {
  const std::size_t count = mesh.vertices.size();
  if (count == 0) return make_error(ErrorCode::kInvalidArgument, "vertices: the mesh has none");
  if (mesh.faces.empty())
    return make_error(ErrorCode::kInvalidArgument, "faces: the mesh has none");
  if (auto checked = check_point_fields(mesh.vertices, "vertices"); !checked) return checked;
  for (std::size_t face = 0; face < mesh.faces.size(); ++face) {
    for (int corner = 0; corner < 3; ++corner) {
      const VertexIndex vertex = mesh.faces[face][corner];
      if (vertex >= count) {
        return make_error(ErrorCode::kInvalidArgument,
                          "faces[" + std::to_string(face) + "][" + std::to_string(corner) +
                              "] = " + std::to_string(vertex) + " is out of range (" +
                              std::to_string(count) + " vertices)");
      }
    }
  }
  return {};
}

Result<std::string> comment_lines(const Metadata& metadata, std::string_view prefix) {
  std::string lines;
  for (const auto& [key, value] : metadata) {
    if (key.empty() || key.find_first_of(" \t\r\n") != std::string::npos ||
        value.find_first_of("\r\n") != std::string::npos) {
      return make_error(
          ErrorCode::kInvalidArgument,
          "metadata key " + quote(key) + " must be one word and its value one line for a comment");
    }
    lines += std::string(prefix) + " " + key + " " + value + "\n";
  }
  return lines;
}

}  // namespace bluedart::core::io::detail
