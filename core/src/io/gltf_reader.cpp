// glTF 2.0 meshes and point sets in (.glb and .gltf, with KHR_draco_mesh_compression and
// KHR_mesh_quantization): every object index, buffer view against its buffer, accessor span
// against its view (stride and overflow included), sparse indices and index values against
// the vertex count are checked before they are read. The document itself is parsed by
// parse_model (gltf_document.h).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "io/draco_decode.h"
#include "io/formats.h"
#include "io/gltf_document.h"
#include "io/gltf_materials.h"

namespace bluedart::core::io::detail {
namespace {

// ---------------------------------------------------------------------------------------------
// Accessors: locate every byte before reading it.

int component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;  // INT and DOUBLE are not glTF 2.0 accessor types
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

// One component as a double, normalized integers mapped as the glTF specification says.
double component_value(const unsigned char* at, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t value;
      std::memcpy(&value, at, 1);
      return normalized ? std::max(value / 127.0, -1.0) : value;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      std::uint8_t value;
      std::memcpy(&value, at, 1);
      return normalized ? value / 255.0 : value;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t value;
      std::memcpy(&value, at, 2);
      return normalized ? std::max(value / 32767.0, -1.0) : value;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t value;
      std::memcpy(&value, at, 2);
      return normalized ? value / 65535.0 : value;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t value;
      std::memcpy(&value, at, 4);
      return normalized ? value / 4294967295.0 : value;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float value;
      std::memcpy(&value, at, 4);
      return value;
    }
    default: return 0.0;
  }
}

// The first byte of `count` elements of `element_bytes`, `stride` apart, starting at `offset`
// inside buffer view `view_index`; every bound checked without overflow.
Result<const unsigned char*> view_span(const tinygltf::Model& model, int view_index,
                                       std::uint64_t offset, std::uint64_t stride,
                                       std::uint64_t count, std::uint64_t element_bytes,
                                       const std::string& context) {
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size()) {
    return std::unexpected(bad(context + ": bufferView " + std::to_string(view_index) +
                               " does not exist (" + std::to_string(model.bufferViews.size()) +
                               " buffer views)"));
  }
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(view_index)];
  const std::string view_name = "bufferView " + std::to_string(view_index);
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
    return std::unexpected(bad(view_name + ": buffer " + std::to_string(view.buffer) +
                               " does not exist (" + std::to_string(model.buffers.size()) +
                               " buffers)"));
  }
  const std::vector<unsigned char>& data =
      model.buffers[static_cast<std::size_t>(view.buffer)].data;
  std::uint64_t view_end = 0;
  if (__builtin_add_overflow(std::uint64_t{view.byteOffset}, std::uint64_t{view.byteLength},
                             &view_end) ||
      view_end > data.size()) {
    return std::unexpected(bad(view_name + ": byteOffset " + std::to_string(view.byteOffset) +
                               " + byteLength " + std::to_string(view.byteLength) +
                               " exceeds buffer " + std::to_string(view.buffer) + " of " +
                               std::to_string(data.size()) + " bytes"));
  }
  std::uint64_t span = 0;  // offset + (count - 1) * stride + element_bytes
  if (count > 0 && (__builtin_mul_overflow(count - 1, stride, &span) ||
                    __builtin_add_overflow(span, element_bytes, &span) ||
                    __builtin_add_overflow(span, offset, &span) || span > view.byteLength)) {
    return std::unexpected(bad(
        context + ": " + std::to_string(count) + " elements of " + std::to_string(element_bytes) +
        " bytes, stride " + std::to_string(stride) + ", from byteOffset " + std::to_string(offset) +
        " exceed " + view_name + " byteLength " + std::to_string(view.byteLength)));
  }
  return data.data() + view.byteOffset + offset;
}

/// What an accessor may be, for one use.
struct AccessorRule {
  int components = 3;                // required element width
  std::vector<int> component_types;  // allowed component types
  std::size_t max_count = 0;         // limit on `count` (from ReadOptions)
  const char* limit_name = "max_vertices";
};

