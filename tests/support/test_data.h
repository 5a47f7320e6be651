#pragma once
// The one way tests find ../shared/data. A test that needs a shared file calls
// BLUEDART_REQUIRE_SHARED(path_var, "meshes/fandisk.off"), which skips the test when the file
// (or the whole ../shared folder) is absent, so a fresh clone still passes on built-in shapes.

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace bluedart::testing {

/// Root of the shared data: $BLUEDART_SHARED_DATA if set, else the path CMake baked in.
inline std::filesystem::path shared_data_root() {
  if (const char* env = std::getenv("BLUEDART_SHARED_DATA"); env != nullptr && *env != '\0') {
    return env;
  }
  return BLUEDART_SHARED_DATA_DIR;
}

/// Full path of a shared file, or nullopt when it is not there.
inline std::optional<std::string> shared_file(const std::string& relative) {
  const std::filesystem::path path = shared_data_root() / relative;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;
  return path.string();
}

}  // namespace bluedart::testing

#define BLUEDART_REQUIRE_SHARED(var, relative)                               \
  const auto var##_optional = ::bluedart::testing::shared_file(relative);    \
  if (!var##_optional) GTEST_SKIP() << "shared data absent: " << (relative); \
  const std::string& var = *var##_optional
