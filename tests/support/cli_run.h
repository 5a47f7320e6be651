#pragma once
// The one way the CLI tests run the bluedart binary (BLUEDART_CLI_BINARY, set per test target):
// a shell command with stdout and stderr captured in files of a folder the test owns, and the
// fixture that gives each test that folder.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bluedart::testing {

struct CliRun {
  int exit_code = -1;  ///< the binary's exit status; -1 when it did not exit normally
  std::string out;     ///< stdout
  std::string err;     ///< stderr
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs `bluedart ARGS` (`args` already shell-quoted), its outputs kept in `dir`.
inline CliRun run_cli(const std::string& args, const std::filesystem::path& dir) {
  const std::string command = std::string("'") + BLUEDART_CLI_BINARY + "' " + args + " >'" +
                              (dir / "stdout.txt").string() + "' 2>'" +
                              (dir / "stderr.txt").string() + "'";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = slurp(dir / "stdout.txt");
  run.err = slurp(dir / "stderr.txt");
  return run;
}

/// A fixture whose every test gets its own empty folder `dir_` (named for the suite, the test
/// and the process, so parallel ctest runs never share one), removed when the test ends.
class CliFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("bluedart_" + std::string(info->test_suite_name()) + "_" + std::to_string(::getpid()) +
            "_" + info->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// `dir_ / name`, single-quoted for the shell.
  std::string quoted(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }

  std::filesystem::path dir_;
};

}  // namespace bluedart::testing
