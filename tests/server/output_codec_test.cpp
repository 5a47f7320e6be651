// The Redis store's output codec keeps every field a GET endpoint serves, the spectrum figure
// of spectrum.svg and the point set's issue-21 attributes included, and still reads what the
// previous layout stored.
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

// Layout 2 is layout 3 without the four attribute vectors at the end and with its own magic:
// made here from a layout-3 encoding of a set without them.
TEST(OutputCodec, ReadsTheLayoutBeforeTheAttributes) {
  const JobOutput output = sample_output(true);
  std::string bytes = encode_output(output);
  const std::size_t attributes_bytes = 4 * sizeof(std::uint64_t);  // four empty vectors
  bytes.resize(bytes.size() - attributes_bytes);
  ASSERT_EQ(bytes.substr(8, 6), "BDOUT3");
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