// Reads an accessor (dense part and sparse substitution) as `count * components` values.
template <class T>
Result<std::vector<T>> read_accessor(const tinygltf::Model& model, int accessor_index,
                                     const AccessorRule& rule, const std::string& use) {
  if (accessor_index < 0 || static_cast<std::size_t>(accessor_index) >= model.accessors.size()) {
    return std::unexpected(bad(use + ": accessor " + std::to_string(accessor_index) +
                               " does not exist (" + std::to_string(model.accessors.size()) +
                               " accessors)"));
  }
  const tinygltf::Accessor& accessor = model.accessors[static_cast<std::size_t>(accessor_index)];
  const std::string context = use + " accessor " + std::to_string(accessor_index);
  const int components = type_components(accessor.type);
  const int value_bytes = component_bytes(accessor.componentType);
  if (components != rule.components) {
    return std::unexpected(bad(context + ": type has " + std::to_string(components) +
                               " components, expected " + std::to_string(rule.components)));
  }
  if (value_bytes == 0 || std::find(rule.component_types.begin(), rule.component_types.end(),
                                    accessor.componentType) == rule.component_types.end()) {
    return std::unexpected(bad(context + ": componentType " +
                               std::to_string(accessor.componentType) + " is not allowed here"));
  }
  if (accessor.count == 0) return std::unexpected(bad(context + ": count is 0"));
  if (accessor.count > rule.max_count) {
    return std::unexpected(over_limit(context + ": count " + std::to_string(accessor.count) +
                                      " exceeds " + rule.limit_name + " = " +
                                      std::to_string(rule.max_count)));
  }
  const std::size_t count = accessor.count;
  const std::size_t element_bytes = static_cast<std::size_t>(components) * value_bytes;
  if (count > std::numeric_limits<std::size_t>::max() / (2 * element_bytes * sizeof(T))) {
    return std::unexpected(
        over_limit(context + ": count " + std::to_string(count) + " is too large"));
  }
  std::vector<T> values;  // allocated once every span below is known to be inside its buffer

  const auto decode = [&](const unsigned char* at, std::size_t element) {
    for (int component = 0; component < components; ++component) {
      values[element * components + component] = static_cast<T>(component_value(
          at + component * value_bytes, accessor.componentType, accessor.normalized));
    }
  };

  if (accessor.bufferView >= 0) {
    if (static_cast<std::size_t>(accessor.bufferView) >= model.bufferViews.size()) {
      return std::unexpected(
          bad(context + ": bufferView " + std::to_string(accessor.bufferView) + " does not exist"));
    }
    const tinygltf::BufferView& view =
        model.bufferViews[static_cast<std::size_t>(accessor.bufferView)];
    const std::size_t stride = view.byteStride == 0 ? element_bytes : view.byteStride;
    if (stride < element_bytes) {
      return std::unexpected(bad(context + ": byteStride " + std::to_string(view.byteStride) +
                                 " is smaller than the element size " +
                                 std::to_string(element_bytes)));
    }
    auto base = view_span(model, accessor.bufferView, accessor.byteOffset, stride, count,
                          element_bytes, context);
    if (!base) return std::unexpected(base.error());
    values.resize(count * static_cast<std::size_t>(components));
    for (std::size_t element = 0; element < count; ++element)
      decode(*base + element * stride, element);
  } else {
    // No buffer view: all zeros, as the specification says, until sparse values replace some.
    // Such an accessor costs memory without input bytes behind it, so it may hold no more
    // bytes than all buffers together (or 1 MiB).
    std::uint64_t buffer_bytes = 0;
    for (const auto& buffer : model.buffers) buffer_bytes += buffer.data.size();
    if (std::uint64_t{count} * element_bytes > std::max<std::uint64_t>(buffer_bytes, 1 << 20)) {
      return std::unexpected(over_limit(context + ": " + std::to_string(count) +
                                        " elements without a bufferView exceed the " +
                                        std::to_string(buffer_bytes) + " buffer bytes"));
    }
    values.assign(count * static_cast<std::size_t>(components), T{});
  }

  if (accessor.sparse.isSparse) {
    const auto& sparse = accessor.sparse;
    const std::string sparse_context = context + " sparse";
    if (sparse.count <= 0 || static_cast<std::size_t>(sparse.count) > count) {
      return std::unexpected(bad(sparse_context + ": count " + std::to_string(sparse.count) +
                                 " is not in [1, " + std::to_string(count) + "]"));
    }
    const int index_bytes = component_bytes(sparse.indices.componentType);
    if (sparse.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        sparse.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        sparse.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      return std::unexpected(bad(sparse_context + ": indices componentType " +
                                 std::to_string(sparse.indices.componentType) +
                                 " is not an unsigned integer type"));
    }
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
      return std::unexpected(bad(sparse_context + ": negative byteOffset"));
    }
    const auto sparse_count = static_cast<std::uint64_t>(sparse.count);
    auto indices = view_span(model, sparse.indices.bufferView,
                             static_cast<std::uint64_t>(sparse.indices.byteOffset),
                             static_cast<std::uint64_t>(index_bytes), sparse_count,
                             static_cast<std::uint64_t>(index_bytes), sparse_context + " indices");
    if (!indices) return std::unexpected(indices.error());
    auto substitutes = view_span(
        model, sparse.values.bufferView, static_cast<std::uint64_t>(sparse.values.byteOffset),
        element_bytes, sparse_count, element_bytes, sparse_context + " values");
    if (!substitutes) return std::unexpected(substitutes.error());
    for (std::size_t entry = 0; entry < sparse_count; ++entry) {
      const auto target = static_cast<std::uint64_t>(
          component_value(*indices + entry * index_bytes, sparse.indices.componentType, false));
      if (target >= count) {
        return std::unexpected(bad(sparse_context + ": index " + std::to_string(target) +
                                   " of entry " + std::to_string(entry) + " >= count " +
                                   std::to_string(count)));
      }
      decode(*substitutes + entry * element_bytes, static_cast<std::size_t>(target));
    }
  }
  return values;
}

const std::vector<int> kPositionTypes = {
    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
    TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};  // integers: KHR_mesh_quantization
const std::vector<int> kIndexTypes = {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT};
const std::vector<int> kScalarTypes = {
    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT};

Result<std::vector<Eigen::Vector3d>> read_vec3(const tinygltf::Model& model, int accessor_index,
                                               const ReadOptions& options, const std::string& use) {
  AccessorRule rule{3, kPositionTypes, options.max_vertices, "max_vertices"};
  auto values = read_accessor<double>(model, accessor_index, rule, use);
  if (!values) return std::unexpected(values.error());
  std::vector<Eigen::Vector3d> vectors(values->size() / 3);
  for (std::size_t index = 0; index < vectors.size(); ++index) {
    vectors[index] =
        Eigen::Vector3d((*values)[3 * index], (*values)[3 * index + 1], (*values)[3 * index + 2]);
    if (!vectors[index].allFinite()) {
      return std::unexpected(bad(use + " accessor " + std::to_string(accessor_index) +
                                 ": element " + std::to_string(index) + " is not finite"));
    }
  }
  return vectors;
}

// ---------------------------------------------------------------------------------------------
// Primitives.

struct PrimitiveTriangles {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<std::uint32_t, 3>> faces;
  // With ReadOptions::read_attributes: per vertex, [n] = TEXCOORD_n (empty when absent).
  std::vector<std::vector<Eigen::Vector2f>> texcoords;
  std::vector<Eigen::Vector4f> colors;  // COLOR_0 as linear RGBA, or empty
  int material = -1;
  std::size_t index = 0;  // in the mesh's primitives
};

struct MeshTriangles {
  std::vector<PrimitiveTriangles> primitives;
  std::size_t point_primitives = 0;
  std::size_t line_primitives = 0;
};

std::string primitive_name(std::size_t mesh, std::size_t primitive) {
  return "mesh " + std::to_string(mesh) + " primitive " + std::to_string(primitive);
}

