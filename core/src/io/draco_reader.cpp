// Raw Draco bitstreams (.drc) in: meshes and point clouds; and the Draco mesh decoding that
// the glTF reader uses for KHR_draco_mesh_compression. The writer is draco_writer.cpp.
//
// The decoder is trusted only to return a structure: every attribute it returns is checked
// (present, enough components, point-to-value mapping in range, each value's bytes inside the
// attribute buffer) and every face index against the point count before anything is read.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <draco/attributes/point_attribute.h>
#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <draco/metadata/geometry_metadata.h>
#include <draco/point_cloud/point_cloud.h>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "io/draco_decode.h"
#include "io/formats.h"
#include "io/isolated.h"

namespace bluedart::core::io::detail {
namespace {

constexpr int kMaxComponents = 4;

std::string prefixed(std::string_view context, const std::string& message) {
  return std::string(context) + ": " + message;
}

// Reads one attribute's values point by point after validating what the decoder returned.
class AttributeReader {
 public:
  static Result<AttributeReader> make(const draco::PointAttribute* attribute,
                                      std::uint32_t num_points, int components,
                                      std::string_view context, std::string_view name) {
    const auto fail = [&](const std::string& why) {
      return make_error(ErrorCode::kBadInput,
                        prefixed(context, "attribute " + std::string(name) + ": " + why));
    };
    if (attribute == nullptr) return fail("missing");
    if (attribute->num_components() < components || components > kMaxComponents) {
      return fail("has " + std::to_string(attribute->num_components()) + " components, expected " +
                  std::to_string(components));
    }
    const draco::DataType type = attribute->data_type();
    if (type < draco::DT_INT8 || type > draco::DT_FLOAT64) {
      return fail("has data type " + std::to_string(static_cast<int>(type)) +
                  ", expected an integer or floating-point type");
    }
    const std::int32_t value_bytes = draco::DataTypeLength(type);
    if (value_bytes <= 0 || attribute->buffer() == nullptr) return fail("has no data");
    if (attribute->byte_offset() < 0 ||
        attribute->byte_stride() < std::int64_t{value_bytes} * attribute->num_components()) {
      return fail("has an invalid layout (stride " + std::to_string(attribute->byte_stride()) +
                  ")");
    }
    if (!attribute->is_mapping_identity() && attribute->indices_map_size() < num_points) {
      return fail("maps " + std::to_string(attribute->indices_map_size()) + " of " +
                  std::to_string(num_points) + " points");
    }
    AttributeReader reader;
    reader.attribute_ = attribute;
    reader.components_ = components;
    reader.value_bytes_ = value_bytes;
    reader.context_ = std::string(context);
    reader.name_ = std::string(name);
    return reader;
  }

  // Writes `components_` values of `point` into `out`; false when its value is out of range.
  bool read(std::uint32_t point, double* out) const {
    const draco::AttributeValueIndex value = attribute_->mapped_index(draco::PointIndex(point));
    if (value.value() >= attribute_->size()) return false;
    const std::int64_t begin =
        attribute_->byte_offset() + attribute_->byte_stride() * std::int64_t{value.value()};
    const std::int64_t end = begin + std::int64_t{value_bytes_} * components_;
    if (begin < 0 || end > static_cast<std::int64_t>(attribute_->buffer()->data_size())) {
      return false;
    }
    // Converted here from the raw bytes (memcpy: the buffer gives no alignment guarantee).
    const std::uint8_t* at = attribute_->buffer()->data() + begin;
    for (int component = 0; component < components_; ++component) {
      out[component] = component_value(at + component * value_bytes_);
    }
    return true;
  }

