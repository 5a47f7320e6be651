#pragma once
// Draco streams made by the tests themselves: a small textured grid, and copies of it with a
// crafted texture-coordinate orientation count (the field libdraco 1.5 trusts).

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <draco/compression/encode.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <draco/point_cloud/point_cloud_builder.h>

namespace bluedart::testing {

/// A cells x cells grid of 2 cells^2 triangles with texture coordinates, encoded as Draco's
/// default encoder does at level 7 (edgebreaker, speed 3; positions 14 bits, texture
/// coordinates 10): texture coordinates use the portable predictor, whose stream carries a
/// 32-bit orientation count the 1.5 decoder does not check. corner(i, j) gives the grid point
/// (i, j) as {x, y, z, u, v}, for 0 <= i, j <= cells. Empty when encoding fails.
template <class Corner>
std::string encode_textured_grid(int cells, Corner&& corner) {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(2 * cells * cells);
  const int position =
      builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int texcoord =
      builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  int face = 0;
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      const std::array<float, 5> a = corner(i, j), b = corner(i + 1, j), c = corner(i + 1, j + 1),
                                 d = corner(i, j + 1);
      for (const auto& [p, q, r] : {std::array{a, b, c}, std::array{a, c, d}}) {
        builder.SetAttributeValuesForFace(position, draco::FaceIndex(face), p.data(), q.data(),
                                          r.data());
        builder.SetAttributeValuesForFace(texcoord, draco::FaceIndex(face), p.data() + 3,
                                          q.data() + 3, r.data() + 3);
        ++face;
      }
    }
  }
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  if (mesh == nullptr) return {};
  draco::Encoder encoder;
  encoder.SetSpeedOptions(3, 3);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 10);
  draco::EncoderBuffer buffer;
  if (!encoder.EncodeMeshToBuffer(*mesh, &buffer).ok()) return {};
  return std::string(buffer.data(), buffer.size());
}

/// A small wavy textured grid (see encode_textured_grid).
inline std::string textured_grid_stream(int cells) {
  return encode_textured_grid(cells, [cells](int i, int j) {
    return std::array<float, 5>{float(i), float(j), std::sin(0.5f * i) * std::cos(0.3f * j),
                                float(i) / cells, float(j) / cells};
  });
}

/// Copies of `stream` (from textured_grid_stream(cells)) with one 32-bit field near its end set
/// to 2^31 - 1, for every field there whose value could be a count. The orientation count sits
/// there: the texture coordinates are the last attribute and only their quantization parameters
/// follow. One copy makes libdraco 1.5 allocate 256 MB and decode 2^31 bits, as the fuzzer's
/// 11 KB stream did; the others are ordinary corrupt streams.
inline std::vector<std::string> crafted_orientation_streams(const std::string& stream, int cells) {
  std::vector<std::string> crafted;
  if (stream.size() < 64) return crafted;
  for (std::size_t offset = stream.size() - 64; offset + 4 <= stream.size(); ++offset) {
    std::int32_t value;
    std::memcpy(&value, stream.data() + offset, 4);
    if (value < 1 || value > 6 * cells * cells) continue;
    std::string copy = stream;
    const std::int32_t huge = 0x7fffffff;
    std::memcpy(copy.data() + offset, &huge, 4);
    crafted.push_back(std::move(copy));
  }
  return crafted;
}

/// A Draco point cloud of `points` positions (sequential encoding, no metadata) whose header
/// then declares `declared` points instead: libdraco 1.5 sizes its point-id sequence from that
/// count before reading any attribute data (4 bytes per declared point). The fuzzer found one
/// declaring 572 million points, a 2.3 GB allocation at once. Empty when encoding fails.
inline std::string point_cloud_declaring(int points, std::int32_t declared) {
  draco::PointCloudBuilder builder;
  builder.Start(points);
  const int position =
      builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (int i = 0; i < points; ++i) {
    const std::array<float, 3> p{float(i), float(i % 7), 0.5f * float(i % 3)};
    builder.SetAttributeValueForPoint(position, draco::PointIndex(i), p.data());
  }
  std::unique_ptr<draco::PointCloud> cloud = builder.Finalize(false);
  if (cloud == nullptr) return {};
  draco::Encoder encoder;
  encoder.SetSpeedOptions(10, 10);  // sequential encoding: the count follows the header
  draco::EncoderBuffer buffer;
  if (!encoder.EncodePointCloudToBuffer(*cloud, &buffer).ok()) return {};
  std::string stream(buffer.data(), buffer.size());
  // Header: "DRACO", version (2 bytes), geometry type, method, flags (2 bytes); then the count.
  constexpr std::size_t kCountOffset = 11;
  std::int32_t count = 0;
  if (stream.size() < kCountOffset + 4) return {};
  std::memcpy(&count, stream.data() + kCountOffset, 4);
  if (count != points || stream[8] != 0 || stream[9] != 0 || stream[10] != 0) return {};
  std::memcpy(stream.data() + kCountOffset, &declared, 4);
  return stream;
}

}  // namespace bluedart::testing
