#include "attributes/texture_lookup.h"

#include <array>
#include <cmath>

#include "bluedart/core/attributes/attribute_transfer.h"

namespace bluedart::core::detail {

LinearImage::LinearImage(const Image& image)
    : image_(image), width_(image.width), height_(image.height) {
  for (int v = 0; v < 256; ++v) to_linear_[v] = srgb_to_linear(static_cast<float>(v) / 255.0f);
}

int wrap_texel(long long i, int size, TextureWrap wrap) {
  const long long n = size;
  switch (wrap) {
    case TextureWrap::kClampToEdge: return static_cast<int>(i < 0 ? 0 : (i >= n ? n - 1 : i));
    case TextureWrap::kMirroredRepeat: {
      const long long m = ((i % (2 * n)) + 2 * n) % (2 * n);
      return static_cast<int>(m < n ? m : 2 * n - 1 - m);
    }
    case TextureWrap::kRepeat: break;
  }
  return static_cast<int>(((i % n) + n) % n);
}

Eigen::Vector4f LinearImage::texel(int x, int y) const {
  const std::uint8_t* p =
      &image_.rgba[4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                        static_cast<std::size_t>(x))];
  return {to_linear_[p[0]], to_linear_[p[1]], to_linear_[p[2]], static_cast<float>(p[3]) / 255.0f};
}

Eigen::Vector4f LinearImage::lookup(Eigen::Vector2f uv, const TextureSampler& sampler) const {
  // Texel centres at (i + 0.5) / size, as OpenGL and glTF viewers address them. Coordinates
  // far outside [0, 1] are brought within 2^20 first (a whole number of periods for the
  // repeating modes, the same edge for clamping) so texel indices stay representable.
  auto reduce = [](double t, TextureWrap wrap) {
    constexpr double kFar = 1 << 20;
    if (!std::isfinite(t)) return 0.0;
    if (std::abs(t) <= kFar) return t;
    return wrap == TextureWrap::kClampToEdge ? std::copysign(kFar, t) : std::fmod(t, kFar);
  };
  const double x = reduce(uv.x(), sampler.wrap_s) * width_;
  const double y = reduce(uv.y(), sampler.wrap_t) * height_;
  if (sampler.mag == TextureFilter::kNearest) {
    // A coordinate of exactly 1 is the image's far edge, and the texel under it the last one
    // (samples on a mesh's boundary land there often; a renderer almost never does, and would
    // wrap it to the first texel under REPEAT).
    auto index = [](float t, double scaled, int size) {
      return t == 1.0f ? static_cast<long long>(size) - 1
                       : static_cast<long long>(std::floor(scaled));
    };
    return texel(wrap_texel(index(uv.x(), x, width_), width_, sampler.wrap_s),
                 wrap_texel(index(uv.y(), y, height_), height_, sampler.wrap_t));
  }
  const double fx = x - 0.5, fy = y - 0.5;
  const double x0 = std::floor(fx), y0 = std::floor(fy);
  const float tx = static_cast<float>(fx - x0), ty = static_cast<float>(fy - y0);
  const auto ix = static_cast<long long>(x0), iy = static_cast<long long>(y0);
  const int xa = wrap_texel(ix, width_, sampler.wrap_s);
  const int xb = wrap_texel(ix + 1, width_, sampler.wrap_s);
  const int ya = wrap_texel(iy, height_, sampler.wrap_t);
  const int yb = wrap_texel(iy + 1, height_, sampler.wrap_t);
  const Eigen::Vector4f top = (1 - tx) * texel(xa, ya) + tx * texel(xb, ya);
  const Eigen::Vector4f bottom = (1 - tx) * texel(xa, yb) + tx * texel(xb, yb);
  return (1 - ty) * top + ty * bottom;
}

Eigen::Vector2f transformed_uv(const TextureTransform& transform, Eigen::Vector2f uv) {
  // The extension's example (offset (0, 1), rotation pi/2, scale 0.5 reads the lower-left
  // quadrant turned clockwise) fixes the signs: u' = c su u + s sv v, v' = -s su u + c sv v.
  const float c = std::cos(transform.rotation), s = std::sin(transform.rotation);
  const float u = transform.scale.x() * uv.x(), v = transform.scale.y() * uv.y();
  return {transform.offset.x() + c * u + s * v, transform.offset.y() - s * u + c * v};
}

}  // namespace bluedart::core::detail
