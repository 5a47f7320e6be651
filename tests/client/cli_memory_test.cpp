// `--max-memory SIZE` of `bluedart sample` and `bluedart remesh` (issue 19): a job whose
// estimated peak is above it is refused before it starts (exit 2, the message naming the
// budget), a generous one changes nothing, a bad value is a usage error naming the flag, and
// without the flag the budget is the machine's memory.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_run.h"

namespace bluedart::cli {
namespace {

namespace fs = std::filesystem;

using testing::CliRun;
using testing::run_cli;
using testing::slurp;

using CliMemory = testing::CliFolderTest;

TEST_F(CliMemory, SmallBudgetIsRefusedBeforeTheJobStarts) {
  const CliRun run =
      run_cli("sample builtin:torus -n 2000 --max-memory 2M -o " + quoted("points.ply"), dir_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("max_memory_bytes = 2.0 MiB (2097152 bytes)"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("the job needs about"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "points.ply"));
  const CliRun remesh =
      run_cli("remesh builtin:cube -n 500 --max-memory 1048576 -o " + quoted("mesh.ply"), dir_);
  EXPECT_EQ(remesh.exit_code, 2) << remesh.err;
  EXPECT_NE(remesh.err.find("max_memory_bytes = 1.0 MiB"), std::string::npos) << remesh.err;
}

TEST_F(CliMemory, GenerousBudgetGivesTheSameBytes) {
  const CliRun free = run_cli("sample builtin:holed_box -n 800 -o " + quoted("free.ply"), dir_);
  ASSERT_EQ(free.exit_code, 0) << free.err;
  const CliRun budgeted =
      run_cli("sample builtin:holed_box -n 800 --max-memory 4G -o " + quoted("budget.ply"), dir_);
  ASSERT_EQ(budgeted.exit_code, 0) << budgeted.err;
  EXPECT_EQ(slurp(dir_ / "free.ply"), slurp(dir_ / "budget.ply"));
  const CliRun lower =
      run_cli("sample builtin:holed_box -n 800 --max-memory 4096m -o " + quoted("lower.ply"), dir_);
  ASSERT_EQ(lower.exit_code, 0) << lower.err;
  EXPECT_EQ(slurp(dir_ / "free.ply"), slurp(dir_ / "lower.ply"));
}

TEST_F(CliMemory, BadValuesNameTheFlagAndTheValue) {
  for (const char* value : {"12X", "-5", "2GB", "", "99999999999999999999", "20000000T"}) {
    const CliRun run = run_cli(std::string("sample builtin:cube -n 10 --max-memory '") + value +
                                   "' -o " + quoted("points.ply"),
                               dir_);
    EXPECT_EQ(run.exit_code, 1) << value << ": " << run.err;
    EXPECT_NE(run.err.find("--max-memory"), std::string::npos) << value << ": " << run.err;
    EXPECT_NE(run.err.find(std::string("got '") + value + "'"), std::string::npos)
        << value << ": " << run.err;
  }
  const CliRun missing =
      run_cli("sample builtin:cube -n 10 -o " + quoted("p.ply") + " --max-memory", dir_);
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
  EXPECT_NE(missing.err.find("--max-memory needs a value"), std::string::npos) << missing.err;
}

// Without --max-memory the budget is the machine's memory: a job estimated at hundreds of GiB
// (2^31 domain vertices) is refused before it starts, the message naming the flag; on the base
// (no default budget) it started sampling.
TEST_F(CliMemory, DefaultBudgetIsTheMachinesMemory) {
  const CliRun run = run_cli(
      "sample builtin:sphere -n 10000000 --max-vertices 2147483647 --edges-per-radius 64 -o " +
          quoted("points.ply"),
      dir_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("the job needs about"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("(--max-memory; the default is this machine's memory)"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "points.ply"));
  const CliRun vertices =
      run_cli("sample builtin:cube -n 100 --max-vertices 50 -o " + quoted("cube.ply"), dir_);
  EXPECT_EQ(vertices.exit_code, 2) << vertices.err;
  EXPECT_NE(vertices.err.find("(domain.max_vertices = 50) (--max-vertices)"), std::string::npos)
      << vertices.err;
}

TEST_F(CliMemory, HelpListsTheFlag) {
  const CliRun run = run_cli("sample --help", dir_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE((run.out + run.err).find("--max-memory SIZE"), std::string::npos);
}

}  // namespace
}  // namespace bluedart::cli