Result<PrimitiveTriangles> decode_draco_primitive(const tinygltf::Model& model,
                                                  const tinygltf::Value& extension,
                                                  const ReadOptions& options,
                                                  const std::string& name) {
  const std::string context = name + " " + kDracoExtension;
  if (!extension.IsObject() || !extension.Get("bufferView").IsInt() ||
      !extension.Get("attributes").IsObject()) {
    return std::unexpected(bad(context + ": needs an integer bufferView and an attributes object"));
  }
  const tinygltf::Value& position = extension.Get("attributes").Get("POSITION");
  if (!position.IsInt() || position.GetNumberAsInt() < 0) {
    return std::unexpected(bad(context + ": attributes.POSITION is not a valid attribute id"));
  }
  const int view_index = extension.Get("bufferView").GetNumberAsInt();
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size()) {
    return std::unexpected(
        bad(context + ": bufferView " + std::to_string(view_index) + " does not exist"));
  }
  const auto& view = model.bufferViews[static_cast<std::size_t>(view_index)];
  auto begin = view_span(model, view_index, 0, 1, view.byteLength, 1, context);
  if (!begin) return std::unexpected(begin.error());
  const std::string_view bytes(reinterpret_cast<const char*>(*begin), view.byteLength);
  DracoAttributeIds ids;
  if (options.read_attributes) {
    const tinygltf::Value& texcoord = extension.Get("attributes").Get("TEXCOORD_0");
    const tinygltf::Value& color = extension.Get("attributes").Get("COLOR_0");
    if (texcoord.IsInt()) ids.texcoord = std::max(texcoord.GetNumberAsInt(), 0);
    if (color.IsInt()) ids.color = std::max(color.GetNumberAsInt(), 0);
  }
  auto decoded = decode_draco_triangles(bytes, position.GetNumberAsInt(), options, context, ids);
  if (!decoded) return std::unexpected(decoded.error());
  PrimitiveTriangles triangles;
  triangles.positions = std::move(decoded->positions);
  triangles.faces = std::move(decoded->faces);
  if (!decoded->texcoords.empty()) triangles.texcoords.push_back(std::move(decoded->texcoords));
  triangles.colors = std::move(decoded->colors);
  return triangles;
}

const std::vector<int> kColorTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};

// TEXCOORD_n (n < 8) and COLOR_0 of a primitive, one value per vertex (glTF requires every
// attribute of a primitive to have the vertex count). Integer forms must be normalized, as
// the specification allows them only so; the component_value decode applies that.
Result<void> read_vertex_attributes(const tinygltf::Model& model,
                                    const tinygltf::Primitive& primitive, std::size_t vertex_count,
                                    const ReadOptions& options, const std::string& name,
                                    PrimitiveTriangles& triangles) {
  auto accessor_of = [&](const std::string& semantic) {
    const auto found = primitive.attributes.find(semantic);
    return found == primitive.attributes.end() ? -1 : found->second;
  };
  auto check = [&](int accessor, const std::string& semantic) -> Result<void> {
    const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(accessor)];
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized) {
      return std::unexpected(bad(name + " " + semantic +
                                 ": integer components must be "
                                 "normalized"));
    }
    if (a.count != vertex_count) {
      return std::unexpected(bad(name + " " + semantic + ": " + std::to_string(a.count) +
                                 " values for " + std::to_string(vertex_count) + " vertices"));
    }
    return {};
  };
  auto exists = [&](int accessor, const std::string& semantic) -> Result<void> {
    if (accessor < 0 || static_cast<std::size_t>(accessor) >= model.accessors.size()) {
      return std::unexpected(bad(name + " " + semantic + ": accessor " + std::to_string(accessor) +
                                 " does not exist"));
    }
    return {};
  };
  for (int set = 0; set < 8; ++set) {
    const std::string semantic = "TEXCOORD_" + std::to_string(set);
    const int accessor = accessor_of(semantic);
    if (accessor < 0) {
      if (primitive.attributes.count(semantic) == 0) continue;
    }
    if (auto ok = exists(accessor, semantic); !ok) return ok;
    if (auto ok = check(accessor, semantic); !ok) return ok;
    AccessorRule rule{2, kColorTypes, options.max_vertices, "max_vertices"};
    auto values = read_accessor<float>(model, accessor, rule, name + " " + semantic);
    if (!values) return std::unexpected(values.error());
    std::vector<Eigen::Vector2f> uvs(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v) {
      uvs[v] = {(*values)[2 * v], (*values)[2 * v + 1]};
      if (!uvs[v].allFinite()) {
        return std::unexpected(
            bad(name + " " + semantic + ": value " + std::to_string(v) + " is not finite"));
      }
    }
    triangles.texcoords.resize(static_cast<std::size_t>(set) + 1);
    triangles.texcoords[static_cast<std::size_t>(set)] = std::move(uvs);
  }
  if (const int accessor = accessor_of("COLOR_0"); primitive.attributes.count("COLOR_0") > 0) {
    if (auto ok = exists(accessor, "COLOR_0"); !ok) return ok;
    if (auto ok = check(accessor, "COLOR_0"); !ok) return ok;
    const int width = type_components(model.accessors[static_cast<std::size_t>(accessor)].type);
    if (width != 3 && width != 4) {
      return std::unexpected(bad(name + " COLOR_0: type must be VEC3 or VEC4"));
    }
    AccessorRule rule{width, kColorTypes, options.max_vertices, "max_vertices"};
    auto values = read_accessor<float>(model, accessor, rule, name + " COLOR_0");
    if (!values) return std::unexpected(values.error());
    triangles.colors.resize(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v) {
      const float* c = values->data() + v * static_cast<std::size_t>(width);
      Eigen::Vector4f colour(c[0], c[1], c[2], width == 4 ? c[3] : 1.0f);
      if (!colour.allFinite()) {
        return std::unexpected(
            bad(name + " COLOR_0: value " + std::to_string(v) + " is not finite"));
      }
      triangles.colors[v] = colour.cwiseMax(0.0f).cwiseMin(1.0f);
    }
  }
  return {};
}

