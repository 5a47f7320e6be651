// libFuzzer target over the untrusted-bytes loaders: the read_mesh/read_points facade and the
// glTF/GLB and Draco readers directly (whatever the sniffed format), as meshes and point sets. Besides the sanitizers, it traps when a reader reports success with an index out of
// range or a non-finite coordinate, or when a written point set does not read back.
//
// Built by scripts/fuzz.sh (see there for why g++ instruments it instead of clang).
//
// Draco decodes in this process (a child's coverage would not reach the fuzzer), so the target
// meets libdraco 1.5's own slow streams (seconds per decode; see docs/input_meshes.md), which
// the product stops in its decoder child. Each reader runs once per input (the facade covers
// the sniffed format) to keep such inputs at two decodes; CI allows 120 s per input.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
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
      (!points->radii.empty() && points->radii.size() != count) ||
      (!points->source_faces.empty() && points->source_faces.size() != count) ||
      (!points->barycentrics.empty() && points->barycentrics.size() != count) ||
      (!points->texcoords.empty() && points->texcoords.size() != count) ||
      (!points->colors.empty() && points->colors.size() != count) ||
      (!points->materials.empty() && points->materials.size() != count)) {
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
  // Draco in this process (see the top of this file).
  options.isolate_decoder = false;
  const io::Format format = io::sniff_format(bytes);
  const bool draco = format == io::Format::kDraco;
  const bool gltf = format == io::Format::kGltf || format == io::Format::kGlb;
  check_mesh(io::read_mesh(bytes, options));  // the facade: sniffing and dispatch
  auto points = io::read_points(bytes, options);
  check_points(points);
  // The readers directly, whatever the bytes are; the facade already ran the sniffed one.
  if (!gltf) check_mesh(io::detail::read_gltf(bytes, options));
  if (!draco) check_mesh(io::detail::read_draco(bytes, options));
  if (!gltf) check_points(io::detail::read_gltf_points(bytes, options));
  auto draco_points = draco ? std::move(points) : io::detail::read_draco_points(bytes, options);
  check_points(draco_points);
  // Whatever point set was read must be writable and read back.
  if (draco_points && !draco_points->empty() && draco_points->size() < 4096) {
    // Only sets the writer accepts: normals of usable length, float-sized values.
    bool writable = true;
    for (const auto& normal : draco_points->normals) {
      const double length = normal.norm();
      writable &= std::isfinite(length) && length > 1e-12;
    }
    for (const auto& position : draco_points->positions) {
      writable &= position.cwiseAbs().maxCoeff() < 1e30;
    }
    for (const float radius : draco_points->radii) writable &= std::isfinite(radius);
    // A valid .drc may hold material indices that glb's uint16 _MATERIAL cannot (an error
    // there, not a crash).
    for (const std::uint32_t m : draco_points->materials) {
      writable &= m == kNoMaterial || m < 65535;
    }
    if (writable) {
      auto glb = io::detail::write_glb_points(*draco_points, {});
      if (!glb) __builtin_trap();
      auto back = io::detail::read_gltf_points(*glb, options);
      if (!back || back->size() != draco_points->size()) __builtin_trap();
    }
  }
  return 0;
}
