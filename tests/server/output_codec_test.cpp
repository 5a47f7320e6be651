// The Redis store's output codec keeps every field a GET endpoint serves, the spectrum figure
// of spectrum.svg included.
#include "redis/output_codec.h"

#include <gtest/gtest.h>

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

TEST(OutputCodec, TruncatedBytesAreAnError) {
  const std::string bytes = encode_output(sample_output(true));
  for (std::size_t length = 0; length < bytes.size(); length += 7) {
    EXPECT_FALSE(decode_output(std::string_view(bytes).substr(0, length)).has_value()) << length;
  }
}

}  // namespace
}  // namespace bluedart::server::detail
