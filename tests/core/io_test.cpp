#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "test_data.h"

namespace bluedart::core::io {
namespace {

using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------------
// Helpers

// A binary PLY mesh with chosen types, written here independently of the library's writer.
struct BinaryPlySpec {
  bool is_big_endian = false;
  std::string position_type = "float";    // float or double
  std::string count_type = "uchar";       // list count type
  std::string index_type = "int";         // list index type
  bool add_extra_vertex_property = true;  // a "confidence" float before x
  bool add_extra_element = true;          // an "edge" element after the faces
};

template <class T>
void append_value(std::string& out, T value, bool is_big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (is_big_endian != (std::endian::native == std::endian::big)) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  }
  out.append(raw, sizeof(T));
}

void append_typed(std::string& out, const std::string& type, double value, bool big) {
  if (type == "float")
    append_value<float>(out, static_cast<float>(value), big);
  else if (type == "double")
    append_value<double>(out, value, big);
  else if (type == "uchar")
    append_value<std::uint8_t>(out, static_cast<std::uint8_t>(value), big);
  else if (type == "char")
    append_value<std::int8_t>(out, static_cast<std::int8_t>(value), big);
  else if (type == "ushort")
    append_value<std::uint16_t>(out, static_cast<std::uint16_t>(value), big);
  else if (type == "short")
    append_value<std::int16_t>(out, static_cast<std::int16_t>(value), big);
  else if (type == "uint")
    append_value<std::uint32_t>(out, static_cast<std::uint32_t>(value), big);
  else if (type == "int")
    append_value<std::int32_t>(out, static_cast<std::int32_t>(value), big);
  else
    ADD_FAILURE() << "unknown type " << type;
}

// `polygons` lets a test write quads; by default the mesh's triangles.
std::string binary_ply(const TriangleMesh& mesh, const BinaryPlySpec& spec,
                       std::vector<std::vector<VertexIndex>> polygons = {}) {
  if (polygons.empty()) {
    for (const auto& f : mesh.faces) polygons.push_back({f[0], f[1], f[2]});
  }
  std::string out = "ply\nformat ";
  out += spec.is_big_endian ? "binary_big_endian" : "binary_little_endian";
  out += " 1.0\ncomment made by io_test\n";
  out += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  if (spec.add_extra_vertex_property) out += "property float confidence\n";
  for (const char* axis : {"x", "y", "z"}) {
    out += "property " + spec.position_type + " " + axis + "\n";
  }
  out += "element face " + std::to_string(polygons.size()) + "\n";
  out += "property list " + spec.count_type + " " + spec.index_type + " vertex_indices\n";
  if (spec.add_extra_element) out += "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
  out += "end_header\n";
  for (const auto& p : mesh.positions) {
    if (spec.add_extra_vertex_property) append_typed(out, "float", 0.5, spec.is_big_endian);
    for (int axis = 0; axis < 3; ++axis)
      append_typed(out, spec.position_type, p[axis], spec.is_big_endian);
  }
  for (const auto& polygon : polygons) {
    append_typed(out, spec.count_type, static_cast<double>(polygon.size()), spec.is_big_endian);
    for (VertexIndex v : polygon) append_typed(out, spec.index_type, v, spec.is_big_endian);
  }
  if (spec.add_extra_element) {
    append_typed(out, "int", 0, spec.is_big_endian);
    append_typed(out, "int", 1, spec.is_big_endian);
  }
  return out;
}

// A grid of n x n squares, two triangles each, at coordinates floats hold exactly.
TriangleMesh grid_mesh(int n) {
  TriangleMesh mesh;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) mesh.positions.emplace_back(x / 256.0, y / 256.0, (x % 7) / 8.0);
  }
  const auto at = [n](int x, int y) { return static_cast<VertexIndex>(y * (n + 1) + x); };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      mesh.faces.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
      mesh.faces.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
    }
  }
  return mesh;
}

std::string obj_text(const TriangleMesh& mesh) {
  std::string out = "# test mesh\n";
  char line[128];
  for (const auto& p : mesh.positions) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out += line;
  }
  for (const auto& f : mesh.faces) {
    out += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " +
           std::to_string(f[2] + 1) + "\n";
  }
  return out;
}

std::string off_text(const TriangleMesh& mesh) {
  std::string out = "OFF\n" + std::to_string(mesh.positions.size()) + " " +
                    std::to_string(mesh.faces.size()) + " 0\n";
  char line[128];
  for (const auto& p : mesh.positions) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out += line;
  }
  for (const auto& f : mesh.faces) {
    out += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
           "\n";
  }
  return out;
}

TriangleMesh small_cube() { return *make_shape("cube", 1); }

void expect_same_mesh(const TriangleMesh& expected, const TriangleMesh& actual, double tolerance) {
  ASSERT_EQ(actual.positions.size(), expected.positions.size());
  ASSERT_EQ(actual.faces.size(), expected.faces.size());
  for (std::size_t v = 0; v < expected.positions.size(); ++v) {
    EXPECT_LE((actual.positions[v] - expected.positions[v]).norm(), tolerance) << "vertex " << v;
  }
  for (std::size_t f = 0; f < expected.faces.size(); ++f) {
    EXPECT_EQ(actual.faces[f], expected.faces[f]) << "face " << f;
  }
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / ("bluedart_io_test_" + name)).string();
}

// Topology the test computes on its own: components of the raw index graph (no welding) and
// boundary loops (components of the boundary-edge graph) of a checked mesh.
std::size_t raw_components(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<bool> used(mesh.positions.size(), false);
  for (const auto& f : mesh.faces) {
    for (VertexIndex v : f) used[v] = true;
    parent[find(f[1])] = find(f[0]);
    parent[find(f[2])] = find(f[0]);
  }
  std::size_t count = 0;
  for (std::uint32_t v = 0; v < parent.size(); ++v) count += used[v] && find(v) == v;
  return count;
}

std::size_t boundary_loops(const TriangleMesh& mesh) {
  std::map<std::pair<VertexIndex, VertexIndex>, int> edge_faces;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = std::min(f[k], f[(k + 1) % 3]);
      const VertexIndex b = std::max(f[k], f[(k + 1) % 3]);
      ++edge_faces[{a, b}];
    }
  }
  std::vector<std::uint32_t> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<bool> on_boundary(mesh.positions.size(), false);
  for (const auto& [edge, count] : edge_faces) {
    if (count != 1) continue;
    on_boundary[edge.first] = on_boundary[edge.second] = true;
    parent[find(edge.second)] = find(edge.first);
  }
  std::size_t loops = 0;
  for (std::uint32_t v = 0; v < parent.size(); ++v) loops += on_boundary[v] && find(v) == v;
  return loops;
}

// ---------------------------------------------------------------------------------------------
// Format names and sniffing

