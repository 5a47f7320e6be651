// The mesh writers (io::write_mesh: glb, ply, obj, off): every format reads back through
// read_mesh with its positions (float32 or bit-identical) and the same faces in the same
// winding; glb and ply vertex fields read back through read_points; bad meshes are refused
// with the field named; the glb passes the Khronos validator with no error and no warning.

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "gltf_validator.h"
#include "test_data.h"

namespace bluedart::core::io {
namespace {

// A sphere whose vertices carry every field (`with_fields`) or none: normals from the centre,
// classes, radii, a source face with barycentrics, UVs, colours and materials.
AttributedMesh make_mesh(bool with_fields, int resolution = 8, std::uint32_t seed = 5) {
  auto sphere = make_shape("sphere", resolution);
  EXPECT_TRUE(sphere.has_value());
  AttributedMesh mesh;
  mesh.vertices.positions = sphere->positions;
  mesh.faces = sphere->faces;
  if (!with_fields) return mesh;
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  PointSet& v = mesh.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    v.normals.push_back(v.positions[i].normalized());
    v.classes.push_back(static_cast<VertexClass>(i % 3));
    v.radii.push_back(0.01f + 0.001f * static_cast<float>(i % 17));
    v.source_faces.push_back(i == 0 ? 0xFFFFFFFEu : static_cast<std::uint32_t>(random()));
    const float a = unit(random);
    const float b = (1.0f - a) * unit(random);
    v.barycentrics.emplace_back(a, b, 1.0f - a - b);
    v.texcoords.emplace_back(unit(random), unit(random));
    v.colors.emplace_back(unit(random), unit(random), unit(random), unit(random));
    v.materials.push_back(i % 4 == 0 ? kNoMaterial : static_cast<std::uint32_t>(i % 3));
  }
  return mesh;
}

// A flat grid of side x side vertices (two triangles per cell), counter-clockwise seen from +z.
AttributedMesh make_grid(int side) {
  AttributedMesh mesh;
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) mesh.vertices.positions.emplace_back(0.01 * x, 0.01 * y, 0.0);
  }
  for (int y = 0; y + 1 < side; ++y) {
    for (int x = 0; x + 1 < side; ++x) {
      const auto at = [&](int dx, int dy) {
        return static_cast<VertexIndex>((y + dy) * side + x + dx);
      };
      mesh.faces.push_back({at(0, 0), at(1, 0), at(1, 1)});
      mesh.faces.push_back({at(0, 0), at(1, 1), at(0, 1)});
    }
  }
  return mesh;
}

// `read` is `written` rounded to float32, component by component (compared as scalars).
void expect_float32_of(const Eigen::Vector3d& read, const Eigen::Vector3d& written,
                       std::size_t index) {
  for (int axis = 0; axis < 3; ++axis) {
    const float rounded = static_cast<float>(written[axis]);
    EXPECT_EQ(read[axis], static_cast<double>(rounded)) << "vertex " << index << " axis " << axis;
  }
}

bool is_float_format(Format format) { return format == Format::kGlb || format == Format::kPly; }

class MeshWriterFormats : public ::testing::TestWithParam<Format> {};

TEST_P(MeshWriterFormats, ReadsBackWithItsPositionsAndTheSameFacesInTheSameWinding) {
  for (const bool with_fields : {false, true}) {
    const AttributedMesh mesh = make_mesh(with_fields);
    auto bytes = write_mesh(mesh, GetParam(), {{"vertices", "482"}});
    ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
    auto read = read_mesh(*bytes);
    ASSERT_TRUE(read.has_value()) << read.error().message;
    EXPECT_EQ(read->report.format, GetParam());
    ASSERT_EQ(read->mesh.positions.size(), mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      if (is_float_format(GetParam())) {
        expect_float32_of(read->mesh.positions[i], mesh.vertices.positions[i], i);
      } else {
        EXPECT_EQ(read->mesh.positions[i], mesh.vertices.positions[i]) << "vertex " << i;
      }
    }
    // Equal index triples in the same order: the same faces, each with its own winding.
    EXPECT_EQ(read->mesh.faces, mesh.faces);
  }
}

