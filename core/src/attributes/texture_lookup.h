#pragma once
// A point lookup of a base-colour texture as glTF samples it: KHR_texture_transform on the
// UV, the sampler's wrap modes per axis, nearest or bilinear filtering of the decoded (linear)
// texels. Private to core/src/attributes.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/attributes/surface_attributes.h"

namespace bluedart::core::detail {

/// An image read as linear RGBA: texels decoded from sRGB through a table (alpha stays as
/// stored), without a copy of the pixels. Keeps a reference to `image`.
class LinearImage {
 public:
  explicit LinearImage(const Image& image);
  /// Linear RGBA at `uv` (glTF UV: (0, 0) the top-left corner of the image).
  Eigen::Vector4f lookup(Eigen::Vector2f uv, const TextureSampler& sampler) const;

 private:
  Eigen::Vector4f texel(int x, int y) const;
  const Image& image_;
  int width_ = 0;
  int height_ = 0;
  std::array<float, 256> to_linear_{};
};

/// The UV a texture reference reads: KHR_texture_transform's T(offset) R(rotation) S(scale).
Eigen::Vector2f transformed_uv(const TextureTransform& transform, Eigen::Vector2f uv);

/// Index of texel `i` on an axis of `size` texels under `wrap` (i may be any integer).
int wrap_texel(long long i, int size, TextureWrap wrap);

}  // namespace bluedart::core::detail
