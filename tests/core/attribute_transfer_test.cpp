// The attribute stage: the sample record reproduces positions; UVs, vertex colours and
// texture colours come from the sample's own triangle corners (seams stay sharp); the
// texture lookup follows glTF's sampler and KHR_texture_transform rules; the attribute list's
// grammar.
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "attributes/texture_lookup.h"
#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"

namespace bluedart::core {
namespace {

SampleSet sampled(const TriangleMesh& mesh, std::size_t count, bool uniform = false) {
  SampleOptions options;
  options.target_count = count;
  options.seed = 5;
  options.use_adaptive_radius = !uniform;
  auto set = sample(mesh, options);
  EXPECT_TRUE(set.has_value()) << (set ? "" : set.error().message);
  return *set;
}

// A cube whose six sides have their own four corners (24 vertices), as exporters write a cube
// with one atlas block per side: positions coincide along the edges, attributes do not.
struct AtlasCube {
  TriangleMesh mesh;
  SurfaceAttributes attributes;
  std::vector<Eigen::Vector4f> side_colour;  // linear, per side
};

// 3 x 2 blocks of 8 x 8 texels, one colour per block; side s maps inside block s with a
// margin of two texels, so bilinear filtering never reaches the next block.
AtlasCube atlas_cube(TextureFilter filter) {
  AtlasCube cube;
  Image image;
  image.name = "atlas";
  image.width = 24;
  image.height = 16;
  image.rgba.resize(24 * 16 * 4);
  const std::uint8_t palette[6][3] = {{220, 30, 30},  {30, 200, 40},  {40, 60, 230},
                                      {240, 220, 20}, {20, 210, 220}, {200, 40, 210}};
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 24; ++x) {
      const int block = (y / 8) * 3 + x / 8;
      for (int c = 0; c < 3; ++c) image.rgba[4 * (y * 24 + x) + c] = palette[block][c];
      image.rgba[4 * (y * 24 + x) + 3] = 255;
    }
  }
  for (const auto& colour : palette) {
    cube.side_colour.emplace_back(srgb_to_linear(colour[0] / 255.0f),
                                  srgb_to_linear(colour[1] / 255.0f),
                                  srgb_to_linear(colour[2] / 255.0f), 1.0f);
  }
  CornerValues<Eigen::Vector2f> uvs;
  for (int side = 0; side < 6; ++side) {
    const int axis = side / 2;
    const double sign = side % 2 == 0 ? 1.0 : -1.0;
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const auto first = static_cast<VertexIndex>(cube.mesh.positions.size());
    const float u0 = (8.0f * (side % 3) + 2.0f) / 24.0f, u1 = (8.0f * (side % 3) + 6.0f) / 24.0f;
    const float v0 = (8.0f * (side / 3) + 2.0f) / 16.0f, v1 = (8.0f * (side / 3) + 6.0f) / 16.0f;
    for (int corner = 0; corner < 4; ++corner) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      p[axis] = sign;
      p[a] = (corner & 1) ? 1.0 : -1.0;
      p[b] = (corner & 2) ? 1.0 : -1.0;
      cube.mesh.positions.push_back(p);
      uvs.values.emplace_back((corner & 1) ? u1 : u0, (corner & 2) ? v1 : v0);
    }
    cube.mesh.faces.push_back({first, first + 1, first + 3});
    cube.mesh.faces.push_back({first, first + 3, first + 2});
  }
  cube.attributes.texcoords.push_back(uvs);
  Material material;
  material.base_color_texture.image = 0;
  material.base_color_texture.sampler.mag = filter;
  cube.attributes.materials.push_back(material);
  cube.attributes.face_material.assign(cube.mesh.faces.size(), 0);
  cube.attributes.images.push_back(image);
  return cube;
}

int side_of(const TriangleMesh& mesh, FaceIndex face) { return static_cast<int>(face / 2); }