// The glb switches to uint32 indices past 65535 vertices; the faces still read back.
TEST_P(MeshWriterFormats, LargeMeshReadsBack) {
  const AttributedMesh mesh = make_grid(260);  // 67 600 vertices
  auto bytes = write_mesh(mesh, GetParam());
  ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
  auto read = read_mesh(*bytes);
  ASSERT_TRUE(read.has_value()) << read.error().message;
  EXPECT_EQ(read->mesh.positions.size(), mesh.vertices.size());
  EXPECT_EQ(read->mesh.faces, mesh.faces);
}

TEST_P(MeshWriterFormats, RefusesBadMeshesNamingTheField) {
  const Format format = GetParam();
  const auto message_of = [&](const AttributedMesh& mesh) {
    auto bytes = write_mesh(mesh, format);
    EXPECT_FALSE(bytes.has_value());
    if (bytes) return std::string("(written)");
    EXPECT_EQ(bytes.error().code, ErrorCode::kInvalidArgument) << bytes.error().message;
    return bytes.error().message;
  };
  AttributedMesh mesh = make_mesh(true);
  mesh.faces[3][1] = static_cast<VertexIndex>(mesh.vertices.size());
  EXPECT_NE(message_of(mesh).find("faces[3][1]"), std::string::npos) << message_of(mesh);

  mesh = make_mesh(true);
  mesh.vertices.colors.pop_back();
  EXPECT_NE(message_of(mesh).find("vertices.colors"), std::string::npos) << message_of(mesh);

  mesh = make_mesh(true);
  mesh.vertices.positions[5].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message_of(mesh).find("positions[5]"), std::string::npos) << message_of(mesh);

  mesh = make_mesh(true);
  mesh.vertices.positions[6].x() = std::numeric_limits<double>::infinity();
  EXPECT_NE(message_of(mesh).find("positions[6]"), std::string::npos) << message_of(mesh);

  if (format != Format::kOff) {  // OFF carries positions only
    mesh = make_mesh(true);
    mesh.vertices.normals[7].z() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(message_of(mesh).find("normals[7]"), std::string::npos) << message_of(mesh);
  }

  mesh = make_mesh(false);
  mesh.faces.clear();
  EXPECT_NE(message_of(mesh).find("faces"), std::string::npos);
  EXPECT_NE(message_of(AttributedMesh{}).find("vertices"), std::string::npos);

  auto bad_metadata = write_mesh(make_mesh(false), format, {{"two lines", "a\nb"}});
  ASSERT_FALSE(bad_metadata.has_value());
  EXPECT_NE(bad_metadata.error().message.find("two lines"), std::string::npos)
      << bad_metadata.error().message;
}

