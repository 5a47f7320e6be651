// The `attributes` option end to end with the real core engine: a textured quad (a glTF the
// test builds, with an embedded PNG whose left half is red and right half blue) submitted with
// auto, none and uv,color comes back carrying exactly those attributes in every format, each
// sample's colour the texel under it; bad lists are refused naming the parameter; the Redis
// store gives the same bytes as the embedded one.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"
#include "redis_server.h"
#include "textured_quad.h"

namespace bluedart::server {
namespace {

using testing::kTexels;
using testing::textured_quad_glb;

// The JSON chunk of a GLB (the points' file), or null.
nlohmann::json glb_json(const std::string& glb) {
  if (glb.size() < 20 || glb.compare(0, 4, "glTF") != 0) return nullptr;
  std::uint32_t length = 0;
  std::memcpy(&length, glb.data() + 12, 4);
  if (20 + std::size_t{length} > glb.size()) return nullptr;
  return nlohmann::json::parse(glb.substr(20, length), nullptr, false);
}

// The value of `key` in the document's extras (where run parameters go), or null.
nlohmann::json extras_value(const nlohmann::json& json, const std::string& key) {
  if (!json.is_object() || !json.contains("extras") || !json["extras"].contains(key))
    return nullptr;
  return json["extras"][key];
}

// --- expectations ---------------------------------------------------------------------------

struct Carried {
  bool face, uv, color, material;
};

void expect_carries(const core::PointSet& points, Carried expected, const std::string& what) {
  ASSERT_GT(points.size(), 100u) << what;
  EXPECT_EQ(points.source_faces.size(), expected.face ? points.size() : 0) << what;
  EXPECT_EQ(points.barycentrics.size(), expected.face ? points.size() : 0) << what;
  EXPECT_EQ(points.texcoords.size(), expected.uv ? points.size() : 0) << what;
  EXPECT_EQ(points.colors.size(), expected.color ? points.size() : 0) << what;
  EXPECT_EQ(points.materials.size(), expected.material ? points.size() : 0) << what;
}

// Every sample's colour is the texel under it: red left of x = 0.5, blue right of it (points
// within half a texel of the edge are left out: NEAREST picks either there).
void expect_texel_colours(const core::PointSet& points, const std::string& what) {
  ASSERT_EQ(points.colors.size(), points.size()) << what;
  std::size_t red = 0;
  std::size_t blue = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = points.positions[i].x();
    if (std::abs(x - 0.5) < 0.5 / kTexels) continue;
    const Eigen::Vector4f expected =
        x < 0.5 ? Eigen::Vector4f(1, 0, 0, 1) : Eigen::Vector4f(0, 0, 1, 1);
    ASSERT_LT((points.colors[i] - expected).cwiseAbs().maxCoeff(), 2e-3)
        << what << ": point " << i << " at x = " << x << " has colour "
        << points.colors[i].transpose();
    (x < 0.5 ? red : blue) += 1;
  }
  EXPECT_GT(red, points.size() / 4) << what;
  EXPECT_GT(blue, points.size() / 4) << what;
}

void expect_uv_is_position(const core::PointSet& points, const std::string& what) {
  ASSERT_EQ(points.texcoords.size(), points.size()) << what;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_NEAR(points.texcoords[i].x(), points.positions[i].x(), 1e-5) << what << " point " << i;
    ASSERT_NEAR(points.texcoords[i].y(), 1 - points.positions[i].y(), 1e-5)
        << what << " point " << i;
  }
}

class AttributesTest : public ::testing::Test {
 protected:
  void start(ServerConfig config = {}) {
    config.host = "127.0.0.1";
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    auto service = Service::start(config);
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
  }
  void TearDown() override {
    if (service_) service_->stop();
  }
  client::Client make_client() const {
    return client::Client(testing::recorded_client_options(service_->port()));
  }

  // Submits and waits; the finished status (state checked by the caller).
  proto::JobStatus run(client::Client& client, std::string_view bytes,
                       const proto::SampleOptions& options) {
    const auto submitted = client.submit(bytes, options);
    EXPECT_TRUE(submitted.has_value()) << (submitted ? "" : submitted.error().describe());
    if (!submitted) return {};
    const auto done = client.wait(submitted->id);
    EXPECT_TRUE(done.has_value());
    return done.value_or(proto::JobStatus{});
  }

