// Fuzz target for the texture decoder (io/image_decode.h: PNG and JPEG through stb_image): any
// bytes must give an image or an error value, never a crash, a hang or a read out of bounds. A
// decoded image must have the size it reports and fit the pixel limit.
//
// Decodes in this process (isolate_decoder = false), as fuzz_mesh_loader.cpp does for Draco:
// a child's coverage and crashes would not reach the fuzzer. The pixel limit is smaller than the
// default so that a mutated header claiming a large image costs milliseconds, not a second.
// Run by tests/fuzz/fuzz_driver.cpp (the image_decode_fuzz_smoke test, seeded from
// tests/fuzz/seeds).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/image_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bluedart::core;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  io::ReadOptions options;
  options.isolate_decoder = false;
  options.max_image_pixels = std::size_t{1} << 20;
  auto image = io::detail::decode_image(bytes, "image 0 'fuzz'", options);
  if (!image) {
    if (image.error().message.rfind("image 0 'fuzz'", 0) != 0) __builtin_trap();
    return 0;
  }
  const auto pixels = static_cast<std::size_t>(image->width) * image->height;
  if (image->width <= 0 || image->height <= 0 || pixels > options.max_image_pixels ||
      image->rgba.size() != pixels * 4) {
    __builtin_trap();
  }
  return 0;
}
