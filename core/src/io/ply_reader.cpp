// Stanford PLY: ASCII, binary little-endian and binary big-endian. Any vertex property layout
// (x, y, z and the optional nx ny nz, class, radius are found by name), faces as a
// `vertex_indices` or `vertex_index` list of any integer type, every other element and
// property skipped. Reads never go past the buffer. The writer is ply_writer.cpp.
// Attributes: vertex colours `red green blue [alpha]` (or `diffuse_*`; integers scaled by
// their type's maximum, display sRGB values kept linear), vertex UVs (`texture_u texture_v`,
// `u v`, `s t`, `texture_s texture_t`) and per-corner UVs (a face `texcoord` list of 2 floats
// per corner, as MeshLab writes them), both kept with glTF's axis (v' = 1 - v); for point sets
// also `face`, `bary0 bary1 bary2` and `material`.

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "common/parallel.h"
#include "io/formats.h"
#include "io/text_scan.h"

namespace bluedart::core::io::detail {

namespace {

enum class Encoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class ScalarType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::size_t size_of(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kUint8: return 1;
    case ScalarType::kInt16:
    case ScalarType::kUint16: return 2;
    case ScalarType::kInt32:
    case ScalarType::kUint32:
    case ScalarType::kFloat32: return 4;
    case ScalarType::kFloat64: return 8;
  }
  return 1;
}

bool is_integer(ScalarType type) {
  return type != ScalarType::kFloat32 && type != ScalarType::kFloat64;
}

bool parse_scalar_type(std::string_view name, ScalarType& type) {
  struct Entry {
    std::string_view name;
    ScalarType type;
  };
  static constexpr Entry kTypes[] = {
      {"char", ScalarType::kInt8},      {"int8", ScalarType::kInt8},
      {"uchar", ScalarType::kUint8},    {"uint8", ScalarType::kUint8},
      {"short", ScalarType::kInt16},    {"int16", ScalarType::kInt16},
      {"ushort", ScalarType::kUint16},  {"uint16", ScalarType::kUint16},
      {"int", ScalarType::kInt32},      {"int32", ScalarType::kInt32},
      {"uint", ScalarType::kUint32},    {"uint32", ScalarType::kUint32},
      {"float", ScalarType::kFloat32},  {"float32", ScalarType::kFloat32},
      {"double", ScalarType::kFloat64}, {"float64", ScalarType::kFloat64}};
  for (const Entry& entry : kTypes) {
    if (entry.name == name) {
      type = entry.type;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  bool is_list = false;
  ScalarType count_type = ScalarType::kUint8;  // lists only
  ScalarType value_type = ScalarType::kFloat32;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
  std::size_t data_line = 0;  // line number of the first data line (ASCII)
};

constexpr std::size_t kMaxElementCount = std::size_t{1} << 40;

Result<Header> parse_header(std::string_view bytes) {
  LineReader lines(bytes);
  std::string_view line;
  if (!lines.next(line) || next_token(line) != "ply" || !next_token(line).empty()) {
    return make_error(ErrorCode::kBadInput, "PLY input does not start with a 'ply' line");
  }
  Header header;
  bool has_format = false;
  while (true) {
    if (!lines.next(line)) {
      return make_error(ErrorCode::kBadInput, "PLY header has no 'end_header' line");
    }
    std::string_view rest = line;
    const std::string_view keyword = next_token(rest);
    const std::size_t line_number = lines.line_number();
    if (keyword == "end_header") break;
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      const std::string_view encoding = next_token(rest);
      const std::string_view version = next_token(rest);
      if (encoding == "ascii") {
        header.encoding = Encoding::kAscii;
      } else if (encoding == "binary_little_endian") {
        header.encoding = Encoding::kBinaryLittleEndian;
      } else if (encoding == "binary_big_endian") {
        header.encoding = Encoding::kBinaryBigEndian;
      } else {
        return line_error("PLY", line_number, "unknown format " + quote(encoding));
      }
      if (version != "1.0") {
        return line_error("PLY", line_number, "unsupported version " + quote(version));
      }
      has_format = true;
    } else if (keyword == "element") {
      Element element;
      element.name = std::string(next_token(rest));
      const std::string_view count_text = next_token(rest);
      std::int64_t count = 0;
      if (element.name.empty() || !parse_int64(count_text, count) || count < 0 ||
          static_cast<std::uint64_t>(count) > kMaxElementCount) {
        return line_error("PLY", line_number, "bad element line " + quote(line));
      }
      element.count = static_cast<std::size_t>(count);
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) {
        return line_error("PLY", line_number, "property before any element: " + quote(line));
      }
      Property property;
      std::string_view type_name = next_token(rest);
      if (type_name == "list") {
        property.is_list = true;
        const std::string_view count_type = next_token(rest);
        if (!parse_scalar_type(count_type, property.count_type) ||
            !is_integer(property.count_type)) {
          return line_error("PLY", line_number, "bad list count type " + quote(count_type));
        }
        type_name = next_token(rest);
      }
      if (!parse_scalar_type(type_name, property.value_type)) {
        return line_error("PLY", line_number, "unknown property type " + quote(type_name));
      }
      property.name = std::string(next_token(rest));
      if (property.name.empty()) {
        return line_error("PLY", line_number, "property without a name: " + quote(line));
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      return line_error("PLY", line_number, "unknown header keyword " + quote(keyword));
    }
  }
  if (!has_format) return make_error(ErrorCode::kBadInput, "PLY header has no 'format' line");
  for (const Element& element : header.elements) {
    if (element.count > 0 && element.properties.empty()) {
      return make_error(ErrorCode::kBadInput, "PLY element '" + element.name + "' has " +
                                                  std::to_string(element.count) +
                                                  " items but no properties");
    }
  }
  header.data_offset = lines.position();
  header.data_line = lines.line_number() + 1;
  return header;
}

template <class T>
T load_raw(const unsigned char* raw) {
  T value;
  std::memcpy(&value, raw, sizeof value);
  return value;
}

// The binary scalar of `type` at `at` as a double (exact for every PLY type); byte-swapped
// when `swap`.
double decode_scalar(const char* at, ScalarType type, bool swap) {
  const std::size_t size = size_of(type);
  unsigned char raw[8];
  std::memcpy(raw, at, size);
  if (swap) {
    for (std::size_t i = 0; i < size / 2; ++i) std::swap(raw[i], raw[size - 1 - i]);
  }
  switch (type) {
    case ScalarType::kInt8: return static_cast<std::int8_t>(raw[0]);
    case ScalarType::kUint8: return raw[0];
    case ScalarType::kInt16: return load_raw<std::int16_t>(raw);
    case ScalarType::kUint16: return load_raw<std::uint16_t>(raw);
    case ScalarType::kInt32: return load_raw<std::int32_t>(raw);
    case ScalarType::kUint32: return load_raw<std::uint32_t>(raw);
    case ScalarType::kFloat32: return load_raw<float>(raw);
    case ScalarType::kFloat64: return load_raw<double>(raw);
  }
  return 0;
}

// Binary values with bounds checks; `error` is set on the first read past the end.
class BinarySource {
 public:
  BinarySource(std::string_view bytes, std::size_t offset, bool is_big_endian)
      : bytes_(bytes),
        offset_(offset),
        swap_(is_big_endian != (std::endian::native == std::endian::big)) {}

  bool read(ScalarType type, double& value) {
    const std::size_t size = size_of(type);
    if (bytes_.size() - offset_ < size) return false;
    value = decode_scalar(bytes_.data() + offset_, type, swap_);
    offset_ += size;
    return true;
  }
  bool skip(std::size_t size) {
    if (bytes_.size() - offset_ < size) return false;
    offset_ += size;
    return true;
  }
  std::size_t remaining() const { return bytes_.size() - offset_; }
  std::size_t offset() const { return offset_; }
  std::string_view bytes() const { return bytes_; }
  bool swaps() const { return swap_; }
  std::string where() const { return "byte offset " + std::to_string(offset_); }
  std::string bad_token() const { return {}; }

 private:
  std::string_view bytes_;
  std::size_t offset_;
  bool swap_;
};

// ASCII values: whitespace-separated tokens across lines.
class AsciiSource {
 public:
  AsciiSource(std::string_view bytes, std::size_t offset, std::size_t line)
      : bytes_(bytes), offset_(offset), line_(line) {}

  bool read(ScalarType type, double& value) {
    while (offset_ < bytes_.size() && (is_space(bytes_[offset_]) || bytes_[offset_] == '\n')) {
      if (bytes_[offset_] == '\n') ++line_;
      ++offset_;
    }
    std::size_t end = offset_;
    while (end < bytes_.size() && !is_space(bytes_[end]) && bytes_[end] != '\n') ++end;
    token_ = bytes_.substr(offset_, end - offset_);
    offset_ = end;
    if (token_.empty()) return false;
    if (!parse_double(token_, value)) return false;
    if (is_integer(type) && value != std::floor(value)) return false;
    return true;
  }
  std::size_t remaining() const { return bytes_.size() - offset_; }
  std::string where() const { return "line " + std::to_string(line_); }
  std::string bad_token() const {
    return token_.empty() ? std::string(" (end of input)") : " (got " + quote(token_) + ")";
  }

 private:
  std::string_view bytes_;
  std::size_t offset_;
  std::size_t line_;
  std::string_view token_;
};

struct PlyData {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;
  std::vector<VertexClass> classes;
  std::vector<float> radii;
  std::vector<Eigen::Vector4f> colors;     // linear RGBA per vertex
  std::vector<Eigen::Vector2f> texcoords;  // per vertex, glTF axis
  std::vector<std::uint32_t> source_faces;
  std::vector<Eigen::Vector3f> barycentrics;
  std::vector<std::uint32_t> materials;
  std::vector<std::array<VertexIndex, 3>> faces;
  std::vector<Eigen::Vector2f> corner_uvs;  // 3 per triangle, from a face `texcoord` list
  std::size_t polygons_triangulated = 0;
  bool has_face_element = false;
};

int find_property(const Element& element, std::string_view name) {
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    if (element.properties[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

// A colour component read as `type` scaled to [0, 1] (integers by their type's maximum).
float unit_value(double value, ScalarType type) {
  switch (type) {
    case ScalarType::kUint8: return static_cast<float>(value / 255.0);
    case ScalarType::kUint16: return static_cast<float>(value / 65535.0);
    case ScalarType::kInt8: return static_cast<float>(value / 127.0);
    case ScalarType::kInt16: return static_cast<float>(value / 32767.0);
    case ScalarType::kInt32: return static_cast<float>(value / 2147483647.0);
    case ScalarType::kUint32: return static_cast<float>(value / 4294967295.0);
    default: return static_cast<float>(value);
  }
}

// The optional vertex attributes beyond position, normal, class and radius: slot indices of
// the properties that hold them, -1 when absent.
struct AttributeSlots {
  int colour[4] = {-1, -1, -1, -1};
  int uv[2] = {-1, -1};
  int face = -1;
  int bary[3] = {-1, -1, -1};
  int material = -1;
};

Result<AttributeSlots> find_attribute_slots(const Element& element, bool for_points) {
  AttributeSlots slots;
  const auto scalar = [&](std::string_view name, int& slot) -> Result<void> {
    slot = find_property(element, name);
    if (slot >= 0 && element.properties[slot].is_list) {
      return make_error(ErrorCode::kBadInput,
                        "PLY vertex property '" + std::string(name) + "' is a list");
    }
    return {};
  };
  for (const std::string_view prefix : {"", "diffuse_"}) {
    if (slots.colour[0] >= 0) break;
    const std::string_view names[4] = {"red", "green", "blue", "alpha"};
    for (int c = 0; c < 4; ++c) {
      if (auto ok = scalar(std::string(prefix) + std::string(names[c]), slots.colour[c]); !ok) {
        return std::unexpected(ok.error());
      }
    }
    if (slots.colour[0] < 0 || slots.colour[1] < 0 || slots.colour[2] < 0) {
      slots.colour[0] = slots.colour[1] = slots.colour[2] = slots.colour[3] = -1;
    }
  }
  static constexpr std::string_view kUvNames[4][2] = {
      {"texture_u", "texture_v"}, {"u", "v"}, {"s", "t"}, {"texture_s", "texture_t"}};
  for (const auto& pair : kUvNames) {
    if (auto ok = scalar(pair[0], slots.uv[0]); !ok) return std::unexpected(ok.error());
    if (auto ok = scalar(pair[1], slots.uv[1]); !ok) return std::unexpected(ok.error());
    if (slots.uv[0] >= 0 && slots.uv[1] >= 0) break;
    slots.uv[0] = slots.uv[1] = -1;
  }
  if (for_points) {
    if (auto ok = scalar("face", slots.face); !ok) return std::unexpected(ok.error());
    if (auto ok = scalar("material", slots.material); !ok) return std::unexpected(ok.error());
    for (int k = 0; k < 3; ++k) {
      if (auto ok = scalar("bary" + std::to_string(k), slots.bary[k]); !ok) {
        return std::unexpected(ok.error());
      }
    }
    if (slots.face < 0 || slots.bary[0] < 0 || slots.bary[1] < 0 || slots.bary[2] < 0) {
      slots.face = slots.bary[0] = slots.bary[1] = slots.bary[2] = -1;
    }
  }
  return slots;
}

// Bytes per item of `element` when no property is a list; 0 otherwise.
std::size_t fixed_item_size(const Element& element, std::vector<std::size_t>& offsets) {
  offsets.clear();
  std::size_t size = 0;
  for (const Property& property : element.properties) {
    if (property.is_list) return 0;
    offsets.push_back(size);
    size += size_of(property.value_type);
  }
  return size;
}

// Items per task of the binary fast path (a fixed size: the same chunks for any thread count).
constexpr std::size_t kItemsPerChunk = std::size_t{1} << 16;

// The binary fast path of read_elements, on ReadOptions::threads threads: an element whose
// items all have one size is decoded item by item at its offset. That is every element
// without lists (vertices among them, stored by `store_vertex`), and a face element whose
// only list is its vertex indices (`index_list`, of an integer type) when every face has as
// many corners as the first. Returns true when it read the whole element (the source is then
// past it), false when the caller must read the element item by item: a layout it does not
// take, too few bytes, a limit reached, or any bad value, whose error the caller's loop then
// names as it always does.
template <class StoreVertex>
bool read_fixed_items(const Element& element, BinarySource& source, bool is_vertex, int index_list,
                      bool no_corner_lists, std::size_t vertex_count, const ReadOptions& options,
                      const StoreVertex& store_vertex, PlyData& data) {
  const std::size_t count = element.count;
  if (count == 0) return false;
  const char* base = source.bytes().data() + source.offset();
  const bool swap = source.swaps();
  const unsigned threads = core::detail::resolve_threads(options.threads);
  std::atomic<bool> failed{false};
  if (index_list < 0) {
    std::vector<std::size_t> offsets;
    const std::size_t size = fixed_item_size(element, offsets);
    if (size == 0 || count > source.remaining() / size) return false;
    if (is_vertex) {
      core::detail::parallel_for(
          count, kItemsPerChunk, threads, [&](std::size_t begin, std::size_t end) {
            std::vector<double> values(offsets.size());
            for (std::size_t item = begin; item < end; ++item) {
              if (failed.load(std::memory_order_relaxed)) return;
              const char* at = base + item * size;
              for (std::size_t p = 0; p < offsets.size(); ++p) {
                values[p] = decode_scalar(at + offsets[p], element.properties[p].value_type, swap);
              }
              if (!store_vertex(item, values.data())) failed.store(true);
            }
          });
      if (failed.load()) return false;
    }
    source.skip(count * size);
    return true;
  }
  if (!no_corner_lists) return false;
  std::size_t before = 0, after = 0;  // bytes of the fixed properties before and after the list
  for (std::size_t p = 0; p < element.properties.size(); ++p) {
    if (static_cast<int>(p) == index_list) continue;
    if (element.properties[p].is_list) return false;
    (static_cast<int>(p) < index_list ? before : after) +=
        size_of(element.properties[p].value_type);
  }
  const Property& list = element.properties[index_list];
  if (!is_integer(list.value_type)) return false;
  const std::size_t count_size = size_of(list.count_type);
  const std::size_t value_size = size_of(list.value_type);
  if (source.remaining() < before + count_size) return false;
  const double first_count = decode_scalar(base + before, list.count_type, swap);
  constexpr std::size_t kMaxCorners = 64;
  if (!(first_count >= 3 && first_count <= kMaxCorners)) return false;
  const auto corners = static_cast<std::size_t>(first_count);
  const std::size_t triangles = corners - 2;
  const std::size_t size = before + count_size + corners * value_size + after;
  if (count > source.remaining() / size || count > options.max_faces / triangles) return false;
  const std::size_t first_face = data.faces.size();
  data.faces.resize(first_face + count * triangles);
  const auto vertices = static_cast<double>(vertex_count);
  core::detail::parallel_for(
      count, kItemsPerChunk, threads, [&](std::size_t begin, std::size_t end) {
        VertexIndex polygon[kMaxCorners];
        for (std::size_t item = begin; item < end; ++item) {
          if (failed.load(std::memory_order_relaxed)) return;
          const char* at = base + item * size + before;
          if (decode_scalar(at, list.count_type, swap) != first_count) {
            failed.store(true);
            return;
          }
          for (std::size_t k = 0; k < corners; ++k) {
            const double value =
                decode_scalar(at + count_size + k * value_size, list.value_type, swap);
            if (!(value >= 0 && value < vertices)) {
              failed.store(true);
              return;
            }
            polygon[k] = static_cast<VertexIndex>(value);
          }
          std::array<VertexIndex, 3>* out = data.faces.data() + first_face + item * triangles;
          for (std::size_t k = 1; k + 1 < corners; ++k)
            out[k - 1] = {polygon[0], polygon[k], polygon[k + 1]};
        }
      });
  if (failed.load()) {
    data.faces.resize(first_face);
    return false;
  }
  if (corners > 3) data.polygons_triangulated += count;
  source.skip(count * size);
  return true;
}

// Reads every element of the data section from `source`.
template <class Source>
Result<void> read_elements(const Header& header, Source& source, const ReadOptions& options,
                           bool want_faces, bool want_attributes, bool want_surface,
                           PlyData& data) {
  std::size_t vertex_count = 0;
  for (const Element& element : header.elements) {
    if (element.name == "vertex") vertex_count = element.count;
  }
  std::vector<double> values;
  std::vector<VertexIndex> polygon;
  std::vector<float> polygon_uvs;
  for (const Element& element : header.elements) {
    // Refuse counts the remaining bytes cannot hold before reserving anything: every item
    // takes at least one byte per scalar (binary) or two per token (ASCII).
    std::size_t min_item_bytes = 0;
    for (const Property& property : element.properties) {
      min_item_bytes +=
          property.is_list ? size_of(property.count_type) : size_of(property.value_type);
    }
    if constexpr (std::is_same_v<Source, AsciiSource>) {
      min_item_bytes = 2 * element.properties.size();
    }
    if (min_item_bytes > 0 && element.count > source.remaining() / min_item_bytes + 1) {
      return make_error(ErrorCode::kBadInput, "PLY element '" + element.name + "' claims " +
                                                  std::to_string(element.count) +
                                                  " items but only " +
                                                  std::to_string(source.remaining()) +
                                                  " bytes follow at " + source.where());
    }
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face" && want_faces;
    int slots[8] = {-1, -1, -1, -1, -1, -1, -1, -1};  // x y z nx ny nz class radius
    int index_list = -1;
    int texcoord_list = -1;  // a face's per-corner UVs
    AttributeSlots extra;
    if (is_vertex) {
      static constexpr std::string_view kNames[8] = {"x",  "y",  "z",     "nx",
                                                     "ny", "nz", "class", "radius"};
      for (int k = 0; k < 8; ++k) {
        slots[k] = find_property(element, kNames[k]);
        if (slots[k] >= 0 && element.properties[slots[k]].is_list) {
          return make_error(ErrorCode::kBadInput,
                            "PLY vertex property '" + std::string(kNames[k]) + "' is a list");
        }
      }
      for (int k = 0; k < 3; ++k) {
        if (slots[k] < 0) {
          return make_error(ErrorCode::kBadInput,
                            "PLY vertex element has no property '" + std::string(kNames[k]) + "'");
        }
      }
      if (element.count > options.max_vertices) {
        return limit_error("max_vertices", options.max_vertices,
                           "PLY vertex count " + std::to_string(element.count));
      }
      const bool has_normals = slots[3] >= 0 && slots[4] >= 0 && slots[5] >= 0;
      if (!has_normals) slots[3] = slots[4] = slots[5] = -1;
      if (!want_attributes) slots[3] = slots[4] = slots[5] = slots[6] = slots[7] = -1;
      if (want_attributes || want_surface) {
        auto found = find_attribute_slots(element, want_attributes);
        if (!found) return std::unexpected(found.error());
        extra = *found;
      }
      // Sized up front: item i is stored at [i], by the sequential loop and the chunks alike.
      data.positions.resize(element.count);
      if (slots[3] >= 0) data.normals.resize(element.count);
      if (slots[6] >= 0) data.classes.resize(element.count);
      if (slots[7] >= 0) data.radii.resize(element.count);
      if (extra.colour[0] >= 0) data.colors.resize(element.count);
      if (extra.uv[0] >= 0) data.texcoords.resize(element.count);
      if (extra.face >= 0) {
        data.source_faces.resize(element.count);
        data.barycentrics.resize(element.count);
      }
      if (extra.material >= 0) data.materials.resize(element.count);
    }
    if (is_face) {
      data.has_face_element = true;
      index_list = find_property(element, "vertex_indices");
      if (index_list < 0) index_list = find_property(element, "vertex_index");
      if (index_list < 0 || !element.properties[index_list].is_list) {
        return make_error(ErrorCode::kBadInput,
                          "PLY face element has no 'vertex_indices' (or 'vertex_index') list");
      }
      if (want_surface) {
        texcoord_list = find_property(element, "texcoord");
        if (texcoord_list >= 0 && !element.properties[texcoord_list].is_list) texcoord_list = -1;
      }
      if (element.count > options.max_faces) {
        return limit_error("max_faces", options.max_faces,
                           "PLY face count " + std::to_string(element.count));
      }
      data.faces.reserve(element.count);
    }
    // A vertex item's values (one per property) into the arrays at [item]; the errors name the
    // item. Safe on several threads at once for different items.
    const auto store_vertex = [&](std::size_t item, const double* values) -> Result<void> {
      data.positions[item] = {values[slots[0]], values[slots[1]], values[slots[2]]};
      if (slots[3] >= 0) {
        data.normals[item] = {values[slots[3]], values[slots[4]], values[slots[5]]};
      }
      if (slots[6] >= 0) {
        const double value = values[slots[6]];
        if (!(value == 0 || value == 1 || value == 2)) {
          return make_error(ErrorCode::kBadInput, "PLY vertex " + std::to_string(item) + " class " +
                                                      format_number(value) + " is not 0, 1 or 2");
        }
        data.classes[item] = static_cast<VertexClass>(static_cast<int>(value));
      }
      if (slots[7] >= 0) data.radii[item] = static_cast<float>(values[slots[7]]);
      if (extra.colour[0] >= 0) {
        Eigen::Vector4f colour(1.0f, 1.0f, 1.0f, 1.0f);
        for (int c = 0; c < 4; ++c) {
          if (extra.colour[c] < 0) continue;
          const float unit = std::clamp(
              unit_value(values[extra.colour[c]], element.properties[extra.colour[c]].value_type),
              0.0f, 1.0f);
          if (!std::isfinite(values[extra.colour[c]])) {
            return make_error(ErrorCode::kBadInput,
                              "PLY vertex " + std::to_string(item) + " colour is not finite");
          }
          colour[c] = c < 3 ? srgb_to_linear(unit) : unit;
        }
        data.colors[item] = colour;
      }
      if (extra.uv[0] >= 0) {
        const double u = values[extra.uv[0]], v = values[extra.uv[1]];
        if (!std::isfinite(u) || !std::isfinite(v)) {
          return make_error(ErrorCode::kBadInput, "PLY vertex " + std::to_string(item) +
                                                      " texture coordinate is not finite");
        }
        data.texcoords[item] = {static_cast<float>(u), static_cast<float>(1.0 - v)};
      }
      if (extra.face >= 0) {
        const double face = values[extra.face];
        if (!(face >= 0 && face <= 4294967295.0) || face != std::floor(face)) {
          return make_error(ErrorCode::kBadInput, "PLY vertex " + std::to_string(item) + " face " +
                                                      format_number(face) + " is not a face index");
        }
        data.source_faces[item] = static_cast<std::uint32_t>(face);
        data.barycentrics[item] = {static_cast<float>(values[extra.bary[0]]),
                                   static_cast<float>(values[extra.bary[1]]),
                                   static_cast<float>(values[extra.bary[2]])};
      }
      if (extra.material >= 0) {
        const double material = values[extra.material];
        if (!(material >= 0 && material <= 4294967295.0) || material != std::floor(material)) {
          return make_error(ErrorCode::kBadInput, "PLY vertex " + std::to_string(item) +
                                                      " material " + format_number(material) +
                                                      " is not a material index");
        }
        data.materials[item] = static_cast<std::uint32_t>(material);
      }
      return {};
    };
    if constexpr (std::is_same_v<Source, BinarySource>) {
      // Fixed-size items are decoded on `threads` threads; anything the fast path does not
      // take, or any error in it, falls through to the item-by-item loop from the element's
      // start, which then gives the same result and the same first error.
      if (read_fixed_items(element, source, is_vertex, is_face ? index_list : -1, texcoord_list < 0,
                           vertex_count, options, store_vertex, data)) {
        continue;
      }
    }
    values.resize(element.properties.size());
    for (std::size_t item = 0; item < element.count; ++item) {
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const Property& property = element.properties[p];
        const auto fail = [&](const std::string& what) {
          return make_error(ErrorCode::kBadInput, "PLY element '" + element.name + "' item " +
                                                      std::to_string(item) + " property '" +
                                                      property.name + "': " + what + " at " +
                                                      source.where() + source.bad_token());
        };
        if (!property.is_list) {
          if (!source.read(property.value_type, values[p])) return fail("bad or missing value");
          continue;
        }
        double count_value = 0;
        if (!source.read(property.count_type, count_value))
          return fail("bad or missing list count");
        if (!(count_value >= 0 && count_value <= static_cast<double>(source.remaining()))) {
          return fail("list count " + std::to_string(static_cast<long long>(count_value)) +
                      " exceeds the remaining data");
        }
        const std::size_t list_size = static_cast<std::size_t>(count_value);
        const bool is_index_list = is_face && static_cast<int>(p) == index_list;
        const bool is_uv_list = is_face && static_cast<int>(p) == texcoord_list;
        if (is_index_list) polygon.clear();
        if (is_uv_list) polygon_uvs.clear();
        for (std::size_t k = 0; k < list_size; ++k) {
          double value = 0;
          if (!source.read(property.value_type, value)) return fail("bad or missing list value");
          if (is_uv_list) {
            if (!std::isfinite(value)) return fail("texture coordinate is not finite");
            polygon_uvs.push_back(static_cast<float>(k % 2 == 0 ? value : 1.0 - value));
          }
          if (!is_index_list) continue;
          if (!(value >= 0 && value < static_cast<double>(vertex_count)) ||
              value != std::floor(value)) {
            return fail("vertex index " + format_number(value) + " is out of range (" +
                        std::to_string(vertex_count) + " vertices)");
          }
          polygon.push_back(static_cast<VertexIndex>(value));
        }
        if (is_index_list) {
          if (polygon.size() < 3) {
            return fail("face has " + std::to_string(polygon.size()) +
                        " corners (needs at least 3)");
          }
          if (polygon.size() > 3) ++data.polygons_triangulated;
          for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
            if (data.faces.size() >= options.max_faces) {
              return limit_error("max_faces", options.max_faces, "PLY triangle count");
            }
            data.faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
          }
        }
      }
      if (texcoord_list >= 0) {
        // Per-corner UVs of the triangles this face gave (NaN when the list does not match
        // the corners: the triangles then have no UV).
        const std::size_t corners = polygon.size();
        const bool matches = polygon_uvs.size() == 2 * corners;
        const float nan = std::numeric_limits<float>::quiet_NaN();
        auto uv_of = [&](std::size_t corner) {
          return matches ? Eigen::Vector2f(polygon_uvs[2 * corner], polygon_uvs[2 * corner + 1])
                         : Eigen::Vector2f(nan, nan);
        };
        for (std::size_t k = 1; k + 1 < corners; ++k) {
          data.corner_uvs.push_back(uv_of(0));
          data.corner_uvs.push_back(uv_of(k));
          data.corner_uvs.push_back(uv_of(k + 1));
        }
      }
      if (is_vertex) {
        if (auto stored = store_vertex(item, values.data()); !stored) return stored;
      }
    }
  }
  return {};
}

Result<PlyData> parse_ply(std::string_view bytes, const ReadOptions& options, bool want_faces,
                          bool want_attributes, bool want_surface) {
  auto header = parse_header(bytes);
  if (!header) return std::unexpected(header.error());
  bool has_vertex = false;
  for (const Element& element : header->elements) has_vertex |= element.name == "vertex";
  if (!has_vertex) return make_error(ErrorCode::kBadInput, "PLY has no 'vertex' element");
  PlyData data;
  Result<void> status;
  if (header->encoding == Encoding::kAscii) {
    AsciiSource source(bytes, header->data_offset, header->data_line);
    status =
        read_elements(*header, source, options, want_faces, want_attributes, want_surface, data);
  } else {
    BinarySource source(bytes, header->data_offset, header->encoding == Encoding::kBinaryBigEndian);
    status =
        read_elements(*header, source, options, want_faces, want_attributes, want_surface, data);
  }
  if (!status) return std::unexpected(status.error());
  return data;
}

}  // namespace

Result<LoadedMesh> read_ply(std::string_view bytes, const ReadOptions& options) {
  auto data = parse_ply(bytes, options, true, false, options.read_attributes);
  if (!data) return std::unexpected(data.error());
  if (data->faces.empty()) {
    return make_error(ErrorCode::kBadInput, data->has_face_element
                                                ? "PLY face element holds no faces"
                                                : "PLY has no 'face' element (a point cloud?)");
  }
  LoadedMesh loaded;
  loaded.report.format = Format::kPly;
  loaded.report.polygons_triangulated = data->polygons_triangulated;
  loaded.mesh.positions = std::move(data->positions);
  loaded.mesh.faces = std::move(data->faces);
  SurfaceAttributes& attributes = loaded.attributes;
  if (!data->texcoords.empty()) {
    attributes.texcoords.push_back({std::move(data->texcoords), {}});
  } else if (!data->corner_uvs.empty() && data->corner_uvs.size() == 3 * loaded.mesh.faces.size()) {
    CornerValues<Eigen::Vector2f> uvs;
    uvs.values = std::move(data->corner_uvs);
    uvs.corners.resize(loaded.mesh.faces.size());
    for (std::size_t t = 0; t < uvs.corners.size(); ++t) {
      const auto first = static_cast<std::uint32_t>(3 * t);
      uvs.corners[t] = {first, first + 1, first + 2};
    }
    attributes.texcoords.push_back(std::move(uvs));
  }
  if (!data->colors.empty()) attributes.colors.values = std::move(data->colors);
  return loaded;
}

Result<PointSet> read_ply_points(std::string_view bytes, const ReadOptions& options) {
  auto data = parse_ply(bytes, options, false, true, false);
  if (!data) return std::unexpected(data.error());
  PointSet points;
  points.positions = std::move(data->positions);
  points.normals = std::move(data->normals);
  points.classes = std::move(data->classes);
  points.radii = std::move(data->radii);
  points.colors = std::move(data->colors);
  points.texcoords = std::move(data->texcoords);
  points.source_faces = std::move(data->source_faces);
  points.barycentrics = std::move(data->barycentrics);
  points.materials = std::move(data->materials);
  return points;
}

}  // namespace bluedart::core::io::detail
