#pragma once
/// \file The connectivity of a checked mesh, built once (build_topology) and passed to the
/// stages that need it, instead of each building its own tables (geometry-central's
/// "connectivity built once, algorithms require it"): the faces around each vertex and the
/// unique undirected edges with the edge of every face side.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core {

/// Index of an undirected edge in MeshTopology::edges.
using EdgeIndex = std::uint32_t;

/// Vertex-face and edge tables of one mesh. Face side k of face f joins its corners k and
/// k + 1 (mod 3); it is slot f * 3 + k.
struct MeshTopology {
  VertexFaceTable vertex_faces;
  /// Unique undirected edges (a, b), a < b, sorted by a then b.
  std::vector<std::array<VertexIndex, 2>> edges;
  /// Edge of each face side (3 per face, slot f * 3 + k).
  std::vector<EdgeIndex> face_edge;

  /// Faces around vertex v, in increasing face order.
  std::span<const FaceIndex> faces_of(VertexIndex v) const { return vertex_faces.faces_of(v); }
  /// Faces incident to the edge (a, b), in increasing face order: 1 on a boundary, 2 inside a
  /// manifold, more at a non-manifold edge, none when a and b share no face.
  std::vector<FaceIndex> faces_of_edge(const TriangleMesh& mesh, VertexIndex a,
                                       VertexIndex b) const;
};

/// The vertex-face table of `mesh` alone (build_topology's first half), for callers that need
/// no edges. \pre valid indices.
VertexFaceTable build_vertex_faces(const TriangleMesh& mesh);

/// The tables of `mesh`, in time linear in its size, on `threads` worker threads (1 or more;
/// the same tables for any count). \pre valid indices and no face that repeats a vertex
/// (check_mesh guarantees both).
MeshTopology build_topology(const TriangleMesh& mesh, unsigned threads = 1);
/// As above, with the vertex-face table given (check_mesh's, MeshCheckOptions::
/// keep_vertex_faces) instead of built; an empty table is built here. \pre a non-empty
/// `vertex_faces` is build_vertex_faces(mesh).
MeshTopology build_topology(const TriangleMesh& mesh, unsigned threads,
                            VertexFaceTable vertex_faces);

}  // namespace bluedart::core
