#pragma once
// The dual of a labelling: the triangles of the restricted Delaunay triangulation of the
// samples, read off the fine faces whose three corners carry three different labels, and the
// repairs that make it a two-manifold (dropping the least-supported of the triangles that
// overfill an edge or a vertex, filling holes that are no input boundary). Private to
// core/src.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"
#include "remesh/labelling.h"

namespace bluedart::core::detail {

using Triangle = std::array<VertexIndex, 3>;

/// The triangles around each vertex in compressed rows: those at vertex v are
/// around[offsets[v] .. offsets[v + 1]), in increasing index.
struct VertexFans {
  std::vector<std::uint32_t> offsets;  ///< vertex_count + 1 entries
  std::vector<std::uint32_t> around;   ///< triangle indices
};
VertexFans triangles_around(const std::vector<Triangle>& triangles, std::size_t vertex_count);

/// A dual triangle (smallest index first, winding of its fine faces), how many fine faces
/// gave it and, of their corners, the one farthest from its sample (the largest labelling
/// distance, ties to the lower cut vertex).
struct SupportedTriangle {
  Triangle corners;
  std::uint32_t support = 0;
  VertexIndex farthest = 0;
};

/// The distinct dual triangles of a labelling, sorted by corners. A triple seen with both
/// windings appears twice, once per winding.
std::vector<SupportedTriangle> dual_triangles(const CutTessellation& tessellation,
                                              const Labelling& labelling);

/// Undirected sample pairs (a < b) whose cells meet along a cut, by kind of cut.
struct CutPairs {
  std::vector<std::array<VertexIndex, 2>> crease;    // along creases, sorted, unique
  std::vector<std::array<VertexIndex, 2>> boundary;  // along input boundaries, sorted, unique
  bool has_crease(VertexIndex a, VertexIndex b) const;
  bool has_boundary(VertexIndex a, VertexIndex b) const;
};
CutPairs cut_pairs(const CutTessellation& tessellation, const Labelling& labelling);

/// Keeps, in decreasing support (ties by corners), each triangle whose three directed edges are
/// still free and whose undirected edges hold fewer than two triangles: the result is
/// edge-manifold and consistently oriented. `dropped` counts the others.
std::vector<Triangle> select_manifold(const std::vector<SupportedTriangle>& triangles,
                                      std::size_t& dropped);

/// The pillows of `triangles`: the vertex triples (each sorted increasing; the list sorted)
/// that carry more than one triangle, after select_manifold a pair with opposite windings
/// (three cells meeting on both sides of a part thinner than the spacing).
std::vector<Triangle> pillows(const std::vector<Triangle>& triangles);

/// Drops every triangle on a pillow (pillows()): such a pair is a closed piece of its own,
/// never joined to the rest; its vertices are then left to insert_unused_vertices. Returns the
/// number of triangles dropped.
std::size_t drop_pillows(std::vector<Triangle>& triangles);

/// The vertices whose triangles form more than one fan (triangles at v joined when they share
/// an edge v-w), in increasing order.
std::vector<VertexIndex> pinched_vertices(const std::vector<Triangle>& triangles,
                                          std::size_t vertex_count);

/// Drops, at every vertex whose triangles form more than one fan, the fans but the one of
/// the most triangles (ties: the one holding the lowest triangle index), until every vertex
/// has one fan. Returns the number of triangles dropped.
std::size_t drop_extra_fans(std::vector<Triangle>& triangles, std::size_t vertex_count);

/// Fills the holes of `triangles` that are no input boundary: each boundary loop whose edges
/// are not all pairs along an input boundary is triangulated (the triangulation of the loop
/// that maximises its smallest angle). Loops longer than `max_loop` stay open. Returns the
/// number of loops filled.
std::size_t fill_holes(std::vector<Triangle>& triangles,
                       const std::vector<Eigen::Vector3d>& positions, const CutPairs& pairs,
                       std::size_t max_loop);

/// Drops each triangle (a, b, c) whose edge ab is a boundary edge of `triangles` but no pair
/// along an input boundary, while ac and cb are: the boundary then runs a -> c -> b along the
/// input's, as its 1-D labelling says (such a cap is flat, c lies between a and b). Returns the
/// number of triangles dropped.
std::size_t drop_boundary_caps(std::vector<Triangle>& triangles, const CutPairs& pairs);

/// Gives each input component (`piece`, per vertex) that holds vertices but no triangle a
/// closed or open mesh of its own when it holds enough of them: a tetrahedron of four
/// (`piece_is_open[piece]` 0) or a triangle of three (open), taken far apart (the farthest from
/// the first, the farthest from that one, from their line, from their plane), the triangle
/// facing as the vertices' `normals`. Its other vertices are left to insert_unused_vertices.
/// Returns how many components got one.
std::size_t close_bare_pieces(std::vector<Triangle>& triangles,
                              const std::vector<Eigen::Vector3d>& positions,
                              const std::vector<Eigen::Vector3d>& normals,
                              const std::vector<std::uint32_t>& piece,
                              const std::vector<char>& piece_is_open);

/// Puts every vertex of `positions` that no triangle uses (its cell gave none, or the repairs
/// dropped them) into the nearest triangle of its own `piece` (the input component each vertex
/// lies on; empty: all one), split in three, or, when it lies near one of that triangle's
/// interior edges, into that edge, split with its two triangles; a vertex farther than
/// `max_distance[v]` from every triangle of its piece, or whose piece has none, stays unused
/// (an assembly's parts stay apart where they touch). Returns how many vertices were inserted.
std::size_t insert_unused_vertices(std::vector<Triangle>& triangles,
                                   const std::vector<Eigen::Vector3d>& positions,
                                   const std::vector<float>& max_distance,
                                   const std::vector<std::uint32_t>& piece);

/// Joins the components that the repairs split out of one input component (`piece`, per
/// vertex; each input component is connected): while a piece's triangles form more than one
/// component (joined through shared vertices), its smallest one is joined to the nearest of the
/// others: when both have a boundary, by two triangles across the nearest pair of boundary
/// edges (their boundaries become one); otherwise by a tube of six triangles in place of the
/// nearest two triangles (a connected sum). Each vertex keeps one fan and the winding stays
/// consistent, so a two-manifold stays one. Returns how many joins were made.
std::size_t join_split_pieces(std::vector<Triangle>& triangles,
                              const std::vector<Eigen::Vector3d>& positions,
                              const std::vector<std::uint32_t>& piece);

}  // namespace bluedart::core::detail