  core::PointSet fetch(client::Client& client, const std::string& id, proto::PointFormat format,
                       std::string* bytes = nullptr) {
    const auto encoded = client.fetch_points(id, format);
    EXPECT_TRUE(encoded.has_value()) << (encoded ? "" : encoded.error().describe());
    if (!encoded) return {};
    if (bytes != nullptr) *bytes = *encoded;
    auto points = core::io::read_points(*encoded);
    EXPECT_TRUE(points.has_value()) << (points ? "" : points.error().message);
    return points.value_or(core::PointSet{});
  }

  std::unique_ptr<Service> service_;
};

proto::SampleOptions quad_options(const std::string& attributes) {
  proto::SampleOptions options;
  options.samples = 400;
  options.seed = 5;
  options.attributes = attributes;
  return options;
}

TEST_F(AttributesTest, TexturedQuadCarriesWhatWasAskedInEveryFormat) {
  start();
  client::Client client = make_client();
  const std::string glb = textured_quad_glb();
  struct Case {
    std::string attributes;
    Carried carried;
    std::vector<std::string> written;
  };
  const Case cases[] = {
      {"auto", {true, true, true, true}, {"face", "uv", "color", "material"}},
      {"none", {false, false, false, false}, {}},
      {"uv,color", {false, true, true, false}, {"uv", "color"}},
  };
  std::vector<Eigen::Vector3d> first_positions;
  for (const Case& c : cases) {
    const proto::JobStatus done = run(client, glb, quad_options(c.attributes));
    ASSERT_EQ(done.state, proto::JobState::kSucceeded)
        << c.attributes << ": " << (done.error ? done.error->message : std::string());
    EXPECT_EQ(done.options.attributes, c.attributes);
    ASSERT_TRUE(done.result.has_value());
    EXPECT_EQ(done.result->attributes, c.written) << c.attributes;
    EXPECT_TRUE(done.result->warnings.empty()) << done.result->warnings.front();
    // Every sample of the quad reads the texture when colour is written, none otherwise.
    EXPECT_EQ(done.result->texture_lookups, c.carried.color ? done.result->count : 0u)
        << c.attributes;

    for (const proto::PointFormat format :
         {proto::PointFormat::kGlb, proto::PointFormat::kPly, proto::PointFormat::kDraco}) {
      const std::string what = c.attributes + " as " + std::string(proto::to_string(format));
      std::string bytes;
      const core::PointSet points = fetch(client, done.id, format, &bytes);
      expect_carries(points, c.carried, what);
      if (c.carried.color) expect_texel_colours(points, what);
      if (c.carried.uv) expect_uv_is_position(points, what);
      if (c.carried.face && points.source_faces.size() == points.size() &&
          points.materials.size() == points.size()) {
        for (std::size_t i = 0; i < points.size(); ++i) {
          ASSERT_LT(points.source_faces[i], 2u) << what;
          EXPECT_EQ(points.materials[i], 0u) << what;
        }
      }
      if (format == proto::PointFormat::kGlb) {
        const nlohmann::json json = glb_json(bytes);
        ASSERT_FALSE(json.is_discarded() || json.is_null()) << what;
        EXPECT_EQ(extras_value(json, "attributes"), nlohmann::json(c.written)) << what;
        // _FACE maps back to the primitive: one run of both triangles, node 0, mesh 0, prim 0.
        EXPECT_EQ(extras_value(json, "source_triangles"),
                  c.carried.face ? nlohmann::json::parse("[[0, 2, 0, 0, 0]]") : nullptr)
            << what;
      }
      // Attributes never move a sample: same seed, same positions whatever is written.
      if (first_positions.empty()) first_positions = points.positions;
      EXPECT_EQ(points.positions, first_positions) << what;
    }
  }
}

