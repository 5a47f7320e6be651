// The sRGB transfer functions (IEC 61966-2-1, as glTF uses them for baseColorTexture and as
// PLY colours are stored): a linear segment near black, a 2.4 power above it.

#include <algorithm>
#include <cmath>

#include "bluedart/core/attributes/attribute_transfer.h"

namespace bluedart::core {

float srgb_to_linear(float encoded) {
  const float value = std::clamp(encoded, 0.0f, 1.0f);
  if (value <= 0.04045f) return value / 12.92f;
  return std::pow((value + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float linear) {
  const float value = std::clamp(linear, 0.0f, 1.0f);
  if (value <= 0.0031308f) return 12.92f * value;
  return 1.055f * std::pow(value, 1.0f / 2.4f) - 0.055f;
}

}  // namespace bluedart::core
