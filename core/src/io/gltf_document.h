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

/// A document parsed by tinygltf, and whether it came as .glb or .gltf.
struct ParsedModel {
  tinygltf::Model model;
  Format format = Format::kUnknown;
};

/// Parses `bytes` (.glb or .gltf): size limits, the GLB container and the JSON depth checked
/// first; images and Draco primitives' indices removed from the JSON (tinygltf 2.7 mishandles
/// both); buffer URIs resolved only under options.base_directory within the byte budget;
/// required extensions other than geometry-neutral ones refused (kUnsupported).
Result<ParsedModel> parse_model(std::string_view bytes, const ReadOptions& options);

}  // namespace bluedart::core::io::detail
