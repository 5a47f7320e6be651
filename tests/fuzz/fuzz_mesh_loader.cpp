// libFuzzer target over the untrusted-bytes loaders: glTF/GLB and Draco, as meshes and as point
// sets. Besides the sanitizers, it traps when a reader reports success with an index out of
// range or a non-finite coordinate, or when a written point set does not read back.
//
// Built by scripts/fuzz.sh (see there for why g++ instruments it instead of clang).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/formats.h"

namespace {

using namespace bluedart::core;

void check_mesh(const Result<io::LoadedMesh>& loaded) {
  if (!loaded) return;
  const auto& mesh = loaded->mesh;
  if (mesh.faces.empty()) __builtin_trap();
  for (const auto& face : mesh.faces) {
    for (auto vertex : face) {
      if (vertex >= mesh.positions.size()) __builtin_trap();
    }
  }
  for (const auto& position : mesh.positions) {
    if (!position.allFinite()) __builtin_trap();
  }
}

void check_points(const Result<PointSet>& points) {
  if (!points) return;
  const std::size_t count = points->size();
  if ((!points->normals.empty() && points->normals.size() != count) ||
      (!points->classes.empty() && points->classes.size() != count) ||
      (!points->radii.empty() && points->radii.size() != count)) {
    __builtin_trap();
  }
  for (const auto& position : points->positions) {
    if (!position.allFinite()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  io::ReadOptions options;  // smaller limits than the defaults keep each run in memory
  options.max_input_bytes = std::size_t{4} << 20;
  options.max_vertices = std::size_t{1} << 20;
  options.max_faces = std::size_t{1} << 20;
  check_mesh(io::detail::read_gltf(bytes, options));
  check_mesh(io::detail::read_draco(bytes, options));
  check_points(io::detail::read_gltf_points(bytes, options));
  auto draco_points = io::detail::read_draco_points(bytes, options);
  check_points(draco_points);
  // Whatever point set was read must be writable and read back.
  if (draco_points && !draco_points->empty() && draco_points->size() < 4096) {
    bool unit_normals = true;
    for (const auto& normal : draco_points->normals) unit_normals &= normal.norm() > 1e-12;
    bool small = true;
    for (const auto& position : draco_points->positions) small &= position.cwiseAbs().maxCoeff() < 1e30;
    if (unit_normals && small) {
      auto glb = io::detail::write_glb_points(*draco_points, {});
      if (!glb) __builtin_trap();
      auto back = io::detail::read_gltf_points(*glb, options);
      if (!back || back->size() != draco_points->size()) __builtin_trap();
    }
  }
  return 0;
}
