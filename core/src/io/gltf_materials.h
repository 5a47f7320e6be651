#pragma once
// The colour part of a glTF document's materials (baseColorFactor, baseColorTexture with its
// texCoord, sampler and KHR_texture_transform) and the images they use, decoded in the
// isolated child (io/image_decode.h). Private to core/src/io.

#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/error.h"
#include "bluedart/core/io/mesh_io.h"
#include "io/gltf_document.h"

namespace bluedart::core::io::detail {

/// Fills `attributes.materials` (one per glTF material, same index) and `attributes.images`
/// (one per glTF image, same index; only those a material of some triangle in
/// `attributes.face_material` uses are decoded, the others stay empty). An image that cannot
/// be read or decoded, or exceeds the pixel budget, leaves its materials untextured and adds a
/// warning naming the image and why. Errors: kBadInput for a material, texture or sampler that
/// names an object that does not exist.
Result<void> read_gltf_materials(const ParsedModel& parsed, const ReadOptions& options,
                                 SurfaceAttributes& attributes);

}  // namespace bluedart::core::io::detail