  // One component as a double; normalized integers map to [0, 1] or [-1, 1] as in Draco.
  double component_value(const std::uint8_t* at) const {
    const bool normalized = attribute_->normalized();
    const auto integer = [&](auto value) {
      std::memcpy(&value, at, sizeof(value));
      using T = decltype(value);
      return normalized
                 ? static_cast<double>(value) / static_cast<double>(std::numeric_limits<T>::max())
                 : static_cast<double>(value);
    };
    switch (attribute_->data_type()) {
      case draco::DT_INT8: return integer(std::int8_t{});
      case draco::DT_UINT8: return integer(std::uint8_t{});
      case draco::DT_INT16: return integer(std::int16_t{});
      case draco::DT_UINT16: return integer(std::uint16_t{});
      case draco::DT_INT32: return integer(std::int32_t{});
      case draco::DT_UINT32: return integer(std::uint32_t{});
      case draco::DT_INT64: return integer(std::int64_t{});
      case draco::DT_UINT64: return integer(std::uint64_t{});
      case draco::DT_FLOAT32: {
        float value;
        std::memcpy(&value, at, sizeof(value));
        return value;
      }
      case draco::DT_FLOAT64: {
        double value;
        std::memcpy(&value, at, sizeof(value));
        return value;
      }
      default: return 0.0;  // excluded by make()
    }
  }

  Error error_at(std::uint32_t point) const {
    return Error{ErrorCode::kBadInput,
                 prefixed(context_, "attribute " + name_ + " of point " + std::to_string(point) +
                                        " is out of range")};
  }

 private:
  const draco::PointAttribute* attribute_ = nullptr;
  int components_ = 0;
  std::int32_t value_bytes_ = 0;
  std::string context_;
  std::string name_;
};

Result<std::vector<Eigen::Vector3d>> read_vectors(const draco::PointAttribute* attribute,
                                                  std::uint32_t num_points,
                                                  std::string_view context, std::string_view name,
                                                  bool require_finite) {
  auto reader = AttributeReader::make(attribute, num_points, 3, context, name);
  if (!reader) return std::unexpected(reader.error());
  std::vector<Eigen::Vector3d> values(num_points);
  for (std::uint32_t point = 0; point < num_points; ++point) {
    double value[kMaxComponents] = {};
    if (!reader->read(point, value)) return std::unexpected(reader->error_at(point));
    if (require_finite &&
        !(std::isfinite(value[0]) && std::isfinite(value[1]) && std::isfinite(value[2]))) {
      return make_error(ErrorCode::kBadInput,
                        prefixed(context, std::string(name) + " of point " + std::to_string(point) +
                                              " is not finite"));
    }
    values[point] = Eigen::Vector3d(value[0], value[1], value[2]);
  }
  return values;
}

// `components` floats per point (the attribute may have more; they are ignored), finite.
Result<std::vector<float>> read_floats(const draco::PointAttribute* attribute,
                                       std::uint32_t num_points, int components,
                                       std::string_view context, std::string_view name) {
  auto reader = AttributeReader::make(attribute, num_points, components, context, name);
  if (!reader) return std::unexpected(reader.error());
  std::vector<float> values(static_cast<std::size_t>(num_points) * components);
  for (std::uint32_t point = 0; point < num_points; ++point) {
    double value[kMaxComponents] = {};
    if (!reader->read(point, value)) return std::unexpected(reader->error_at(point));
    for (int c = 0; c < components; ++c) {
      if (!std::isfinite(value[c])) {
        return make_error(ErrorCode::kBadInput,
                          prefixed(context, std::string(name) + " of point " +
                                                std::to_string(point) + " is not finite"));
      }
      values[static_cast<std::size_t>(point) * components + c] = static_cast<float>(value[c]);
    }
  }
  return values;
}

Result<std::vector<double>> read_scalars(const draco::PointAttribute* attribute,
                                         std::uint32_t num_points, std::string_view context,
                                         std::string_view name) {
  auto reader = AttributeReader::make(attribute, num_points, 1, context, name);
  if (!reader) return std::unexpected(reader.error());
  std::vector<double> values(num_points);
  for (std::uint32_t point = 0; point < num_points; ++point) {
    double value[kMaxComponents] = {};
    if (!reader->read(point, value)) return std::unexpected(reader->error_at(point));
    values[point] = value[0];
  }
  return values;
}

Result<void> check_input_size(std::string_view bytes, const ReadOptions& options,
                              std::string_view context) {
  if (bytes.size() > options.max_input_bytes) {
    return make_error(ErrorCode::kLimitExceeded,
                      prefixed(context, "input of " + std::to_string(bytes.size()) +
                                            " bytes exceeds max_input_bytes = " +
                                            std::to_string(options.max_input_bytes)));
  }
  return {};
}

Result<draco::EncodedGeometryType> geometry_type(draco::DecoderBuffer& buffer,
                                                 std::string_view context) {
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) {
    return make_error(
        ErrorCode::kBadInput,
        prefixed(context, "not a Draco bitstream: " + type.status().error_msg_string()));
  }
  return type.value();
}

// Decodes the whole bitstream as a point cloud or mesh (a Mesh is a PointCloud).
Result<std::unique_ptr<draco::PointCloud>> decode_geometry(std::string_view bytes,
                                                           bool require_mesh,
                                                           std::string_view context) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  auto type = geometry_type(buffer, context);
  if (!type) return std::unexpected(type.error());
  if (*type == draco::POINT_CLOUD && require_mesh) {
    return make_error(
        ErrorCode::kBadInput,
        prefixed(context,
                 "a point cloud has no faces to sample (as points it is input for analyze)"));
  }
  draco::Decoder decoder;
  std::unique_ptr<draco::PointCloud> geometry;
  if (*type == draco::TRIANGULAR_MESH) {
    auto mesh = decoder.DecodeMeshFromBuffer(&buffer);
    if (!mesh.ok()) {
      return make_error(
          ErrorCode::kBadInput,
          prefixed(context, "Draco mesh decoding failed: " + mesh.status().error_msg_string()));
    }
    geometry = std::move(mesh).value();
  } else if (*type == draco::POINT_CLOUD) {
    auto cloud = decoder.DecodePointCloudFromBuffer(&buffer);
    if (!cloud.ok()) {
      return make_error(ErrorCode::kBadInput,
                        prefixed(context, "Draco point cloud decoding failed: " +
                                              cloud.status().error_msg_string()));
    }
    geometry = std::move(cloud).value();
  } else {
    return make_error(ErrorCode::kBadInput, prefixed(context, "unknown Draco geometry type"));
  }
  if (geometry == nullptr) {
    return make_error(ErrorCode::kBadInput, prefixed(context, "Draco decoder returned nothing"));
  }
  return geometry;
}