INSTANTIATE_TEST_SUITE_P(AllFormats, MeshWriterFormats,
                         ::testing::Values(Format::kGlb, Format::kPly, Format::kObj, Format::kOff),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(MeshWriter, RefusesFormatsWithoutAMeshWriter) {
  for (const Format format : {Format::kDraco, Format::kXyz, Format::kGltf, Format::kUnknown}) {
    auto bytes = write_mesh(make_mesh(false), format);
    ASSERT_FALSE(bytes.has_value());
    EXPECT_EQ(bytes.error().code, ErrorCode::kUnsupported);
    EXPECT_NE(bytes.error().message.find("glb, ply, obj, off"), std::string::npos);
  }
}

// read_points takes a mesh's vertices as points and keeps their fields: glb bit-exact (the
// normals as the writer normalised them to float), PLY as its encodings allow.
TEST(MeshWriter, GlbAndPlyVertexFieldsReadBack) {
  const AttributedMesh mesh = make_mesh(true);
  const PointSet& v = mesh.vertices;
  for (const Format format : {Format::kGlb, Format::kPly}) {
    SCOPED_TRACE(std::string(to_string(format)));
    auto bytes = write_mesh(mesh, format);
    ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
    auto points = read_points(*bytes);
    ASSERT_TRUE(points.has_value()) << points.error().message;
    ASSERT_EQ(points->size(), v.size());
    ASSERT_EQ(points->normals.size(), v.size());
    ASSERT_EQ(points->classes, v.classes);
    ASSERT_EQ(points->radii, v.radii);
    ASSERT_EQ(points->source_faces, v.source_faces);
    ASSERT_EQ(points->barycentrics.size(), v.size());
    ASSERT_EQ(points->texcoords.size(), v.size());
    ASSERT_EQ(points->colors.size(), v.size());
    ASSERT_EQ(points->materials, v.materials);
    for (std::size_t i = 0; i < v.size(); ++i) {
      expect_float32_of(points->positions[i], v.positions[i], i);
      EXPECT_EQ(points->barycentrics[i], v.barycentrics[i]);
      if (format == Format::kGlb) {
        expect_float32_of(points->normals[i], v.normals[i].normalized(), i);
        EXPECT_EQ(points->texcoords[i], v.texcoords[i]);
        EXPECT_EQ(points->colors[i], v.colors[i]);
      } else {
        expect_float32_of(points->normals[i], v.normals[i], i);
        // texture_v = 1 - v in float, read back as 1 - texture_v.
        EXPECT_NEAR(points->texcoords[i].x(), v.texcoords[i].x(), 0.0f);
        EXPECT_NEAR(points->texcoords[i].y(), v.texcoords[i].y(), 1e-7f);
        for (int c = 0; c < 3; ++c) {  // sRGB bytes: within half a step, plus rounding
          EXPECT_NEAR(linear_to_srgb(points->colors[i][c]), linear_to_srgb(v.colors[i][c]),
                      0.5f / 255.0f + 1e-5f);
        }
        EXPECT_NEAR(points->colors[i][3], v.colors[i][3], 0.5f / 255.0f + 1e-6f);
      }
    }
  }
}

// read_points on other tools' mesh glTF: the triangle primitives' vertices in read_mesh's
// order, with the attributes they have; Draco-compressed ones give positions only.
TEST(MeshWriter, ReadPointsTakesAForeignMeshGlbsVertices) {
  BLUEDART_REQUIRE_SHARED(box, "gltf/BoxTextured/glTF-Binary/BoxTextured.glb");
  BLUEDART_REQUIRE_SHARED(draco, "gltf/BoxTextured/glTF-Draco-Binary/BoxTextured.glb");
  auto mesh = read_mesh_file(box);
  auto points = read_points_file(box);
  ASSERT_TRUE(mesh.has_value() && points.has_value());
  EXPECT_EQ(points->positions, mesh->mesh.positions);
  EXPECT_EQ(points->normals.size(), points->size());
  ASSERT_EQ(points->texcoords.size(), points->size());
  ASSERT_EQ(mesh->attributes.texcoords.size(), 1u);
  EXPECT_EQ(points->texcoords, mesh->attributes.texcoords[0].values);
  auto draco_mesh = read_mesh_file(draco);
  auto draco_points = read_points_file(draco);
  ASSERT_TRUE(draco_mesh.has_value()) << draco_mesh.error().message;
  ASSERT_TRUE(draco_points.has_value()) << draco_points.error().message;
  EXPECT_EQ(draco_points->positions, draco_mesh->mesh.positions);
  EXPECT_TRUE(draco_points->normals.empty());
}

// OBJ carries the UVs (`vt`, OBJ's bottom-left origin) on every corner, back in glTF's axis.
TEST(MeshWriter, ObjTexcoordsReadBackOnEveryCorner) {
  const AttributedMesh mesh = make_mesh(true);
  auto bytes = write_mesh(mesh, Format::kObj);
  ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
  EXPECT_NE(bytes->find("\nvn "), std::string::npos);
  EXPECT_NE(bytes->find("f 1/1/1 "), std::string::npos);
  auto read = read_mesh(*bytes);
  ASSERT_TRUE(read.has_value()) << read.error().message;
  ASSERT_EQ(read->attributes.texcoords.size(), 1u);
  const auto& uvs = read->attributes.texcoords[0];
  for (FaceIndex t = 0; t < read->mesh.faces.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(uvs.at(read->mesh, t, k), mesh.vertices.texcoords[mesh.faces[t][k]]);
    }
  }
}

