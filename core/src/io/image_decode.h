#pragma once
// PNG and JPEG decoding for base-colour textures (stb_image, compiled in core), run in the
// isolated child (io/isolated.h) like Draco: images come from untrusted uploads. Private to
// core/src/io.

#include <cstddef>
#include <string_view>

#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/error.h"
#include "bluedart/core/io/mesh_io.h"

namespace bluedart::core::io::detail {

/// Decodes one encoded image to 8-bit RGBA (Image::rgba, sRGB values as stored; 16-bit PNGs
/// are reduced to 8 bits, grey and palette images expanded). The header's size is checked
/// against `options.max_image_pixels` before any pixel is decoded. Runs in a child process
/// under options' decoder limits unless `options.isolate_decoder` is false. `name` names the
/// image in every message ("image 2 'Avocado_baseColor.png'").
/// Errors: kUnsupported (neither PNG nor JPEG, saying what the bytes look like),
/// kLimitExceeded (over max_image_pixels, with the claimed size; the child's CPU or memory
/// limit), kBadInput (truncated or corrupt, with the decoder's reason).
Result<Image> decode_image(std::string_view bytes, std::string_view name,
                           const ReadOptions& options);

}  // namespace bluedart::core::io::detail
