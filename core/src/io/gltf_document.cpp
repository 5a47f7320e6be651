// glTF documents: the GLB container checked, buffer URIs resolved under base_directory only,
// the JSON cleaned of what tinygltf 2.7 mishandles, then parsed by tinygltf (gltf_document.h).

#include <cctype>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/gltf_document.h"

namespace bluedart::core::io::detail {
namespace {

/// Deepest JSON nesting accepted. tinygltf converts `extras`/`extensions` recursively, so a
/// deeply nested document would exhaust the stack; real assets stay far below this.
constexpr int kMaxJsonDepth = 64;

/// Required extensions that do not change geometry (materials, textures, lights): accepted.
/// Any other required extension we do not decode is refused with its name.
bool is_accepted_required_extension(const std::string& name) {
  if (name == kDracoExtension || name == "KHR_mesh_quantization") return true;
  if (name.starts_with("KHR_materials_")) return true;
  static const std::set<std::string> kHarmless = {"KHR_texture_transform", "KHR_texture_basisu",
                                                  "EXT_texture_webp",      "EXT_texture_avif",
                                                  "KHR_lights_punctual",   "KHR_xmp_json_ld"};
  return kHarmless.contains(name);
}

std::uint32_t read_u32(const unsigned char* bytes) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes, sizeof(value));
  return value;  // GLB is little-endian, as are the hosts we build for
}

// Largest nesting of objects and arrays in a JSON text (strings skipped).
int json_depth(std::string_view text) {
  int depth = 0;
  int deepest = 0;
  bool in_string = false;
  for (std::size_t at = 0; at < text.size(); ++at) {
    const char c = text[at];
    if (in_string) {
      if (c == '\\') {
        ++at;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      deepest = std::max(deepest, ++depth);
      if (deepest > kMaxJsonDepth) return deepest;
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return deepest;
}

// ---------------------------------------------------------------------------------------------
// Container: GLB header and chunks, checked before tinygltf sees them.

struct GlbParts {
  std::string_view json;
  std::size_t declared_length = 0;  // header `length`; bytes past it are ignored
};

Result<GlbParts> check_glb(std::string_view bytes) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < kGlbHeaderBytes + kGlbChunkHeaderBytes) {
    return std::unexpected(bad("GLB of " + std::to_string(bytes.size()) +
                               " bytes is shorter than its 20-byte header"));
  }
  if (read_u32(data) != kGlbMagic) return std::unexpected(bad("GLB magic is not 'glTF'"));
  const std::uint32_t version = read_u32(data + 4);
  if (version != 2) {
    return std::unexpected(
        Error{ErrorCode::kUnsupported,
              "glTF: GLB version " + std::to_string(version) + " is not supported (only 2)"});
  }
  const std::uint64_t length = read_u32(data + 8);
  if (length > bytes.size()) {
    return std::unexpected(bad("GLB header length " + std::to_string(length) + " exceeds the " +
                               std::to_string(bytes.size()) + " bytes given (truncated file?)"));
  }
  const std::uint64_t json_length = read_u32(data + 12);
  if (read_u32(data + 16) != kGlbJsonChunk) {
    return std::unexpected(bad("GLB first chunk is not JSON"));
  }
  const std::uint64_t json_end = kGlbHeaderBytes + kGlbChunkHeaderBytes + json_length;
  if (json_length == 0 || json_end > length) {
    return std::unexpected(bad("GLB JSON chunk length " + std::to_string(json_length) +
                               " does not fit in length " + std::to_string(length)));
  }
  if (json_end < length) {
    // A BIN chunk follows: its header and payload must lie inside `length`.
    if (json_end + kGlbChunkHeaderBytes > length) {
      return std::unexpected(bad("GLB has " + std::to_string(length - json_end) +
                                 " stray bytes after the JSON chunk"));
    }
    const std::uint64_t bin_length = read_u32(data + json_end);
    if (json_end + kGlbChunkHeaderBytes + bin_length > length) {
      return std::unexpected(bad("GLB BIN chunk length " + std::to_string(bin_length) +
                                 " runs past length " + std::to_string(length)));
    }
    if (read_u32(data + json_end + 4) != kGlbBinChunk) {
      return std::unexpected(bad("GLB second chunk is not BIN"));
    }
  }
  GlbParts parts;
  parts.json = bytes.substr(kGlbHeaderBytes + kGlbChunkHeaderBytes, json_length);
  parts.declared_length = length;
  return parts;
}

// ---------------------------------------------------------------------------------------------
// File access for buffer URIs: refused unless relative, inside base_directory, within budget.

struct FileAccess {
  std::string base_directory;
  std::size_t byte_budget = 0;  // bytes still allowed (max_input_bytes minus what was read)
  std::string refusal;          // first refusal, reported instead of tinygltf's message
};

std::optional<std::filesystem::path> resolve(const std::string& requested, FileAccess& access) {
  std::string_view name = requested;
  if (name.starts_with("./")) name.remove_prefix(2);  // tinygltf retries under "."
  const auto refuse = [&](const std::string& why) -> std::optional<std::filesystem::path> {
    if (access.refusal.empty()) access.refusal = "buffer URI '" + std::string(name) + "' " + why;
    return std::nullopt;
  };
  if (access.base_directory.empty()) {
    return refuse("refused: only embedded data URIs are allowed here");
  }
  if (name.empty() || name.front() == '/' || name.find('\\') != std::string_view::npos ||
      name.find(':') != std::string_view::npos || std::any_of(name.begin(), name.end(), [](char c) {
        return static_cast<unsigned char>(c) < 0x20;
      })) {
    return refuse("refused: not a plain relative file name");
  }
  for (std::size_t begin = 0; begin <= name.size();) {
    const std::size_t end = std::min(name.find('/', begin), name.size());
    if (name.substr(begin, end - begin) == "..") return refuse("refused: '..' is not allowed");
    begin = end + 1;
  }
  std::error_code error;
  const std::filesystem::path base = std::filesystem::canonical(access.base_directory, error);
  if (error) return refuse("refused: base directory is not accessible");
  const std::filesystem::path target =
      std::filesystem::weakly_canonical(base / std::filesystem::path(name), error);
  if (error) return refuse("not found in the base directory");
  // A symbolic link may still point outside: compare canonical paths component by component.
  auto base_part = base.begin();
  auto target_part = target.begin();
  for (; base_part != base.end(); ++base_part, ++target_part) {
    if (target_part == target.end() || *base_part != *target_part) {
      return refuse("refused: resolves outside the base directory");
    }
  }
  if (!std::filesystem::is_regular_file(target, error)) {
    return refuse("not found in the base directory");
  }
  return target;
}

bool file_exists(const std::string& path, void* user_data) {
  return resolve(path, *static_cast<FileAccess*>(user_data)).has_value();
}

std::string expand_file_path(const std::string& path, void*) { return path; }

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user_data) {
  auto& access = *static_cast<FileAccess*>(user_data);
  const auto target = resolve(path, access);
  if (!target) return false;
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(*target, error);
  if (error || size > access.byte_budget) {
    if (access.refusal.empty()) {
      access.refusal = "buffer URI '" + path + "' of " + std::to_string(size) +
                       " bytes exceeds what remains of max_input_bytes";
    }
    if (err) *err = "refused";
    return false;
  }
  std::ifstream stream(*target, std::ios::binary);
  out->resize(static_cast<std::size_t>(size));
  if (size > 0)
    stream.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size));
  if (!stream) {
    if (err) *err = "read failed";
    return false;
  }
  access.byte_budget -= static_cast<std::size_t>(size);
  return true;
}

bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
  if (err) *err = "writing files is disabled";
  return false;
}

// Images are never decoded; the pixels are not needed to sample a surface.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

std::string first_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (const auto newline = text.find('\n'); newline != std::string::npos) {
    text = text.substr(0, newline) + " ...";
  }
  return text;
}

// Two things are removed from the JSON before tinygltf sees it, when present:
// - `images`: never needed to sample a surface, and tinygltf 2.7 takes the address of
//   buffer.data[bufferView.byteOffset] for an image without checking the offset (and decodes
//   embedded image data URIs for nothing);
// - the `indices` of KHR_draco_mesh_compression primitives: tinygltf 2.7 built without Draco
//   rejects an indices accessor without bufferView, which is how those primitives look, and
//   the Draco stream holds the faces anyway.
// Returns the rewritten JSON, or nothing when no change is needed.
// The removed `images` are returned in `images` (what each declares; malformed entries keep
// what could be read, so their use fails later with the image's name).
std::optional<std::string> without_unused_parts(std::string_view json,
                                                std::vector<ImageSource>& images) {
  if (json.find("\"images\"") == std::string_view::npos &&
      json.find(kDracoExtension) == std::string_view::npos) {
    return std::nullopt;
  }
  nlohmann::json document = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded() || !document.is_object()) return std::nullopt;
  if (const auto declared = document.find("images");
      declared != document.end() && declared->is_array()) {
    for (std::size_t index = 0; index < declared->size(); ++index) {
      const nlohmann::json& entry = (*declared)[index];
      ImageSource image;
      auto text = [&](const char* key) {
        const auto found = entry.is_object() ? entry.find(key) : entry.end();
        return found != entry.end() && found->is_string() ? found->get<std::string>()
                                                          : std::string();
      };
      image.uri = text("uri");
      image.mime_type = text("mimeType");
      if (entry.is_object()) {
        const auto view = entry.find("bufferView");
        if (view != entry.end() && view->is_number_integer()) {
          image.buffer_view = view->get<int>();
        }
      }
      std::string label = text("name");
      if (label.empty() && !image.uri.starts_with("data:")) label = image.uri;
      image.name = "image " + std::to_string(index) + (label.empty() ? "" : " '" + label + "'");
      images.push_back(std::move(image));
    }
  }
  bool changed = document.erase("images") > 0;
  const auto meshes = document.find("meshes");
  if (meshes != document.end() && meshes->is_array()) {
    for (auto& mesh : *meshes) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) {
        continue;
      }
      for (auto& primitive : mesh["primitives"]) {
        if (!primitive.is_object() || !primitive.contains("extensions")) continue;
        const auto& extensions = primitive["extensions"];
        if (extensions.is_object() && extensions.contains(kDracoExtension) &&
            primitive.contains("indices")) {
          primitive.erase("indices");
          changed = true;
        }
      }
    }
  }
  if (!changed) return std::nullopt;
  return document.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// The GLB bytes with its JSON chunk replaced (BIN chunk kept as it is).