TEST(SampleRecord, BarycentricsReproducePositionsOnTheCallersFaces) {
  // Shapes with gap fill on (default) and features; a mesh whose check welds and drops faces
  // so the checked numbering differs from the caller's.
  std::vector<TriangleMesh> meshes;
  for (const char* name : {"sphere", "torus", "fandisk", "cube", "plane"}) {
    auto shape = make_shape(name, 10);
    if (shape) meshes.push_back(*shape);
  }
  ASSERT_GE(meshes.size(), 2u);
  TriangleMesh messy = meshes[0];
  messy.faces.insert(messy.faces.begin(), {0, 0, 1});  // degenerate: dropped by the check
  const auto copy = static_cast<VertexIndex>(messy.positions.size());
  messy.positions.push_back(messy.positions[messy.faces[5][0]]);  // a duplicate, welded
  messy.faces[5][0] = copy;
  meshes.push_back(messy);
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = meshes[m];
    const double diagonal = bounding_box(mesh).diagonal();
    for (bool uniform : {false, true}) {
      const SampleSet set = sampled(mesh, 400, uniform);
      const PointSet& points = set.points;
      ASSERT_EQ(points.barycentrics.size(), points.size());
      ASSERT_EQ(points.source_faces.size(), points.size());
      double worst = 0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto& face = mesh.faces.at(points.source_faces[i]);
        const Eigen::Vector3f& b = points.barycentrics[i];
        EXPECT_GE(b.minCoeff(), 0.0f);
        EXPECT_NEAR(b.sum(), 1.0f, 1e-5f);
        const Eigen::Vector3d p = b[0] * mesh.positions[face[0]] + b[1] * mesh.positions[face[1]] +
                                  b[2] * mesh.positions[face[2]];
        worst = std::max(worst, (p - points.positions[i]).norm());
      }
      EXPECT_LE(worst, 1e-6 * diagonal) << "mesh " << m << " uniform " << uniform;
    }
  }
}

TEST(AttributeTransfer, AtlasCubeColoursComeFromTheSamplesOwnSide) {
  for (TextureFilter filter : {TextureFilter::kNearest, TextureFilter::kLinear}) {
    AtlasCube cube = atlas_cube(filter);
    SampleSet set = sampled(cube.mesh, 600);
    auto report = transfer_attributes(cube.mesh, cube.attributes, {}, set.points);
    ASSERT_TRUE(report.has_value()) << report.error().message;
    EXPECT_TRUE(report->written.color && report->written.texcoord && report->written.material);
    EXPECT_EQ(report->texture_lookups, set.points.size());
    std::set<int> sides;
    for (std::size_t i = 0; i < set.points.size(); ++i) {
      const int side = side_of(cube.mesh, set.points.source_faces[i]);
      sides.insert(side);
      // Samples on cube edges lie on two sides; the record names one, and the colour is that
      // side's, never a blend of two blocks.
      EXPECT_LT((set.points.colors[i] - cube.side_colour[side]).cwiseAbs().maxCoeff(), 1e-5f)
          << "sample " << i << " on side " << side;
      EXPECT_EQ(set.points.materials[i], 0u);
    }
    EXPECT_EQ(sides.size(), 6u);
  }
}

TEST(AttributeTransfer, NearestColourIsTheTexelUnderTheUv) {
  // One quad, uv = (x, y) over a 16 x 16 image of distinct texels, nearest filtering.
  TriangleMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  quad.faces = {{0, 1, 3}, {0, 3, 2}};
  SurfaceAttributes attributes;
  attributes.texcoords.push_back({{{0, 0}, {1, 0}, {0, 1}, {1, 1}}, {}});
  Image image;
  image.width = image.height = 16;
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      image.rgba.insert(image.rgba.end(), {static_cast<std::uint8_t>(16 * x),
                                           static_cast<std::uint8_t>(16 * y), 77, 200});
    }
  }
  attributes.images.push_back(image);
  Material material;
  material.base_color_factor = {1.0f, 1.0f, 0.5f, 1.0f};
  material.base_color_texture.image = 0;
  material.base_color_texture.sampler.mag = TextureFilter::kNearest;
  attributes.materials.push_back(material);
  attributes.face_material = {0, 0};
  SampleSet set = sampled(quad, 300);
  ASSERT_TRUE(transfer_attributes(quad, attributes, {}, set.points).has_value());
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const Eigen::Vector2f uv = set.points.texcoords[i];
    // The uv is the barycentric blend of the corners' uvs, i.e. the position here.
    EXPECT_NEAR(uv.x(), set.points.positions[i].x(), 1e-5);
    EXPECT_NEAR(uv.y(), set.points.positions[i].y(), 1e-5);
    const int x = std::min(15, static_cast<int>(std::floor(uv.x() * 16)));
    const int y = std::min(15, static_cast<int>(std::floor(uv.y() * 16)));
    const Eigen::Vector4f expected(srgb_to_linear(16 * x / 255.0f), srgb_to_linear(16 * y / 255.0f),
                                   0.5f * srgb_to_linear(77 / 255.0f), 200 / 255.0f);
    // Samples exactly on a texel boundary may take either side's texel.
    const bool on_boundary = std::abs(uv.x() * 16 - std::round(uv.x() * 16)) < 1e-4 ||
                             std::abs(uv.y() * 16 - std::round(uv.y() * 16)) < 1e-4;
    if (!on_boundary) {
      EXPECT_LT((set.points.colors[i] - expected).cwiseAbs().maxCoeff(), 1e-6f) << "sample " << i;
    }
  }
}