// Metadata: glTF extras, PLY `comment`, OBJ/OFF `#` lines; the files still read.
TEST(MeshWriter, WritesMetadataInEachFormatsPlace) {
  const Metadata metadata = {{"target_vertices", "2000"}, {"seed", "7"}};
  auto glb = write_mesh(make_mesh(false), Format::kGlb, metadata);
  ASSERT_TRUE(glb.has_value());
  EXPECT_NE(glb->find("\"extras\":{\"seed\":7,\"target_vertices\":2000}"), std::string::npos);
  auto ply = write_mesh(make_mesh(false), Format::kPly, metadata);
  ASSERT_TRUE(ply.has_value());
  EXPECT_NE(ply->find("comment seed 7\n"), std::string::npos);
  EXPECT_NE(ply->find("element face "), std::string::npos);
  for (const Format format : {Format::kObj, Format::kOff}) {
    auto text = write_mesh(make_mesh(false), format, metadata);
    ASSERT_TRUE(text.has_value());
    EXPECT_NE(text->find("# target_vertices 2000\n"), std::string::npos) << *text;
    EXPECT_TRUE(read_mesh(*text).has_value());
  }
}

// A mesh whose vertices have no normals still gets NORMAL in the glb (renderers expect it):
// unit, area-weighted, outward on a sphere wound counter-clockwise from outside.
TEST(MeshWriter, GlbComputesNormalsWhenTheVerticesHaveNone) {
  const AttributedMesh mesh = make_mesh(false);
  auto bytes = write_mesh(mesh, Format::kGlb);
  ASSERT_TRUE(bytes.has_value());
  auto points = read_points(*bytes);
  ASSERT_TRUE(points.has_value()) << points.error().message;
  ASSERT_EQ(points->normals.size(), mesh.vertices.size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    EXPECT_NEAR(points->normals[i].norm(), 1.0, 1e-6);
    EXPECT_GT(points->normals[i].dot(mesh.vertices.positions[i].normalized()), 0.9) << i;
  }
}

TEST(MeshWriter, WritesFilesAndNamesAPathItCannotWrite) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("bluedart_mesh_writer_" + std::to_string(::getpid()) + ".off");
  ASSERT_TRUE(write_mesh_file(make_mesh(false), file.string(), Format::kOff).has_value());
  auto read = read_mesh_file(file.string());
  std::filesystem::remove(file);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->mesh.faces, make_mesh(false).faces);
  auto refused = write_mesh_file(make_mesh(false), "/nonexistent-dir/out.ply", Format::kPly);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::kIoError);
  EXPECT_NE(refused.error().message.find("/nonexistent-dir/out.ply"), std::string::npos);
}

TEST(MeshWriter, KhronosValidatorReportsNoErrorsAndNoWarnings) {
  BLUEDART_REQUIRE_GLTF_VALIDATOR();
  const std::pair<const char*, AttributedMesh> cases[] = {{"plain_sphere", make_mesh(false)},
                                                          {"every_field", make_mesh(true)},
                                                          {"uint32_indices", make_grid(260)}};
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [name, mesh] : cases) {
    auto glb = write_mesh(mesh, Format::kGlb, {{"seed", "42"}, {"mode", "\"uniform\""}});
    ASSERT_TRUE(glb.has_value()) << glb.error().message;
    files.emplace_back(name, std::move(*glb));
  }
  const testing::GlbValidation validation = testing::validate_glb_bytes(files);
  EXPECT_TRUE(validation.is_clean) << validation.output;
}

}  // namespace
}  // namespace bluedart::core::io
