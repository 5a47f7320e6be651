// The attribute stage: per sample, values interpolated on its source triangle's own corners.

#include "bluedart/core/attributes/attribute_transfer.h"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "attributes/texture_lookup.h"

namespace bluedart::core {
namespace {

constexpr std::array<std::string_view, 4> kItems = {"face", "uv", "color", "material"};

bool& item(AttributeSelection& selection, std::size_t index) {
  switch (index) {
    case 0:
      return selection.face;
    case 1:
      return selection.texcoord;
    case 2:
      return selection.color;
    default:
      return selection.material;
  }
}

std::string accepted_items() {
  return "auto, none, all, or a comma-separated list of face, uv, color, material";
}

template <class Value>
bool missing(const Value& value) {
  return std::isnan(value[0]);
}

// The value of `values` at barycentrics `b` on triangle `t`, or nullopt when a corner has none.
template <class Value>
std::optional<Value> interpolate(const CornerValues<Value>& values, const TriangleMesh& mesh,
                                 FaceIndex t, const Eigen::Vector3f& b) {
  const Value& v0 = values.at(mesh, t, 0);
  const Value& v1 = values.at(mesh, t, 1);
  const Value& v2 = values.at(mesh, t, 2);
  if (missing(v0) || missing(v1) || missing(v2)) return std::nullopt;
  return Value(b[0] * v0 + b[1] * v1 + b[2] * v2);
}

bool is_white(const Eigen::Vector4f& factor) { return factor == Eigen::Vector4f::Ones(); }

}  // namespace

Result<AttributeRequest> parse_attribute_list(std::string_view list) {
  AttributeRequest request;
  if (list == "auto") return request;
  request.automatic = false;
  if (list == "none") return request;
  if (list == "all") {
    request.selection = AttributeSelection::all();
    return request;
  }
  if (list.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "attributes: the list is empty; use " + accepted_items());
  }
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view name = list.substr(start, comma - start);
    std::size_t index = 0;
    while (index < kItems.size() && kItems[index] != name) ++index;
    if (index == kItems.size()) {
      return make_error(ErrorCode::kInvalidArgument,
                        "attributes: unknown item '" + std::string(name) + "'; use " +
                            accepted_items());
    }
    bool& chosen = item(request.selection, index);
    if (chosen) {
      return make_error(ErrorCode::kInvalidArgument,
                        "attributes: '" + std::string(name) + "' is listed twice");
    }
    chosen = true;
    start = comma + 1;
  }
  return request;
}

std::string to_string(const AttributeRequest& request) {
  if (request.automatic) return "auto";
  std::string text;
  AttributeSelection selection = request.selection;
  for (std::size_t index = 0; index < kItems.size(); ++index) {
    if (!item(selection, index)) continue;
    if (!text.empty()) text += ',';
    text += kItems[index];
  }
  return text.empty() ? "none" : text;
}

AttributeSelection available_attributes(const SurfaceAttributes& attributes) {
  AttributeSelection selection;
  selection.face = true;
  selection.texcoord = !attributes.texcoords.empty() && !attributes.texcoords[0].empty();
  bool material_used = false;
  bool material_colours = false;
  std::vector<char> used(attributes.materials.size(), 0);
  for (const std::uint32_t m : attributes.face_material) {
    if (m < used.size()) used[m] = 1;
  }
  for (std::size_t m = 0; m < used.size(); ++m) {
    if (!used[m]) continue;
    material_used = true;
    const Material& material = attributes.materials[m];
    if (material.base_color_texture.image >= 0 || !is_white(material.base_color_factor)) {
      material_colours = true;
    }
  }
  selection.color = !attributes.colors.empty() || material_colours;
  selection.material = material_used;
  return selection;
}