// Runs `body`, turning what the Draco library throws (allocation failures) into errors.
template <class Body>
auto guarded(std::string_view context, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kLimitExceeded,
                      prefixed(context, "out of memory while decoding Draco data"));
  } catch (const std::exception& exception) {
    return make_error(ErrorCode::kBadInput,
                      prefixed(context, std::string("Draco decoder failed: ") + exception.what()));
  } catch (...) {
    return make_error(ErrorCode::kBadInput, prefixed(context, "Draco decoder failed"));
  }
}

// The generic attribute whose metadata entry "name" equals `name`, or null.
const draco::PointAttribute* generic_attribute_named(const draco::PointCloud& cloud,
                                                     const std::string& name) {
  if (cloud.GetMetadata() == nullptr) return nullptr;
  for (std::int32_t id = 0; id < cloud.num_attributes(); ++id) {
    const draco::PointAttribute* attribute = cloud.attribute(id);
    if (attribute == nullptr || attribute->attribute_type() != draco::GeometryAttribute::GENERIC) {
      continue;
    }
    const draco::AttributeMetadata* metadata = cloud.GetAttributeMetadataByAttributeId(id);
    std::string value;
    if (metadata != nullptr && metadata->GetEntryString("name", &value) && value == name) {
      return attribute;
    }
  }
  return nullptr;
}

Result<void> check_point_limit(std::uint32_t num_points, const ReadOptions& options,
                               std::string_view context) {
  if (num_points > options.max_vertices) {
    return make_error(
        ErrorCode::kLimitExceeded,
        prefixed(context, std::to_string(num_points) + " points exceed max_vertices = " +
                              std::to_string(options.max_vertices)));
  }
  return {};
}

