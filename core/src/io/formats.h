#pragma once
// Per-format readers and writers behind the io facade (mesh_io.cpp dispatches to these).
// Private to core: nothing outside core/src includes this.

#include <string>
#include <string_view>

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

Result<std::string> write_ply_points(const PointSet& points, const Metadata& metadata);
Result<std::string> write_xyz_points(const PointSet& points);
Result<std::string> write_glb_points(const PointSet& points, const Metadata& metadata);
Result<std::string> write_draco_points(const PointSet& points);

}  // namespace bluedart::core::io::detail
