#pragma once
// The one way the CLI tests run the bluedart binary (BLUEDART_CLI_BINARY, set per test target):
// a shell command with stdout and stderr captured in files of a folder the test owns.

#include <sys/wait.h>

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

}  // namespace bluedart::testing