// The attribute `id` names (a unique id, or the first of `type` for kDracoNamedAttribute).
const draco::PointAttribute* requested_attribute(const draco::Mesh& mesh, int id,
                                                 draco::GeometryAttribute::Type type) {
  if (id == kDracoNamedAttribute) return mesh.GetNamedAttribute(type);
  if (id < 0) return nullptr;
  return mesh.GetAttributeByUniqueId(static_cast<std::uint32_t>(id));
}

Result<void> read_surface_attributes(const draco::Mesh& mesh, const DracoAttributeIds& ids,
                                     std::string_view context, DracoTriangles& triangles) {
  const std::uint32_t num_points = mesh.num_points();
  if (const auto* attribute =
          requested_attribute(mesh, ids.texcoord, draco::GeometryAttribute::TEX_COORD)) {
    auto values = read_floats(attribute, num_points, 2, context, "TEXCOORD_0");
    if (!values) return std::unexpected(values.error());
    triangles.texcoords.resize(num_points);
    for (std::uint32_t p = 0; p < num_points; ++p) {
      triangles.texcoords[p] = {(*values)[2 * p], (*values)[2 * p + 1]};
    }
  } else if (ids.texcoord >= 0) {
    return make_error(ErrorCode::kBadInput,
                      prefixed(context, "TEXCOORD_0 attribute id " + std::to_string(ids.texcoord) +
                                            " is not in the stream"));
  }
  if (const auto* attribute =
          requested_attribute(mesh, ids.color, draco::GeometryAttribute::COLOR)) {
    const int width = attribute->num_components() >= 4 ? 4 : 3;
    auto values = read_floats(attribute, num_points, width, context, "COLOR_0");
    if (!values) return std::unexpected(values.error());
    triangles.colors.resize(num_points);
    for (std::uint32_t p = 0; p < num_points; ++p) {
      const float* c = values->data() + static_cast<std::size_t>(p) * width;
      triangles.colors[p] =
          Eigen::Vector4f(c[0], c[1], c[2], width == 4 ? c[3] : 1.0f).cwiseMax(0.0f).cwiseMin(1.0f);
    }
  } else if (ids.color >= 0) {
    return make_error(ErrorCode::kBadInput,
                      prefixed(context, "COLOR_0 attribute id " + std::to_string(ids.color) +
                                            " is not in the stream"));
  }
  return {};
}

Result<DracoTriangles> decode_triangles_here(std::string_view bytes, int position_unique_id,
                                             const DracoAttributeIds& ids,
                                             const ReadOptions& options, std::string_view context) {
  if (auto size = check_input_size(bytes, options, context); !size) {
    return std::unexpected(size.error());
  }
  return guarded(context, [&]() -> Result<DracoTriangles> {
    auto geometry = decode_geometry(bytes, /*require_mesh=*/true, context);
    if (!geometry) return std::unexpected(geometry.error());
    const auto* mesh = dynamic_cast<const draco::Mesh*>(geometry->get());
    if (mesh == nullptr || mesh->num_faces() == 0) {
      return make_error(ErrorCode::kBadInput, prefixed(context, "Draco mesh has no faces"));
    }
    const std::uint32_t num_points = mesh->num_points();
    if (auto limit = check_point_limit(num_points, options, context); !limit) {
      return std::unexpected(limit.error());
    }
    if (mesh->num_faces() > options.max_faces) {
      return make_error(
          ErrorCode::kLimitExceeded,
          prefixed(context, std::to_string(mesh->num_faces()) +
                                " faces exceed max_faces = " + std::to_string(options.max_faces)));
    }

    const draco::PointAttribute* position =
        position_unique_id < 0
            ? mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION)
            : mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(position_unique_id));
    const std::string name = position_unique_id < 0
                                 ? "POSITION"
                                 : "POSITION (id " + std::to_string(position_unique_id) + ")";
    DracoTriangles triangles;
    auto positions = read_vectors(position, num_points, context, name, /*require_finite=*/true);
    if (!positions) return std::unexpected(positions.error());
    triangles.positions = std::move(*positions);

    triangles.faces.resize(mesh->num_faces());
    for (std::uint32_t face = 0; face < mesh->num_faces(); ++face) {
      const draco::Mesh::Face& corners = mesh->face(draco::FaceIndex(face));
      for (int corner = 0; corner < 3; ++corner) {
        const std::uint32_t point = corners[corner].value();
        if (point >= num_points) {
          return make_error(
              ErrorCode::kBadInput,
              prefixed(context, "face " + std::to_string(face) + " index " + std::to_string(point) +
                                    " >= point count " + std::to_string(num_points)));
        }
        triangles.faces[face][corner] = point;
      }
    }
    if (auto read = read_surface_attributes(*mesh, ids, context, triangles); !read) {
      return std::unexpected(read.error());
    }
    return triangles;
  });
}

