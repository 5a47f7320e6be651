// `bluedart remesh` as a user runs it: the built binary on builtin:sphere and on shared meshes,
// every output format read back here (glb JSON chunk, PLY header, OBJ/OFF counts) against
// the asked vertex count and the --report JSON; the glb through the Khronos validator; a
// textured glTF keeps its colours and UVs on the vertices; bad flags exit 1 naming them.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "gltf_validator.h"
#include "test_data.h"

namespace bluedart::cli {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::run_cli;
using testing::slurp;

// The JSON chunk of a .glb (empty object when the container is malformed).
nlohmann::json glb_json(const fs::path& path) {
  const std::string bytes = slurp(path);
  if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) return nlohmann::json::object();
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  if (20 + std::size_t{length} > bytes.size()) return nlohmann::json::object();
  return nlohmann::json::parse(bytes.substr(20, length), nullptr, false);
}

// `element NAME N` of a PLY header, or -1.
long long ply_count(const fs::path& path, const std::string& element) {
  std::ifstream in(path, std::ios::binary);
  const std::string prefix = "element " + element + " ";
  for (std::string line; std::getline(in, line) && line != "end_header";) {
    if (line.starts_with(prefix)) return std::stoll(line.substr(prefix.size()));
  }
  return -1;
}

// Lines of a text file starting with `prefix`.
long long count_lines(const fs::path& path, const std::string& prefix) {
  std::ifstream in(path);
  long long count = 0;
  for (std::string line; std::getline(in, line);) count += line.starts_with(prefix) ? 1 : 0;
  return count;
}

class CliRemesh : public testing::CliFolderTest {
 protected:
  // The --report JSON of a run that wrote it.
  nlohmann::json report(const std::string& name) const {
    return nlohmann::json::parse(slurp(dir_ / name), nullptr, false);
  }
};

// The asked count within the sampler's 1% plus the vertices the repairs added.
void expect_vertex_count(long long vertices, long long asked, const nlohmann::json& report) {
  const long long added = report["repairs"]["added_vertices"].get<long long>();
  EXPECT_GE(vertices, asked - asked / 100) << report.dump();
  EXPECT_LE(vertices, asked + asked / 100 + added) << report.dump();
  EXPECT_EQ(vertices, report["vertex_count"].get<long long>());
}

