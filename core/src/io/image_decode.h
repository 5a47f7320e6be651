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

/// Decodes one encoded image to 8-bit RGBA (Image::rgba, sRGB values as stored, rows from the
/// top; 16-bit PNGs keep the high byte of each sample, grey, grey + alpha, palette (tRNS alpha
/// applied) and RGB images are expanded, alpha 255 where the image has none). Baseline and
/// progressive Huffman-coded 8-bit JPEGs (grey, YCbCr, Adobe CMYK: what stb_image 2.27 reads)
/// and every standard PNG (interlaced too; chunk CRCs are not checked, bytes after IEND are
/// ignored) are decoded.
///
/// The size the header claims (PNG IHDR, JPEG SOF, read here by our own code) is checked
/// before any pixel is decoded: each side at most 65535 and width * height at most
/// `options.max_image_pixels`. The decoder (stb_image) then runs in a child process
/// (io/isolated.h) unless `options.isolate_decoder` is false; it reads the header again and
/// the same checks run on its reading, and only pixels of the claimed size are accepted back.
/// The child's limits, when options leave them 0 (measured in docs/input_meshes.md, "Images"):
/// `decoder_cpu_seconds` 2 s + 0.15 s per megapixel claimed + 0.05 s per MB of input;
/// `decoder_memory_bytes` 256 MiB + 24 bytes per pixel claimed + 2 bytes per input byte.
/// Reentrant: may be called from several threads at once (one child per call; in-process, no
/// state is shared between calls).
///
/// `name` names the image and starts every message ("image 2 'Avocado_baseColor.png'").
/// Errors: kUnsupported (neither PNG nor JPEG, saying what the bytes look like: GIF, BMP, WebP,
/// KTX2, ...; a JPEG coding process stb_image lacks: arithmetic, lossless, hierarchical,
/// 12-bit), kLimitExceeded (a side over 65535 or over max_image_pixels, with the claimed size;
/// the child's CPU or memory limit), kBadInput (empty, truncated or corrupt, with the
/// decoder's reason), kInternal (the child could not be started or sent back a wrong result).
Result<Image> decode_image(std::string_view bytes, std::string_view name,
                           const ReadOptions& options);

}  // namespace bluedart::core::io::detail
