#pragma once
// Draco decoding shared by the raw .drc reader (draco_reader.cpp) and the
// KHR_draco_mesh_compression path of the glTF reader (gltf_reader.cpp), and the attribute
// names the .drc writer (draco_writer.cpp) and reader agree on. Private to core/src/io; no
// Draco type crosses it.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/error.h"
#include "bluedart/core/io/mesh_io.h"

namespace bluedart::core::io::detail {

/// Metadata names of the generic attributes a Draco point set carries (written and read back):
/// class (uint8), radius (float32), face (the source triangle as 2 x uint16, low + 65536 *
/// high), barycentric (3 x float32 on that triangle's corners), material (2 x uint16 likewise,
/// 0xFFFFFFFF = none). Colour and texture coordinates use Draco's COLOR and TEX_COORD.
inline constexpr const char* kDracoClassName = "class";
inline constexpr const char* kDracoRadiusName = "radius";
inline constexpr const char* kDracoFaceName = "face";
inline constexpr const char* kDracoBarycentricName = "barycentric";
inline constexpr const char* kDracoMaterialName = "material";

/// Triangles decoded from a Draco mesh bitstream: one position per Draco point, and the
/// requested attributes per point (empty when not requested or absent).
struct DracoTriangles {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::vector<Eigen::Vector2f> texcoords;  ///< as stored (glTF's axis in glTF files)
  std::vector<Eigen::Vector4f> colors;     ///< as stored, RGB(A) in [0, 1]
};

/// Attribute selectors of DracoAttributeIds.
inline constexpr int kDracoNoAttribute = -1;     ///< not read
inline constexpr int kDracoNamedAttribute = -2;  ///< the first of its kind, if any (raw .drc)

/// Which attributes decode_draco_triangles reads besides positions: a unique id (the glTF
/// extension's `attributes` map; an error when the stream lacks it), or a selector above.
struct DracoAttributeIds {
  int texcoord = kDracoNoAttribute;
  int color = kDracoNoAttribute;
};

/// Decodes a Draco mesh. `position_unique_id` selects the position attribute by its unique id
/// (the glTF extension's `attributes.POSITION`); negative: the attribute named POSITION.
/// Every attribute address, point mapping and face index the decoder returns is checked.
/// `context` prefixes error messages ("Draco", "mesh 2 primitive 0 (Draco)").
/// Errors: kBadInput (not a Draco mesh, corrupt, a point cloud: "has no faces"),
/// kLimitExceeded (options.max_vertices / max_faces).
Result<DracoTriangles> decode_draco_triangles(std::string_view bytes, int position_unique_id,
                                              const ReadOptions& options, std::string_view context,
                                              const DracoAttributeIds& ids = {});

}  // namespace bluedart::core::io::detail