// The largest value of an integer Draco type (normalized integers map it to 1).
double integer_type_max(draco::DataType type) {
  switch (type) {
    case draco::DT_INT8: return std::numeric_limits<std::int8_t>::max();
    case draco::DT_UINT8: return std::numeric_limits<std::uint8_t>::max();
    case draco::DT_INT16: return std::numeric_limits<std::int16_t>::max();
    case draco::DT_UINT16: return std::numeric_limits<std::uint16_t>::max();
    case draco::DT_INT32: return std::numeric_limits<std::int32_t>::max();
    case draco::DT_UINT32: return std::numeric_limits<std::uint32_t>::max();
    case draco::DT_INT64: return static_cast<double>(std::numeric_limits<std::int64_t>::max());
    case draco::DT_UINT64: return static_cast<double>(std::numeric_limits<std::uint64_t>::max());
    default: return 1.0;
  }
}

bool is_float_type(draco::DataType type) {
  return type == draco::DT_FLOAT32 || type == draco::DT_FLOAT64;
}

// COLOR, RGB or RGBA. Float colours are linear (what write_draco_points writes, as glTF's
// COLOR_0); integer colours are taken as sRGB-encoded fractions of the type's maximum (as PLY
// and scanners store them, and Draco's own PLY import keeps them) and decoded to linear; alpha
// is linear in both. Clamped to [0, 1].
Result<std::vector<Eigen::Vector4f>> read_colors(const draco::PointAttribute* attribute,
                                                 std::uint32_t num_points,
                                                 std::string_view context) {
  const int components = attribute->num_components() >= 4 ? 4 : 3;
  auto reader = AttributeReader::make(attribute, num_points, components, context, "COLOR");
  if (!reader) return std::unexpected(reader.error());
  const bool is_float = is_float_type(attribute->data_type());
  const double scale =
      is_float || attribute->normalized() ? 1.0 : 1.0 / integer_type_max(attribute->data_type());
  std::vector<Eigen::Vector4f> colors(num_points);
  for (std::uint32_t point = 0; point < num_points; ++point) {
    double value[kMaxComponents] = {1.0, 1.0, 1.0, 1.0};
    if (!reader->read(point, value)) return std::unexpected(reader->error_at(point));
    Eigen::Vector4f color;
    for (int channel = 0; channel < 4; ++channel) {
      const double scaled = channel < components ? value[channel] * scale : 1.0;
      if (!std::isfinite(scaled)) {
        return make_error(
            ErrorCode::kBadInput,
            prefixed(context, "COLOR of point " + std::to_string(point) + " is not finite"));
      }
      color[channel] = static_cast<float>(std::clamp(scaled, 0.0, 1.0));
    }
    if (!is_float) {
      for (int channel = 0; channel < 3; ++channel) color[channel] = srgb_to_linear(color[channel]);
    }
    colors[point] = color;
  }
  return colors;
}