// Triangles of one TRIANGLES/TRIANGLE_STRIP/TRIANGLE_FAN primitive in the mesh's own frame.
Result<PrimitiveTriangles> decode_primitive(const tinygltf::Model& model,
                                            const tinygltf::Primitive& primitive,
                                            const ReadOptions& options, const std::string& name) {
  if (const auto draco = primitive.extensions.find(kDracoExtension);
      draco != primitive.extensions.end()) {
    return decode_draco_primitive(model, draco->second, options, name);
  }
  const auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end()) {
    return std::unexpected(bad(name + ": no POSITION attribute"));
  }
  PrimitiveTriangles triangles;
  auto positions = read_vec3(model, position->second, options, name + " POSITION");
  if (!positions) return std::unexpected(positions.error());
  triangles.positions = std::move(*positions);
  const std::size_t vertex_count = triangles.positions.size();
  triangles.material = primitive.material;
  if (options.read_attributes) {
    auto read = read_vertex_attributes(model, primitive, vertex_count, options, name, triangles);
    if (!read) return std::unexpected(read.error());
  }

  std::vector<std::uint32_t> corners;
  if (primitive.indices >= 0) {
    const std::size_t max_corners = options.max_faces > std::numeric_limits<std::size_t>::max() / 4
                                        ? std::numeric_limits<std::size_t>::max()
                                        : 3 * options.max_faces + 2;
    AccessorRule rule{1, kIndexTypes, max_corners, "3 * max_faces"};
    auto indices = read_accessor<std::uint32_t>(model, primitive.indices, rule, name + " indices");
    if (!indices) return std::unexpected(indices.error());
    corners = std::move(*indices);
    for (std::size_t at = 0; at < corners.size(); ++at) {
      if (corners[at] >= vertex_count) {
        return std::unexpected(bad(name + " indices: index " + std::to_string(corners[at]) +
                                   " at " + std::to_string(at) + " >= vertex count " +
                                   std::to_string(vertex_count)));
      }
    }
  } else {
    corners.resize(vertex_count);
    for (std::size_t at = 0; at < vertex_count; ++at) corners[at] = static_cast<std::uint32_t>(at);
  }

  const std::size_t n = corners.size();
  switch (primitive.mode) {
    case TINYGLTF_MODE_TRIANGLES:
      if (n % 3 != 0) {
        return std::unexpected(
            bad(name + ": TRIANGLES with " + std::to_string(n) + " corners, not a multiple of 3"));
      }
      for (std::size_t at = 0; at < n; at += 3) {
        triangles.faces.push_back({corners[at], corners[at + 1], corners[at + 2]});
      }
      break;
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      // Triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}): every other one flipped to keep winding.
      for (std::size_t at = 0; at + 2 < n; ++at) {
        const std::size_t odd = at % 2;
        triangles.faces.push_back({corners[at], corners[at + 1 + odd], corners[at + 2 - odd]});
      }
      break;
    case TINYGLTF_MODE_TRIANGLE_FAN:
      for (std::size_t at = 1; at + 1 < n; ++at) {
        triangles.faces.push_back({corners[at], corners[at + 1], corners[0]});
      }
      break;
    default:
      return std::unexpected(
          bad(name + ": mode " + std::to_string(primitive.mode) + " is not a triangle mode"));
  }
  if (triangles.faces.size() > options.max_faces) {
    return std::unexpected(
        over_limit(name + ": " + std::to_string(triangles.faces.size()) +
                   " faces exceed max_faces = " + std::to_string(options.max_faces)));
  }
  return triangles;
}

Result<MeshTriangles> decode_mesh(const tinygltf::Model& model, std::size_t mesh_index,
                                  const ReadOptions& options) {
  MeshTriangles result;
  const tinygltf::Mesh& mesh = model.meshes[mesh_index];
  for (std::size_t index = 0; index < mesh.primitives.size(); ++index) {
    const tinygltf::Primitive& primitive = mesh.primitives[index];
    switch (primitive.mode) {
      case TINYGLTF_MODE_POINTS: ++result.point_primitives; continue;
      case TINYGLTF_MODE_LINE:
      case TINYGLTF_MODE_LINE_LOOP:
      case TINYGLTF_MODE_LINE_STRIP: ++result.line_primitives; continue;
      default: break;
    }
    auto triangles = decode_primitive(model, primitive, options, primitive_name(mesh_index, index));
    if (!triangles) return std::unexpected(triangles.error());
    triangles->material = primitive.material;
    triangles->index = index;
    result.primitives.push_back(std::move(*triangles));
  }
  return result;
}

// ---------------------------------------------------------------------------------------------
// Scene: nodes placed with their world transforms.

struct Instance {
  std::size_t node = 0;
  std::size_t mesh = 0;
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
};

Result<Eigen::Matrix4d> local_transform(const tinygltf::Node& node, std::size_t index) {
  const std::string name = "node " + std::to_string(index);
  const auto finite = [](const std::vector<double>& values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16 || !finite(node.matrix)) {
      return std::unexpected(bad(name + ": matrix needs 16 finite numbers"));
    }
    return Eigen::Map<const Eigen::Matrix4d>(node.matrix.data());  // column-major, as glTF
  }
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  if (!node.translation.empty()) {
    if (node.translation.size() != 3 || !finite(node.translation)) {
      return std::unexpected(bad(name + ": translation needs 3 finite numbers"));
    }
    transform.translate(
        Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4 || !finite(node.rotation)) {
      return std::unexpected(bad(name + ": rotation needs 4 finite numbers"));
    }
    Eigen::Quaterniond rotation(node.rotation[3], node.rotation[0], node.rotation[1],
                                node.rotation[2]);
    if (!(rotation.norm() > 1e-12)) return std::unexpected(bad(name + ": rotation is zero"));
    transform.rotate(rotation.normalized());
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3 || !finite(node.scale)) {
      return std::unexpected(bad(name + ": scale needs 3 finite numbers"));
    }
    transform.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  }
  return transform.matrix();
}