TEST(FormatNames, ExtensionsAndNames) {
  EXPECT_EQ(format_from_extension("ply"), Format::kPly);
  EXPECT_EQ(format_from_extension(".PLY"), Format::kPly);
  EXPECT_EQ(format_from_extension(".obj"), Format::kObj);
  EXPECT_EQ(format_from_extension("off"), Format::kOff);
  EXPECT_EQ(format_from_extension(".glb"), Format::kGlb);
  EXPECT_EQ(format_from_extension("gltf"), Format::kGltf);
  EXPECT_EQ(format_from_extension(".drc"), Format::kDraco);
  EXPECT_EQ(format_from_extension("xyz"), Format::kXyz);
  EXPECT_EQ(format_from_extension(".stl"), Format::kUnknown);
  EXPECT_EQ(format_from_extension(""), Format::kUnknown);
  for (Format format :
       {Format::kObj, Format::kPly, Format::kOff, Format::kGlb, Format::kGltf, Format::kXyz}) {
    EXPECT_EQ(format_from_extension(to_string(format)), format) << to_string(format);
  }
  EXPECT_EQ(to_string(Format::kUnknown), "unknown");
}

TEST(SniffFormat, RecognisesEachFormat) {
  EXPECT_EQ(sniff_format(std::string("glTF\x02\0\0\0", 8)), Format::kGlb);
  EXPECT_EQ(sniff_format("DRACO\x02\x02"), Format::kDraco);
  EXPECT_EQ(sniff_format("ply\nformat ascii 1.0\n"), Format::kPly);
  EXPECT_EQ(sniff_format("ply\r\nformat ascii 1.0\r\n"), Format::kPly);
  EXPECT_EQ(sniff_format("OFF\n3 1 0\n"), Format::kOff);
  EXPECT_EQ(sniff_format("# made by hand\nCOFF\n3 1 0\n"), Format::kOff);
  EXPECT_EQ(sniff_format("NOFF 3 1 0\n"), Format::kOff);
  EXPECT_EQ(sniff_format("  {\"asset\": {\"version\": \"2.0\"}}"), Format::kGltf);
  EXPECT_EQ(sniff_format("{\"name\": 1}"), Format::kUnknown);
  EXPECT_EQ(sniff_format("# comment\nv 0 0 0\nf 1 2 3\n"), Format::kObj);
  EXPECT_EQ(sniff_format("o thing\nv 0 0 0\n"), Format::kObj);
  EXPECT_EQ(sniff_format("0.5 1 2\n3 4 5\n"), Format::kXyz);
  EXPECT_EQ(sniff_format(std::string("\x01\x02\0\xff\xfe junk", 10)), Format::kUnknown);
  EXPECT_EQ(sniff_format(""), Format::kUnknown);
}

TEST(ReadMesh, EmptyTooLargeAndUnknownInputsAreErrors) {
  auto empty = read_mesh("");
  ASSERT_FALSE(empty.has_value());
  EXPECT_EQ(empty.error().code, ErrorCode::kBadInput);

  ReadOptions options;
  options.max_input_bytes = 10;
  auto large = read_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", options);
  ASSERT_FALSE(large.has_value());
  EXPECT_EQ(large.error().code, ErrorCode::kLimitExceeded);
  EXPECT_THAT(large.error().message, HasSubstr("max_input_bytes"));
  EXPECT_THAT(large.error().message, HasSubstr("10"));

  auto junk = read_mesh(std::string("\x01\x02\0\xff\xfe junk", 10));
  ASSERT_FALSE(junk.has_value());
  EXPECT_EQ(junk.error().code, ErrorCode::kUnsupported);

  auto points_only = read_mesh("0 0 0\n1 0 0\n");
  ASSERT_FALSE(points_only.has_value());
  EXPECT_EQ(points_only.error().code, ErrorCode::kBadInput);

  // glTF and Draco go to their readers (another branch); whatever those say, junk after the
  // magic must not read as a mesh.
  EXPECT_FALSE(read_mesh(std::string("glTF\x02\0\0\0junk", 12)).has_value());
  EXPECT_FALSE(read_mesh("DRACO junk").has_value());
}

TEST(ReadMesh, FormatHintAppliesOnlyWithoutMagic) {
  ReadOptions options;
  options.format_hint = Format::kOff;
  // Text without an OFF header but hinted as OFF: the OFF reader explains what is wrong.
  auto hinted = read_mesh("v 0 0 0\n", options);
  ASSERT_FALSE(hinted.has_value());
  EXPECT_THAT(hinted.error().message, HasSubstr("OFF"));
  // A real PLY stays PLY whatever the hint says.
  auto ply = read_mesh(binary_ply(small_cube(), {}), options);
  ASSERT_TRUE(ply.has_value()) << ply.error().message;
  EXPECT_EQ(ply->report.format, Format::kPly);
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST(ObjWriter, MeshRoundTripsBitIdentical) {
  auto mesh = make_shape("torus", 6);
  ASSERT_TRUE(mesh.has_value());
  auto loaded = read_mesh(write_mesh_obj(*mesh));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->report.format, Format::kObj);
  EXPECT_EQ(loaded->mesh.positions, mesh->positions);
  EXPECT_EQ(loaded->mesh.faces, mesh->faces);
}

TEST(ObjReader, ReadsCornerFormsNegativeIndicesAndPolygons) {
  const std::string text =
      "# square and a triangle\n"
      "mtllib x.mtl\n"
      "o square\n"
      "v 0 0 0\n"
      "v 1 0 0 1.0\n"          // w is ignored
      "v 1 1 0 0.1 0.2 0.3\n"  // a vertex colour (attribute_readers_test checks those)
      "v 0 1 0\n"
      "vn 0 0 1\n"
      "vt 0 0\n"
      "usemtl m\n"
      "s off\n"
      "f 1/1/1 2/2/1 3//1 4/1\n"
      "v 2 0 0\r\n"
      "f -4 -1 -3\r\n"
      "l 1 2\n";
  auto loaded = read_mesh(text);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->report.format, Format::kObj);
  EXPECT_EQ(loaded->report.polygons_triangulated, 1u);
  ASSERT_EQ(loaded->mesh.positions.size(), 5u);
  ASSERT_EQ(loaded->mesh.faces.size(), 3u);
  EXPECT_EQ(loaded->mesh.faces[0], (std::array<VertexIndex, 3>{0, 1, 2}));
  EXPECT_EQ(loaded->mesh.faces[1], (std::array<VertexIndex, 3>{0, 2, 3}));
  EXPECT_EQ(loaded->mesh.faces[2], (std::array<VertexIndex, 3>{1, 4, 2}));
  EXPECT_EQ(loaded->mesh.positions[4], Eigen::Vector3d(2, 0, 0));
  EXPECT_NEAR(surface_area(loaded->mesh), 1.0 + 0.5, 1e-12);
}

TEST(ObjReader, ErrorsNameTheLineAndToken) {
  struct Case {
    std::string text;
    std::string line;
    std::string token;
  };
  const Case cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x7\n", "line 4", "x7"},
      {"v 0 0 0\nv 1 oops 0\n", "line 2", "oops"},
      {"v 0 0\n", "line 1", "v 0 0"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "line 4", "0"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "line 4", "f 1 2"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 9\n", "line 5", "9"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "line 4", "-4"},
  };
  for (const Case& c : cases) {
    auto loaded = read_mesh(c.text);
    ASSERT_FALSE(loaded.has_value()) << c.text;
    EXPECT_EQ(loaded.error().code, ErrorCode::kBadInput) << c.text;
    EXPECT_THAT(loaded.error().message, HasSubstr(c.line)) << c.text;
    EXPECT_THAT(loaded.error().message, HasSubstr(c.token)) << c.text;
  }
  auto no_faces = read_mesh("v 0 0 0\nv 1 0 0\n");
  ASSERT_FALSE(no_faces.has_value());
  EXPECT_THAT(no_faces.error().message, HasSubstr("no faces"));
}

