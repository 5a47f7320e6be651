#include "io/gltf_materials.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/image_decode.h"

namespace bluedart::core::io::detail {
namespace {

constexpr const char* kTextureTransform = "KHR_texture_transform";

TextureWrap to_wrap(int mode) {
  switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::kClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::kMirroredRepeat;
    default: return TextureWrap::kRepeat;  // REPEAT and undefined, as the specification says
  }
}

// A number array of `size` from a tinygltf value, or nothing when absent or malformed.
bool read_numbers(const tinygltf::Value& value, std::size_t size, float* out) {
  if (!value.IsArray() || value.ArrayLen() != size) return false;
  for (std::size_t i = 0; i < size; ++i) {
    const tinygltf::Value& entry = value.Get(static_cast<int>(i));
    if (!entry.IsNumber()) return false;
    const double number = entry.GetNumberAsDouble();
    if (!std::isfinite(number)) return false;
    out[i] = static_cast<float>(number);
  }
  return true;
}

Result<TextureReference> texture_reference(const tinygltf::Model& model,
                                           const tinygltf::TextureInfo& info,
                                           const std::string& name) {
  TextureReference reference;
  if (info.index < 0) return reference;
  if (static_cast<std::size_t>(info.index) >= model.textures.size()) {
    return std::unexpected(bad(name + ": baseColorTexture " + std::to_string(info.index) +
                               " does not exist (" + std::to_string(model.textures.size()) +
                               " textures)"));
  }
  if (info.texCoord < 0) return std::unexpected(bad(name + ": texCoord is negative"));
  reference.texcoord = info.texCoord;
  const tinygltf::Texture& texture = model.textures[static_cast<std::size_t>(info.index)];
  reference.image = texture.source;  // -1 with only an extension's source (WebP, KTX2)
  if (texture.sampler >= 0) {
    if (static_cast<std::size_t>(texture.sampler) >= model.samplers.size()) {
      return std::unexpected(bad("texture " + std::to_string(info.index) + ": sampler " +
                                 std::to_string(texture.sampler) + " does not exist"));
    }
    const tinygltf::Sampler& sampler = model.samplers[static_cast<std::size_t>(texture.sampler)];
    reference.sampler.mag = sampler.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST
                                ? TextureFilter::kNearest
                                : TextureFilter::kLinear;
    reference.sampler.wrap_s = to_wrap(sampler.wrapS);
    reference.sampler.wrap_t = to_wrap(sampler.wrapT);
  }
  if (const auto found = info.extensions.find(kTextureTransform); found != info.extensions.end()) {
    const tinygltf::Value& transform = found->second;
    TextureTransform& out = reference.transform;
    float pair[2];
    if (transform.Has("offset")) {
      if (!read_numbers(transform.Get("offset"), 2, pair)) {
        return std::unexpected(bad(name + ": " + kTextureTransform + " offset needs 2 numbers"));
      }
      out.offset = {pair[0], pair[1]};
    }
    if (transform.Has("scale")) {
      if (!read_numbers(transform.Get("scale"), 2, pair)) {
        return std::unexpected(bad(name + ": " + kTextureTransform + " scale needs 2 numbers"));
      }
      out.scale = {pair[0], pair[1]};
    }
    if (transform.Has("rotation")) {
      const tinygltf::Value& rotation = transform.Get("rotation");
      if (!rotation.IsNumber() || !std::isfinite(rotation.GetNumberAsDouble())) {
        return std::unexpected(bad(name + ": " + kTextureTransform + " rotation is not a number"));
      }
      out.rotation = static_cast<float>(rotation.GetNumberAsDouble());
    }
    if (transform.Has("texCoord")) {
      const tinygltf::Value& set = transform.Get("texCoord");
      if (!set.IsInt() || set.GetNumberAsInt() < 0) {
        return std::unexpected(bad(name + ": " + kTextureTransform + " texCoord is not a set"));
      }
      reference.texcoord = set.GetNumberAsInt();
    }
  }
  return reference;
}

}  // namespace

