#pragma once
// What the glTF reader and writer share: the GLB container's constants, the Draco extension's
// name, and the parse of a document into a checked tinygltf model. Private to core/src/io.
//
// tinygltf parses the JSON and the GLB container and resolves buffer URIs through callbacks
// that refuse everything but relative files under ReadOptions::base_directory. It checks
// little beyond the JSON syntax, so parse_model checks what it can before tinygltf sees the
// bytes (the GLB chunk lengths: tinygltf 2.7 lets the BIN chunk run 8 bytes past the declared
// length; the JSON depth), and the reader checks everything that indexes memory before it is
// read.

#include <tiny_gltf.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bluedart/core/error.h"
#include "bluedart/core/io/mesh_io.h"

namespace bluedart::core::io::detail {

constexpr std::uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kGlbJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kGlbBinChunk = 0x004E4942;   // "BIN\0"
constexpr std::size_t kGlbHeaderBytes = 12;
constexpr std::size_t kGlbChunkHeaderBytes = 8;

constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

/// A kBadInput / kLimitExceeded error, its message prefixed with "glTF: ".
inline Error bad(std::string message) {
  return Error{ErrorCode::kBadInput, "glTF: " + std::move(message)};
}
inline Error over_limit(std::string message) {
  return Error{ErrorCode::kLimitExceeded, "glTF: " + std::move(message)};
}

/// A glTF image as the JSON declares it (the reader resolves and decodes it itself: tinygltf
/// never sees `images`, see parse_model).
struct ImageSource {
  std::string name;       ///< "image N 'name-or-uri'", for messages
  std::string uri;        ///< data URI or relative file name; empty with a bufferView
  std::string mime_type;  ///< as declared, possibly empty
  int buffer_view = -1;
};

/// A document parsed by tinygltf, and whether it came as .glb or .gltf.
struct ParsedModel {
  tinygltf::Model model;
  Format format = Format::kUnknown;
  std::vector<ImageSource> images;
};

/// Parses `bytes` (.glb or .gltf): size limits, the GLB container and the JSON depth checked
/// first; images and Draco primitives' indices removed from the JSON (tinygltf 2.7 mishandles
/// both); buffer URIs resolved only under options.base_directory within the byte budget;
/// required extensions other than geometry-neutral ones refused (kUnsupported).
Result<ParsedModel> parse_model(std::string_view bytes, const ReadOptions& options);

/// The encoded bytes of image `index`: from its bufferView (bounds checked), its data URI
/// (base64), or a file beside the document under the same rules as buffer URIs (relative,
/// no '..', inside options.base_directory, at most max_input_bytes). Errors name the image.
Result<std::string> image_bytes(const ParsedModel& parsed, std::size_t index,
                                const ReadOptions& options);

}  // namespace bluedart::core::io::detail