// OBJ text of `grid` as scans exported by other tools carry it: CRLF lines, vertex colours,
// one vt per vertex, `f v/t` corners, every third face by relative indices (reaching back
// across the whole file), every fifth square as one quad.
std::string rich_obj(const TriangleMesh& grid) {
  std::string out = "# rich\r\n";
  char line[160];
  for (std::size_t v = 0; v < grid.positions.size(); ++v) {
    const Eigen::Vector3d& p = grid.positions[v];
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g %.2f 0.5 0.25\r\n", p.x(), p.y(), p.z(),
                  (v % 5) / 4.0);
    out += line;
  }
  for (const Eigen::Vector3d& p : grid.positions) {
    std::snprintf(line, sizeof line, "vt %.17g %.17g\r\n", p.x(), p.y());
    out += line;
  }
  const auto total = static_cast<long long>(grid.positions.size());
  for (std::size_t f = 0; f < grid.faces.size(); ++f) {
    const auto& face = grid.faces[f];
    std::vector<long long> corners = {face[0], face[1], face[2]};
    if (f % 10 == 0) {  // the square's two triangles as one quad
      corners.push_back(grid.faces[f + 1][2]);
    } else if (f % 10 == 1) {
      continue;
    }
    out += "f";
    for (const long long v : corners) {
      const long long index = f % 3 == 0 ? v - total : v + 1;
      out += " " + std::to_string(index) + "/" + std::to_string(index);
    }
    out += "\r\n";
  }
  return out;
}

// What read_mesh gives on one thread, it gives on 2 and 3: the mesh, its attributes and
// report, or the same error.
void expect_same_on_any_thread_count(const std::string& text, ReadOptions options = {}) {
  options.threads = 1;
  const auto one = read_mesh(text, options);
  for (unsigned threads : {2u, 3u}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    options.threads = threads;
    const auto many = read_mesh(text, options);
    ASSERT_EQ(many.has_value(), one.has_value());
    if (!one) {
      EXPECT_EQ(many.error().code, one.error().code);
      EXPECT_EQ(many.error().message, one.error().message);
      continue;
    }
    EXPECT_EQ(many->mesh.positions, one->mesh.positions);
    EXPECT_EQ(many->mesh.faces, one->mesh.faces);
    EXPECT_EQ(many->report.polygons_triangulated, one->report.polygons_triangulated);
    ASSERT_EQ(many->attributes.texcoords.size(), one->attributes.texcoords.size());
    for (std::size_t k = 0; k < one->attributes.texcoords.size(); ++k) {
      const auto& a = one->attributes.texcoords[k];
      const auto& b = many->attributes.texcoords[k];
      EXPECT_EQ(b.corners, a.corners);
      ASSERT_EQ(b.values.size(), a.values.size());
      for (std::size_t i = 0; i < a.values.size(); ++i) {
        EXPECT_TRUE(a.values[i] == b.values[i] || (a.values[i].hasNaN() && b.values[i].hasNaN()));
      }
    }
    EXPECT_EQ(many->attributes.colors.values, one->attributes.colors.values);
    EXPECT_EQ(many->attributes.warnings, one->attributes.warnings);
  }
}

// OBJ text is parsed in chunks of lines on ReadOptions::threads threads, merged with their
// indices made absolute; anything a chunk cannot judge alone goes to the whole-file parse, so
// meshes, warnings and errors are the same for any count (files of several 1 MiB chunks).
TEST(ObjReader, ReadsTheSameMeshAndErrorsOnAnyThreadCount) {
  const TriangleMesh grid = grid_mesh(210);  // 44,521 vertices, 88,200 triangles
  const std::string plain = obj_text(grid);
  // Three chunks; the threaded parse takes files of 2 MiB and more.
  ASSERT_GT(plain.size(), std::size_t{5} << 19);
  ReadOptions three;
  three.threads = 3;
  auto loaded = read_mesh(plain, three);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  expect_same_mesh(grid, loaded->mesh, 0.0);
  expect_same_on_any_thread_count(plain);

  const std::string rich = rich_obj(grid);
  auto rich_loaded = read_mesh(rich, three);
  ASSERT_TRUE(rich_loaded.has_value()) << rich_loaded.error().message;
  EXPECT_EQ(rich_loaded->mesh.positions, grid.positions);
  EXPECT_EQ(rich_loaded->report.polygons_triangulated, grid.faces.size() / 10);
  ASSERT_EQ(rich_loaded->attributes.texcoords.size(), 1u);
  const auto& uv = rich_loaded->attributes.texcoords[0];
  ASSERT_EQ(uv.corners.size(), rich_loaded->mesh.faces.size());
  for (std::size_t f = 0; f < uv.corners.size(); ++f) {
    for (int c = 0; c < 3; ++c) {  // each corner's vt is its vertex's
      ASSERT_EQ(uv.corners[f][c], rich_loaded->mesh.faces[f][c]) << "face " << f;
    }
  }
  EXPECT_EQ(rich_loaded->attributes.colors.values.size(), grid.positions.size());
  expect_same_on_any_thread_count(rich);

  // Errors and warnings in a late chunk, and those only the whole file can judge.
  const std::size_t late = plain.rfind("\nv ") + 1;  // the last vertex line
  std::string bad_coordinate = plain;
  bad_coordinate.replace(late, 2, "v x");
  const std::string cases[] = {
      bad_coordinate,
      plain + "f 1 2 " + std::to_string(grid.positions.size() + 1) + "\n",
      plain + "f -1 -2 -" + std::to_string(grid.positions.size() + 1) + "\n",
      plain + "f 1 2\n",
      rich + "f 1/1 2/" + std::to_string(grid.positions.size() + 5) + " 3/1\r\n",
      rich + "f 1/1 2/-" + std::to_string(grid.positions.size() + 5) + " 3/1\r\n",
      rich + "f 1/1 2/0 3/1\r\n",
  };
  for (const std::string& text : cases) expect_same_on_any_thread_count(text);
  auto bad = read_mesh(bad_coordinate, three);
  ASSERT_FALSE(bad.has_value());
  const auto line = std::count(plain.begin(), plain.begin() + late, '\n') + 1;
  EXPECT_THAT(bad.error().message, HasSubstr("line " + std::to_string(line) + ":"));
  auto warned = read_mesh(cases[4], three);
  ASSERT_TRUE(warned.has_value()) << warned.error().message;
  ASSERT_EQ(warned->attributes.warnings.size(), 1u);
  EXPECT_THAT(warned->attributes.warnings[0], HasSubstr("out of range"));

  ReadOptions limited;
  limited.max_faces = grid.faces.size() - 1;
  expect_same_on_any_thread_count(plain, limited);
  limited = {};
  limited.max_vertices = grid.positions.size() - 1;
  expect_same_on_any_thread_count(rich, limited);
  limited.threads = 3;
  auto refused = read_mesh(rich, limited);
  ASSERT_FALSE(refused.has_value());
  EXPECT_THAT(refused.error().message, HasSubstr("max_vertices"));
}

