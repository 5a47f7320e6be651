// Point sets out as raw Draco bitstreams (.drc): a point cloud with POSITION, NORMAL when
// present, the colour as COLOR (4 x float32, linear RGBA as glTF's COLOR_0: exact, and no
// second transfer function beside glTF's), the texture coordinates as TEX_COORD (2 x float32),
// and the class, radius, face (a uint16 pair, lossless for any uint32), barycentrics and
// material (a uint16 pair) as generic attributes named by metadata (draco_decode.h), so that
// read_draco_points (draco_reader.cpp) reads them back.

#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <draco/attributes/point_attribute.h>
#include <draco/compression/encode.h>
#include <draco/core/encoder_buffer.h>
#include <draco/metadata/geometry_metadata.h>
#include <draco/point_cloud/point_cloud.h>
#include <draco/point_cloud/point_cloud_builder.h>

#include "io/draco_decode.h"
#include "io/formats.h"

namespace bluedart::core::io::detail {
namespace {

// A uint32 as its low and high 16 bits. Draco 1.5's integer attribute encoder works in int32
// and sizes its tables by the value range: uint32 values of 2^31 and more fail to encode (and
// 2^31 - 1 asks for an impossible allocation), so face ids and materials go as uint16 pairs,
// value = low + 65536 * high, as in the glTF output.
std::array<std::uint16_t, 2> split_halves(std::uint32_t value) {
  return {static_cast<std::uint16_t>(value & 0xFFFFu), static_cast<std::uint16_t>(value >> 16)};
}

}  // namespace

Result<std::string> write_draco_points(const PointSet& points) {
  const std::size_t count = points.size();
  if (count == 0) return make_error(ErrorCode::kInvalidArgument, "points: the point set is empty");
  if (count > std::numeric_limits<std::uint32_t>::max() / 2) {
    return make_error(ErrorCode::kLimitExceeded,
                      "points: " + std::to_string(count) + " points are too many for Draco");
  }
  if (auto checked = check_point_fields(points); !checked) return std::unexpected(checked.error());
  // The face and its barycentrics are written together or not at all: neither alone places
  // a point on the input (and a face alone is what sets sampled before issue 21 hold).
  const bool has_faces = !points.source_faces.empty() && !points.barycentrics.empty();
  const auto not_finite = [](const char* field, std::size_t index) {
    return make_error(ErrorCode::kInvalidArgument, std::string("points.") + field + "[" +
                                                       std::to_string(index) + "] is not finite");
  };

  try {
    draco::PointCloudBuilder builder;
    builder.Start(static_cast<std::uint32_t>(count));
    const int position_id =
        builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int normal_id =
        points.normals.empty()
            ? -1
            : builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
    const int class_id =
        points.classes.empty()
            ? -1
            : builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT8);
    const int radius_id =
        points.radii.empty()
            ? -1
            : builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_FLOAT32);
    const int color_id =
        points.colors.empty()
            ? -1
            : builder.AddAttribute(draco::GeometryAttribute::COLOR, 4, draco::DT_FLOAT32);
    const int texcoord_id =
        points.texcoords.empty()
            ? -1
            : builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
    const int face_id =
        has_faces ? builder.AddAttribute(draco::GeometryAttribute::GENERIC, 2, draco::DT_UINT16)
                  : -1;
    const int barycentric_id =
        has_faces ? builder.AddAttribute(draco::GeometryAttribute::GENERIC, 3, draco::DT_FLOAT32)
                  : -1;
    const int material_id =
        points.materials.empty()
            ? -1
            : builder.AddAttribute(draco::GeometryAttribute::GENERIC, 2, draco::DT_UINT16);
    for (std::size_t index = 0; index < count; ++index) {
      const draco::PointIndex point(static_cast<std::uint32_t>(index));
      const std::optional<Eigen::Vector3f> converted = to_float32(points.positions[index]);
      if (!converted) {
        return make_error(ErrorCode::kInvalidArgument,
                          "points.positions[" + std::to_string(index) + "] is not finite");
      }
      const Eigen::Vector3f& position = *converted;
      builder.SetAttributeValueForPoint(position_id, point, position.data());
      if (normal_id >= 0) {
        const double length = points.normals[index].norm();
        if (!std::isfinite(length) || length < 1e-12) {
          return make_error(ErrorCode::kInvalidArgument,
                            "points.normals[" + std::to_string(index) + "] is zero or not finite");
        }
        const Eigen::Vector3f normal = (points.normals[index] / length).cast<float>();
        builder.SetAttributeValueForPoint(normal_id, point, normal.data());
      }
      if (class_id >= 0) {
        const auto value = static_cast<std::uint8_t>(points.classes[index]);
        builder.SetAttributeValueForPoint(class_id, point, &value);
      }
      if (radius_id >= 0) builder.SetAttributeValueForPoint(radius_id, point, &points.radii[index]);
      if (color_id >= 0) {
        if (!points.colors[index].allFinite()) return not_finite("colors", index);
        const Eigen::Vector4f color = points.colors[index].cwiseMax(0.0f).cwiseMin(1.0f);
        builder.SetAttributeValueForPoint(color_id, point, color.data());
      }
      if (texcoord_id >= 0) {
        if (!points.texcoords[index].allFinite()) return not_finite("texcoords", index);
        builder.SetAttributeValueForPoint(texcoord_id, point, points.texcoords[index].data());
      }
      if (has_faces) {
        if (!points.barycentrics[index].allFinite()) return not_finite("barycentrics", index);
        const auto face = split_halves(points.source_faces[index]);
        builder.SetAttributeValueForPoint(face_id, point, face.data());
        builder.SetAttributeValueForPoint(barycentric_id, point, points.barycentrics[index].data());
      }
      if (material_id >= 0) {
        const auto material = split_halves(points.materials[index]);
        builder.SetAttributeValueForPoint(material_id, point, material.data());
      }
    }
    const auto add_name = [&builder](int id, const char* name) {
      if (id < 0) return;
      auto metadata = std::make_unique<draco::AttributeMetadata>();
      metadata->AddEntryString("name", name);
      builder.AddAttributeMetadata(id, std::move(metadata));
    };
    add_name(class_id, kDracoClassName);
    add_name(radius_id, kDracoRadiusName);
    add_name(face_id, kDracoFaceName);
    add_name(barycentric_id, kDracoBarycentricName);
    add_name(material_id, kDracoMaterialName);
    std::unique_ptr<draco::PointCloud> cloud = builder.Finalize(/*deduplicate_points=*/false);
    if (cloud == nullptr)
      return make_error(ErrorCode::kInternal, "Draco: point cloud builder failed");

    // Sequential encoding without quantization stores the float values as they are, so the
    // written points read back bit-identical (after the float32 conversion).
    draco::Encoder encoder;
    encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
    draco::EncoderBuffer buffer;
    const draco::Status status = encoder.EncodePointCloudToBuffer(*cloud, &buffer);
    if (!status.ok()) {
      return make_error(ErrorCode::kInternal,
                        "Draco: encoding failed: " + status.error_msg_string());
    }
    return std::string(buffer.data(), buffer.size());
  } catch (const std::exception& exception) {
    return make_error(ErrorCode::kInternal,
                      std::string("Draco: encoder failed: ") + exception.what());
  }
}

}  // namespace bluedart::core::io::detail
