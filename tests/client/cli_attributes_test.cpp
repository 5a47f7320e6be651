// `bluedart sample --attributes` on a textured quad the test builds: the default writes what
// the input has and says so in --json and in the file's metadata, `none` writes exactly the
// properties of before, bad lists and lists the input cannot give exit 1 naming the item, and
// an image that does not decode is a warning on stderr, not a failure.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "textured_quad.h"

namespace bluedart::cli {
namespace {

namespace fs = std::filesystem;

using testing::CliRun;
using testing::run_cli;

// The PLY header's lines up to end_header.
std::vector<std::string> ply_header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line) && line != "end_header";) lines.push_back(line);
  return lines;
}

std::vector<std::string> vertex_properties(const std::vector<std::string>& header) {
  std::vector<std::string> names;
  for (const std::string& line : header) {
    if (line.starts_with("property ")) names.push_back(line.substr(line.rfind(' ') + 1));
  }
  return names;
}

// The value of `comment KEY VALUE`, or "" when absent.
std::string comment(const std::vector<std::string>& header, const std::string& key) {
  const std::string prefix = "comment " + key + " ";
  for (const std::string& line : header) {
    if (line.starts_with(prefix)) return line.substr(prefix.size());
  }
  return "";
}

class CliAttributes : public testing::CliFolderTest {
 protected:
  fs::path write_quad(const std::string& png = testing::texture_png()) {
    const fs::path path = dir_ / "quad.glb";
    std::ofstream(path, std::ios::binary) << testing::textured_quad_glb(png);
    return path;
  }
  CliRun sample(const fs::path& input, const std::string& extra, const fs::path& output) {
    return run_cli("sample '" + input.string() + "' -n 300 --seed 3 -o '" + output.string() +
                       "' --json " + extra,
                   dir_);
  }
};

TEST_F(CliAttributes, DefaultWritesWhatTheInputHasAndNoneWritesTodaysProperties) {
  const fs::path quad = write_quad();
  const CliRun automatic = sample(quad, "", dir_ / "auto.ply");
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  const nlohmann::json report = nlohmann::json::parse(automatic.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << automatic.out;
  const nlohmann::json& attributes = report.at("attributes");
  EXPECT_EQ(attributes.at("written"), nlohmann::json({"face", "uv", "color", "material"}));
  EXPECT_EQ(attributes.at("texture_lookups"), report.at("output_count"));
  EXPECT_TRUE(attributes.at("warnings").empty());
  EXPECT_GE(attributes.at("ms").get<double>(), 0.0);
  EXPECT_TRUE(automatic.err.find("warning") == std::string::npos) << automatic.err;

  const auto header = ply_header(dir_ / "auto.ply");
  EXPECT_EQ(nlohmann::json::parse(comment(header, "attributes"), nullptr, false),
            nlohmann::json({"face", "uv", "color", "material"}));
  // One run of two triangles from node 0, mesh 0, primitive 0.
  EXPECT_EQ(nlohmann::json::parse(comment(header, "source_triangles"), nullptr, false),
            nlohmann::json::parse("[[0, 2, 0, 0, 0]]"));

  const CliRun none = sample(quad, "--attributes none", dir_ / "none.ply");
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_EQ(nlohmann::json::parse(none.out).at("attributes").at("written"),
            nlohmann::json::array());
  const auto plain = ply_header(dir_ / "none.ply");
  EXPECT_EQ(vertex_properties(plain),
            (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "class", "radius"}));
  EXPECT_EQ(comment(plain, "source_triangles"), "");
  EXPECT_GT(vertex_properties(header).size(), vertex_properties(plain).size());

  const CliRun some = sample(quad, "--attributes color,uv", dir_ / "some.glb");
  ASSERT_EQ(some.exit_code, 0) << some.err;
  EXPECT_EQ(nlohmann::json::parse(some.out).at("attributes").at("written"),
            nlohmann::json({"uv", "color"}));
}

TEST_F(CliAttributes, BadListsAndMissingAttributesExitOneNamingTheItem) {
  const fs::path quad = write_quad();
  for (const auto& [list, named] : std::vector<std::pair<std::string, std::string>>{
           {"uv,bogus", "bogus"}, {"uv,uv", "uv"}, {"''", "--attributes"}}) {
    const CliRun run = sample(quad, "--attributes " + list, dir_ / "out.ply");
    EXPECT_EQ(run.exit_code, 1) << list << ": " << run.err;
    EXPECT_NE(run.err.find("--attributes"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(named), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(dir_ / "out.ply"));
  }
  // A built-in shape has faces only: asking for UVs is an error naming them.
  const CliRun cube = run_cli(
      "sample builtin:cube -n 50 -o '" + (dir_ / "cube.ply").string() + "' --attributes face,uv",
      dir_);
  EXPECT_EQ(cube.exit_code, 1) << cube.err;
  EXPECT_NE(cube.err.find("uv"), std::string::npos) << cube.err;
  // The remote path checks the list before it sends anything.
  const CliRun submit = run_cli("submit builtin:cube -n 50 -o '" + (dir_ / "r.glb").string() +
                                    "' --server http://127.0.0.1:9 --attributes colour",
                                dir_);
  EXPECT_EQ(submit.exit_code, 1) << submit.err;
  EXPECT_NE(submit.err.find("'colour'"), std::string::npos) << submit.err;
}

TEST_F(CliAttributes, AnImageThatDoesNotDecodeIsAWarningNamingIt) {
  std::string broken = testing::texture_png();
  broken.resize(broken.size() / 2);  // truncated
  const fs::path quad = write_quad(broken);
  const CliRun run = sample(quad, "", dir_ / "out.ply");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("bluedart: warning: "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("image 0"), std::string::npos) << run.err;
  const nlohmann::json report = nlohmann::json::parse(run.out);
  EXPECT_FALSE(report.at("attributes").at("warnings").empty());
  EXPECT_EQ(report.at("attributes").at("texture_lookups"), 0);
}

}  // namespace
}  // namespace bluedart::cli