TEST(ObjReader, ByteOrderMarkIsSkipped) {
  auto loaded = read_mesh("\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->mesh.positions.size(), 3u);
}

TEST(ObjReader, RoundTripsAShape) {
  const TriangleMesh sphere = *make_shape("sphere", 4);
  auto loaded = read_mesh(obj_text(sphere));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  expect_same_mesh(sphere, loaded->mesh, 0.0);
}

// ---------------------------------------------------------------------------------------------
// OFF

TEST(OffReader, ReadsHeaderVariantsCommentsAndPolygons) {
  const std::string coff =
      "COFF # coloured\n"
      "# a comment line\n"
      "\n"
      "5 2 0\n"
      "0 0 0 255 0 0 255\n"
      "1 0 0 0 255 0 255\n"
      "1 1 0 0 0 255 255   # trailing comment\n"
      "0 1 0 1 1 1 1\n"
      "2 0 0 0 0 0 0\n"
      "4 0 1 2 3 0.5 0.5 0.5\n"
      "3 1 4 2\n";
  auto loaded = read_mesh(coff);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->report.format, Format::kOff);
  EXPECT_EQ(loaded->report.polygons_triangulated, 1u);
  EXPECT_EQ(loaded->mesh.positions.size(), 5u);
  ASSERT_EQ(loaded->mesh.faces.size(), 3u);
  EXPECT_NEAR(surface_area(loaded->mesh), 1.5, 1e-12);

  auto counts_on_header = read_mesh("NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
  ASSERT_TRUE(counts_on_header.has_value()) << counts_on_header.error().message;
  EXPECT_EQ(counts_on_header->mesh.faces.size(), 1u);
}

TEST(OffReader, ErrorsNameTheLineAndToken) {
  struct Case {
    std::string text;
    std::string expected[2];
  };
  const Case cases[] = {
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", {"line 6", "5"}},
      {"OFF\n3 1 0\n0 0 0\n1 zz 0\n0 1 0\n3 0 1 2\n", {"line 4", "zz"}},
      {"OFF\nthree 1 0\n", {"line 2", "three"}},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", {"line 6", "2 corners"}},
      {"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"ends after 1 of 2 faces", ""}},
      {"OFF\n4 1 0\n0 0 0\n1 0 0\n", {"does not fit", "4"}},
      {"OFF\n1000000000000 1 0\n0 0 0\n", {"max_vertices", ""}},
  };
  for (const Case& c : cases) {
    auto loaded = read_mesh(c.text);
    ASSERT_FALSE(loaded.has_value()) << c.text;
    for (const std::string& part : c.expected) {
      EXPECT_THAT(loaded.error().message, HasSubstr(part)) << c.text;
    }
  }
  auto binary = read_mesh("OFF BINARY\n");
  ASSERT_FALSE(binary.has_value());
  EXPECT_EQ(binary.error().code, ErrorCode::kUnsupported);
  auto four_d = read_mesh("4OFF\n1 0 0\n0 0 0 0\n");
  ASSERT_FALSE(four_d.has_value());
  EXPECT_EQ(four_d.error().code, ErrorCode::kUnsupported);
}

TEST(OffReader, RoundTripsAShape) {
  const TriangleMesh torus = *make_shape("torus", 3);
  auto loaded = read_mesh(off_text(torus));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  expect_same_mesh(torus, loaded->mesh, 0.0);
}

// ---------------------------------------------------------------------------------------------
// PLY

TEST(PlyReader, AsciiWithExtraPropertiesAndElements) {
  const std::string text =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "comment hello\r\n"
      "obj_info test\r\n"
      "element vertex 4\r\n"
      "property float confidence\r\n"
      "property double z\r\n"
      "property float y\r\n"
      "property float x\r\n"
      "property list uchar float texcoord\r\n"
      "element face 1\r\n"
      "property uchar flags\r\n"
      "property list uchar uint vertex_index\r\n"
      "element material 1\r\n"
      "property list int int junk\r\n"
      "end_header\r\n"
      "0.9 0 0 0 2 0.1 0.2\r\n"
      "0.9 0 0 1 0\r\n"
      "0.9 0 1 1 1 5\r\n"
      "0.9 0 1 0 0\r\n"
      "7 4 0 1 2 3\r\n"
      "3 1 2 3\r\n";
  auto loaded = read_mesh(text);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->report.format, Format::kPly);
  EXPECT_EQ(loaded->report.polygons_triangulated, 1u);
  ASSERT_EQ(loaded->mesh.positions.size(), 4u);
  EXPECT_EQ(loaded->mesh.positions[1], Eigen::Vector3d(1, 0, 0));  // x is the 4th value
  EXPECT_EQ(loaded->mesh.positions[2], Eigen::Vector3d(1, 1, 0));
  ASSERT_EQ(loaded->mesh.faces.size(), 2u);
  EXPECT_NEAR(surface_area(loaded->mesh), 1.0, 1e-12);
}

TEST(PlyReader, BinaryEveryEndiannessAndTypeLayout) {
  const TriangleMesh cube = *make_shape("cube", 2);
  const std::string count_types[] = {"uchar", "char", "ushort", "int", "uint"};
  const std::string index_types[] = {"int", "uint", "ushort", "short", "uchar"};
  for (bool big : {false, true}) {
    for (const std::string& position_type : {std::string("float"), std::string("double")}) {
      for (std::size_t t = 0; t < 5; ++t) {
        BinaryPlySpec spec;
        spec.is_big_endian = big;
        spec.position_type = position_type;
        spec.count_type = count_types[t];
        spec.index_type = index_types[t];
        spec.add_extra_element = t % 2 == 0;
        spec.add_extra_vertex_property = t % 2 == 1;
        SCOPED_TRACE((big ? "big " : "little ") + position_type + " " + spec.count_type + " " +
                     spec.index_type);
        auto loaded = read_mesh(binary_ply(cube, spec));
        ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
        // float positions are exact here: the cube's coordinates are multiples of 1/2.
        expect_same_mesh(cube, loaded->mesh, 0.0);
      }
    }
  }
}

TEST(PlyReader, BinaryQuadsAreTriangulated) {
  TriangleMesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  auto loaded = read_mesh(binary_ply(square, {}, {{0, 1, 2, 3}}));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->report.polygons_triangulated, 1u);
  EXPECT_EQ(loaded->mesh.faces.size(), 2u);
  EXPECT_NEAR(surface_area(loaded->mesh), 1.0, 1e-12);
}

