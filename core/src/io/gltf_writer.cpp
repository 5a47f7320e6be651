// Point sets and attributed meshes out as glTF 2.0 (.glb): one mesh with one primitive, POINTS
// for a point set, indexed TRIANGLES for a mesh. Both carry the same vertex attributes,
// written by one function here: POSITION and, when the set has them, NORMAL, _RADIUS, _CLASS,
// COLOR_0, TEXCOORD_0, _FACE + _BARYCENTRIC and _MATERIAL (docs/attributes.md, "In the
// outputs"); the metadata and the encodings of the application-specific attributes in the
// document's extras; 4-byte aligned views, as validators expect.
//
// glTF allows UNSIGNED_INT only for indices and float holds integers exactly only up to 2^24,
// so the integers go as uint16: a face id as a pair (x + 65536 y, lossless up to 2^32 - 1),
// a material index as one uint16 with 65535 for none. Triangle indices are uint16 when every
// index is below 65535 (the primitive-restart value glTF forbids), else uint32.

#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "bluedart/core/attributes/surface_attributes.h"
#include "io/formats.h"
#include "io/gltf_document.h"

namespace bluedart::core::io::detail {
namespace {

using Json = nlohmann::ordered_json;

void append_bytes(std::string& out, const void* data, std::size_t size) {
  out.append(static_cast<const char*>(data), size);
}

void append_u32(std::string& out, std::uint32_t value) { append_bytes(out, &value, 4); }

void append_u16(std::string& out, std::uint16_t value) { append_bytes(out, &value, 2); }

// The extras key that documents the encodings; callers' metadata may not use it.
constexpr const char* kAttributesKey = "bluedart_attributes";
constexpr std::uint16_t kNoMaterialGlb = 65535;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kModePoints = 0;
constexpr int kModeTriangles = 4;
constexpr std::uint64_t kMaxGlbBytes = std::numeric_limits<std::uint32_t>::max() - 4096;

// The binary chunk and the JSON arrays that index it, one view per accessor.
struct GlbBuffers {
  std::string bin;
  Json buffer_views = Json::array();
  Json accessors = Json::array();

