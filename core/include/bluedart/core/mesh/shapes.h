#pragma once
/// \file Built-in procedural shapes for demos and tests (`builtin:NAME` in the CLI).

#include <string>
#include <string_view>
#include <vector>

#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core {

/// Names accepted by make_shape (the list below).
std::vector<std::string> shape_names();

/// Builds a built-in shape, unit-ish sized and centred at the origin:
/// - `cube`: side 1, each face a regular grid (sharp edges, 8 corners);
/// - `cylinder`: radius 0.5, height 1, with flat caps (two circular creases);
/// - `torus`: radii 1 and 0.35, smooth, genus 1;
/// - `holed_box`: a 2x2x1 box with a 1x1 square hole through it (genus 1, 16 corners);
/// - `sphere`: radius 1, subdivided icosahedron;
/// - `plane`: unit square, regular grid, open (boundary), for spectral tests;
/// - CAD- and scan-style tessellations, for the sampler's spacing on badly shaped input:
///   `cad_cylinder` (radius 0.49, height 2.75, 2 resolution + 3 side segments of two slivers
///   each, fan caps), `box12` (a 2 x 1 x 0.5 box of 12 triangles), `bracket` (an extruded L,
///   each planar face triangulated minimally), `strip_plane` (unit square as resolution / 5
///   long zigzag strips), `random_delaunay` (unit square, Delaunay of 20 resolution random
///   points of exponentially varying density: face areas vary by 10^3-10^5), `stepped_block`
///   (a skyline profile of max(3, resolution / 2) uneven steps and notches extruded, every
///   planar face triangulated minimally: many crease junctions among slivers),
///   `noisy_scan_box` (a 1 x 1 x 0.6 box as a grid of max(4, resolution) cells per unit, with
///   positional noise of 0.15 cell and four small holes), `thin_plate` (the cube squashed to
///   1 x 1 x 0.005: two sheets closer than the sampling radius, side faces of slivers).
/// `resolution` scales the tessellation (faces grow as resolution^2); range [1, 512].
/// Errors: kInvalidArgument for an unknown name (listing the known ones) or resolution.
Result<TriangleMesh> make_shape(std::string_view name, int resolution = 16);

}  // namespace bluedart::core