// Every mesh placement of the scene (default scene, else every root node), walked without
// recursion. Nodes must form trees: a node reached twice (a cycle, or a child of two parents,
// which could also multiply instances exponentially) is an error.
Result<std::vector<Instance>> scene_instances(const tinygltf::Model& model) {
  const std::size_t node_count = model.nodes.size();
  std::vector<int> roots;
  if (model.defaultScene >= 0) {
    if (static_cast<std::size_t>(model.defaultScene) >= model.scenes.size()) {
      return std::unexpected(bad("scene " + std::to_string(model.defaultScene) +
                                 " does not exist (" + std::to_string(model.scenes.size()) +
                                 " scenes)"));
    }
    roots = model.scenes[static_cast<std::size_t>(model.defaultScene)].nodes;
  } else {
    // No default scene: every root node (a node that is nobody's child).
    std::vector<char> is_child(node_count, 0);
    for (const auto& node : model.nodes) {
      for (int child : node.children) {
        if (child >= 0 && static_cast<std::size_t>(child) < node_count) is_child[child] = 1;
      }
    }
    for (std::size_t node = 0; node < node_count; ++node) {
      if (!is_child[node]) roots.push_back(static_cast<int>(node));
    }
  }

  std::vector<Instance> instances;
  std::vector<char> visited(node_count, 0);
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  for (auto root = roots.rbegin(); root != roots.rend(); ++root) {
    stack.emplace_back(*root, Eigen::Matrix4d::Identity());
  }
  while (!stack.empty()) {
    const auto [index, parent] = stack.back();
    stack.pop_back();
    if (index < 0 || static_cast<std::size_t>(index) >= node_count) {
      return std::unexpected(bad("node " + std::to_string(index) + " does not exist (" +
                                 std::to_string(node_count) + " nodes)"));
    }
    if (visited[index]) {
      return std::unexpected(bad("node " + std::to_string(index) +
                                 " is reached twice: the node hierarchy has a cycle or a node "
                                 "with two parents"));
    }
    visited[index] = 1;
    const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
    auto local = local_transform(node, static_cast<std::size_t>(index));
    if (!local) return std::unexpected(local.error());
    const Eigen::Matrix4d world = parent * *local;
    if (!world.allFinite()) {
      return std::unexpected(bad("node " + std::to_string(index) + ": world transform overflows"));
    }
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model.meshes.size()) {
        return std::unexpected(bad("node " + std::to_string(index) + ": mesh " +
                                   std::to_string(node.mesh) + " does not exist (" +
                                   std::to_string(model.meshes.size()) + " meshes)"));
      }
      instances.push_back(
          {static_cast<std::size_t>(index), static_cast<std::size_t>(node.mesh), world});
    }
    for (auto child = node.children.rbegin(); child != node.children.rend(); ++child) {
      stack.emplace_back(*child, world);
    }
  }
  return instances;
}

Eigen::Vector3d apply(const Eigen::Matrix4d& world, const Eigen::Vector3d& point) {
  return world.topLeftCorner<3, 3>() * point + world.topRightCorner<3, 1>();
}

template <class Body>
auto guarded(Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return std::unexpected(over_limit("out of memory while reading"));
  } catch (const std::exception& exception) {
    return std::unexpected(bad(std::string("reader failed: ") + exception.what()));
  }
}

// ---------------------------------------------------------------------------------------------
// Points of POINTS primitives.

struct PrimitivePoints {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;
  std::vector<VertexClass> classes;
  std::vector<float> radii;
  std::vector<std::uint32_t> source_faces;
  std::vector<Eigen::Vector3f> barycentrics;
  std::vector<Eigen::Vector2f> texcoords;
  std::vector<Eigen::Vector4f> colors;
  std::vector<std::uint32_t> materials;
};

// What the point-set writer (gltf_writer.cpp) writes and the point reader takes back besides
// the core attributes; docs/attributes.md lists them.
constexpr std::uint32_t kGlbNoMaterial = 65535;
const std::vector<int> kUnitTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT,
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
const std::vector<int> kFloatTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT};

const tinygltf::Accessor* find_accessor(const tinygltf::Model& model, int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) return nullptr;
  return &model.accessors[static_cast<std::size_t>(index)];
}

// A COLOR_0 or TEXCOORD_n accessor: float, or unsigned byte/short that must be normalized (as
// glTF requires for these semantics). `components` values per element, all finite.
Result<std::vector<double>> read_unit_accessor(const tinygltf::Model& model, int index,
                                               int components, const ReadOptions& options,
                                               const std::string& use) {
  const tinygltf::Accessor* accessor = find_accessor(model, index);
  if (accessor != nullptr && accessor->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT &&
      !accessor->normalized) {
    return std::unexpected(bad(use + " accessor " + std::to_string(index) +
                               ": integer components must be normalized"));
  }
  const AccessorRule rule{components, kUnitTypes, options.max_vertices, "max_vertices"};
  auto values = read_accessor<double>(model, index, rule, use);
  if (!values) return std::unexpected(values.error());
  for (std::size_t at = 0; at < values->size(); ++at) {
    if (!std::isfinite((*values)[at])) {
      return std::unexpected(bad(use + " accessor " + std::to_string(index) + ": element " +
                                 std::to_string(at / components) + " is not finite"));
    }
  }
  return values;
}

// An integer-valued accessor (not normalized): each element's `components` values must be
// integers in [0, 2^32).
Result<std::vector<double>> read_integer_accessor(const tinygltf::Model& model, int index,
                                                  const AccessorRule& rule,
                                                  const std::string& use) {
  const tinygltf::Accessor* accessor = find_accessor(model, index);
  if (accessor != nullptr && accessor->normalized) {
    return std::unexpected(
        bad(use + " accessor " + std::to_string(index) + ": must not be normalized"));
  }
  auto values = read_accessor<double>(model, index, rule, use);
  if (!values) return std::unexpected(values.error());
  for (std::size_t at = 0; at < values->size(); ++at) {
    const double value = (*values)[at];
    if (!(value >= 0.0 && value <= 4294967295.0 && value == std::floor(value))) {
      return std::unexpected(bad(use + " accessor " + std::to_string(index) + ": element " +
                                 std::to_string(at / rule.components) + " holds " +
                                 std::to_string(value) + ", not an unsigned 32-bit integer"));
    }
  }
  return values;
}