Result<void> read_gltf_materials(const ParsedModel& parsed, const ReadOptions& options,
                                 SurfaceAttributes& attributes) {
  const tinygltf::Model& model = parsed.model;
  attributes.materials.resize(model.materials.size());
  std::vector<char> used(model.materials.size(), 0);
  for (const std::uint32_t m : attributes.face_material) {
    if (m == kNoMaterial) continue;
    if (m >= used.size()) {
      return std::unexpected(bad("a primitive names material " + std::to_string(m) + " of " +
                                 std::to_string(model.materials.size())));
    }
    used[m] = 1;
  }
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::Material& source = model.materials[m];
    Material& material = attributes.materials[m];
    const std::string name = "material " + std::to_string(m);
    material.name = source.name.empty() ? name : source.name;
    const auto& factor = source.pbrMetallicRoughness.baseColorFactor;
    if (factor.size() == 4) {
      for (int c = 0; c < 4; ++c) {
        if (!std::isfinite(factor[c])) {
          return std::unexpected(bad(name + ": baseColorFactor is not finite"));
        }
        material.base_color_factor[c] = std::clamp(static_cast<float>(factor[c]), 0.0f, 1.0f);
      }
    }
    auto texture = texture_reference(model, source.pbrMetallicRoughness.baseColorTexture, name);
    if (!texture) return std::unexpected(texture.error());
    material.base_color_texture = *texture;
    if (used[m] && source.pbrMetallicRoughness.baseColorTexture.index >= 0 && texture->image < 0) {
      attributes.warnings.push_back(name + " '" + material.name +
                                    "': its base colour texture has no PNG or JPEG source "
                                    "(only those are decoded); it uses its factor only");
    }
    if (texture->image >= 0 && static_cast<std::size_t>(texture->image) >= parsed.images.size()) {
      return std::unexpected(bad(name + ": its texture names image " +
                                 std::to_string(texture->image) + " of " +
                                 std::to_string(parsed.images.size())));
    }
  }

  // Decode every image a used material reads, once, within a total budget of four images of
  // the largest size allowed.
  attributes.images.resize(parsed.images.size());
  std::vector<char> wanted(parsed.images.size(), 0);
  for (std::size_t m = 0; m < attributes.materials.size(); ++m) {
    const int image = attributes.materials[m].base_color_texture.image;
    if (used[m] && image >= 0) wanted[static_cast<std::size_t>(image)] = 1;
  }
  const std::size_t pixel_budget = 4 * options.max_image_pixels;
  std::size_t pixels = 0;
  std::vector<char> failed(parsed.images.size(), 0);
  for (std::size_t index = 0; index < parsed.images.size(); ++index) {
    attributes.images[index].name = parsed.images[index].name;
    if (!wanted[index]) continue;
    auto fallback = [&](const std::string& why) {
      failed[index] = 1;
      attributes.warnings.push_back(why + "; the materials using it use their factor only");
    };
    auto bytes = image_bytes(parsed, index, options);
    if (!bytes) {
      fallback(bytes.error().message);
      continue;
    }
    auto decoded = decode_image(*bytes, parsed.images[index].name, options);
    if (!decoded) {
      fallback(decoded.error().message);
      continue;
    }
    const std::size_t size =
        static_cast<std::size_t>(decoded->width) * static_cast<std::size_t>(decoded->height);
    if (pixels + size > pixel_budget) {
      fallback(parsed.images[index].name + ": over the budget of " + std::to_string(pixel_budget) +
               " decoded pixels for all images (4 x max_image_pixels)");
      continue;
    }
    pixels += size;
    decoded->name = parsed.images[index].name;
    attributes.images[index] = std::move(*decoded);
  }
  for (Material& material : attributes.materials) {
    const int image = material.base_color_texture.image;
    if (image >= 0 && failed[static_cast<std::size_t>(image)])
      material.base_color_texture.image = -1;
  }
  return {};
}

}  // namespace bluedart::core::io::detail