  // A view of `data` and its accessor (returned, for extra fields); views start 4-byte aligned.
  Json& add(const std::string& data, std::optional<int> stride, int target, int component_type,
            std::size_t count, const char* type) {
    while (bin.size() % 4 != 0) bin.push_back('\0');
    Json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", data.size()}};
    if (stride) view["byteStride"] = *stride;
    view["target"] = target;
    bin += data;
    buffer_views.push_back(std::move(view));
    accessors.push_back({{"bufferView", buffer_views.size() - 1},
                         {"componentType", component_type},
                         {"count", count},
                         {"type", type}});
    return accessors.back();
  }
};

// A primitive's vertex attributes (name -> accessor) and the encodings of those a reader that
// does not know bluedart cannot guess.
struct VertexAttributes {
  Json attributes = Json::object();
  Json encodings = Json::object();
};

// Bytes per vertex in the buffer: position 12, normal 12, radius 4, class 4 (one byte in a
// 4-byte slot), colour 16, texcoord 8, face 4 + barycentric 12, material 4 (two bytes in a
// 4-byte slot).
std::uint64_t vertex_bytes(const PointSet& points, bool has_normals) {
  const bool has_faces = !points.source_faces.empty() && !points.barycentrics.empty();
  return 12 + (has_normals ? 12 : 0) + (points.radii.empty() ? 0 : 4) +
         (points.classes.empty() ? 0 : 4) + (points.colors.empty() ? 0 : 16) +
         (points.texcoords.empty() ? 0 : 8) + (has_faces ? 16 : 0) +
         (points.materials.empty() ? 0 : 4);
}

// Writes the vertex fields of `points` (named `owner` in errors: "points", "vertices") into
// `buffers`; `normals` is empty or one per point (the set's own, or a mesh's computed ones).
Result<VertexAttributes> add_vertex_fields(const PointSet& points,
                                           const std::vector<Eigen::Vector3d>& normals,
                                           std::string_view owner, GlbBuffers& buffers) {
  const std::size_t count = points.size();
  const auto field = [&](const char* name, std::size_t index) {
    return std::string(owner) + "." + name + "[" + std::to_string(index) + "]";
  };
  VertexAttributes out;
  const auto add_attribute = [&](const char* name, const std::string& data,
                                 std::optional<int> stride, int component_type,
                                 const char* type) -> Json& {
    Json& accessor = buffers.add(data, stride, kArrayBuffer, component_type, count, type);
    out.attributes[name] = buffers.accessors.size() - 1;
    return accessor;
  };

  // POSITION with the exact float32 bounds.
  std::string positions;
  positions.reserve(12 * count);
  Eigen::Vector3f low = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f high = -low;
  for (std::size_t index = 0; index < count; ++index) {
    const std::optional<Eigen::Vector3f> converted = to_float32(points.positions[index]);
    if (!converted) {
      return make_error(ErrorCode::kInvalidArgument,
                        field("positions", index) + " is not finite as float32");
    }
    low = low.cwiseMin(*converted);
    high = high.cwiseMax(*converted);
    append_bytes(positions, converted->data(), 12);
  }
  const auto as_doubles = [](const Eigen::Vector3f& v) {
    return Json::array({double{v.x()}, double{v.y()}, double{v.z()}});
  };
  Json& position_accessor =
      add_attribute("POSITION", positions, std::nullopt, TINYGLTF_COMPONENT_TYPE_FLOAT, "VEC3");
  position_accessor["min"] = as_doubles(low);
  position_accessor["max"] = as_doubles(high);

  if (!normals.empty()) {
    std::string data;
    data.reserve(12 * count);
    for (std::size_t index = 0; index < count; ++index) {
      const Eigen::Vector3d& normal = normals[index];
      const double length = normal.norm();
      if (!std::isfinite(length) || length < 1e-12) {
        return make_error(ErrorCode::kInvalidArgument,
                          field("normals", index) + " is zero or not finite");
      }
      const Eigen::Vector3f unit = (normal / length).cast<float>();
      append_bytes(data, unit.data(), 12);
    }
    add_attribute("NORMAL", data, std::nullopt, TINYGLTF_COMPONENT_TYPE_FLOAT, "VEC3");
  }
  if (!points.radii.empty()) {
    std::string radii;
    radii.reserve(4 * count);
    for (std::size_t index = 0; index < count; ++index) {
      const float radius = points.radii[index];
      if (!std::isfinite(radius)) {
        return make_error(ErrorCode::kInvalidArgument, field("radii", index) + " is not finite");
      }
      append_bytes(radii, &radius, 4);
    }
    add_attribute("_RADIUS", radii, std::nullopt, TINYGLTF_COMPONENT_TYPE_FLOAT, "SCALAR");
  }
  if (!points.classes.empty()) {
    // Vertex attribute elements must start on 4-byte boundaries: stride 4.
    std::string classes(4 * count, '\0');
    for (std::size_t index = 0; index < count; ++index) {
      const auto value = static_cast<std::uint8_t>(points.classes[index]);
      if (value > 2) {
        return make_error(
            ErrorCode::kInvalidArgument,
            field("classes", index) + " is " + std::to_string(value) + ", expected 0, 1 or 2");
      }
      classes[4 * index] = static_cast<char>(value);
    }
    add_attribute("_CLASS", classes, 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, "SCALAR");
  }

  // The asset's attributes (issue 21); `encodings` says what each application-specific one
  // holds, for readers that do not know bluedart.
  Json& encodings = out.encodings;
  if (!points.colors.empty()) {
    // COLOR_0 is linear RGBA, and float colours must lie in [0, 1]: clamped.
    std::string colors;
    colors.reserve(16 * count);
    for (std::size_t index = 0; index < count; ++index) {
      const Eigen::Vector4f& color = points.colors[index];
      if (!color.allFinite()) {
        return make_error(ErrorCode::kInvalidArgument, field("colors", index) + " is not finite");
      }
      const Eigen::Vector4f clamped = color.cwiseMax(0.0f).cwiseMin(1.0f);
      append_bytes(colors, clamped.data(), 16);
    }
    add_attribute("COLOR_0", colors, std::nullopt, TINYGLTF_COMPONENT_TYPE_FLOAT, "VEC4");
    encodings["COLOR_0"] = "base colour of the source triangle, linear RGBA (float)";
  }
  if (!points.texcoords.empty()) {
    std::string texcoords;
    texcoords.reserve(8 * count);
    for (std::size_t index = 0; index < count; ++index) {
      if (!points.texcoords[index].allFinite()) {
        return make_error(ErrorCode::kInvalidArgument,
                          field("texcoords", index) + " is not finite");
      }
      append_bytes(texcoords, points.texcoords[index].data(), 8);
    }
    add_attribute("TEXCOORD_0", texcoords, std::nullopt, TINYGLTF_COMPONENT_TYPE_FLOAT, "VEC2");
    encodings["TEXCOORD_0"] = "TEXCOORD_0 of the input at the point (float)";
  }
  // The face and its barycentrics are written together or not at all: neither alone places
  // a point on the input (and a face alone is what sets sampled before issue 21 hold).
  if (!points.source_faces.empty() && !points.barycentrics.empty()) {
    std::string faces;
    std::string barycentrics;
    faces.reserve(4 * count);
    barycentrics.reserve(12 * count);
    for (std::size_t index = 0; index < count; ++index) {
      const std::uint32_t face = points.source_faces[index];
      append_u16(faces, static_cast<std::uint16_t>(face & 0xFFFFu));
      append_u16(faces, static_cast<std::uint16_t>(face >> 16));
      if (!points.barycentrics[index].allFinite()) {
        return make_error(ErrorCode::kInvalidArgument,
                          field("barycentrics", index) + " is not finite");
      }
      append_bytes(barycentrics, points.barycentrics[index].data(), 12);
    }
    add_attribute("_FACE", faces, std::nullopt, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, "VEC2");
    add_attribute("_BARYCENTRIC", barycentrics, std::nullopt, TINYGLTF_COMPONENT_TYPE_FLOAT,
                  "VEC3");
    encodings["_FACE"] =
        "source triangle = x + 65536 y (uint16 pair), counted as bluedart reads the input "
        "(OBJ/PLY/OFF: file order after fan triangulation; glTF: node instances in scene "
        "order, their primitives, the triangles of each)";
    encodings["_BARYCENTRIC"] = "coordinates on the source triangle's corners 0, 1, 2 (float)";
  }
  if (!points.materials.empty()) {
    // Vertex attribute elements start on 4-byte boundaries: stride 4.
    std::string materials(4 * count, '\0');
    for (std::size_t index = 0; index < count; ++index) {
      const std::uint32_t material = points.materials[index];
      if (material != kNoMaterial && material >= kNoMaterialGlb) {
        return make_error(ErrorCode::kLimitExceeded,
                          field("materials", index) + " is " + std::to_string(material) +
                              ": glTF _MATERIAL holds indices up to " +
                              std::to_string(kNoMaterialGlb - 1) + " (" +
                              std::to_string(kNoMaterialGlb) + " means none)");
      }
      const std::uint16_t value =
          material == kNoMaterial ? kNoMaterialGlb : static_cast<std::uint16_t>(material);
      std::memcpy(materials.data() + 4 * index, &value, 2);
    }
    add_attribute("_MATERIAL", materials, 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, "SCALAR");
    encodings["_MATERIAL"] = "material index of the source triangle (uint16), 65535 = none";
  }
  if (!encodings.empty()) {
    // Documented beside the others once any is written (a set without them keeps its bytes).
    if (!points.classes.empty())
      encodings["_CLASS"] = "feature class: 0 smooth, 1 sharp, 2 corner (uint8)";
    if (!points.radii.empty()) encodings["_RADIUS"] = "patch radius in mesh units (float)";
  }
  return out;
}

// The document around one primitive and the GLB container around the document and `buffers`.
Result<std::string> assemble_glb(GlbBuffers buffers, Json primitive, Json encodings,
                                 const Metadata& metadata) {
  Json document;
  document["asset"] = {{"version", "2.0"},
                       {"generator", std::string("bluedart ") + BLUEDART_VERSION}};
  document["scene"] = 0;
  document["scenes"] = Json::array({{{"nodes", Json::array({0})}}});
  document["nodes"] = Json::array({{{"mesh", 0}}});
  document["meshes"] = Json::array({{{"primitives", Json::array({std::move(primitive)})}}});
  document["accessors"] = std::move(buffers.accessors);
  document["bufferViews"] = std::move(buffers.buffer_views);
  std::string& bin = buffers.bin;
  while (bin.size() % 4 != 0) bin.push_back('\0');
  document["buffers"] = Json::array({{{"byteLength", bin.size()}}});
  if (!metadata.empty() || !encodings.empty()) {
    Json extras = Json::object();
    for (const auto& [key, text] : metadata) {
      Json value = Json::parse(text, nullptr, /*allow_exceptions=*/false);
      if (value.is_discarded()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "metadata '" + key + "': value is not a JSON text: " + text);
      }
      extras[key] = std::move(value);
    }
    if (!encodings.empty()) extras[kAttributesKey] = std::move(encodings);
    document["extras"] = std::move(extras);
  }

