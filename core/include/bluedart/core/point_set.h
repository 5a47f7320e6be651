#pragma once
/// \file A point set on a surface: what the sampler returns and what the analysis and the
/// point-set writers take.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace bluedart::core {

/// Feature class of a vertex or sample (paper section 3.2.1). The numeric values are part of
/// the output formats (`class` in PLY, `_CLASS` in glTF): keep them.
enum class VertexClass : std::uint8_t {
  kSmooth = 0,
  kSharp = 1,
  kCorner = 2,
};

/// Points with optional per-point attributes. Every vector but `positions` is either empty or
/// as long as `positions`. `source_faces` and `barycentrics` are the sample record
/// (docs/sample_record.md); the attribute stage (attributes/attribute_transfer.h) fills the
/// last three.
struct PointSet {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;       ///< unit surface normals
  std::vector<VertexClass> classes;           ///< feature class of each point
  std::vector<float> radii;                   ///< patch radius R of each point (mesh units)
  std::vector<std::uint32_t> source_faces;    ///< face of the input mesh holding the point
  std::vector<Eigen::Vector3f> barycentrics;  ///< coordinates on that face's corners
  std::vector<Eigen::Vector2f> texcoords;     ///< TEXCOORD_0 of the source triangle
  std::vector<Eigen::Vector4f> colors;        ///< base colour, linear RGBA in [0, 1]
  std::vector<std::uint32_t> materials;       ///< material index, or 0xFFFFFFFF (none)

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
};

}  // namespace bluedart::core