// TEX_COORD: float, or integers as Draco maps them (normalized to [0, 1]).
Result<std::vector<Eigen::Vector2f>> read_texcoords(const draco::PointAttribute* attribute,
                                                    std::uint32_t num_points,
                                                    std::string_view context) {
  auto reader = AttributeReader::make(attribute, num_points, 2, context, "TEX_COORD");
  if (!reader) return std::unexpected(reader.error());
  std::vector<Eigen::Vector2f> texcoords(num_points);
  for (std::uint32_t point = 0; point < num_points; ++point) {
    double value[kMaxComponents] = {};
    if (!reader->read(point, value)) return std::unexpected(reader->error_at(point));
    const Eigen::Vector2f texcoord(static_cast<float>(value[0]), static_cast<float>(value[1]));
    if (!texcoord.allFinite()) {
      return make_error(ErrorCode::kBadInput,
                        prefixed(context, "TEX_COORD of point " + std::to_string(point) +
                                              " is not a finite float"));
    }
    texcoords[point] = texcoord;
  }
  return texcoords;
}

// A generic attribute of unsigned 32-bit integers (face, material): two components as
// write_draco_points writes them (low + 65536 * high, each in [0, 65535]), or one integer.
Result<std::vector<std::uint32_t>> read_indices(const draco::PointAttribute* attribute,
                                                std::uint32_t num_points, std::string_view context,
                                                const char* name) {
  const bool is_pair = attribute->num_components() >= 2;
  auto reader = AttributeReader::make(attribute, num_points, is_pair ? 2 : 1, context, name);
  if (!reader) return std::unexpected(reader.error());
  const auto is_integer = [](double value, double most) {
    return value >= 0.0 && value <= most && value == std::floor(value);
  };
  std::vector<std::uint32_t> indices(num_points);
  for (std::uint32_t point = 0; point < num_points; ++point) {
    double value[kMaxComponents] = {};
    if (!reader->read(point, value)) return std::unexpected(reader->error_at(point));
    const bool valid = is_pair ? is_integer(value[0], 65535.0) && is_integer(value[1], 65535.0)
                               : is_integer(value[0], 4294967295.0);
    if (!valid) {
      return make_error(ErrorCode::kBadInput,
                        prefixed(context, std::string(name) + " of point " + std::to_string(point) +
                                              " is not an unsigned 32-bit integer" +
                                              (is_pair ? " as two 16-bit halves" : "")));
    }
    indices[point] = is_pair ? static_cast<std::uint32_t>(value[0]) +
                                   (static_cast<std::uint32_t>(value[1]) << 16)
                             : static_cast<std::uint32_t>(value[0]);
  }
  return indices;
}

// The attributes issue 21 added: COLOR, TEX_COORD and the generic face, barycentric, material.
Result<void> decode_point_attributes(const draco::PointCloud& cloud, std::string_view context,
                                     PointSet& points) {
  const std::uint32_t num_points = cloud.num_points();
  if (const auto* attribute = cloud.GetNamedAttribute(draco::GeometryAttribute::COLOR)) {
    auto colors = read_colors(attribute, num_points, context);
    if (!colors) return std::unexpected(colors.error());
    points.colors = std::move(*colors);
  }
  if (const auto* attribute = cloud.GetNamedAttribute(draco::GeometryAttribute::TEX_COORD)) {
    auto texcoords = read_texcoords(attribute, num_points, context);
    if (!texcoords) return std::unexpected(texcoords.error());
    points.texcoords = std::move(*texcoords);
  }
  if (const auto* attribute = generic_attribute_named(cloud, kDracoFaceName)) {
    auto faces = read_indices(attribute, num_points, context, kDracoFaceName);
    if (!faces) return std::unexpected(faces.error());
    points.source_faces = std::move(*faces);
  }
  if (const auto* attribute = generic_attribute_named(cloud, kDracoBarycentricName)) {
    auto values = read_vectors(attribute, num_points, context, kDracoBarycentricName,
                               /*require_finite=*/true);
    if (!values) return std::unexpected(values.error());
    points.barycentrics.reserve(num_points);
    for (const Eigen::Vector3d& value : *values) {
      if (!(value.cwiseAbs().maxCoeff() <= std::numeric_limits<float>::max())) {
        return make_error(ErrorCode::kBadInput,
                          prefixed(context, "barycentric beyond float range"));
      }
      points.barycentrics.push_back(value.cast<float>());
    }
  }
  if (const auto* attribute = generic_attribute_named(cloud, kDracoMaterialName)) {
    auto materials = read_indices(attribute, num_points, context, kDracoMaterialName);
    if (!materials) return std::unexpected(materials.error());
    points.materials = std::move(*materials);
  }
  return {};
}