  std::string json = document.dump();
  while (json.size() % 4 != 0) json.push_back(' ');

  std::string glb;
  const std::size_t total =
      kGlbHeaderBytes + kGlbChunkHeaderBytes + json.size() + kGlbChunkHeaderBytes + bin.size();
  glb.reserve(total);
  append_u32(glb, kGlbMagic);
  append_u32(glb, 2);
  append_u32(glb, static_cast<std::uint32_t>(total));
  append_u32(glb, static_cast<std::uint32_t>(json.size()));
  append_u32(glb, kGlbJsonChunk);
  glb += json;
  append_u32(glb, static_cast<std::uint32_t>(bin.size()));
  append_u32(glb, kGlbBinChunk);
  glb += bin;
  return glb;
}

Result<void> check_metadata_keys(const Metadata& metadata) {
  if (metadata.contains(kAttributesKey)) {
    return make_error(ErrorCode::kInvalidArgument, std::string("metadata key '") + kAttributesKey +
                                                       "' is reserved for the attribute encodings");
  }
  return {};
}

// Area-weighted vertex normals of a mesh whose vertices carry none (glTF renderers expect
// NORMAL on a triangle primitive); +z for a vertex no face of non-zero area touches.
std::vector<Eigen::Vector3d> vertex_normals(const AttributedMesh& mesh) {
  const auto& positions = mesh.vertices.positions;
  std::vector<Eigen::Vector3d> normals(positions.size(), Eigen::Vector3d::Zero());
  for (const auto& face : mesh.faces) {
    // The cross product's length is twice the area: the weight.
    const Eigen::Vector3d weighted =
        (positions[face[1]] - positions[face[0]]).cross(positions[face[2]] - positions[face[0]]);
    for (const VertexIndex corner : face) normals[corner] += weighted;
  }
  for (Eigen::Vector3d& normal : normals) {
    const double length = normal.norm();
    normal = std::isfinite(length) && length > 0 ? Eigen::Vector3d(normal / length)
                                                 : Eigen::Vector3d::UnitZ();
  }
  return normals;
}

}  // namespace