// Binary PLY's items are decoded in chunks on ReadOptions::threads threads: the same mesh and
// the same first error for any count, on files of several chunks (65,536 items each).
TEST(PlyReader, BinaryReadsTheSameMeshAndErrorOnAnyThreadCount) {
  const TriangleMesh grid = grid_mesh(300);  // 90,601 vertices, 180,000 triangles
  for (bool big : {false, true}) {
    BinaryPlySpec spec;
    spec.is_big_endian = big;
    spec.position_type = big ? "double" : "float";
    spec.index_type = big ? "uint" : "int";
    const std::string bytes = binary_ply(grid, spec);
    for (unsigned threads : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(big ? "big" : "little") + ", threads " + std::to_string(threads));
      ReadOptions options;
      options.threads = threads;
      auto loaded = read_mesh(bytes, options);
      ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
      expect_same_mesh(grid, loaded->mesh, 0.0);
    }
  }

  // All quads: fanned on the threads as the item-by-item loop fans them, which a last
  // triangle (a second polygon size) sends the whole element to.
  std::vector<std::vector<VertexIndex>> quads;
  for (std::size_t f = 0; f < grid.faces.size(); f += 2) {
    quads.push_back({grid.faces[f][0], grid.faces[f][1], grid.faces[f][2], grid.faces[f + 1][2]});
  }
  std::vector<std::vector<VertexIndex>> mixed = quads;
  mixed.push_back({0, 1, 2});
  ReadOptions three;
  three.threads = 3;
  auto fast = read_mesh(binary_ply(grid, {}, quads), three);
  auto loop = read_mesh(binary_ply(grid, {}, mixed), three);
  ASSERT_TRUE(fast.has_value()) << fast.error().message;
  ASSERT_TRUE(loop.has_value()) << loop.error().message;
  EXPECT_EQ(fast->report.polygons_triangulated, quads.size());
  EXPECT_EQ(loop->report.polygons_triangulated, quads.size());
  ASSERT_EQ(fast->mesh.faces.size(), grid.faces.size());
  ASSERT_EQ(loop->mesh.faces.size(), grid.faces.size() + 1);
  EXPECT_TRUE(
      std::equal(fast->mesh.faces.begin(), fast->mesh.faces.end(), loop->mesh.faces.begin()));
  EXPECT_EQ(fast->mesh.faces, grid.faces);

  // A bad index in the last chunk is named by item, the same for any thread count.
  std::vector<std::vector<VertexIndex>> bad;
  for (const auto& f : grid.faces) bad.push_back({f[0], f[1], f[2]});
  bad[170'000][1] = static_cast<VertexIndex>(grid.positions.size());
  const std::string bad_bytes = binary_ply(grid, {}, bad);
  std::string first_message;
  for (unsigned threads : {1u, 2u, 3u}) {
    ReadOptions options;
    options.threads = threads;
    auto loaded = read_mesh(bad_bytes, options);
    ASSERT_FALSE(loaded.has_value());
    EXPECT_EQ(loaded.error().code, ErrorCode::kBadInput);
    EXPECT_THAT(loaded.error().message, HasSubstr("item 170000"));
    EXPECT_THAT(loaded.error().message, HasSubstr("out of range (90601 vertices)"));
    if (threads == 1) first_message = loaded.error().message;
    EXPECT_EQ(loaded.error().message, first_message);
  }

  // The face limit still names itself when the fast path's faces would pass it.
  ReadOptions limited;
  limited.max_faces = grid.faces.size() - 1;
  auto refused = read_mesh(binary_ply(grid, {}, quads), limited);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kLimitExceeded);
  EXPECT_THAT(refused.error().message, HasSubstr("max_faces"));
}

TEST(PlyReader, MalformedHeadersAndDataAreClearErrors) {
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::string vertex_header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\n";
  const Case cases[] = {
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "end_header"},
      {"ply\nformat binary_middle_endian 1.0\nend_header\n", "binary_middle_endian"},
      {"ply\nformat ascii 2.0\nend_header\n", "2.0"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "quad"},
      {"ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", "element"},
      {"ply\nformat ascii 1.0\nelement vertex 5\nend_header\n", "no properties"},
      {"ply\nformat ascii 1.0\nfrobnicate\nend_header\n", "frobnicate"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "end_header\n1 2\n",
       "'z'"},
      {vertex_header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
       "out of range"},
      {vertex_header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n",
       "out of range"},
      {vertex_header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n",
       "line 13"},
      {vertex_header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n",
       "abc"},
      {vertex_header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
       "2 corners"},
      {vertex_header + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n",
       "end of input"},
      {vertex_header + "end_header\n0 0 0\n1 0 0\n0 1 0\n", "no 'face' element"},
      {vertex_header + "element face 1\nproperty int flags\nend_header\n0 0 0\n1 0 0\n0 1 0\n1\n",
       "vertex_indices"},
      {"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\n"
       "end_header\n",
       "no 'vertex' element"},
  };
  for (const Case& c : cases) {
    auto loaded = read_mesh(c.text);
    ASSERT_FALSE(loaded.has_value()) << c.text;
    EXPECT_EQ(loaded.error().code, ErrorCode::kBadInput) << c.text;
    EXPECT_THAT(loaded.error().message, HasSubstr(c.expected)) << c.text;
  }
}

TEST(PlyReader, TruncatedBinaryNamesTheOffset) {
  const std::string full = binary_ply(small_cube(), {});
  const std::string cut = full.substr(0, full.size() - 20);
  auto loaded = read_mesh(cut);
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, ErrorCode::kBadInput);
  EXPECT_THAT(loaded.error().message, HasSubstr("byte offset"));
}

TEST(PlyReader, LyingCountsDoNotAllocateOrHang) {
  // A header that claims 2^40 vertices with 12 bytes of data, and a list claiming 4e9 entries.
  const std::string huge_element =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
      std::string(12, '\0');
  ReadOptions options;
  options.max_vertices = std::size_t{1} << 41;
  auto loaded = read_mesh(huge_element, options);
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr("bytes follow"));

  std::string huge_list =
      "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n";
  append_value<std::uint32_t>(huge_list, 4000000000u, false);
  loaded = read_mesh(huge_list);
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr("list count"));
}

// ---------------------------------------------------------------------------------------------
// Limits

TEST(ReadLimits, VertexAndFaceLimitsNameTheLimitAndValue) {
  const TriangleMesh cube = *make_shape("cube", 2);  // 26 vertices, 48 faces
  const std::string inputs[] = {obj_text(cube), off_text(cube), binary_ply(cube, {})};
  for (const std::string& input : inputs) {
    ReadOptions options;
    options.max_vertices = 25;
    auto loaded = read_mesh(input, options);
    ASSERT_FALSE(loaded.has_value());
    EXPECT_EQ(loaded.error().code, ErrorCode::kLimitExceeded);
    EXPECT_THAT(loaded.error().message, HasSubstr("max_vertices = 25"));

    options = {};
    options.max_faces = 47;
    loaded = read_mesh(input, options);
    ASSERT_FALSE(loaded.has_value());
    EXPECT_EQ(loaded.error().code, ErrorCode::kLimitExceeded);
    EXPECT_THAT(loaded.error().message, HasSubstr("max_faces = 47"));

    options = {};
    options.max_vertices = 26;
    options.max_faces = 48;
    EXPECT_TRUE(read_mesh(input, options).has_value());
  }
}

// ---------------------------------------------------------------------------------------------
// Points

