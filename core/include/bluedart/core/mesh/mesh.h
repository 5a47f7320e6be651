#pragma once
/// \file The triangle mesh type, its basic measures, and the input check that every pipeline
/// runs first (weld, drop degenerate faces, count topology defects).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/error.h"

namespace bluedart::core {

/// Index of a vertex in TriangleMesh::positions.
using VertexIndex = std::uint32_t;
/// Index of a face in TriangleMesh::faces.
using FaceIndex = std::uint32_t;

/// An indexed triangle mesh. Faces index `positions`; orientation is not required to be
/// consistent (non-orientable inputs are accepted: nothing in the pipeline uses the sign of a
/// face normal except the output normals, whose sign then follows the face's winding).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<VertexIndex, 3>> faces;
};

/// Axis-aligned bounding box; `min > max` componentwise for an empty mesh.
struct BoundingBox {
  Eigen::Vector3d min{Eigen::Vector3d::Constant(1e300)};
  Eigen::Vector3d max{Eigen::Vector3d::Constant(-1e300)};
  /// Length of the diagonal, 0 for an empty box.
  double diagonal() const;
};

/// Total area of the faces (same units squared as the positions).
double surface_area(const TriangleMesh& mesh);
/// Area of one face.
double face_area(const TriangleMesh& mesh, FaceIndex face);
/// Unit normal of one face by its winding; zero vector for a zero-area face.
Eigen::Vector3d face_normal(const TriangleMesh& mesh, FaceIndex face);
/// Bounding box of the referenced and unreferenced positions alike.
BoundingBox bounding_box(const TriangleMesh& mesh);

/// What the input check found and did. Counts refer to the mesh after welding.
struct MeshCheckReport {
  std::size_t input_vertices = 0;
  std::size_t input_faces = 0;
  std::size_t welded_vertices = 0;        ///< vertices merged into an identical position
  std::size_t unused_vertices = 0;        ///< positions no face references (removed)
  std::size_t degenerate_faces = 0;       ///< faces dropped: repeated index or zero area
  std::size_t duplicate_faces = 0;        ///< faces dropped: same three vertices as another
  std::size_t boundary_edges = 0;         ///< edges with one incident face
  std::size_t non_manifold_edges = 0;     ///< edges with three or more incident faces
  std::size_t non_manifold_vertices = 0;  ///< vertices whose faces form several fans
  std::size_t components = 0;             ///< connected components by shared vertices
  std::size_t output_vertices = 0;
  std::size_t output_faces = 0;
};

/// Options of check_mesh.
struct MeshCheckOptions {
  /// Positions closer than this fraction of the bounding-box diagonal are welded; 0 welds only
  /// bit-identical positions. Range [0, 1e-3].
  double weld_tolerance = 0.0;
  /// Faces whose area is below this fraction of the squared bounding-box diagonal are dropped
  /// as degenerate. Range [0, 1e-6].
  double min_face_area = 1e-14;
  /// Worker threads of the per-vertex and per-face work; 0: every core. The result is the
  /// same bytes for any value. sample() sets it from SampleOptions::threads. Range [0, 1024].
  unsigned threads = 1;
  /// Also hand over the cleaned mesh's vertex-face rows, which the check builds to find
  /// duplicate faces (CheckedMesh::vertex_faces; for build_topology). Changes no byte of the
  /// cleaned mesh.
  bool keep_vertex_faces = false;
};

/// The faces around each vertex of one mesh, in compressed rows, each row in increasing face
/// order.
struct VertexFaceTable {
  std::vector<std::uint32_t> offsets;  ///< vertex_count + 1 entries
  std::vector<FaceIndex> faces;
  std::span<const FaceIndex> faces_of(VertexIndex v) const {
    return {faces.data() + offsets[v], faces.data() + offsets[v + 1]};
  }
};

/// A cleaned mesh and the report of what the check changed or found.
struct CheckedMesh {
  TriangleMesh mesh;
  MeshCheckReport report;
  std::vector<FaceIndex> input_face;  ///< index in the input mesh of each face of `mesh`
  /// With MeshCheckOptions::keep_vertex_faces and no duplicate face dropped: the vertex-face
  /// table of `mesh` (build_vertex_faces(mesh), the same bytes); empty otherwise.
  VertexFaceTable vertex_faces;
};

/// Validates and cleans a mesh: rejects NaN/inf coordinates and out-of-range indices (errors
/// name the vertex or face), welds duplicate positions, drops degenerate and duplicate faces and
/// unused vertices, and counts boundaries, non-manifold edges/vertices and components. A mesh
/// with non-manifold parts, boundaries or several components is accepted (the sampler works on
/// the edge graph); a mesh with no face left is an error (kBadInput).
Result<CheckedMesh> check_mesh(const TriangleMesh& mesh, const MeshCheckOptions& options = {});

}  // namespace bluedart::core
