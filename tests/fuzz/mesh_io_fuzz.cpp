// Fuzz target for the mesh and point-set readers: any bytes must give an error value or a
// result, never a crash, a hang or a read out of bounds. Results are pushed further: a mesh
// through check_mesh, a point set through the PLY and XYZ writers and back (which must
// succeed with the same point count).
//
// The entry point is libFuzzer's; tests/fuzz/fuzz_driver.cpp runs it without libFuzzer (g++
// has none, and clang 14 cannot compile std::expected from libstdc++ 12).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bluedart::core;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  io::ReadOptions options;
  options.max_input_bytes = std::size_t{1} << 22;
  options.max_vertices = 200'000;
  options.max_faces = 200'000;

  if (auto mesh = io::read_mesh(bytes, options)) {
    (void)check_mesh(mesh->mesh);
  }
  auto points = io::read_points(bytes, options);
  if (!points) return 0;
  for (io::Format format : {io::Format::kPly, io::Format::kXyz}) {
    auto encoded = io::write_points(*points, format, {{"source", "fuzz"}});
    if (!encoded) std::abort();
    auto decoded = io::read_points(*encoded, options);
    if (!decoded || decoded->size() != points->size()) std::abort();
  }
  return 0;
}
