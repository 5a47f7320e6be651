// bluedart command-line tool: a thin dispatcher over the subcommands in cmd_*.cpp.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>

#include "cli.h"
#include "commands.h"

namespace {

constexpr const char* kUsage =
    "usage: bluedart COMMAND [ARGS]\n"
    "\n"
    "Blue-noise resampling of triangle meshes, with sharp features kept.\n"
    "\n"
    "commands:\n"
    "  sample    sample a mesh file or builtin:NAME into a blue-noise point set\n"
    "  remesh    remesh a mesh file or builtin:NAME into a triangle mesh of about N vertices\n"
    "  analyze   spectral analysis (RAPS, anisotropy, rho) of point sets on a mesh\n"
    "  shapes    list the built-in shapes\n"
    "  submit    sample on a bluedart server (--server URL or $BLUEDART_URL)\n"
    "  status    print a remote job's status\n"
    "  cancel    cancel a remote job\n"
    "  jobs      list your remote jobs\n"
    "\n"
    "Run 'bluedart COMMAND --help' for the options of a command.\n"
    "exit codes: 0 ok, 1 usage, 2 bad input, 3 service unavailable, 4 cannot write output\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace bluedart;
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return cli::kExitUsage;
  }
  const std::string_view command = argv[1];
  const cli::Args args(argv + 2, argv + argc);
  try {
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kUsage, stdout);
      return cli::kExitOk;
    }
    if (command == "--version") {
      std::printf("bluedart %s\n", BLUEDART_VERSION);
      return cli::kExitOk;
    }
    if (command == "sample") return cli::run_sample(args);
    if (command == "remesh") return cli::run_remesh(args);
    if (command == "shapes") return cli::run_shapes(args);
    if (command == "analyze") return cli::run_analyze(args);
    if (command == "submit") return cli::run_submit(args);
    if (command == "status") return cli::run_status(args);
    if (command == "cancel") return cli::run_cancel(args);
    if (command == "jobs") return cli::run_jobs(args);
  } catch (const std::exception& error) {
    cli::print_error(std::string("internal error: ") + error.what());
    return cli::kExitBadInput;
  }
  cli::print_error("unknown command '" + std::string(command) + "'");
  std::fputs(kUsage, stderr);
  return cli::kExitUsage;
}