Result<std::string> write_glb_points(const PointSet& points, const Metadata& metadata) {
  const std::size_t count = points.size();
  if (count == 0) return make_error(ErrorCode::kInvalidArgument, "points: the point set is empty");
  if (auto checked = check_point_fields(points); !checked) return std::unexpected(checked.error());
  if (auto checked = check_metadata_keys(metadata); !checked) {
    return std::unexpected(checked.error());
  }
  if (std::uint64_t{count} * vertex_bytes(points, !points.normals.empty()) > kMaxGlbBytes - 65536) {
    return make_error(ErrorCode::kLimitExceeded,
                      "points: " + std::to_string(count) + " points do not fit in a 4 GiB GLB");
  }
  try {
    GlbBuffers buffers;
    auto fields = add_vertex_fields(points, points.normals, "points", buffers);
    if (!fields) return std::unexpected(fields.error());
    Json primitive = {{"attributes", std::move(fields->attributes)}, {"mode", kModePoints}};
    return assemble_glb(std::move(buffers), std::move(primitive), std::move(fields->encodings),
                        metadata);
  } catch (const std::exception& exception) {
    return make_error(ErrorCode::kInternal, std::string("glTF writer failed: ") + exception.what());
  }
}

Result<std::string> write_glb_mesh(const AttributedMesh& mesh, const Metadata& metadata) {
  const PointSet& vertices = mesh.vertices;
  const std::size_t count = vertices.size();
  if (auto checked = check_mesh_for_writing(mesh); !checked) {
    return std::unexpected(checked.error());
  }
  if (auto checked = check_metadata_keys(metadata); !checked) {
    return std::unexpected(checked.error());
  }
  // uint16 indices while no index reaches 65535, glTF's primitive-restart value.
  const bool use_short_indices = count <= 65535;
  const std::uint64_t index_bytes =
      std::uint64_t{3} * mesh.faces.size() * (use_short_indices ? 2 : 4);
  if (count >= std::numeric_limits<std::uint32_t>::max() ||
      std::uint64_t{count} * vertex_bytes(vertices, true) + index_bytes > kMaxGlbBytes - 65536) {
    return make_error(ErrorCode::kLimitExceeded,
                      "mesh: " + std::to_string(count) + " vertices and " +
                          std::to_string(mesh.faces.size()) + " faces do not fit in a 4 GiB GLB");
  }
  try {
    GlbBuffers buffers;
    const std::vector<Eigen::Vector3d> computed =
        vertices.normals.empty() ? vertex_normals(mesh) : std::vector<Eigen::Vector3d>{};
    auto fields = add_vertex_fields(
        vertices, vertices.normals.empty() ? computed : vertices.normals, "vertices", buffers);
    if (!fields) return std::unexpected(fields.error());
    std::string indices;
    indices.reserve(index_bytes);
    for (const auto& face : mesh.faces) {
      for (const VertexIndex corner : face) {
        if (use_short_indices) {
          append_u16(indices, static_cast<std::uint16_t>(corner));
        } else {
          append_u32(indices, corner);
        }
      }
    }
    buffers.add(indices, std::nullopt, kElementArrayBuffer,
                use_short_indices ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                  : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                3 * mesh.faces.size(), "SCALAR");
    Json primitive = {{"attributes", std::move(fields->attributes)},
                      {"indices", buffers.accessors.size() - 1},
                      {"mode", kModeTriangles}};
    return assemble_glb(std::move(buffers), std::move(primitive), std::move(fields->encodings),
                        metadata);
  } catch (const std::exception& exception) {
    return make_error(ErrorCode::kInternal, std::string("glTF writer failed: ") + exception.what());
  }
}

}  // namespace bluedart::core::io::detail
