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

/// Points with optional per-point attributes. `normals`, `classes`, `radii` and
/// `source_faces` are either empty or as long as `positions`.
struct PointSet {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;     ///< unit surface normals
  std::vector<VertexClass> classes;         ///< feature class of each point
  std::vector<float> radii;                 ///< patch radius R of each point (mesh units)
  std::vector<std::uint32_t> source_faces;  ///< face of the input mesh holding the point

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
};

}  // namespace bluedart::core