// The attributes issue 21 added to point sets: COLOR_0 (VEC3 or VEC4; float or normalized
// integers; clamped to [0, 1]), TEXCOORD_0, _FACE (VEC2 uint16 pair x + 65536 y as written, or
// an integer SCALAR), _BARYCENTRIC (VEC3 float) and _MATERIAL (integer SCALAR, uint16 65535 =
// none). `check_count` rejects an accessor whose count differs from the positions'.
template <class CheckCount>
Result<void> decode_point_attributes(const tinygltf::Model& model,
                                     const tinygltf::Primitive& primitive,
                                     const ReadOptions& options, const std::string& name,
                                     const CheckCount& check_count, PrimitivePoints& points) {
  const auto attribute = [&](const char* key) {
    const auto found = primitive.attributes.find(key);
    return found == primitive.attributes.end() ? -1 : found->second;
  };
  const std::size_t count = points.positions.size();
  if (const int colors = attribute("COLOR_0"); colors >= 0) {
    const tinygltf::Accessor* accessor = find_accessor(model, colors);
    const int components = accessor != nullptr && accessor->type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
    auto values = read_unit_accessor(model, colors, components, options, name + " COLOR_0");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size() / components, "COLOR_0"); !ok) return ok;
    points.colors.resize(count);
    for (std::size_t index = 0; index < count; ++index) {
      Eigen::Vector4f color(1.0f, 1.0f, 1.0f, 1.0f);
      for (int channel = 0; channel < components; ++channel) {
        color[channel] = static_cast<float>((*values)[index * components + channel]);
      }
      points.colors[index] = color.cwiseMax(0.0f).cwiseMin(1.0f);
    }
  }
  if (const int texcoords = attribute("TEXCOORD_0"); texcoords >= 0) {
    auto values = read_unit_accessor(model, texcoords, 2, options, name + " TEXCOORD_0");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size() / 2, "TEXCOORD_0"); !ok) return ok;
    points.texcoords.resize(count);
    for (std::size_t index = 0; index < count; ++index) {
      points.texcoords[index] = Eigen::Vector2f(static_cast<float>((*values)[2 * index]),
                                                static_cast<float>((*values)[2 * index + 1]));
    }
  }
  if (const int faces = attribute("_FACE"); faces >= 0) {
    const tinygltf::Accessor* accessor = find_accessor(model, faces);
    const bool is_pair = accessor == nullptr || accessor->type != TINYGLTF_TYPE_SCALAR;
    const AccessorRule rule =
        is_pair ? AccessorRule{2,
                               {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                               options.max_vertices,
                               "max_vertices"}
                : AccessorRule{1, kScalarTypes, options.max_vertices, "max_vertices"};
    auto values = read_integer_accessor(model, faces, rule, name + " _FACE");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size() / rule.components, "_FACE"); !ok) return ok;
    points.source_faces.resize(count);
    for (std::size_t index = 0; index < count; ++index) {
      points.source_faces[index] =
          is_pair ? static_cast<std::uint32_t>((*values)[2 * index]) +
                        (static_cast<std::uint32_t>((*values)[2 * index + 1]) << 16)
                  : static_cast<std::uint32_t>((*values)[index]);
    }
  }
  if (const int barycentrics = attribute("_BARYCENTRIC"); barycentrics >= 0) {
    const AccessorRule rule{3, kFloatTypes, options.max_vertices, "max_vertices"};
    auto values = read_accessor<double>(model, barycentrics, rule, name + " _BARYCENTRIC");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size() / 3, "_BARYCENTRIC"); !ok) return ok;
    points.barycentrics.resize(count);
    for (std::size_t index = 0; index < count; ++index) {
      const Eigen::Vector3f value(static_cast<float>((*values)[3 * index]),
                                  static_cast<float>((*values)[3 * index + 1]),
                                  static_cast<float>((*values)[3 * index + 2]));
      if (!value.allFinite()) {
        return std::unexpected(
            bad(name + " _BARYCENTRIC: element " + std::to_string(index) + " is not finite"));
      }
      points.barycentrics[index] = value;
    }
  }
  if (const int materials = attribute("_MATERIAL"); materials >= 0) {
    const tinygltf::Accessor* accessor = find_accessor(model, materials);
    const bool is_ushort =
        accessor != nullptr && accessor->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    const AccessorRule rule{1, kScalarTypes, options.max_vertices, "max_vertices"};
    auto values = read_integer_accessor(model, materials, rule, name + " _MATERIAL");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size(), "_MATERIAL"); !ok) return ok;
    points.materials.resize(count);
    for (std::size_t index = 0; index < count; ++index) {
      const auto value = static_cast<std::uint32_t>((*values)[index]);
      points.materials[index] = is_ushort && value == kGlbNoMaterial ? kNoMaterial : value;
    }
  }
  return {};
}

Result<PrimitivePoints> decode_points(const tinygltf::Model& model,
                                      const tinygltf::Primitive& primitive,
                                      const ReadOptions& options, const std::string& name) {
  PrimitivePoints points;
  const auto attribute = [&](const char* key) {
    const auto found = primitive.attributes.find(key);
    return found == primitive.attributes.end() ? -1 : found->second;
  };
  const int position = attribute("POSITION");
  if (position < 0) return std::unexpected(bad(name + ": no POSITION attribute"));
  auto positions = read_vec3(model, position, options, name + " POSITION");
  if (!positions) return std::unexpected(positions.error());
  points.positions = std::move(*positions);
  const std::size_t count = points.positions.size();
  const auto check_count = [&](std::size_t size, const char* key) -> Result<void> {
    if (size != count) {
      return std::unexpected(bad(name + " " + key + ": " + std::to_string(size) + " values for " +
                                 std::to_string(count) + " points"));
    }
    return {};
  };
  if (const int normal = attribute("NORMAL"); normal >= 0) {
    auto normals = read_vec3(model, normal, options, name + " NORMAL");
    if (!normals) return std::unexpected(normals.error());
    if (auto ok = check_count(normals->size(), "NORMAL"); !ok) return std::unexpected(ok.error());
    points.normals = std::move(*normals);
  }
  const AccessorRule scalar{1, kScalarTypes, options.max_vertices, "max_vertices"};
  if (const int classes = attribute("_CLASS"); classes >= 0) {
    auto values = read_accessor<double>(model, classes, scalar, name + " _CLASS");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size(), "_CLASS"); !ok) return std::unexpected(ok.error());
    for (std::size_t index = 0; index < count; ++index) {
      const double value = (*values)[index];
      if (!(value == 0.0 || value == 1.0 || value == 2.0)) {
        return std::unexpected(bad(name + " _CLASS: value " + std::to_string(value) + " of point " +
                                   std::to_string(index) + " is not 0, 1 or 2"));
      }
      points.classes.push_back(static_cast<VertexClass>(static_cast<int>(value)));
    }
  }
  if (const int radii = attribute("_RADIUS"); radii >= 0) {
    auto values = read_accessor<double>(model, radii, scalar, name + " _RADIUS");
    if (!values) return std::unexpected(values.error());
    if (auto ok = check_count(values->size(), "_RADIUS"); !ok) return std::unexpected(ok.error());
    points.radii.assign(values->begin(), values->end());
  }
  if (auto ok = decode_point_attributes(model, primitive, options, name, check_count, points);
      !ok) {
    return std::unexpected(ok.error());
  }
  return points;
}