std::string replace_glb_json(std::string_view glb, std::size_t declared_length,
                             std::string_view old_json, std::string json) {
  while (json.size() % 4 != 0) json.push_back(' ');
  const std::size_t rest_begin = kGlbHeaderBytes + kGlbChunkHeaderBytes + old_json.size();
  const std::string_view rest = glb.substr(rest_begin, declared_length - rest_begin);
  std::string out;
  out.reserve(kGlbHeaderBytes + kGlbChunkHeaderBytes + json.size() + rest.size());
  out.append(glb.substr(0, 8));
  const auto append = [&out](std::uint32_t value) {
    out.append(reinterpret_cast<const char*>(&value), 4);
  };
  append(static_cast<std::uint32_t>(kGlbHeaderBytes + kGlbChunkHeaderBytes + json.size() +
                                    rest.size()));
  append(static_cast<std::uint32_t>(json.size()));
  append(kGlbJsonChunk);
  out += json;
  out.append(rest);
  return out;
}

}  // namespace

Result<ParsedModel> parse_model(std::string_view bytes, const ReadOptions& options) {
  if (bytes.size() > options.max_input_bytes) {
    return std::unexpected(
        over_limit("input of " + std::to_string(bytes.size()) +
                   " bytes exceeds max_input_bytes = " + std::to_string(options.max_input_bytes)));
  }
  if (bytes.size() > std::numeric_limits<std::uint32_t>::max()) {
    return std::unexpected(over_limit("inputs of 4 GiB or more are not supported"));
  }
  const bool is_binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  std::string_view json = bytes;
  std::size_t binary_length = bytes.size();
  if (is_binary) {
    auto parts = check_glb(bytes);
    if (!parts) return std::unexpected(parts.error());
    json = parts->json;
    binary_length = parts->declared_length;
  }
  if (const int depth = json_depth(json); depth > kMaxJsonDepth) {
    return std::unexpected(
        over_limit("JSON nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels"));
  }

  std::string rewritten;  // owns the bytes given to tinygltf when the JSON was rewritten
  std::vector<ImageSource> images;
  if (auto json_text = without_unused_parts(json, images)) {
    if (is_binary) {
      rewritten = replace_glb_json(bytes, binary_length, json, std::move(*json_text));
      binary_length = rewritten.size();
    } else {
      rewritten = std::move(*json_text);
    }
    if (rewritten.size() > std::numeric_limits<std::uint32_t>::max()) {
      return std::unexpected(over_limit("inputs of 4 GiB or more are not supported"));
    }
  }
  const std::string_view input = rewritten.empty() ? bytes : std::string_view(rewritten);

  FileAccess access;
  access.base_directory = options.base_directory;
  access.byte_budget = options.max_input_bytes - bytes.size();
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&file_exists, &expand_file_path, &read_whole_file,
                                              &write_whole_file, &access});
  ParsedModel parsed;
  parsed.format = is_binary ? Format::kGlb : Format::kGltf;
  parsed.images = std::move(images);
  std::string err;
  std::string warn;
  bool ok = false;
  try {
    // base_dir is empty: the callbacks see the URI itself and resolve it under base_directory.
    ok = is_binary
             ? loader.LoadBinaryFromMemory(&parsed.model, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(input.data()),
                                           static_cast<unsigned int>(binary_length), "")
             : loader.LoadASCIIFromString(&parsed.model, &err, &warn, input.data(),
                                          static_cast<unsigned int>(input.size()), "");
  } catch (const std::bad_alloc&) {
    return std::unexpected(over_limit("out of memory while parsing"));
  } catch (const std::exception& exception) {
    return std::unexpected(bad(std::string("parser failed: ") + exception.what()));
  }
  if (!access.refusal.empty()) return std::unexpected(bad(access.refusal));
  if (!ok) {
    return std::unexpected(bad(err.empty() ? "parser failed" : first_line(err)));
  }
  for (const std::string& extension : parsed.model.extensionsRequired) {
    if (!is_accepted_required_extension(extension)) {
      return std::unexpected(Error{ErrorCode::kUnsupported, "glTF: required extension '" +
                                                                extension + "' is not supported"});
    }
  }
  return parsed;
}

