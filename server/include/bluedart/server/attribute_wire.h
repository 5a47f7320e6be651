#pragma once
/// \file What the attribute stage (core attributes/attribute_transfer.h) puts on the wire and
/// in the files beside the points, shared by the server and the CLI (bluedart::spectrum_wire,
/// core + proto only): the written attributes by name, and the metadata that maps `_FACE`
/// back to the input file's glTF primitives.

#include <string>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/io/mesh_io.h"

namespace bluedart::server {

/// The selected items by their wire names, in proto::kAttributeItems order ("face", "uv",
/// "color", "material").
std::vector<std::string> attribute_names(const core::AttributeSelection& selection);

/// Metadata entries (JSON texts) for a point set the attribute stage filled: `attributes`, the
/// written names as a JSON array; and when `face` was written and the input was glTF
/// (`attributes.origins` not empty), `source_triangles`: one [first, count, node, mesh,
/// primitive] per run of reader triangles (core::TriangleOrigin), so `_FACE` f lies on
/// triangle f - first of that primitive, placed by that node.
core::io::Metadata attribute_metadata(const core::AttributeReport& report,
                                      const core::SurfaceAttributes& attributes);

}  // namespace bluedart::server
