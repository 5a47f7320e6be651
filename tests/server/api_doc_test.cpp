// proto/API.md against the server: the documented endpoints are exactly the registered routes
// (same order), and every query parameter, error code and metric series is documented.

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "bluedart/client/client.h"
#include "bluedart/proto/error.h"
#include "bluedart/proto/options.h"
#include "bluedart/server/service.h"
#include "fake_engine.h"

namespace bluedart::server {
namespace {

std::string api_document() {
  std::ifstream in(BLUEDART_API_DOC);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The text of the section under "### `POST /v1/jobs`" up to the next "### ".
std::string section(const std::string& doc, const std::string& heading) {
  const auto start = doc.find(heading);
  if (start == std::string::npos) return "";
  const auto end = doc.find("\n### ", start + heading.size());
  return doc.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

TEST(ApiDocument, EndpointsAreExactlyTheRegisteredRoutes) {
  const std::string doc = api_document();
  ASSERT_FALSE(doc.empty()) << "cannot read " << BLUEDART_API_DOC;
  const std::regex heading(R"(^### `(GET|POST|PUT|PATCH|DELETE) (\S+)`\s*$)");
  std::vector<std::string> documented;
  std::istringstream lines(doc);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_match(line, match, heading)) documented.push_back(match[1].str() + " " + match[2].str());
  }
  std::vector<std::string> registered;
  for (const Route& route : routes()) registered.push_back(route.method + " " + route.path);
  EXPECT_EQ(documented, registered);
}

TEST(ApiDocument, EverySubmitParameterIsDocumented) {
  const std::string submit = section(api_document(), "### `POST /v1/jobs`");
  ASSERT_FALSE(submit.empty());
  for (const std::string_view name : proto::sample_option_names()) {
    EXPECT_NE(submit.find("| `" + std::string(name) + "` |"), std::string::npos) << name;
  }
}

TEST(ApiDocument, EveryErrorCodeIsDocumented) {
  const std::string doc = api_document();
  namespace code = proto::error_code;
  for (const std::string_view name :
       {code::kInvalidArgument, code::kNotFound, code::kConflict, code::kGone,
        code::kLengthRequired, code::kPayloadTooLarge, code::kUnsupported, code::kBadInput,
        code::kLimitExceeded, code::kQueueFull, code::kDraining, code::kInternal,
        code::kCancelled, code::kTimeout, code::kUnauthorized, code::kUnavailable,
        code::kAttemptsExhausted}) {
    EXPECT_NE(doc.find("| `" + std::string(name) + "` |"), std::string::npos) << name;
  }
}

TEST(ApiDocument, EveryMetricSeriesIsDocumented) {
  testing::FakeControl control;
  ServerConfig config;
  config.port = 0;
  config.workers = 1;
  config.access_log = false;
  auto service = Service::start(config, testing::fake_engine(control));
  ASSERT_TRUE(service.has_value()) << service.error();
  client::ClientOptions options;
  options.server_url = "http://127.0.0.1:" + std::to_string((*service)->port());
  const auto metrics = client::Client(options).metrics();
  ASSERT_TRUE(metrics.has_value());
  const std::string doc = section(api_document(), "### `GET /metrics`");
  const std::regex type_line(R"(^# TYPE (\S+) \S+$)");
  std::istringstream lines(*metrics);
  int series = 0;
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (!std::regex_match(line, match, type_line)) continue;
    ++series;
    EXPECT_NE(doc.find("`" + match[1].str()), std::string::npos) << match[1].str();
  }
  EXPECT_GT(series, 5);
}

}  // namespace
}  // namespace bluedart::server
