#pragma once
// Per-format readers and writers behind the io facade (mesh_io.cpp dispatches to these).
// Private to core: nothing outside core/src includes this.

#include <cstdio>
#include <initializer_list>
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
/// kInvalidArgument naming the field as `owner`.field ("points.colors: 3 values for 4 points",
/// "vertices.colors: 3 values for 4 vertices" for a mesh's). The facade and every writer
/// check with it.
Result<void> check_point_fields(const PointSet& points, std::string_view owner = "points");

/// What every mesh writer needs: at least one vertex and one face, the vertex fields' lengths
/// (check_point_fields, owner "vertices") and every face index below the vertex count
/// (kInvalidArgument "faces[7][2] = 12 is out of range (10 vertices)"). Values are checked by
/// each writer as it encodes them.
Result<void> check_mesh_for_writing(const AttributedMesh& mesh);

/// The metadata as one comment line per key, `prefix key value` ("comment", "#"); a key that
/// is not one word or a value that is not one line is kInvalidArgument naming the key.
Result<std::string> comment_lines(const Metadata& metadata, std::string_view prefix);

Result<std::string> write_ply_points(const PointSet& points, const Metadata& metadata);
Result<std::string> write_xyz_points(const PointSet& points);
Result<std::string> write_glb_points(const PointSet& points, const Metadata& metadata);
Result<std::string> write_draco_points(const PointSet& points);

// Meshes with vertex fields (write_mesh); each starts with check_mesh_for_writing.
Result<std::string> write_ply_mesh(const AttributedMesh& mesh, const Metadata& metadata);
Result<std::string> write_glb_mesh(const AttributedMesh& mesh, const Metadata& metadata);
Result<std::string> write_obj_mesh(const AttributedMesh& mesh, const Metadata& metadata);
Result<std::string> write_off_mesh(const AttributedMesh& mesh, const Metadata& metadata);

/// Appends `keyword`, the values printed with 17 significant digits (a double reads back
/// bit-identical) and a newline: "v 1 0.25 -3\n" (no keyword: "1 0.25 -3\n"). The text writers' one number format.
inline void append_number_line(std::string& out, std::string_view keyword,
                               std::initializer_list<double> values) {
  out += keyword;
  char number[32];
  bool is_first = keyword.empty();  // no space before the first number without a keyword
  for (const double value : values) {
    std::snprintf(number, sizeof number, is_first ? "%.17g" : " %.17g", value);
    out += number;
    is_first = false;
  }
  out += '\n';
}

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