TEST_F(CliRemesh, SphereToEveryFormatReadsBackWithTheAskedVertexCount) {
  constexpr long long kAsked = 600;
  for (const std::string extension : {"glb", "ply", "obj", "off"}) {
    SCOPED_TRACE(extension);
    const std::string out = "sphere." + extension;
    const CliRun run = run_cli("remesh builtin:sphere -n 600 --seed 4 --threads 1 -o " +
                                   quoted(out) + " --report " + quoted(extension + ".json"),
                               dir_);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    // The one-line summary on stderr.
    EXPECT_NE(run.err.find(" vertices (600 asked)"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("min angle"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("< 30 deg"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("Hausdorff"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("repairs"), std::string::npos) << run.err;
    const nlohmann::json json = report(extension + ".json");
    ASSERT_TRUE(json.is_object()) << slurp(dir_ / (extension + ".json"));
    const long long faces = json["face_count"].get<long long>();
    // A closed sphere: V - E + F = 2 with E = 3F/2, so F = 2V - 4.
    EXPECT_EQ(faces, 2 * json["vertex_count"].get<long long>() - 4);
    long long vertices = -1;
    long long written_faces = -1;
    const fs::path file = dir_ / out;
    if (extension == "glb") {
      const nlohmann::json gltf = glb_json(file);
      const auto& primitive = gltf["meshes"][0]["primitives"][0];
      EXPECT_EQ(primitive["mode"], 4);
      vertices = gltf["accessors"][primitive["attributes"]["POSITION"].get<int>()]["count"];
      written_faces =
          gltf["accessors"][primitive["indices"].get<int>()]["count"].get<long long>() / 3;
      EXPECT_TRUE(primitive["attributes"].contains("NORMAL"));
      EXPECT_TRUE(primitive["attributes"].contains("_CLASS"));
      EXPECT_EQ(gltf["extras"]["requested_count"], 600);
    } else if (extension == "ply") {
      vertices = ply_count(file, "vertex");
      written_faces = ply_count(file, "face");
    } else if (extension == "obj") {
      vertices = count_lines(file, "v ");
      written_faces = count_lines(file, "f ");
      EXPECT_EQ(count_lines(file, "vn "), vertices);
    } else {
      std::ifstream in(file);
      std::string header;
      long long edges = 0;
      in >> header;
      while (in.peek() == '\n' || in.peek() == '#') {  // the metadata comments
        std::string comment;
        std::getline(in, comment);
      }
      in >> vertices >> written_faces >> edges;
      EXPECT_EQ(header, "OFF");
    }
    expect_vertex_count(vertices, kAsked, json);
    EXPECT_EQ(written_faces, faces);
  }
}

TEST_F(CliRemesh, SameSeedSameBytes) {
  for (const char* name : {"a.ply", "b.ply"}) {
    const CliRun run =
        run_cli("remesh builtin:cube -n 300 --seed 9 --no-hausdorff -o " + quoted(name), dir_);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.err.find("Hausdorff not measured"), std::string::npos) << run.err;
  }
  EXPECT_EQ(slurp(dir_ / "a.ply"), slurp(dir_ / "b.ply"));
}

TEST_F(CliRemesh, GlbPassesTheKhronosValidator) {
  BLUEDART_REQUIRE_GLTF_VALIDATOR();
  const CliRun run = run_cli("remesh builtin:torus -n 800 -o " + quoted("torus.glb"), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = (dir_ / "torus.glb").string();
  const testing::ValidatorRun validated = testing::run_gltf_validator({file});
  EXPECT_EQ(validated.status, 0) << validated.output;
  EXPECT_NE(validated.output.find(testing::validator_clean_line(file)), std::string::npos)
      << validated.output;
}

TEST_F(CliRemesh, SharedMeshWithJsonReport) {
  BLUEDART_REQUIRE_SHARED(fandisk, "meshes/fandisk.off");
  const CliRun run =
      run_cli("remesh '" + fandisk + "' -n 2000 --json -o " + quoted("fandisk.ply"), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json json = nlohmann::json::parse(run.out, nullptr, false);
  ASSERT_TRUE(json.is_object()) << run.out;
  expect_vertex_count(ply_count(dir_ / "fandisk.ply", "vertex"), 2000, json);
  EXPECT_EQ(ply_count(dir_ / "fandisk.ply", "face"), json["face_count"].get<long long>());
  EXPECT_GT(json["feature_edges"].get<long long>(), 0);  // fandisk's creases
  EXPECT_EQ(json["angles"]["histogram_10_degrees"].size(), 18u);
  EXPECT_EQ(json["sampling"]["requested_count"], 2000);
  EXPECT_GT(json["hausdorff"].get<double>(), 0.0);
}

// The vertices go through the attribute stage as samples do: a textured glTF's remesh carries
// its base colour and its UVs.
TEST_F(CliRemesh, TexturedGltfKeepsColoursAndUvs) {
  BLUEDART_REQUIRE_SHARED(box, "gltf/BoxTextured/glTF-Binary/BoxTextured.glb");
  const CliRun run = run_cli("remesh '" + box + "' -n 400 -o " + quoted("box.glb"), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json gltf = glb_json(dir_ / "box.glb");
  const auto& attributes = gltf["meshes"][0]["primitives"][0]["attributes"];
  EXPECT_TRUE(attributes.contains("COLOR_0")) << attributes.dump();
  EXPECT_TRUE(attributes.contains("TEXCOORD_0")) << attributes.dump();
  EXPECT_TRUE(attributes.contains("_FACE")) << attributes.dump();
  EXPECT_TRUE(attributes.contains("_MATERIAL")) << attributes.dump();
  if (testing::has_gltf_validator()) {  // every attribute, 0 errors and 0 warnings
    const std::string file = (dir_ / "box.glb").string();
    const testing::ValidatorRun validated = testing::run_gltf_validator({file});
    EXPECT_NE(validated.output.find(testing::validator_clean_line(file)), std::string::npos)
        << validated.output;
  }
  // --attributes none: the geometry and the sampler's fields only.
  const CliRun plain =
      run_cli("remesh '" + box + "' -n 400 --attributes none -o " + quoted("plain.glb"), dir_);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const nlohmann::json plain_gltf = glb_json(dir_ / "plain.glb");
  EXPECT_FALSE(plain_gltf["meshes"][0]["primitives"][0]["attributes"].contains("COLOR_0"));
}

TEST_F(CliRemesh, BadFlagsExitOneNamingTheFlag) {
  struct Case {
    std::string args;
    std::string named;
  };
  const Case cases[] = {
      {"builtin:sphere -n 100 -o " + quoted("out.stl"), "'.stl'"},
      {"builtin:sphere -n 100 -o " + quoted("out.stl"), ".glb, .ply, .obj or .off"},
      {"builtin:sphere -n 100 -o " + quoted("noextension"), "(no extension)"},
      {"builtin:sphere -n 0 -o " + quoted("out.glb"), "-n"},
      {"builtin:sphere -n many -o " + quoted("out.glb"), "-n expects a non-negative integer"},
      {"builtin:sphere -o " + quoted("out.glb"), "missing -n"},
      {"builtin:sphere -n 100", "missing -o"},
      {"builtin:sphere -n 100 --flips 101 -o " + quoted("out.glb"), "--flips"},
      {"builtin:sphere -n 100 --smooth 51 -o " + quoted("out.glb"), "--smooth"},
      {"builtin:sphere -n 100 --threads 2000 -o " + quoted("out.glb"), "--threads"},
      {"builtin:sphere -n 100 --attributes glitter -o " + quoted("out.glb"), "glitter"},
      {"builtin:sphere -n 100 --frobnicate -o " + quoted("out.glb"), "'--frobnicate'"},
  };
  for (const Case& c : cases) {
    const CliRun run = run_cli("remesh " + c.args, dir_);
    EXPECT_EQ(run.exit_code, 1) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.named), std::string::npos) << c.args << "\n" << run.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out.glb"));
  // A missing input is bad input (2), named.
  const CliRun missing =
      run_cli("remesh " + quoted("nope.obj") + " -n 100 -o " + quoted("o.glb"), dir_);
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("nope.obj"), std::string::npos) << missing.err;
  // An output folder that does not exist: cannot write (4).
  const CliRun unwritable =
      run_cli("remesh builtin:cube -n 100 -o " + quoted("no/such/dir/out.glb"), dir_);
  EXPECT_EQ(unwritable.exit_code, 4) << unwritable.err;
}

TEST_F(CliRemesh, HelpListsTheRemeshFlags) {
  const CliRun help = run_cli("remesh --help", dir_);
  EXPECT_EQ(help.exit_code, 0);
  for (const char* flag : {"--flips", "--smooth", "--no-hausdorff", "--report", "--attributes",
                           "--exact", "--uniform", "--no-features", "--max-image-pixels"}) {
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
  }
  const CliRun usage = run_cli("--help", dir_);
  EXPECT_NE(usage.out.find("remesh"), std::string::npos) << usage.out;
}

}  // namespace
}  // namespace bluedart::cli