namespace {

// RFC 4648 base64 (padding optional, no whitespace), or nullopt on a bad character.
std::optional<std::string> decode_base64(std::string_view text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
  };
  while (!text.empty() && text.back() == '=') text.remove_suffix(1);
  std::string out;
  out.reserve(text.size() / 4 * 3 + 3);
  std::uint32_t bits = 0;
  int count = 0;
  for (const char c : text) {
    const int v = value(c);
    if (v < 0) return std::nullopt;
    bits = (bits << 6) | static_cast<std::uint32_t>(v);
    if (++count == 4) {
      out.push_back(static_cast<char>((bits >> 16) & 0xFF));
      out.push_back(static_cast<char>((bits >> 8) & 0xFF));
      out.push_back(static_cast<char>(bits & 0xFF));
      bits = 0;
      count = 0;
    }
  }
  if (count == 1) return std::nullopt;
  if (count == 2) out.push_back(static_cast<char>((bits >> 4) & 0xFF));
  if (count == 3) {
    out.push_back(static_cast<char>((bits >> 10) & 0xFF));
    out.push_back(static_cast<char>((bits >> 2) & 0xFF));
  }
  return out;
}

// %XX escapes of a URI decoded (glTF URIs are RFC 3986 references).
std::string percent_decoded(std::string_view uri) {
  std::string out;
  for (std::size_t at = 0; at < uri.size(); ++at) {
    if (uri[at] == '%' && at + 2 < uri.size() && std::isxdigit(uri[at + 1]) &&
        std::isxdigit(uri[at + 2])) {
      out.push_back(static_cast<char>(std::stoi(std::string(uri.substr(at + 1, 2)), nullptr, 16)));
      at += 2;
    } else {
      out.push_back(uri[at]);
    }
  }
  return out;
}

}  // namespace

Result<std::string> image_bytes(const ParsedModel& parsed, std::size_t index,
                                const ReadOptions& options) {
  const ImageSource& image = parsed.images.at(index);
  const auto fail = [&](const std::string& why) -> Result<std::string> {
    return std::unexpected(bad(image.name + ": " + why));
  };
  const tinygltf::Model& model = parsed.model;
  if (image.buffer_view >= 0) {
    if (static_cast<std::size_t>(image.buffer_view) >= model.bufferViews.size()) {
      return fail("bufferView " + std::to_string(image.buffer_view) + " does not exist");
    }
    const tinygltf::BufferView& view = model.bufferViews[image.buffer_view];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
      return fail("bufferView " + std::to_string(image.buffer_view) + " names no buffer");
    }
    const auto& data = model.buffers[view.buffer].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
      return fail("bufferView " + std::to_string(image.buffer_view) + " runs past its buffer");
    }
    return std::string(reinterpret_cast<const char*>(data.data()) + view.byteOffset,
                       view.byteLength);
  }
  if (image.uri.empty()) return fail("has neither a uri nor a bufferView");
  if (image.uri.starts_with("data:")) {
    const std::size_t comma = image.uri.find(',');
    if (comma == std::string::npos ||
        image.uri.substr(0, comma).find(";base64") == std::string::npos) {
      return fail("data URI is not base64");
    }
    auto decoded = decode_base64(std::string_view(image.uri).substr(comma + 1));
    if (!decoded) return fail("data URI is not valid base64");
    return std::move(*decoded);
  }
  FileAccess access;
  access.base_directory = options.base_directory;
  access.byte_budget = options.max_input_bytes;
  std::vector<unsigned char> content;
  std::string error;
  const std::string name = percent_decoded(image.uri);
  if (!read_whole_file(&content, &error, name, &access)) {
    std::string why = access.refusal.empty() ? error : access.refusal;
    if (why.starts_with("buffer URI")) why = "URI" + why.substr(std::string("buffer URI").size());
    return fail(why);
  }
  return std::string(content.begin(), content.end());
}

}  // namespace bluedart::core::io::detail