// ---------------------------------------------------------------------------------------------
// Attributes of the placed primitives, in reader-vertex and reader-triangle order.

// Appends one placed primitive's per-vertex values (NaN where it lacks a set other primitives
// have, so tables stay aligned with the positions), its triangles' material and its origin.
// Called after the primitive's positions were appended at `first`; faces follow.
void append_attributes(const PrimitiveTriangles& primitive, const Instance& instance,
                       std::size_t first, LoadedMesh& loaded) {
  SurfaceAttributes& attributes = loaded.attributes;
  const std::size_t vertices = primitive.positions.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (primitive.texcoords.size() > attributes.texcoords.size()) {
    attributes.texcoords.resize(primitive.texcoords.size());
  }
  for (std::size_t set = 0; set < attributes.texcoords.size(); ++set) {
    auto& values = attributes.texcoords[set].values;
    const bool has = set < primitive.texcoords.size() && !primitive.texcoords[set].empty();
    if (!has && values.empty()) continue;  // padded when a later primitive brings the set
    values.resize(first, Eigen::Vector2f(nan, nan));
    if (has) {
      values.insert(values.end(), primitive.texcoords[set].begin(), primitive.texcoords[set].end());
    } else {
      values.resize(first + vertices, Eigen::Vector2f(nan, nan));
    }
  }
  if (!primitive.colors.empty() || !attributes.colors.values.empty()) {
    auto& values = attributes.colors.values;
    values.resize(first, Eigen::Vector4f::Constant(nan));
    if (!primitive.colors.empty()) {
      values.insert(values.end(), primitive.colors.begin(), primitive.colors.end());
    } else {
      values.resize(first + vertices, Eigen::Vector4f::Constant(nan));
    }
  }
  const std::uint32_t material =
      primitive.material < 0 ? kNoMaterial : static_cast<std::uint32_t>(primitive.material);
  attributes.face_material.resize(loaded.mesh.faces.size() + primitive.faces.size(), material);
  attributes.origins.push_back({static_cast<std::uint32_t>(loaded.mesh.faces.size()),
                                static_cast<std::uint32_t>(primitive.faces.size()),
                                static_cast<std::uint32_t>(instance.node),
                                static_cast<std::uint32_t>(instance.mesh),
                                static_cast<std::uint32_t>(primitive.index)});
}

// Pads the per-vertex tables to the vertex count, drops what no triangle uses, and reads the
// materials with their decoded images.
Result<void> finish_attributes(const ParsedModel& parsed, const ReadOptions& options,
                               LoadedMesh& loaded) {
  SurfaceAttributes& attributes = loaded.attributes;
  const std::size_t vertices = loaded.mesh.positions.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& set : attributes.texcoords) {
    if (!set.values.empty()) set.values.resize(vertices, Eigen::Vector2f(nan, nan));
  }
  if (!attributes.colors.values.empty()) {
    attributes.colors.values.resize(vertices, Eigen::Vector4f::Constant(nan));
  }
  if (std::all_of(attributes.face_material.begin(), attributes.face_material.end(),
                  [](std::uint32_t m) { return m == kNoMaterial; })) {
    attributes.face_material.clear();
  }
  return read_gltf_materials(parsed, options, attributes);
}

}  // namespace

Result<LoadedMesh> read_gltf(std::string_view bytes, const ReadOptions& options) {
  return guarded([&]() -> Result<LoadedMesh> {
    auto parsed = parse_model(bytes, options);
    if (!parsed) return std::unexpected(parsed.error());
    const tinygltf::Model& model = parsed->model;
    auto instances = scene_instances(model);
    if (!instances) return std::unexpected(instances.error());

    LoadedMesh loaded;
    loaded.report.format = parsed->format;
    const std::size_t max_vertices =
        std::min<std::size_t>(options.max_vertices, std::numeric_limits<VertexIndex>::max());
    std::map<std::size_t, MeshTriangles> decoded;  // each mesh decoded once, placed many times
    for (const Instance& instance : *instances) {
      auto found = decoded.find(instance.mesh);
      if (found == decoded.end()) {
        auto mesh = decode_mesh(model, instance.mesh, options);
        if (!mesh) return std::unexpected(mesh.error());
        found = decoded.emplace(instance.mesh, std::move(*mesh)).first;
      }
      const MeshTriangles& mesh = found->second;
      ++loaded.report.instances;
      loaded.report.skipped_point_primitives += mesh.point_primitives;
      loaded.report.skipped_line_primitives += mesh.line_primitives;
      // A mirroring transform turns the winding around; swap two corners to keep it.
      const bool mirrored = instance.world.topLeftCorner<3, 3>().determinant() < 0.0;
      for (const PrimitiveTriangles& primitive : mesh.primitives) {
        const std::size_t first = loaded.mesh.positions.size();
        if (first + primitive.positions.size() > max_vertices) {
          return std::unexpected(over_limit(
              "scene: " + std::to_string(first + primitive.positions.size()) +
              " vertices after instancing exceed max_vertices = " + std::to_string(max_vertices)));
        }
        if (loaded.mesh.faces.size() + primitive.faces.size() > options.max_faces) {
          return std::unexpected(over_limit(
              "scene: " + std::to_string(loaded.mesh.faces.size() + primitive.faces.size()) +
              " faces after instancing exceed max_faces = " + std::to_string(options.max_faces)));
        }
        for (const Eigen::Vector3d& position : primitive.positions) {
          loaded.mesh.positions.push_back(apply(instance.world, position));
        }
        if (options.read_attributes) {
          append_attributes(primitive, instance, first, loaded);
        }
        const auto offset = static_cast<VertexIndex>(first);
        for (const auto& face : primitive.faces) {
          if (mirrored) {
            loaded.mesh.faces.push_back({offset + face[0], offset + face[2], offset + face[1]});
          } else {
            loaded.mesh.faces.push_back({offset + face[0], offset + face[1], offset + face[2]});
          }
        }
      }
    }
    if (options.read_attributes) finish_attributes(*parsed, options, loaded);
    if (loaded.mesh.faces.empty()) {
      return std::unexpected(
          bad("the scene has no triangles (" + std::to_string(loaded.report.instances) +
              " mesh instances, " + std::to_string(loaded.report.skipped_point_primitives) +
              " POINTS and " + std::to_string(loaded.report.skipped_line_primitives) +
              " LINES primitives skipped)"));
    }
    return loaded;
  });
}

