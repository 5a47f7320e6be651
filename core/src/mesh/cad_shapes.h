#pragma once
// CAD- and scan-style built-in shapes (see shapes.h for the list). Private to core/src.

#include <cstdint>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core::detail {

/// Cylinder of radius 0.49 and height 2.75 with `segments` side quads (two slivers each,
/// spanning the height) and caps triangulated as fans from one rim vertex.
TriangleMesh make_cad_cylinder(int segments);
/// A 2 x 1 x 0.5 box of 12 triangles.
TriangleMesh make_box12();
/// An extruded L bracket with each planar face triangulated minimally (fans, single quads).
TriangleMesh make_bracket();
/// The unit square as `strips` long strips zigzagging between few, uneven boundary points.
TriangleMesh make_strip_plane(int strips, std::uint64_t seed);
/// Delaunay triangulation of the unit square and `points` random points whose density grows
/// as exp(8x + 4y), so face areas vary by 10^3 to 10^5.
TriangleMesh make_random_delaunay(int points, std::uint64_t seed);

/// A block whose cross-section is a skyline (`columns` columns of uneven widths, slanted tops,
/// risers up and down between them: spikes and notches) extruded by 0.8: every profile vertex
/// is a junction of three creases; each planar face triangulated minimally (the profile by ear
/// clipping, the sides as single quads), so long slivers meet at the junctions and the
/// profile's face has angles down to a few degrees there.
TriangleMesh make_stepped_block(int columns, std::uint64_t seed);
/// A scan-like box: the 1 x 1 x 0.6 box as a regular grid of `n` cells per unit, every vertex
/// moved by up to 0.15 cell in each coordinate, and a few patches of faces deleted (holes).
TriangleMesh make_noisy_scan_box(int n, std::uint64_t seed);

}  // namespace bluedart::core::detail