Result<PointSet> decode_points_here(std::string_view bytes, const ReadOptions& options) {
  constexpr std::string_view kContext = "Draco";
  if (auto size = check_input_size(bytes, options, kContext); !size) {
    return std::unexpected(size.error());
  }
  return guarded(kContext, [&]() -> Result<PointSet> {
    auto geometry = decode_geometry(bytes, /*require_mesh=*/false, kContext);
    if (!geometry) return std::unexpected(geometry.error());
    const draco::PointCloud& cloud = **geometry;
    const std::uint32_t num_points = cloud.num_points();
    if (auto limit = check_point_limit(num_points, options, kContext); !limit) {
      return std::unexpected(limit.error());
    }
    if (num_points == 0) {
      return make_error(ErrorCode::kBadInput, "Draco: the bitstream holds no points");
    }
    PointSet points;
    auto positions = read_vectors(cloud.GetNamedAttribute(draco::GeometryAttribute::POSITION),
                                  num_points, kContext, "POSITION", /*require_finite=*/true);
    if (!positions) return std::unexpected(positions.error());
    points.positions = std::move(*positions);

    if (const auto* normal = cloud.GetNamedAttribute(draco::GeometryAttribute::NORMAL)) {
      auto normals = read_vectors(normal, num_points, kContext, "NORMAL", /*require_finite=*/true);
      if (!normals) return std::unexpected(normals.error());
      points.normals = std::move(*normals);
    }
    if (const auto* attribute = generic_attribute_named(cloud, kDracoClassName)) {
      auto classes = read_scalars(attribute, num_points, kContext, kDracoClassName);
      if (!classes) return std::unexpected(classes.error());
      points.classes.reserve(num_points);
      for (std::uint32_t point = 0; point < num_points; ++point) {
        const double value = (*classes)[point];
        if (!(value == 0.0 || value == 1.0 || value == 2.0)) {
          return make_error(ErrorCode::kBadInput, "Draco: class of point " + std::to_string(point) +
                                                      " is " + std::to_string(value) +
                                                      ", expected 0, 1 or 2");
        }
        points.classes.push_back(static_cast<VertexClass>(static_cast<int>(value)));
      }
    }
    if (const auto* attribute = generic_attribute_named(cloud, kDracoRadiusName)) {
      auto radii = read_scalars(attribute, num_points, kContext, kDracoRadiusName);
      if (!radii) return std::unexpected(radii.error());
      points.radii.reserve(num_points);
      for (std::uint32_t point = 0; point < num_points; ++point) {
        const double radius = (*radii)[point];
        if (!(std::abs(radius) <= std::numeric_limits<float>::max())) {
          return make_error(
              ErrorCode::kBadInput,
              "Draco: radius of point " + std::to_string(point) + " is not a finite float");
        }
        points.radii.push_back(static_cast<float>(radius));
      }
    }
    if (auto attributes = decode_point_attributes(cloud, kContext, points); !attributes) {
      return std::unexpected(attributes.error());
    }
    return points;
  });
}

IsolationLimits isolation_limits(std::string_view bytes, const ReadOptions& options) {
  IsolationLimits limits;
  const double megabytes = static_cast<double>(bytes.size()) / double(1 << 20);
  limits.cpu_seconds =
      options.decoder_cpu_seconds > 0 ? options.decoder_cpu_seconds : 1.0 + 8.0 * megabytes;
  limits.memory_bytes = options.decoder_memory_bytes > 0
                            ? options.decoder_memory_bytes
                            : (std::size_t{1} << 30) + std::size_t{1024} * bytes.size();
  return limits;
}

}  // namespace

