// --max-job-memory and the --max-faces default that follows it (issue 19): the derivation from
// the machine's memory and the worker count, explicit values winning, bad values named, and
// --help showing both with their resolved defaults.

#include <gtest/gtest.h>

#include <map>

#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/sampler.h"
#include "bluedart/server/config.h"
#include "env_of.h"

namespace bluedart::server {
namespace {

using testing::env_of;

constexpr std::size_t kGiB = std::size_t{1} << 30;

TEST(MemoryConfig, JobBudgetIsThreeQuartersOfTheMachineOverTheWorkers) {
  EXPECT_EQ(derive_job_memory(16 * kGiB, 4), 3 * kGiB);
  EXPECT_EQ(derive_job_memory(16 * kGiB, 1), 12 * kGiB);
  EXPECT_EQ(derive_job_memory(16 * kGiB, 0), 12 * kGiB);           // as one worker
  EXPECT_EQ(derive_job_memory(kGiB, 64), std::size_t{256} << 20);  // the floor
  EXPECT_EQ(derive_job_memory(0, 4), 2 * kGiB);                    // memory unknown
  EXPECT_GT(core::machine_memory_bytes(), 0u);
}

TEST(MemoryConfig, MaxFacesIsTheLargestInputFineAsItsSpacingThatFits) {
  for (const std::size_t budget : {kGiB / 2, 2 * kGiB, 9 * kGiB}) {
    const std::size_t faces = derive_max_faces(budget);
    core::SampleOptions typical;
    typical.max_memory_bytes = budget;  // as the job runs: features first where only that fits
    EXPECT_LE(core::estimate_peak_bytes(faces / 2, faces, faces / 2, typical), budget) << budget;
    const std::size_t more = faces + 2000;
    EXPECT_GT(core::estimate_peak_bytes(more / 2, more, more / 2, typical), budget) << budget;
    EXPECT_EQ(faces % 1000, 0u);
  }
  EXPECT_LT(derive_max_faces(kGiB), derive_max_faces(4 * kGiB));
  EXPECT_EQ(derive_max_faces(1), 10'000u);                          // the floor
  EXPECT_EQ(derive_max_faces(std::size_t{1} << 50), 100'000'000u);  // the ceiling
}

TEST(MemoryConfig, DefaultsFollowTheMachineAndTheWorkers) {
  const auto two = parse_command({"--workers", "2"}, env_of({}));
  ASSERT_TRUE(two.has_value()) << two.error();
  EXPECT_EQ(two->config.max_job_memory_bytes, 0u);
  EXPECT_EQ(two->config.max_faces, 0u);
  EXPECT_EQ(two->config.resolved_max_job_memory(),
            derive_job_memory(core::machine_memory_bytes(), 2));
  EXPECT_EQ(two->config.resolved_max_faces(),
            derive_max_faces(two->config.resolved_max_job_memory()));
  const auto eight = parse_command({"--workers", "8"}, env_of({}));
  ASSERT_TRUE(eight.has_value());
  EXPECT_LE(eight->config.resolved_max_job_memory(), two->config.resolved_max_job_memory());
}

TEST(MemoryConfig, ExplicitValuesWinAndFlagsBeatTheEnvironment) {
  const auto env_only =
      parse_command({}, env_of({{"BLUEDART_MAX_JOB_MEMORY", "2G"}, {"BLUEDART_MAX_FACES", "0"}}));
  ASSERT_TRUE(env_only.has_value()) << env_only.error();
  EXPECT_EQ(env_only->config.resolved_max_job_memory(), 2 * kGiB);
  EXPECT_EQ(env_only->config.resolved_max_faces(), derive_max_faces(2 * kGiB));
  const auto flags = parse_command({"--max-job-memory=512M", "--max-faces", "1234"},
                                   env_of({{"BLUEDART_MAX_JOB_MEMORY", "2G"}}));
  ASSERT_TRUE(flags.has_value()) << flags.error();
  EXPECT_EQ(flags->config.resolved_max_job_memory(), std::size_t{512} << 20);
  EXPECT_EQ(flags->config.resolved_max_faces(), 1234u);  // not derived from the budget
}

TEST(MemoryConfig, BadValuesNameTheSetting) {
  const auto flag = parse_command({"--max-job-memory", "lots"}, env_of({}));
  ASSERT_FALSE(flag.has_value());
  EXPECT_EQ(flag.error(),
            "--max-job-memory: expected a byte count (optional k, M or G suffix) in [0, "
            "1125899906842624], got 'lots'");
  const auto variable = parse_command({}, env_of({{"BLUEDART_MAX_JOB_MEMORY", "3X"}}));
  ASSERT_FALSE(variable.has_value());
  EXPECT_NE(variable.error().find("BLUEDART_MAX_JOB_MEMORY: expected a byte count"),
            std::string::npos)
      << variable.error();
}

TEST(MemoryConfig, HelpShowsBothSettingsWithTheirDerivedDefaults) {
  const std::string usage = usage_text();
  EXPECT_NE(usage.find("--max-job-memory BYTES"), std::string::npos) << usage;
  EXPECT_NE(usage.find("BLUEDART_MAX_JOB_MEMORY, default 0: "), std::string::npos) << usage;
  const ServerConfig defaults;
  EXPECT_NE(usage.find("default 0: " + std::to_string(defaults.resolved_max_faces()) + " here"),
            std::string::npos)
      << usage;
  EXPECT_NE(usage.find(core::format_bytes(defaults.resolved_max_job_memory())), std::string::npos)
      << usage;
}

}  // namespace
}  // namespace bluedart::server