TEST(AttributeTransfer, VertexColoursAreTheBarycentricBlendOfTheFacesCorners) {
  auto sphere = make_shape("sphere", 8);
  ASSERT_TRUE(sphere.has_value());
  SurfaceAttributes attributes;
  // Per-corner colours with seams: every triangle's corners get their own entries.
  for (std::size_t f = 0; f < sphere->faces.size(); ++f) {
    std::array<std::uint32_t, 3> corners{};
    for (int k = 0; k < 3; ++k) {
      corners[k] = static_cast<std::uint32_t>(attributes.colors.values.size());
      attributes.colors.values.emplace_back(static_cast<float>(f % 7) / 7.0f, 0.25f * k,
                                            static_cast<float>(k == 0), 1.0f);
    }
    attributes.colors.corners.push_back(corners);
  }
  SampleSet set = sampled(*sphere, 500);
  auto report = transfer_attributes(*sphere, attributes, {}, set.points);
  ASSERT_TRUE(report.has_value());
  EXPECT_TRUE(report->written.color);
  EXPECT_FALSE(report->written.texcoord);
  EXPECT_FALSE(report->written.material);
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const FaceIndex f = set.points.source_faces[i];
    const Eigen::Vector3f& b = set.points.barycentrics[i];
    Eigen::Vector4f expected = Eigen::Vector4f::Zero();
    for (int k = 0; k < 3; ++k) expected += b[k] * attributes.colors.at(*sphere, f, k);
    EXPECT_LT((set.points.colors[i] - expected).cwiseAbs().maxCoeff(), 1e-6f);
  }
}

TEST(AttributeTransfer, SelectionsAndMissingAttributes) {
  AtlasCube cube = atlas_cube(TextureFilter::kLinear);
  SampleSet set = sampled(cube.mesh, 200);
  {
    PointSet points = set.points;
    auto none = parse_attribute_list("none");
    ASSERT_TRUE(none.has_value());
    ASSERT_TRUE(transfer_attributes(cube.mesh, cube.attributes, *none, points).has_value());
    EXPECT_TRUE(points.source_faces.empty() && points.barycentrics.empty());
    EXPECT_TRUE(points.colors.empty() && points.texcoords.empty() && points.materials.empty());
    EXPECT_EQ(points.positions, set.points.positions);
  }
  {
    PointSet points = set.points;
    auto some = parse_attribute_list("color,face");
    ASSERT_TRUE(some.has_value());
    ASSERT_TRUE(transfer_attributes(cube.mesh, cube.attributes, *some, points).has_value());
    EXPECT_EQ(points.colors.size(), points.size());
    EXPECT_EQ(points.source_faces, set.points.source_faces);
    EXPECT_TRUE(points.texcoords.empty() && points.materials.empty());
  }
  {
    // Asked for explicitly, an attribute the input lacks is an error naming it.
    PointSet points = set.points;
    SurfaceAttributes bare;
    auto uv = parse_attribute_list("uv");
    ASSERT_TRUE(uv.has_value());
    auto result = transfer_attributes(cube.mesh, bare, *uv, points);
    ASSERT_FALSE(result.has_value());
    EXPECT_NE(result.error().message.find("uv"), std::string::npos);
    // Under auto it is skipped: face only.
    ASSERT_TRUE(transfer_attributes(cube.mesh, bare, {}, points).has_value());
    EXPECT_TRUE(points.colors.empty());
    EXPECT_EQ(points.source_faces.size(), points.size());
  }
  {
    // Same input, same bytes.
    PointSet a = set.points, b = set.points;
    ASSERT_TRUE(transfer_attributes(cube.mesh, cube.attributes, {}, a).has_value());
    ASSERT_TRUE(transfer_attributes(cube.mesh, cube.attributes, {}, b).has_value());
    EXPECT_EQ(a.colors, b.colors);
    EXPECT_EQ(a.texcoords, b.texcoords);
  }
}