Result<DracoTriangles> decode_draco_triangles(std::string_view bytes, int position_unique_id,
                                              const ReadOptions& options, std::string_view context,
                                              const DracoAttributeIds& ids) {
  if (!options.isolate_decoder) {
    return decode_triangles_here(bytes, position_unique_id, ids, options, context);
  }
  if (auto size = check_input_size(bytes, options, context); !size) {
    return std::unexpected(size.error());
  }
  DracoTriangles triangles;
  auto done = run_isolated(
      isolation_limits(bytes, options),
      [&](ChildWriter& out) -> Result<void> {
        auto decoded = decode_triangles_here(bytes, position_unique_id, ids, options, context);
        if (!decoded) return std::unexpected(decoded.error());
        out.put_vector(decoded->positions);
        out.put_vector(decoded->faces);
        out.put_vector(decoded->texcoords);
        out.put_vector(decoded->colors);
        return {};
      },
      [&](ParentReader& in) {
        // What the child sends is checked like input: counts within the limits, and every
        // per-point table empty or as long as the positions.
        const bool read = in.get_vector(triangles.positions, options.max_vertices) &&
                          in.get_vector(triangles.faces, options.max_faces) &&
                          in.get_vector(triangles.texcoords, options.max_vertices) &&
                          in.get_vector(triangles.colors, options.max_vertices);
        const std::size_t n = triangles.positions.size();
        return read && (triangles.texcoords.empty() || triangles.texcoords.size() == n) &&
               (triangles.colors.empty() || triangles.colors.size() == n);
      },
      context);
  if (!done) return std::unexpected(done.error());
  return triangles;
}

Result<LoadedMesh> read_draco(std::string_view bytes, const ReadOptions& options) {
  DracoAttributeIds ids;
  if (options.read_attributes) ids = {kDracoNamedAttribute, kDracoNamedAttribute};
  auto triangles = decode_draco_triangles(bytes, -1, options, "Draco", ids);
  if (!triangles) return std::unexpected(triangles.error());
  LoadedMesh loaded;
  loaded.report.format = Format::kDraco;
  loaded.mesh.positions = std::move(triangles->positions);
  loaded.mesh.faces.reserve(triangles->faces.size());
  for (const auto& face : triangles->faces)
    loaded.mesh.faces.push_back({face[0], face[1], face[2]});
  if (!triangles->texcoords.empty()) {
    loaded.attributes.texcoords.push_back({std::move(triangles->texcoords), {}});
  }
  if (!triangles->colors.empty()) loaded.attributes.colors.values = std::move(triangles->colors);
  return loaded;
}

Result<PointSet> read_draco_points(std::string_view bytes, const ReadOptions& options) {
  if (!options.isolate_decoder) return decode_points_here(bytes, options);
  constexpr std::string_view kContext = "Draco";
  if (auto size = check_input_size(bytes, options, kContext); !size) {
    return std::unexpected(size.error());
  }
  PointSet points;
  const std::uint64_t most = options.max_vertices;
  auto done = run_isolated(
      isolation_limits(bytes, options),
      [&](ChildWriter& out) -> Result<void> {
        auto decoded = decode_points_here(bytes, options);
        if (!decoded) return std::unexpected(decoded.error());
        out.put_vector(decoded->positions);
        out.put_vector(decoded->normals);
        out.put_vector(decoded->classes);
        out.put_vector(decoded->radii);
        out.put_vector(decoded->source_faces);
        out.put_vector(decoded->barycentrics);
        out.put_vector(decoded->texcoords);
        out.put_vector(decoded->colors);
        out.put_vector(decoded->materials);
        return {};
      },
      [&](ParentReader& in) {
        return in.get_vector(points.positions, most) && in.get_vector(points.normals, most) &&
               in.get_vector(points.classes, most) && in.get_vector(points.radii, most) &&
               in.get_vector(points.source_faces, most) &&
               in.get_vector(points.barycentrics, most) && in.get_vector(points.texcoords, most) &&
               in.get_vector(points.colors, most) && in.get_vector(points.materials, most) &&
               check_point_fields(points).has_value();  // the child's lengths, checked as input
      },
      kContext);
  if (!done) return std::unexpected(done.error());
  return points;
}

}  // namespace bluedart::core::io::detail
