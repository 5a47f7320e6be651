// The Redis store's output codec keeps every field a GET endpoint serves, the spectrum figure
// of spectrum.svg, the point set's issue-21 attributes and a mesh job's triangles (issue 22)
// included, and still reads what the previous layouts stored.
#include "redis/output_codec.h"

#include <gtest/gtest.h>

#include <cstring>

namespace bluedart::server::detail {
namespace {

JobOutput sample_output(bool with_spectrum) {
  JobOutput output;
  output.format = proto::PointFormat::kPly;
  output.encoded = "encoded points";
  output.summary.count = 2;
  output.summary.points_format = "ply";
  output.points.positions = {{0, 0, 0}, {1, 2, 3}};
  output.points.normals = {{0, 0, 1}, {0, 1, 0}};
  output.points.classes = {core::VertexClass::kSmooth, core::VertexClass::kCorner};
  output.points.radii = {0.5f, 0.25f};
  if (with_spectrum) {
    output.spectrum_json = R"({"grid_size":0})";
    output.spectrum_svg = "<svg xmlns=\"http://www.w3.org/2000/svg\"/>";
  }
  return output;
}

TEST(OutputCodec, KeepsTheSpectrumDocumentAndFigure) {
  for (const bool with_spectrum : {false, true}) {
    const JobOutput output = sample_output(with_spectrum);
    const auto decoded = decode_output(encode_output(output));
    ASSERT_TRUE(decoded.has_value()) << decoded.error();
    EXPECT_EQ(decoded->spectrum_json, output.spectrum_json);
    EXPECT_EQ(decoded->spectrum_svg, output.spectrum_svg);
    EXPECT_EQ(decoded->encoded, output.encoded);
    EXPECT_EQ(decoded->points.positions, output.points.positions);
    EXPECT_EQ(decoded->points.classes, output.points.classes);
  }
}

JobOutput output_with_attributes() {
  JobOutput output = sample_output(true);
  output.points.source_faces = {0xFFFFFFFFu, 16777217u};
  output.points.barycentrics = {{0.25f, 0.5f, 0.25f}, {1.0f, 0.0f, 0.0f}};
  output.points.texcoords = {{0.125f, -2.5f}, {1.0f, 0.0f}};
  output.points.colors = {{0.1f, 0.2f, 0.3f, 1.0f}, {1.0f, 0.0f, 0.5f, 0.25f}};
  output.points.materials = {0xFFFFFFFFu, 3};
  return output;
}

TEST(OutputCodec, KeepsEveryPointField) {
  const JobOutput output = output_with_attributes();
  const auto decoded = decode_output(encode_output(output));
  ASSERT_TRUE(decoded.has_value()) << decoded.error();
  EXPECT_EQ(decoded->points.positions, output.points.positions);
  EXPECT_EQ(decoded->points.normals, output.points.normals);
  EXPECT_EQ(decoded->points.classes, output.points.classes);
  EXPECT_EQ(decoded->points.radii, output.points.radii);
  EXPECT_EQ(decoded->points.source_faces, output.points.source_faces);
  EXPECT_EQ(decoded->points.barycentrics, output.points.barycentrics);
  EXPECT_EQ(decoded->points.texcoords, output.points.texcoords);
  EXPECT_EQ(decoded->points.colors, output.points.colors);
  EXPECT_EQ(decoded->points.materials, output.points.materials);
}

JobOutput mesh_output() {
  JobOutput output = output_with_attributes();
  output.points.positions.push_back({0, 1, 0});
  output.points.normals.push_back({0, 0, 1});
  output.points.classes.push_back(core::VertexClass::kSharp);
  output.points.radii.push_back(0.125f);
  output.points.source_faces.push_back(7);
  output.points.barycentrics.push_back({0, 0, 1});
  output.points.texcoords.push_back({0.5f, 0.5f});
  output.points.colors.push_back({1, 1, 1, 1});
  output.points.materials.push_back(0);
  output.output = proto::OutputKind::kMesh;
  output.format = proto::OutputFormat::kObj;
  output.faces = {{0, 1, 2}, {2, 1, 0}};
  return output;
}

TEST(OutputCodec, KeepsAMeshJobsKindAndTriangles) {
  const JobOutput output = mesh_output();
  const auto decoded = decode_output(encode_output(output));
  ASSERT_TRUE(decoded.has_value()) << decoded.error();
  EXPECT_EQ(decoded->output, proto::OutputKind::kMesh);
  EXPECT_EQ(decoded->format, proto::OutputFormat::kObj);
  EXPECT_EQ(decoded->faces, output.faces);
  EXPECT_EQ(decoded->points.positions, output.points.positions);
  // A point-set job keeps none.
  const auto points = decode_output(encode_output(sample_output(false)));
  ASSERT_TRUE(points.has_value());
  EXPECT_EQ(points->output, proto::OutputKind::kPoints);
  EXPECT_TRUE(points->faces.empty());
}

TEST(OutputCodec, InconsistentMeshesAreAnError) {
  JobOutput corner_out_of_range = mesh_output();
  corner_out_of_range.faces.push_back({0, 1, 3});
  EXPECT_FALSE(decode_output(encode_output(corner_out_of_range)).has_value());
  JobOutput points_with_faces = mesh_output();
  points_with_faces.output = proto::OutputKind::kPoints;
  points_with_faces.format = proto::OutputFormat::kGlb;
  EXPECT_FALSE(decode_output(encode_output(points_with_faces)).has_value());
  JobOutput mesh_as_xyz = mesh_output();
  mesh_as_xyz.format = proto::OutputFormat::kXyz;
  EXPECT_FALSE(decode_output(encode_output(mesh_as_xyz)).has_value());
}

// Layout 3 is layout 4 without the output kind and the triangles at the end; layout 2 is
// layout 3 without the four attribute vectors: made here from a layout-4 encoding of a point
// set without them.
TEST(OutputCodec, ReadsTheLayoutsBeforeTheMeshAndTheAttributes) {
  const JobOutput output = sample_output(true);
  std::string bytes = encode_output(output);
  ASSERT_EQ(bytes.substr(8, 6), "BDOUT4");
  bytes.resize(bytes.size() - 1 - sizeof(std::uint64_t));  // kind, empty triangles
  bytes.replace(8, 6, "BDOUT3");
  const auto layout3 = decode_output(bytes);
  ASSERT_TRUE(layout3.has_value()) << layout3.error();
  EXPECT_EQ(layout3->points.positions, output.points.positions);
  EXPECT_EQ(layout3->output, proto::OutputKind::kPoints);
  const std::size_t attributes_bytes = 4 * sizeof(std::uint64_t);  // four empty vectors
  bytes.resize(bytes.size() - attributes_bytes);
  bytes.replace(8, 6, "BDOUT2");
  const auto decoded = decode_output(bytes);
  ASSERT_TRUE(decoded.has_value()) << decoded.error();
  EXPECT_EQ(decoded->points.positions, output.points.positions);
  EXPECT_EQ(decoded->spectrum_svg, output.spectrum_svg);
  EXPECT_TRUE(decoded->points.colors.empty());
}

TEST(OutputCodec, FieldsOfAnotherLengthAreAnError) {
  JobOutput output = output_with_attributes();
  output.points.colors.pop_back();
  EXPECT_FALSE(decode_output(encode_output(output)).has_value());
}

TEST(OutputCodec, TruncatedBytesAreAnError) {
  const std::string bytes = encode_output(output_with_attributes());
  for (std::size_t length = 0; length < bytes.size(); length += 7) {
    EXPECT_FALSE(decode_output(std::string_view(bytes).substr(0, length)).has_value()) << length;
  }
}

}  // namespace
}  // namespace bluedart::server::detail
