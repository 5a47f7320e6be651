#pragma once
/// \file Built-in procedural shapes for demos and tests (`builtin:NAME` in the CLI).

#include <string>
#include <string_view>
#include <vector>

#include "bluedart/core/error.h"
#include "bluedart/core/mesh.h"

namespace bluedart::core {

/// Names accepted by make_shape: cube, cylinder, torus, holed_box, sphere, plane.
std::vector<std::string> shape_names();

/// Builds a built-in shape, unit-ish sized and centred at the origin:
/// - `cube`: side 1, each face a regular grid (sharp edges, 8 corners);
/// - `cylinder`: radius 0.5, height 1, with flat caps (two circular creases);
/// - `torus`: radii 1 and 0.35, smooth, genus 1;
/// - `holed_box`: a 2x2x1 box with a 1x1 square hole through it (genus 1, 16 corners);
/// - `sphere`: radius 1, subdivided icosahedron;
/// - `plane`: unit square, regular grid, open (boundary), for spectral tests.
/// `resolution` scales the tessellation (faces grow as resolution^2); range [1, 512].
/// Errors: kInvalidArgument for an unknown name (listing the known ones) or resolution.
Result<TriangleMesh> make_shape(std::string_view name, int resolution = 16);

}  // namespace bluedart::core