TEST(AttributeList, Grammar) {
  EXPECT_TRUE(parse_attribute_list("auto")->automatic);
  EXPECT_EQ(to_string(*parse_attribute_list("none")), "none");
  EXPECT_EQ(to_string(*parse_attribute_list("all")), "face,uv,color,material");
  EXPECT_EQ(to_string(*parse_attribute_list("material,uv")), "uv,material");
  for (const char* bad : {"", "colour", "uv,,color", "uv,uv", "face,", "UV", " uv"}) {
    auto parsed = parse_attribute_list(bad);
    ASSERT_FALSE(parsed.has_value()) << bad;
    EXPECT_EQ(parsed.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(parsed.error().message.find("attributes"), std::string::npos);
  }
}

TEST(Srgb, RoundTripAndKnownValues) {
  for (int v = 0; v < 256; ++v) {
    const float encoded = v / 255.0f;
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(encoded)), encoded, 2e-6f) << v;
    EXPECT_EQ(static_cast<int>(std::lround(255.0f * linear_to_srgb(srgb_to_linear(encoded)))), v);
  }
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404f, 1e-4f);
  EXPECT_NEAR(srgb_to_linear(0.04f), 0.04f / 12.92f, 1e-7f);  // the linear segment
  EXPECT_EQ(srgb_to_linear(0.0f), 0.0f);
  EXPECT_NEAR(srgb_to_linear(1.0f), 1.0f, 1e-6f);
}

TEST(TextureLookup, WrapModes) {
  using detail::wrap_texel;
  EXPECT_EQ(wrap_texel(-1, 4, TextureWrap::kRepeat), 3);
  EXPECT_EQ(wrap_texel(9, 4, TextureWrap::kRepeat), 1);
  EXPECT_EQ(wrap_texel(-1, 4, TextureWrap::kClampToEdge), 0);
  EXPECT_EQ(wrap_texel(9, 4, TextureWrap::kClampToEdge), 3);
  // Mirrored: 0 1 2 3 3 2 1 0 0 1 ...
  const int expected[] = {0, 1, 2, 3, 3, 2, 1, 0, 0, 1};
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(wrap_texel(i, 4, TextureWrap::kMirroredRepeat), expected[i]);
  EXPECT_EQ(wrap_texel(-1, 4, TextureWrap::kMirroredRepeat), 0);
  EXPECT_EQ(wrap_texel(-5, 4, TextureWrap::kMirroredRepeat), 3);
}

TEST(TextureLookup, TransformFollowsTheExtensionsExample) {
  // offset (0, 1), rotation pi/2, scale 0.5: the lower-left quadrant, turned clockwise.
  TextureTransform transform;
  transform.offset = {0.0f, 1.0f};
  transform.rotation = static_cast<float>(M_PI / 2);
  transform.scale = {0.5f, 0.5f};
  for (const Eigen::Vector2f uv : {Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0),
                                   Eigen::Vector2f(0, 1), Eigen::Vector2f(1, 1)}) {
    const Eigen::Vector2f t = detail::transformed_uv(transform, uv);
    EXPECT_GE(t.x(), -1e-6f);
    EXPECT_LE(t.x(), 0.5f + 1e-6f);
    EXPECT_GE(t.y(), 0.5f - 1e-6f);
    EXPECT_LE(t.y(), 1.0f + 1e-6f);
  }
  // The image's top edge (v = 0) lands on the quadrant's left edge (u' = 0).
  EXPECT_NEAR(detail::transformed_uv(transform, {0.7f, 0.0f}).x(), 0.0f, 1e-6f);
  // Identity by default.
  EXPECT_EQ(detail::transformed_uv({}, {0.3f, 0.9f}), Eigen::Vector2f(0.3f, 0.9f));
}

TEST(TextureLookup, BilinearBetweenTexelCentres) {
  Image image;
  image.width = 2;
  image.height = 1;
  image.rgba = {0, 0, 0, 0, 255, 255, 255, 255};
  detail::LinearImage linear(image);
  TextureSampler clamp;
  clamp.wrap_s = clamp.wrap_t = TextureWrap::kClampToEdge;
  // Halfway between the two texel centres (u = 0.25 and 0.75): half of each, in linear.
  EXPECT_NEAR(linear.lookup({0.5f, 0.5f}, clamp)[0], 0.5f, 1e-6f);
  EXPECT_NEAR(linear.lookup({0.25f, 0.5f}, clamp)[0], 0.0f, 1e-6f);
  EXPECT_NEAR(linear.lookup({0.9f, 0.5f}, clamp)[3], 1.0f, 1e-6f);
  // Nearest: u = 1 exactly reads the last texel whatever the wrap mode.
  TextureSampler nearest;
  nearest.mag = TextureFilter::kNearest;
  EXPECT_EQ(linear.lookup({1.0f, 0.5f}, nearest)[0], 1.0f);
  EXPECT_EQ(linear.lookup({0.0f, 0.5f}, nearest)[0], 0.0f);
  // Repeat wraps the left neighbour of texel 0 to texel 1.
  TextureSampler repeat;
  EXPECT_NEAR(linear.lookup({0.0f, 0.5f}, repeat)[0], 0.5f, 1e-6f);
}

}  // namespace
}  // namespace bluedart::core
