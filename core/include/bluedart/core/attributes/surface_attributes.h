#pragma once
/// \file What an input mesh carries besides its triangles: texture coordinates, vertex colours,
/// materials with their base-colour textures (decoded images), and for glTF where each
/// triangle came from. Filled by the readers (io/mesh_io.h), read by the attribute transfer
/// (attributes/attribute_transfer.h). Plain data: no format library's types.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core {

/// Material index of a triangle that has none (glTF's default material: white, untextured).
inline constexpr std::uint32_t kNoMaterial = 0xFFFFFFFFu;

/// Values of one attribute on the corners of a mesh's triangles. With `corners` empty, corner k
/// of triangle t takes `values[mesh.faces[t][k]]` (one value per reader vertex, as glTF and
/// PLY store them); else `values[corners[t][k]]` (OBJ's own `vt` indices). Readers never weld,
/// so a seam's split vertices keep their own values. A value whose first component is NaN is
/// missing (a glTF primitive without the attribute, an OBJ face without `vt`).
template <class Value>
struct CornerValues {
  std::vector<Value> values;
  std::vector<std::array<std::uint32_t, 3>> corners;

  bool empty() const { return values.empty(); }
  /// The value at corner `k` (0-2) of triangle `t` of `mesh` (the mesh these values came with).
  const Value& at(const TriangleMesh& mesh, FaceIndex t, int k) const {
    return values[corners.empty() ? mesh.faces[t][k] : corners[t][k]];
  }
};

/// A decoded image: 8-bit RGBA, sRGB-encoded as stored, rows from the top (glTF's UV (0, 0) is
/// the top-left corner of the first row).
struct Image {
  std::string name;  ///< the glTF image's name or URI, else "image N": used in messages
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4 bytes
};

enum class TextureFilter : std::uint8_t { kNearest, kLinear };
enum class TextureWrap : std::uint8_t { kRepeat, kClampToEdge, kMirroredRepeat };

/// glTF sampler. A sample's colour is a point lookup, i.e. magnification: `mag` is used.
struct TextureSampler {
  TextureFilter mag = TextureFilter::kLinear;
  TextureWrap wrap_s = TextureWrap::kRepeat;
  TextureWrap wrap_t = TextureWrap::kRepeat;
};

/// KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv, as the extension defines.
struct TextureTransform {
  Eigen::Vector2f offset{0.0f, 0.0f};
  float rotation = 0.0f;  ///< radians, counter-clockwise in UV space
  Eigen::Vector2f scale{1.0f, 1.0f};
};

/// A material's use of an image.
struct TextureReference {
  int image = -1;    ///< index in SurfaceAttributes::images; -1: none (or it did not decode)
  int texcoord = 0;  ///< TEXCOORD_n set (the transform's texCoord override applied)
  TextureSampler sampler;
  TextureTransform transform;
};

/// The part of a material that gives a colour: glTF's baseColorFactor x baseColorTexture.
struct Material {
  std::string name;
  Eigen::Vector4f base_color_factor{1.0f, 1.0f, 1.0f, 1.0f};  ///< linear RGBA
  TextureReference base_color_texture;
};

/// A run of consecutive reader triangles from one glTF primitive placed by one node: reader
/// triangle `first + i` is triangle `i` of primitive `primitive` of mesh `mesh`, instanced by
/// node `node` (the input file's own numbering).
struct TriangleOrigin {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
  std::uint32_t node = 0;
  std::uint32_t mesh = 0;
  std::uint32_t primitive = 0;
};

/// Everything per triangle or per corner besides positions. Every vector is empty when the
/// input has none of it; per-triangle vectors are as long as the mesh's faces.
struct SurfaceAttributes {
  std::vector<CornerValues<Eigen::Vector2f>> texcoords;  ///< [n]: TEXCOORD_n (glTF), vt, s/t
  CornerValues<Eigen::Vector4f> colors;                  ///< vertex colours, linear RGBA
  std::vector<std::uint32_t> face_material;              ///< per triangle, or kNoMaterial
  std::vector<Material> materials;
  std::vector<Image> images;
  std::vector<TriangleOrigin> origins;  ///< glTF only, in reader-triangle order
  /// Fallbacks taken while reading (an image that did not decode, a texture set that is
  /// missing), each naming what it concerns; the reports show them.
  std::vector<std::string> warnings;
};

}  // namespace bluedart::core