PointSet sample_points(bool with_attributes) {
  PointSet points;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    points.positions.emplace_back(unit(random), unit(random), unit(random));
    if (with_attributes) {
      points.normals.push_back(Eigen::Vector3d(unit(random), unit(random), 1.0).normalized());
      points.classes.push_back(static_cast<VertexClass>(i % 3));
      points.radii.push_back(static_cast<float>(0.01 * (i + 1)));
    }
  }
  return points;
}

TEST(PlyPoints, WriteReadRoundTripKeepsEveryAttribute) {
  const PointSet points = sample_points(true);
  auto bytes = write_points(points, Format::kPly, {{"seed", "42"}, {"count", "50"}});
  ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
  EXPECT_EQ(sniff_format(*bytes), Format::kPly);
  const std::string header = bytes->substr(0, bytes->find("end_header"));
  EXPECT_THAT(header, HasSubstr("format binary_little_endian 1.0"));
  EXPECT_THAT(header, HasSubstr("comment seed 42\n"));
  EXPECT_THAT(header, HasSubstr("comment count 50\n"));
  EXPECT_THAT(header, HasSubstr("property uchar class"));
  EXPECT_THAT(header, HasSubstr("property float radius"));

  auto read = read_points(*bytes);
  ASSERT_TRUE(read.has_value()) << read.error().message;
  ASSERT_EQ(read->size(), points.size());
  ASSERT_EQ(read->normals.size(), points.size());
  ASSERT_EQ(read->classes.size(), points.size());
  ASSERT_EQ(read->radii.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_LE((read->positions[i] - points.positions[i]).norm(), 1e-6);  // float32
    EXPECT_LE((read->normals[i] - points.normals[i]).norm(), 1e-6);
    EXPECT_EQ(read->classes[i], points.classes[i]);
    EXPECT_EQ(read->radii[i], points.radii[i]);
  }
}

TEST(PlyPoints, OptionalAttributesAreOmitted) {
  const PointSet points = sample_points(false);
  auto bytes = write_points(points, Format::kPly);
  ASSERT_TRUE(bytes.has_value());
  EXPECT_EQ(bytes->find("nx"), std::string::npos);
  EXPECT_EQ(bytes->find("class"), std::string::npos);
  auto read = read_points(*bytes);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->size(), points.size());
  EXPECT_TRUE(read->normals.empty());
  EXPECT_TRUE(read->classes.empty());
  EXPECT_TRUE(read->radii.empty());
}

TEST(PlyPoints, BadMetadataAndInconsistentPointSetsAreRejected) {
  PointSet points = sample_points(true);
  auto bad_key = write_points(points, Format::kPly, {{"two words", "1"}});
  ASSERT_FALSE(bad_key.has_value());
  EXPECT_EQ(bad_key.error().code, ErrorCode::kInvalidArgument);
  auto bad_value = write_points(points, Format::kPly, {{"key", "line\nbreak"}});
  ASSERT_FALSE(bad_value.has_value());
  points.radii.pop_back();
  auto inconsistent = write_points(points, Format::kPly);
  ASSERT_FALSE(inconsistent.has_value());
  EXPECT_EQ(inconsistent.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(inconsistent.error().message, HasSubstr("radii"));
  auto unsupported = write_points(sample_points(false), Format::kObj);
  ASSERT_FALSE(unsupported.has_value());
  EXPECT_EQ(unsupported.error().code, ErrorCode::kUnsupported);
}

TEST(PlyPoints, ClassOutsideTheEnumIsAnError) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar class\nend_header\n0 0 0 7\n";
  auto read = read_points(text);
  ASSERT_FALSE(read.has_value());
  EXPECT_THAT(read.error().message, HasSubstr("class 7"));
}

TEST(XyzPoints, WriteReadRoundTrip) {
  for (bool with_normals : {false, true}) {
    PointSet points = sample_points(with_normals);
    points.classes.clear();
    points.radii.clear();
    auto bytes = write_points(points, Format::kXyz);
    ASSERT_TRUE(bytes.has_value());
    auto read = read_points(*bytes);
    ASSERT_TRUE(read.has_value()) << read.error().message;
    ASSERT_EQ(read->size(), points.size());
    EXPECT_EQ(read->normals.size(), with_normals ? points.size() : 0u);
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_LE((read->positions[i] - points.positions[i]).norm(), 1e-8);
    }
  }
}

TEST(XyzPoints, CommentsSeparatorsAndErrors) {
  auto read = read_points("# header\n1, 2, 3\n\n// note\n4 5 6\n");
  ASSERT_TRUE(read.has_value()) << read.error().message;
  ASSERT_EQ(read->size(), 2u);
  EXPECT_EQ(read->positions[1], Eigen::Vector3d(4, 5, 6));

  auto mixed = read_points("1 2 3\n1 2 3 0 0 1\n");
  ASSERT_FALSE(mixed.has_value());
  EXPECT_THAT(mixed.error().message, HasSubstr("line 2"));
  auto bad = read_points("1 2 3\n1 2 nope\n");
  ASSERT_FALSE(bad.has_value());
  EXPECT_THAT(bad.error().message, HasSubstr("nope"));
  auto four = read_points("1 2 3 4\n");
  ASSERT_FALSE(four.has_value());
  EXPECT_THAT(four.error().message, HasSubstr("got 4"));
}

// PTS as Open3D and Leica scanners write it: a count line, then x y z [intensity] [r g b].
TEST(XyzPoints, PtsBlocksWithCountsAndColours) {
  auto plain = read_points("3\n1 2 3\n4 5 6\n7 8 9\n");
  ASSERT_TRUE(plain.has_value()) << plain.error().message;
  ASSERT_EQ(plain->size(), 3u);
  EXPECT_EQ(plain->positions[2], Eigen::Vector3d(7, 8, 9));
  // Six values are x y z r g b in PTS, never normals; two blocks.
  auto coloured = read_points("2\n1 2 3 255 0 0\n4 5 6 0 255 0\n1\n7 8 9 0 0 255\n");
  ASSERT_TRUE(coloured.has_value()) << coloured.error().message;
  ASSERT_EQ(coloured->size(), 3u);
  EXPECT_TRUE(coloured->normals.empty());
  EXPECT_EQ(coloured->positions[1], Eigen::Vector3d(4, 5, 6));
  auto intensity = read_points("2\n1 2 3 -1200 10 20 30\n4 5 6 -800 40 50 60\n");
  ASSERT_TRUE(intensity.has_value()) << intensity.error().message;
  EXPECT_EQ(intensity->positions[0], Eigen::Vector3d(1, 2, 3));

  auto short_block = read_points("3\n1 2 3\n4 5 6\n");
  ASSERT_FALSE(short_block.has_value());
  EXPECT_THAT(short_block.error().message, HasSubstr("line 1"));
  EXPECT_THAT(short_block.error().message, HasSubstr("announces 1 more point"));
  auto long_block = read_points("1\n1 2 3\n4 5 6\n");
  ASSERT_FALSE(long_block.has_value());
  EXPECT_THAT(long_block.error().message, HasSubstr("line 3"));
  auto bad_count = read_points("2.5\n1 2 3\n");
  ASSERT_FALSE(bad_count.has_value());
  EXPECT_THAT(bad_count.error().message, HasSubstr("got 1"));
  auto stray = read_points("1 2 3\n7\n4 5 6\n");  // XYZ: a lone number is not a count
  ASSERT_FALSE(stray.has_value());
  EXPECT_THAT(stray.error().message, HasSubstr("line 2"));
  ReadOptions small;
  small.max_vertices = 10;
  auto huge = read_points("1000000000\n1 2 3\n", small);
  ASSERT_FALSE(huge.has_value());
  EXPECT_EQ(huge.error().code, ErrorCode::kLimitExceeded);
  EXPECT_EQ(format_from_extension("pts"), Format::kXyz);
}

