// Placeholder for the glTF/Draco readers and writers, which are written on branch `gltf`; that
// branch deletes this file when its implementation lands. Until then the facade reports these
// formats as unsupported instead of failing to link.

#include "io/formats.h"

namespace bluedart::core::io::detail {

namespace {

std::unexpected<Error> not_built() {
  return make_error(ErrorCode::kUnsupported, "glTF/Draco support not built yet");
}

}  // namespace

Result<LoadedMesh> read_gltf(std::string_view, const ReadOptions&) { return not_built(); }
Result<LoadedMesh> read_draco(std::string_view, const ReadOptions&) { return not_built(); }
Result<PointSet> read_gltf_points(std::string_view, const ReadOptions&) { return not_built(); }
Result<PointSet> read_draco_points(std::string_view, const ReadOptions&) { return not_built(); }
Result<std::string> write_glb_points(const PointSet&, const Metadata&) { return not_built(); }
Result<std::string> write_draco_points(const PointSet&) { return not_built(); }

}  // namespace bluedart::core::io::detail
