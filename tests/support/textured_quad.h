#pragma once
// A textured glTF for the attribute tests, built in code: the unit square as two triangles
// with TEXCOORD_0 and one material whose base-colour texture is an embedded PNG (left half
// red, right half blue), as one GLB.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "png_writer.h"

namespace bluedart::testing {

/// Texture side in texels.
constexpr int kTexels = 8;

/// The texture, kTexels x kTexels: columns left of the middle red, the others blue (sRGB 255
/// is linear 1, so the expected colours are exact).
inline std::string texture_png() {
  std::vector<std::uint8_t> rgba;
  for (int y = 0; y < kTexels; ++y) {
    for (int x = 0; x < kTexels; ++x) {
      const bool left = x < kTexels / 2;
      rgba.insert(rgba.end(), {std::uint8_t(left ? 255 : 0), 0, std::uint8_t(left ? 0 : 255), 255});
    }
  }
  return testing::encode_png(kTexels, kTexels, rgba);
}

namespace detail {
template <class T>
inline void append(std::string& bytes, const T& value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof(value));
}
inline void pad(std::string& bytes, char fill) {
  while (bytes.size() % 4 != 0) bytes += fill;
}
}  // namespace detail

/// The unit square z = 0 as two triangles, u = x, v = 1 - y (glTF's UV origin is the image's
/// top left), one material whose base colour is the texture, sampled NEAREST and clamped to
/// the edge (so u = 1 reads the last column, not the first as REPEAT would).
/// `png`: the image bytes (texture_png() by default; tests pass broken ones).
inline std::string textured_quad_glb(const std::string& png = texture_png()) {
  using detail::append;
  using detail::pad;
  std::string bin;
  const float positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const auto& p : positions) {
    for (const float c : p) append(bin, c);
  }
  const std::size_t uv_offset = bin.size();
  for (const auto& p : positions) {
    append(bin, p[0]);
    append(bin, 1.0f - p[1]);
  }
  const std::size_t index_offset = bin.size();
  for (const std::uint16_t index : {0, 1, 2, 0, 2, 3}) append(bin, index);
  pad(bin, '\0');
  const std::size_t image_offset = bin.size();
  bin += png;
  pad(bin, '\0');

  const nlohmann::json document = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}},
            {"indices", 2},
            {"material", 0}}}}}}},
      {"materials", {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}}},
      {"textures", {{{"source", 0}, {"sampler", 0}}}},
      {"samplers",
       {{{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}}}},
      {"images", {{{"bufferView", 3}, {"mimeType", "image/png"}}}},
      {"buffers", {{{"byteLength", bin.size()}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", uv_offset}},
        {{"buffer", 0}, {"byteOffset", uv_offset}, {"byteLength", index_offset - uv_offset}},
        {{"buffer", 0}, {"byteOffset", index_offset}, {"byteLength", 12}},
        {{"buffer", 0}, {"byteOffset", image_offset}, {"byteLength", png.size()}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
        {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
  };
  std::string json = document.dump();
  pad(json, ' ');
  std::string glb = "glTF";
  append(glb, std::uint32_t{2});
  append(glb, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  append(glb, static_cast<std::uint32_t>(json.size()));
  append(glb, std::uint32_t{0x4E4F534A});  // JSON
  glb += json;
  append(glb, static_cast<std::uint32_t>(bin.size()));
  append(glb, std::uint32_t{0x004E4942});  // BIN
  glb += bin;
  return glb;
}

}  // namespace bluedart::testing