TEST(ReadPoints, MeshFilesGiveTheirVertices) {
  const TriangleMesh cube = *make_shape("cube", 2);
  for (const std::string& input : {obj_text(cube), off_text(cube), binary_ply(cube, {})}) {
    auto points = read_points(input);
    ASSERT_TRUE(points.has_value()) << points.error().message;
    ASSERT_EQ(points->size(), cube.positions.size());
    for (std::size_t i = 0; i < cube.positions.size(); ++i) {
      EXPECT_EQ(points->positions[i], cube.positions[i]);
    }
  }
  auto none = read_points("OFF\n0 0 0\n");
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().code, ErrorCode::kBadInput);
}

// ---------------------------------------------------------------------------------------------
// Files

TEST(Files, WriteAndReadBackThroughTheFileSystem) {
  const std::string path = temp_path("points.ply");
  const PointSet points = sample_points(true);
  auto written = write_points_file(points, path, Format::kPly, {{"seed", "1"}});
  ASSERT_TRUE(written.has_value()) << written.error().message;
  auto read = read_points_file(path);
  ASSERT_TRUE(read.has_value()) << read.error().message;
  EXPECT_EQ(read->size(), points.size());

  const std::string mesh_path = temp_path("cube.obj");
  {
    std::ofstream out(mesh_path, std::ios::binary);
    out << obj_text(small_cube());
  }
  auto mesh = read_mesh_file(mesh_path);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
  EXPECT_EQ(mesh->mesh.faces.size(), 12u);

  auto bytes = read_file_bytes(mesh_path, 10);
  ASSERT_FALSE(bytes.has_value());
  EXPECT_EQ(bytes.error().code, ErrorCode::kLimitExceeded);
  EXPECT_THAT(bytes.error().message, HasSubstr(mesh_path));
  std::filesystem::remove(path);
  std::filesystem::remove(mesh_path);
}

TEST(Files, MissingFilesAndUnwritablePathsNameThePath) {
  const std::string missing = temp_path("does_not_exist.obj");
  auto read = read_mesh_file(missing);
  ASSERT_FALSE(read.has_value());
  EXPECT_EQ(read.error().code, ErrorCode::kIoError);
  EXPECT_THAT(read.error().message, HasSubstr(missing));

  auto directory = read_file_bytes(::testing::TempDir(), 1000);
  ASSERT_FALSE(directory.has_value());
  EXPECT_EQ(directory.error().code, ErrorCode::kIoError);

  const std::string unwritable = temp_path("no_such_dir/x.ply");
  auto written = write_points_file(sample_points(false), unwritable, Format::kPly);
  ASSERT_FALSE(written.has_value());
  EXPECT_EQ(written.error().code, ErrorCode::kIoError);
  EXPECT_THAT(written.error().message, HasSubstr(unwritable));
}

TEST(Files, ParseErrorsCarryThePath) {
  const std::string path = temp_path("broken.off");
  {
    std::ofstream out(path, std::ios::binary);
    out << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n";
  }
  auto read = read_mesh_file(path);
  ASSERT_FALSE(read.has_value());
  EXPECT_THAT(read.error().message, HasSubstr(path));
  EXPECT_THAT(read.error().message, HasSubstr("line 6"));
  std::filesystem::remove(path);
}

// ---------------------------------------------------------------------------------------------
// Robustness: every prefix and random byte flips give an error or a mesh, never a crash.

// Returns whether the bytes read as a mesh.
bool read_and_check_everything(const std::string& bytes) {
  ReadOptions options;
  options.max_vertices = 100000;
  options.max_faces = 100000;
  auto loaded = read_mesh(bytes, options);
  if (loaded) {
    auto checked = check_mesh(loaded->mesh);
    if (!checked) EXPECT_FALSE(checked.error().message.empty());
  } else {
    EXPECT_FALSE(loaded.error().message.empty());
  }
  auto points = read_points(bytes, options);
  if (!points) EXPECT_FALSE(points.error().message.empty());
  return loaded.has_value();
}

TEST(Robustness, EveryPrefixIsAnErrorOrAMesh) {
  const TriangleMesh cube = *make_shape("cube", 1);
  BinaryPlySpec big;
  big.is_big_endian = true;
  const std::string inputs[] = {binary_ply(cube, {}), binary_ply(cube, big), obj_text(cube),
                                off_text(cube)};
  for (const std::string& input : inputs) {
    std::size_t successes = 0;
    for (std::size_t length = 0; length <= input.size(); ++length) {
      const std::string prefix = input.substr(0, length);
      successes += read_and_check_everything(prefix);
    }
    // The full input reads; a prefix cut inside the header or the vertices never does.
    EXPECT_TRUE(read_mesh(input).has_value());
    EXPECT_GE(successes, 1u);
    EXPECT_LT(successes, input.size() / 2);
  }
}

TEST(Robustness, SeededRandomByteFlipsNeverCrash) {
  const TriangleMesh cube = *make_shape("cube", 2);
  const std::string inputs[] = {binary_ply(cube, {}), obj_text(cube), off_text(cube)};
  std::mt19937 random(20261214);
  for (const std::string& input : inputs) {
    std::uniform_int_distribution<std::size_t> position(0, input.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    std::uniform_int_distribution<int> flips(1, 8);
    std::size_t successes = 0;
    const std::size_t trials = 1500;
    for (std::size_t trial = 0; trial < trials; ++trial) {
      std::string mutated = input;
      const int count = flips(random);
      for (int k = 0; k < count; ++k) mutated[position(random)] = static_cast<char>(byte(random));
      successes += read_and_check_everything(mutated);
    }
    // The sweep reaches both outcomes: some mutations still parse, most do not.
    EXPECT_GT(successes, 0u);
    EXPECT_LT(successes, trials);
  }
}

// ---------------------------------------------------------------------------------------------
// Shared data: real meshes and the deliberately broken ones (counts from the data README).

struct RealMesh {
  const char* file;
  std::size_t vertices;
  std::size_t triangles;
  std::size_t polygons;  // faces with more than 3 corners
  std::size_t boundary_loops;
};

class RealMeshes : public ::testing::TestWithParam<RealMesh> {};

TEST_P(RealMeshes, ReadWithTheDocumentedCounts) {
  const RealMesh& expected = GetParam();
  BLUEDART_REQUIRE_SHARED(path, std::string("meshes/") + expected.file);
  auto loaded = read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->mesh.positions.size(), expected.vertices);
  EXPECT_EQ(loaded->mesh.faces.size(), expected.triangles);
  EXPECT_EQ(loaded->report.polygons_triangulated, expected.polygons);
  auto checked = check_mesh(loaded->mesh);
  ASSERT_TRUE(checked.has_value()) << checked.error().message;
  EXPECT_EQ(checked->report.non_manifold_edges, 0u);
  EXPECT_EQ(checked->report.non_manifold_vertices, 0u);
  EXPECT_EQ(checked->report.components, 1u);
  EXPECT_EQ(boundary_loops(checked->mesh), expected.boundary_loops);
  EXPECT_EQ(checked->report.boundary_edges == 0, expected.boundary_loops == 0);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealMeshes,
                         ::testing::Values(RealMesh{"fandisk.off", 7229, 14454, 0, 0},
                                           RealMesh{"bun_zipper.ply", 35947, 69451, 0, 5},
                                           RealMesh{"armadillo.obj", 43243, 86482, 0, 0},
                                           RealMesh{"spot_quadrangulated.obj", 2930, 2 * 2928, 2928,
                                                    0},
                                           RealMesh{"halftunnel.off", 831, 2 * 784, 784, 3},
                                           RealMesh{"mask.off", 31756, 62460, 0, 1},
                                           RealMesh{"casting.off", 5096, 10224, 0, 0}),
                         [](const auto& info) {
                           std::string name = info.param.file;
                           for (char& c : name) {
                             if (c == '.') c = '_';
                           }
                           return name;
                         });

