#pragma once
// Per-format readers and writers behind the io facade (mesh_io.cpp dispatches to these).
// Private to core: nothing outside core/src includes this.

#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "bluedart/core/io/mesh_io.h"

namespace bluedart::core::io::detail {

// Meshes. Each checks `options` limits and names the line, offset or field of a failure.
Result<LoadedMesh> read_obj(std::string_view bytes, const ReadOptions& options);
Result<LoadedMesh> read_ply(std::string_view bytes, const ReadOptions& options);
Result<LoadedMesh> read_off(std::string_view bytes, const ReadOptions& options);
Result<LoadedMesh> read_gltf(std::string_view bytes, const ReadOptions& options);   // .glb/.gltf
Result<LoadedMesh> read_draco(std::string_view bytes, const ReadOptions& options);  // .drc

// Point sets.
Result<PointSet> read_ply_points(std::string_view bytes, const ReadOptions& options);
Result<PointSet> read_obj_points(std::string_view bytes, const ReadOptions& options);
Result<PointSet> read_xyz_points(std::string_view bytes, const ReadOptions& options);
Result<PointSet> read_off_points(std::string_view bytes, const ReadOptions& options);  // vertices
Result<PointSet> read_gltf_points(std::string_view bytes, const ReadOptions& options);
Result<PointSet> read_draco_points(std::string_view bytes, const ReadOptions& options);

/// Every per-point field of `points` is empty or as long as its positions; else
/// kInvalidArgument naming the field ("points.colors: 3 values for 4 points"). The facade and
/// every writer check with it.
Result<void> check_point_fields(const PointSet& points);

Result<std::string> write_ply_points(const PointSet& points, const Metadata& metadata);
Result<std::string> write_xyz_points(const PointSet& points);
Result<std::string> write_glb_points(const PointSet& points, const Metadata& metadata);
Result<std::string> write_draco_points(const PointSet& points);

// A position as float32 for the point-set writers, or nothing when it is not finite or beyond
// float's range (range first: converting such a double is undefined behaviour).
inline std::optional<Eigen::Vector3f> to_float32(const Eigen::Vector3d& position) {
  if (!position.allFinite() ||
      !(position.cwiseAbs().maxCoeff() <= std::numeric_limits<float>::max())) {
    return std::nullopt;
  }
  return Eigen::Vector3f(position.cast<float>());
}

}  // namespace bluedart::core::io::detail