Result<AttributeReport> transfer_attributes(const TriangleMesh& mesh,
                                            const SurfaceAttributes& attributes,
                                            const AttributeRequest& request, PointSet& points) {
  const auto start = std::chrono::steady_clock::now();
  AttributeReport report;
  report.warnings = attributes.warnings;
  const AttributeSelection available = available_attributes(attributes);
  AttributeSelection wanted = request.automatic ? available : request.selection;
  if (!request.automatic) {
    for (std::size_t index = 0; index < kItems.size(); ++index) {
      AttributeSelection copy = available;
      if (item(wanted, index) && !item(copy, index)) {
        return make_error(ErrorCode::kInvalidArgument,
                          "attributes: the input has no " + std::string(kItems[index]) +
                              (index == 1   ? " (no TEXCOORD_0 / vt / texture_u)"
                               : index == 2 ? " (no vertex colours, textures or coloured materials)"
                                            : " (no triangle has a material)"));
      }
    }
  }

  const std::size_t count = points.size();
  const bool located = points.source_faces.size() == count && points.barycentrics.size() == count;
  if ((wanted.texcoord || wanted.color || wanted.material) && !located) {
    return make_error(ErrorCode::kInvalidArgument,
                      "attributes: the point set has no source faces and barycentrics to "
                      "interpolate from");
  }
  for (std::size_t i = 0; located && i < count; ++i) {
    if (points.source_faces[i] >= mesh.faces.size()) {
      return make_error(ErrorCode::kBadInput, "sample " + std::to_string(i) + " names face " +
                                                  std::to_string(points.source_faces[i]) +
                                                  " of a mesh with " +
                                                  std::to_string(mesh.faces.size()) + " faces");
    }
  }

  auto material_of = [&](FaceIndex f) {
    return f < attributes.face_material.size() ? attributes.face_material[f] : kNoMaterial;
  };

  if (wanted.texcoord) {
    std::size_t without = 0;
    points.texcoords.assign(count, Eigen::Vector2f::Zero());
    for (std::size_t i = 0; i < count; ++i) {
      auto uv = interpolate(attributes.texcoords[0], mesh, points.source_faces[i],
                            points.barycentrics[i]);
      if (uv) {
        points.texcoords[i] = *uv;
      } else {
        ++without;
      }
    }
    if (without > 0) {
      report.warnings.push_back(std::to_string(without) +
                                " sample(s) lie on triangles without TEXCOORD_0; their uv is "
                                "(0, 0)");
    }
  } else {
    points.texcoords.clear();
  }

  if (wanted.material) {
    points.materials.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      points.materials[i] = material_of(points.source_faces[i]);
    }
  } else {
    points.materials.clear();
  }

  if (wanted.color) {
    // Images decoded to linear once, and only those a material uses.
    std::vector<std::unique_ptr<detail::LinearImage>> linear(attributes.images.size());
    for (const Material& material : attributes.materials) {
      const int image = material.base_color_texture.image;
      if (image < 0 || static_cast<std::size_t>(image) >= linear.size() || linear[image]) {
        continue;
      }
      const Image& pixels = attributes.images[image];
      if (pixels.width <= 0 || pixels.height <= 0 ||
          pixels.rgba.size() != 4 * static_cast<std::size_t>(pixels.width) *
                                    static_cast<std::size_t>(pixels.height)) {
        report.warnings.push_back("image " + std::to_string(image) + " '" + pixels.name +
                                  "' has no pixels; its materials use their factor only");
        continue;
      }
      linear[image] = std::make_unique<detail::LinearImage>(pixels);
    }
    std::size_t without_uv = 0;
    points.colors.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const FaceIndex f = points.source_faces[i];
      const Eigen::Vector3f& b = points.barycentrics[i];
      Eigen::Vector4f colour = Eigen::Vector4f::Ones();
      const std::uint32_t m = material_of(f);
      if (m < attributes.materials.size()) {
        const Material& material = attributes.materials[m];
        colour = material.base_color_factor;
        const TextureReference& texture = material.base_color_texture;
        if (texture.image >= 0 && static_cast<std::size_t>(texture.image) < linear.size() &&
            linear[texture.image]) {
          std::optional<Eigen::Vector2f> uv;
          if (static_cast<std::size_t>(texture.texcoord) < attributes.texcoords.size() &&
              !attributes.texcoords[texture.texcoord].empty()) {
            uv = interpolate(attributes.texcoords[texture.texcoord], mesh, f, b);
          }
          if (uv) {
            colour = colour.cwiseProduct(linear[texture.image]->lookup(
                detail::transformed_uv(texture.transform, *uv), texture.sampler));
            ++report.texture_lookups;
          } else {
            ++without_uv;
          }
        }
      }
      if (!attributes.colors.empty()) {
        if (auto vertex = interpolate(attributes.colors, mesh, f, b)) {
          colour = colour.cwiseProduct(*vertex);
        }
      }
      points.colors[i] = colour.cwiseMax(0.0f).cwiseMin(1.0f);
    }
    if (without_uv > 0) {
      report.warnings.push_back(std::to_string(without_uv) +
                                " sample(s) lie on textured triangles without the texture's "
                                "TEXCOORD set; their colour is the material's factor");
    }
  } else {
    points.colors.clear();
  }

  if (!wanted.face) {
    points.source_faces.clear();
    points.barycentrics.clear();
  }
  report.written = wanted;
  report.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace bluedart::core