TEST_F(AttributesTest, BadListsAreRefusedNamingTheParameter) {
  start();
  client::Client client = make_client();
  const std::string glb = textured_quad_glb();
  const std::pair<std::string, std::string> malformed[] = {
      {"uv,bogus", "'bogus'"}, {"uv,uv", "twice"}, {"", "empty item"}, {"auto,face", "alone"}};
  for (const auto& [list, expected] : malformed) {
    const auto answer = client.submit(glb, quad_options(list));
    ASSERT_FALSE(answer.has_value()) << "'" << list << "' was accepted";
    EXPECT_EQ(answer.error().http_status, 400) << list;
    EXPECT_EQ(answer.error().error.code, proto::error_code::kInvalidArgument) << list;
    EXPECT_NE(answer.error().error.message.find("parameter 'attributes'"), std::string::npos)
        << answer.error().error.message;
    EXPECT_NE(answer.error().error.message.find(expected), std::string::npos)
        << answer.error().error.message;
  }
  // Well-formed, but the input does not have it: an OBJ cube has no UVs and no colours.
  const std::string cube = core::io::write_mesh_obj(core::make_shape("cube", 4).value());
  const auto refused = client.submit(cube, quad_options("face,uv"));
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().http_status, 422);
  EXPECT_EQ(refused.error().error.code, proto::error_code::kBadInput);
  EXPECT_NE(refused.error().error.message.find("parameter 'attributes': 'uv'"), std::string::npos)
      << refused.error().error.message;
  // What it has is given, by default and when asked for by name.
  const proto::JobStatus face = run(client, cube, quad_options("face"));
  ASSERT_EQ(face.state, proto::JobState::kSucceeded);
  EXPECT_EQ(face.result->attributes, std::vector<std::string>{"face"});
  const proto::JobStatus automatic = run(client, cube, quad_options("auto"));
  ASSERT_EQ(automatic.state, proto::JobState::kSucceeded);
  EXPECT_EQ(automatic.result->attributes, std::vector<std::string>{"face"});
}

TEST_F(AttributesTest, ImagesOverThePixelLimitFallBackToTheFactorWithAWarning) {
  ServerConfig config;
  config.max_image_pixels = kTexels * kTexels - 1;  // the quad's texture is one pixel over
  start(config);
  client::Client client = make_client();
  const proto::JobStatus done = run(client, textured_quad_glb(), quad_options("auto"));
  ASSERT_EQ(done.state, proto::JobState::kSucceeded)
      << (done.error ? done.error->message : std::string());
  ASSERT_FALSE(done.result->warnings.empty());
  EXPECT_NE(done.result->warnings.front().find("image 0"), std::string::npos)
      << done.result->warnings.front();
  EXPECT_EQ(done.result->texture_lookups, 0u);
}

TEST_F(AttributesTest, RedisStoreGivesTheEmbeddedStoresBytes) {
  testing::RedisServer redis;
  if (!redis.start()) GTEST_SKIP() << "redis-server did not start (scripts/install-deps.sh)";
  const std::string glb = textured_quad_glb();
  const proto::SampleOptions options = quad_options("uv,color");

  start();
  client::Client embedded = make_client();
  const proto::JobStatus reference = run(embedded, glb, options);
  ASSERT_EQ(reference.state, proto::JobState::kSucceeded);
  const auto expected = embedded.fetch_points(reference.id);
  ASSERT_TRUE(expected.has_value());
  service_->stop();
  service_.reset();

  ServerConfig config;
  config.redis_url = redis.url();  // role all: API and worker in this process, jobs in Redis
  start(config);
  client::Client shared = make_client();
  const proto::JobStatus done = run(shared, glb, options);
  ASSERT_EQ(done.state, proto::JobState::kSucceeded)
      << (done.error ? done.error->message : std::string());
  EXPECT_EQ(done.result->attributes, (std::vector<std::string>{"uv", "color"}));
  const auto bytes = shared.fetch_points(done.id);
  ASSERT_TRUE(bytes.has_value());
  EXPECT_EQ(*bytes, *expected);
  const auto points = core::io::read_points(*bytes);
  ASSERT_TRUE(points.has_value());
  expect_carries(*points, {false, true, true, false}, "redis");
  expect_texel_colours(*points, "redis");
}

}  // namespace
}  // namespace bluedart::server
