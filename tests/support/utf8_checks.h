#pragma once
// UTF-8 in messages: an independent judge of validity, and a corrupt .glb whose JSON chunk
// holds ill-formed UTF-8 (a mesh name with bytes 0xFF 0xFE) that the glTF reader's error
// quotes, so messages printed or sent about it must be made valid UTF-8 first.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace bluedart::testing {

/// True when `text` is well-formed UTF-8, judged by nlohmann's strict serializer (it throws on
/// ill-formed input), not by the code under test.
inline bool is_valid_utf8(const std::string& text) {
  try {
    (void)nlohmann::json(text).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

inline std::string invalid_utf8_glb() {
  std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"name\":\"bad \xFF\xFE name\","
      "\"primitives\":[]}]}";
  while (json.size() % 4 != 0) json += ' ';
  const auto u32 = [](std::uint32_t value) {
    std::string bytes(4, '\0');
    for (int i = 0; i < 4; ++i) bytes[i] = static_cast<char>((value >> (8 * i)) & 0xFF);
    return bytes;
  };
  const std::uint32_t total = 12 + 8 + static_cast<std::uint32_t>(json.size());
  return "glTF" + u32(2) + u32(total) + u32(static_cast<std::uint32_t>(json.size())) +
         u32(0x4E4F534A) + json;
}

}  // namespace bluedart::testing
