#pragma once
// The one way tests run the Khronos glTF validator (npm gltf-validator, pinned in
// tests/gltf_validator, installed by `make deps`) over files they wrote. Without it a test
// skips locally and fails under CI=true: BLUEDART_REQUIRE_GLTF_VALIDATOR() at the test's top.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace bluedart::testing {

/// tests/gltf_validator of the source tree (BLUEDART_GLTF_VALIDATOR_DIR, set by
/// bluedart_add_test).
inline std::filesystem::path gltf_validator_dir() { return BLUEDART_GLTF_VALIDATOR_DIR; }

inline bool has_gltf_validator() {
  return std::filesystem::exists(gltf_validator_dir() / "node_modules" / "gltf-validator");
}

/// What the validator printed (one "FILE: N errors, N warnings, ..." line per file, then its
/// messages) and its exit status (0: no file has an error or a warning).
struct ValidatorRun {
  int status = -1;
  std::string output;
};

/// Validates `files` in one node process.
inline ValidatorRun run_gltf_validator(const std::vector<std::string>& files) {
  static int runs = 0;
  std::string command = "node '" + (gltf_validator_dir() / "validate.mjs").string() + "'";
  for (const std::string& file : files) command += " '" + file + "'";
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() /
      ("bluedart_validator_" + std::to_string(::getpid()) + "_" + std::to_string(++runs) + ".log");
  ValidatorRun run;
  run.status = std::system((command + " > '" + log.string() + "' 2>&1").c_str());
  std::ifstream stream(log);
  std::ostringstream text;
  text << stream.rdbuf();
  run.output = text.str();
  std::filesystem::remove(log);
  return run;
}

/// The line the validator prints for a file without errors and warnings.
inline std::string validator_clean_line(const std::string& file) {
  return file + ": 0 errors, 0 warnings";
}

/// Writes each (name, .glb bytes) pair to NAME.glb in a temporary folder and validates them in
/// one run; `is_clean`: every file has 0 errors and 0 warnings. The folder is removed.
struct GlbValidation {
  bool is_clean = false;
  std::string output;  ///< the validator's
};
inline GlbValidation validate_glb_bytes(
    const std::vector<std::pair<std::string, std::string>>& named_bytes) {
  static int batches = 0;
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() /
      ("bluedart_glb_validate_" + std::to_string(::getpid()) + "_" + std::to_string(++batches));
  std::filesystem::create_directories(folder);
  std::vector<std::string> files;
  for (const auto& [name, bytes] : named_bytes) {
    files.push_back((folder / (name + ".glb")).string());
    std::ofstream(files.back(), std::ios::binary) << bytes;
  }
  const ValidatorRun run = run_gltf_validator(files);
  std::filesystem::remove_all(folder);
  GlbValidation validation{run.status == 0, run.output};
  for (const std::string& file : files) {
    validation.is_clean &= run.output.find(validator_clean_line(file)) != std::string::npos;
  }
  return validation;
}

}  // namespace bluedart::testing

#define BLUEDART_REQUIRE_GLTF_VALIDATOR()                                            \
  do {                                                                               \
    if (!::bluedart::testing::has_gltf_validator()) {                                \
      const char* ci = std::getenv("CI");                                            \
      if (ci != nullptr && std::string(ci) == "true") {                              \
        FAIL() << "gltf-validator is not installed in "                              \
               << ::bluedart::testing::gltf_validator_dir() << " (run `make deps`)"; \
      }                                                                              \
      GTEST_SKIP() << "gltf-validator not installed (run `make deps`)";              \
    }                                                                                \
  } while (false)
