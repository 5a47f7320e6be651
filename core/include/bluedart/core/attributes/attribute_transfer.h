#pragma once
/// \file The attribute stage: after sample(), each sample's texture coordinates, colour and
/// material from the triangle it lies on (PointSet::source_faces, PointSet::barycentrics),
/// interpolated on that triangle's own corners, so seams stay sharp. docs/attributes.md says
/// what each output holds and which fallbacks exist.

#include <string>
#include <string_view>
#include <vector>

#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core {

/// Which per-sample attributes an output carries beyond position, normal, class and radius.
struct AttributeSelection {
  bool face = false;      ///< source face and barycentrics (`_FACE`, `_BARYCENTRIC`)
  bool texcoord = false;  ///< TEXCOORD_0 of the source triangle
  bool color = false;     ///< base colour: factor x texture x vertex colour, linear RGBA
  bool material = false;  ///< material index of the source triangle

  static AttributeSelection all() { return {true, true, true, true}; }
  static AttributeSelection none() { return {}; }
  bool operator==(const AttributeSelection&) const = default;
};

/// How the caller asked: "auto" (what the input has, the default), or a selection.
struct AttributeRequest {
  bool automatic = true;
  AttributeSelection selection;  ///< used when !automatic
};

/// Parses a list as the CLI's `--attributes` and the API's `attributes` take it: "auto",
/// "none", "all", or a comma-separated subset of "face", "uv", "color", "material" (no
/// repeats). Errors: kInvalidArgument naming the bad item and the accepted ones.
Result<AttributeRequest> parse_attribute_list(std::string_view list);
/// The canonical text of a request ("auto", "none", "face,uv,color,material" order).
std::string to_string(const AttributeRequest& request);

/// What `attributes` can give: face always; uv when TEXCOORD_0 exists; color when there are
/// vertex colours or a used material has a texture or a factor other than white; material
/// when any triangle has one.
AttributeSelection available_attributes(const SurfaceAttributes& attributes);

/// What the transfer did, for reports.
struct AttributeReport {
  AttributeSelection written;         ///< what the point set now carries
  std::size_t texture_lookups = 0;    ///< samples whose colour read a texture
  std::vector<std::string> warnings;  ///< the reader's fallbacks and the transfer's own
  double ms = 0;
};

/// Fills `points.texcoords`, `colors`, `materials` from `attributes` of `mesh` (the mesh that
/// sample() was given, with the reader's numbering) as `request` asks, and clears
/// `source_faces`/`barycentrics` unless face is selected. A selected attribute the input does
/// not have is an error (kInvalidArgument naming it) when asked for explicitly, skipped under
/// "auto". Same input, same bytes. Errors also: kBadInput when a source face is out of range.
Result<AttributeReport> transfer_attributes(const TriangleMesh& mesh,
                                            const SurfaceAttributes& attributes,
                                            const AttributeRequest& request, PointSet& points);

/// sRGB transfer functions of glTF (IEC 61966-2-1), on values in [0, 1].
float srgb_to_linear(float encoded);
float linear_to_srgb(float linear);

}  // namespace bluedart::core