TEST(SharedData, BunZipperHasItsUnusedVertices) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/bun_zipper.ply");
  auto loaded = read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value());
  auto checked = check_mesh(loaded->mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.unused_vertices, 1113u);
  EXPECT_EQ(checked->report.output_vertices, 35947u - 1113u);
}

TEST(SharedData, EightOpenSeamsAreWelded) {
  // Duplicated seam vertices at identical positions: welding closes the 4 boundary loops.
  BLUEDART_REQUIRE_SHARED(path, "meshes/eight_open.off");
  auto loaded = read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value());
  EXPECT_EQ(loaded->mesh.positions.size(), 814u);
  auto checked = check_mesh(loaded->mesh);
  ASSERT_TRUE(checked.has_value());
  EXPECT_EQ(checked->report.welded_vertices, 814u - 766u);
  EXPECT_EQ(checked->report.boundary_edges, 0u);
  const auto& r = checked->report;
  const long euler = static_cast<long>(r.output_vertices) -
                     static_cast<long>(3 * r.output_faces / 2) + static_cast<long>(r.output_faces);
  EXPECT_EQ(euler, -2);  // genus 2
}

struct BrokenMesh {
  const char* file;
  std::size_t vertices;
  std::size_t triangles;
  std::size_t unused_vertices;
  std::size_t degenerate_faces;
  std::size_t non_manifold_edges;
  std::size_t non_manifold_vertices;
  std::size_t boundary_loops;
  std::size_t components;
};

class BrokenMeshes : public ::testing::TestWithParam<BrokenMesh> {};

TEST_P(BrokenMeshes, AreAcceptedWithTheDocumentedCounts) {
  const BrokenMesh& expected = GetParam();
  BLUEDART_REQUIRE_SHARED(path, std::string("meshes/") + expected.file);
  auto loaded = read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->mesh.positions.size(), expected.vertices);
  EXPECT_EQ(loaded->mesh.faces.size(), expected.triangles);
  auto checked = check_mesh(loaded->mesh);
  ASSERT_TRUE(checked.has_value()) << checked.error().message;
  const MeshCheckReport& r = checked->report;
  EXPECT_EQ(r.unused_vertices, expected.unused_vertices);
  EXPECT_EQ(r.degenerate_faces, expected.degenerate_faces);
  EXPECT_EQ(r.non_manifold_edges, expected.non_manifold_edges);
  EXPECT_EQ(r.non_manifold_vertices, expected.non_manifold_vertices);
  EXPECT_EQ(boundary_loops(checked->mesh), expected.boundary_loops);
  EXPECT_EQ(r.components, expected.components);
  EXPECT_EQ(r.input_vertices, r.output_vertices + r.welded_vertices + r.unused_vertices);
  EXPECT_EQ(r.input_faces, r.output_faces + r.degenerate_faces + r.duplicate_faces);
}

// Counts from ../shared/data/README.md. Where ours differ the reason is in
// docs/input_meshes.md: deg_faces.obj's "1 non-manifold edge" is the edge 1-3 counted with the
// dropped face "f 1 1 3"; broken.off has 87 components in the raw index graph (checked below)
// and 84 after welding its 13 duplicated positions.
INSTANTIATE_TEST_SUITE_P(
    SharedData, BrokenMeshes,
    ::testing::Values(
        //          file                    V     F    unused deg nm-e nm-v loops comps
        BrokenMesh{"test_nm.obj", 114, 170, 17, 0, 0, 2, 3, 1},
        BrokenMesh{"fan3.obj", 5, 3, 0, 0, 1, 0, 1, 1},
        BrokenMesh{"hourglass_ico.obj", 23, 40, 0, 0, 0, 1, 0, 1},
        BrokenMesh{"non_manifold_wrap.obj", 10, 12, 0, 0, 1, 0, 2, 1},
        BrokenMesh{"deg_faces.obj", 6, 4, 1, 1, 0, 0, 1, 1},
        BrokenMesh{"moebius.obj", 280, 448, 0, 0, 0, 0, 1, 1},
        BrokenMesh{"triple_vierbein.obj", 75, 108, 0, 0, 20, 0, 1, 1}),
    [](const auto& info) {
      std::string name = info.param.file;
      for (char& c : name) {
        if (c == '.') c = '_';
      }
      return name;
    });

TEST(SharedData, BrokenOffIsASoupOfComponents) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/broken.off");
  auto loaded = read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->mesh.positions.size(), 7579u);
  EXPECT_EQ(loaded->mesh.faces.size(), 10220u);
  EXPECT_EQ(raw_components(loaded->mesh), 87u);
  auto checked = check_mesh(loaded->mesh);
  ASSERT_TRUE(checked.has_value()) << checked.error().message;
  EXPECT_EQ(checked->report.non_manifold_edges, 8u);
  // Welding merges 13 duplicated positions, which joins some of the raw components.
  EXPECT_EQ(checked->report.welded_vertices, 13u);
  EXPECT_EQ(checked->report.components, 84u);
  EXPECT_GT(checked->report.boundary_edges, 0u);
}

TEST(SharedData, DegenerateMeshIsRejected) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/degenerate_mesh.obj");
  auto loaded = read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  auto checked = check_mesh(loaded->mesh);
  ASSERT_FALSE(checked.has_value());
  EXPECT_EQ(checked.error().code, ErrorCode::kBadInput);
  EXPECT_THAT(checked.error().message, HasSubstr("no non-degenerate faces"));
}

TEST(SharedData, ReadPointsOnARealPly) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/bun_zipper.ply");
  auto points = read_points_file(path);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_EQ(points->size(), 35947u);
  EXPECT_TRUE(points->normals.empty());  // the scan has confidence and intensity only
}

}  // namespace
}  // namespace bluedart::core::io
