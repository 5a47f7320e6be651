// The bluedart binary's messages on stderr are valid UTF-8 even when the input they quote is
// not: a corrupt glb with ill-formed UTF-8 in its JSON chunk, and an option value with it.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "utf8_checks.h"

namespace bluedart::cli {
namespace {

namespace fs = std::filesystem;

using testing::CliRun;
using testing::run_cli;

using CliMessages = testing::CliFolderTest;

TEST_F(CliMessages, CorruptGlbWithIllFormedUtf8GivesValidUtf8OnStderr) {
  const fs::path input = dir_ / "bad.glb";
  std::ofstream(input, std::ios::binary) << testing::invalid_utf8_glb();
  const CliRun run = run_cli(
      "sample '" + input.string() + "' -n 10 -o '" + (dir_ / "out.ply").string() + "'", dir_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("bluedart: "), std::string::npos) << run.err;
  EXPECT_TRUE(testing::is_valid_utf8(run.err)) << run.err;
  // The reader quoted the bad bytes, and they were replaced rather than dropped.
  EXPECT_NE(run.err.find("\xEF\xBF\xBD"), std::string::npos) << run.err;
}

TEST_F(CliMessages, IllFormedOptionValueIsQuotedAsValidUtf8) {
  const CliRun run = run_cli(
      "sample builtin:cube -n \"$(printf '12\\377')\" -o '" + (dir_ / "out.ply").string() + "'",
      dir_);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("-n"), std::string::npos) << run.err;
  EXPECT_TRUE(testing::is_valid_utf8(run.err)) << run.err;
  EXPECT_NE(run.err.find("12\xEF\xBF\xBD"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace bluedart::cli