Result<PointSet> read_gltf_points(std::string_view bytes, const ReadOptions& options) {
  return guarded([&]() -> Result<PointSet> {
    auto parsed = parse_model(bytes, options);
    if (!parsed) return std::unexpected(parsed.error());
    const tinygltf::Model& model = parsed->model;
    auto instances = scene_instances(model);
    if (!instances) return std::unexpected(instances.error());

    // The POINTS primitives or, in a file without any, the triangle primitives (a mesh's
    // vertices are its points: what write_mesh wrote reads back with its vertex fields, in
    // read_mesh's vertex order). An attribute is kept when every one of them has it.
    const auto is_triangles = [](int mode) {
      return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
             mode == TINYGLTF_MODE_TRIANGLE_FAN;
    };
    bool has_points = false;
    bool has_draco = false;
    for (const Instance& instance : *instances) {
      for (const tinygltf::Primitive& primitive : model.meshes[instance.mesh].primitives) {
        has_points |= primitive.mode == TINYGLTF_MODE_POINTS;
        has_draco |= is_triangles(primitive.mode) &&
                     primitive.extensions.find(kDracoExtension) != primitive.extensions.end();
      }
    }
    PointSet result;
    if (!has_points && has_draco) {
      // Compressed triangles: their positions as the mesh reader decodes them, no fields.
      auto mesh = read_gltf(bytes, options);
      if (!mesh) return std::unexpected(mesh.error());
      result.positions = std::move(mesh->mesh.positions);
      return result;
    }
    std::vector<PrimitivePoints> parts;
    std::vector<Eigen::Matrix4d> transforms;
    for (const Instance& instance : *instances) {
      const tinygltf::Mesh& mesh = model.meshes[instance.mesh];
      for (std::size_t index = 0; index < mesh.primitives.size(); ++index) {
        const int mode = mesh.primitives[index].mode;
        if (has_points ? mode != TINYGLTF_MODE_POINTS : !is_triangles(mode)) continue;
        auto points = decode_points(model, mesh.primitives[index], options,
                                    primitive_name(instance.mesh, index));
        if (!points) return std::unexpected(points.error());
        parts.push_back(std::move(*points));
        transforms.push_back(instance.world);
      }
    }
    if (parts.empty()) {
      // Neither points nor triangles: the mesh reader names what the scene holds.
      auto mesh = read_gltf(bytes, options);
      if (!mesh) return std::unexpected(mesh.error());
      result.positions = std::move(mesh->mesh.positions);
      return result;
    }
    const auto all_have = [&](auto member) {
      return std::all_of(parts.begin(), parts.end(),
                         [&](const PrimitivePoints& part) { return !(part.*member).empty(); });
    };
    const bool has_normals = all_have(&PrimitivePoints::normals);
    const bool has_classes = all_have(&PrimitivePoints::classes);
    const bool has_radii = all_have(&PrimitivePoints::radii);
    const bool has_faces = all_have(&PrimitivePoints::source_faces);
    const bool has_barycentrics = all_have(&PrimitivePoints::barycentrics);
    const bool has_texcoords = all_have(&PrimitivePoints::texcoords);
    const bool has_colors = all_have(&PrimitivePoints::colors);
    const bool has_materials = all_have(&PrimitivePoints::materials);
    std::size_t total = 0;
    for (const auto& part : parts) total += part.positions.size();
    if (total > options.max_vertices) {
      return std::unexpected(
          over_limit("scene: " + std::to_string(total) +
                     " points exceed max_vertices = " + std::to_string(options.max_vertices)));
    }
    for (std::size_t at = 0; at < parts.size(); ++at) {
      const PrimitivePoints& part = parts[at];
      const Eigen::Matrix4d& world = transforms[at];
      const bool is_identity = world.isIdentity(0.0);
      const Eigen::Matrix3d normal_matrix = world.topLeftCorner<3, 3>().inverse().transpose();
      for (std::size_t index = 0; index < part.positions.size(); ++index) {
        result.positions.push_back(is_identity ? part.positions[index]
                                               : apply(world, part.positions[index]));
        if (has_normals) {
          const Eigen::Vector3d normal =
              is_identity ? part.normals[index]
                          : Eigen::Vector3d((normal_matrix * part.normals[index]).normalized());
          result.normals.push_back(normal);
        }
      }
      if (has_classes)
        result.classes.insert(result.classes.end(), part.classes.begin(), part.classes.end());
      if (has_radii) result.radii.insert(result.radii.end(), part.radii.begin(), part.radii.end());
      // Surface attributes do not change with the node's transform.
      const auto append = [](auto& to, const auto& from) {
        to.insert(to.end(), from.begin(), from.end());
      };
      if (has_faces) append(result.source_faces, part.source_faces);
      if (has_barycentrics) append(result.barycentrics, part.barycentrics);
      if (has_texcoords) append(result.texcoords, part.texcoords);
      if (has_colors) append(result.colors, part.colors);
      if (has_materials) append(result.materials, part.materials);
    }
    return result;
  });
}

}  // namespace bluedart::core::io::detail
