// proto/openapi.yaml, as the server serves it at GET /openapi.json, against the server: the
// documented operations are exactly the registered routes (both ways), the submit parameters
// are exactly the accepted options, every error code and metric series is documented.

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "answer_log.h"
#include "bluedart/client/client.h"
#include "bluedart/proto/error.h"
#include "bluedart/proto/options.h"
#include "bluedart/server/service.h"
#include "fake_engine.h"

#include <httplib.h>  // after the core headers (TLS headers' macros upset Eigen otherwise)

namespace bluedart::server {
namespace {

class OpenApiDocument : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerConfig config;
    config.port = 0;
    config.workers = 1;
    config.access_log = false;
    auto service = Service::start(config, testing::fake_engine(control_));
    ASSERT_TRUE(service.has_value()) << service.error();
    service_ = std::move(*service);
    httplib::Client http("http://127.0.0.1:" + std::to_string(service_->port()));
    testing::record_answers_of(http);
    const auto answer = http.Get("/openapi.json");
    ASSERT_TRUE(answer);
    ASSERT_EQ(answer->status, 200);
    ASSERT_EQ(answer->get_header_value("Content-Type"), "application/json");
    doc_ = nlohmann::json::parse(answer->body, nullptr, false);
    ASSERT_FALSE(doc_.is_discarded()) << "GET /openapi.json is not JSON";
  }

  const nlohmann::json& operation(const std::string& path, const std::string& method) const {
    return doc_.at("paths").at(path).at(method);
  }

  testing::FakeControl control_;
  std::unique_ptr<Service> service_;
  nlohmann::json doc_;
};

TEST_F(OpenApiDocument, IsOpenApi31) {
  EXPECT_EQ(doc_.value("openapi", ""), "3.1.0");
  // Integers past 2^53 survive the YAML -> JSON step exactly (the seed's range).
  const auto& seed = operation("/v1/jobs", "post").at("parameters").at(1);
  ASSERT_EQ(seed.at("name"), "seed");
  EXPECT_EQ(seed.at("schema").at("maximum").get<std::uint64_t>(), 18446744073709551615ull);
}

TEST_F(OpenApiDocument, OperationsAreExactlyTheRegisteredRoutes) {
  std::set<std::string> documented;
  for (const auto& [path, item] : doc_.at("paths").items()) {
    for (const auto& [method, op] : item.items()) {
      if (method == "parameters") continue;
      std::string upper = method;
      std::transform(upper.begin(), upper.end(), upper.begin(), ::toupper);
      documented.insert(upper + " " + path);
    }
  }
  std::set<std::string> registered;
  for (const Route& route : routes()) registered.insert(route.method + " " + route.path);
  EXPECT_EQ(documented, registered);
}

TEST_F(OpenApiDocument, SubmitParametersAreExactlyTheAcceptedOptions) {
  std::set<std::string> documented;
  for (const auto& parameter : operation("/v1/jobs", "post").at("parameters")) {
    if (parameter.at("in") == "header") continue;  // Idempotency-Key
    EXPECT_EQ(parameter.at("in"), "query");
    documented.insert(parameter.at("name").get<std::string>());
  }
  std::set<std::string> accepted;
  for (const std::string_view name : proto::sample_option_names()) accepted.emplace(name);
  EXPECT_EQ(documented, accepted);
}

TEST_F(OpenApiDocument, ListingAndWaitParametersAreDocumented) {
  std::set<std::string> listing;
  for (const auto& parameter : operation("/v1/jobs", "get").at("parameters")) {
    listing.insert(parameter.at("name").get<std::string>());
  }
  EXPECT_EQ(listing, (std::set<std::string>{"state", "limit", "cursor"}));
  std::set<std::string> status;
  for (const auto& parameter : operation("/v1/jobs/{id}", "get").at("parameters")) {
    status.insert(parameter.at("name").get<std::string>());
  }
  EXPECT_EQ(status, (std::set<std::string>{"wait", "wait_ms"}));
  bool has_key = false;
  for (const auto& parameter : operation("/v1/jobs", "post").at("parameters")) {
    has_key |= parameter.at("name") == "Idempotency-Key" && parameter.at("in") == "header";
  }
  EXPECT_TRUE(has_key);
}

TEST_F(OpenApiDocument, EveryErrorCodeIsInTheErrorCodeEnum) {
  const auto& values = doc_.at("components").at("schemas").at("ErrorCode").at("enum");
  namespace code = proto::error_code;
  for (const std::string_view name : {code::kInvalidArgument, code::kNotFound,
                                      code::kConflict,        code::kGone,
                                      code::kLengthRequired,  code::kPayloadTooLarge,
                                      code::kUnsupported,     code::kBadInput,
                                      code::kLimitExceeded,   code::kQueueFull,
                                      code::kDraining,        code::kTooManyConnections,
                                      code::kInternal,        code::kCancelled,
                                      code::kTimeout,         code::kUnauthorized,
                                      code::kUnavailable,     code::kAttemptsExhausted,
                                      code::kTenantLimit,     code::kIdempotencyMismatch}) {
    EXPECT_NE(std::find(values.begin(), values.end(), std::string(name)), values.end()) << name;
  }
}

TEST_F(OpenApiDocument, EveryMetricSeriesIsDocumented) {
  client::Client client(testing::recorded_client_options(service_->port()));
  const auto metrics = client.metrics();
  ASSERT_TRUE(metrics.has_value());
  const std::string described = operation("/metrics", "get").at("description");
  const std::regex type_line(R"(^# TYPE (\S+) \S+$)");
  std::istringstream lines(*metrics);
  int series = 0;
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (!std::regex_match(line, match, type_line)) continue;
    ++series;
    EXPECT_NE(described.find("`" + match[1].str()), std::string::npos) << match[1].str();
  }
  EXPECT_GT(series, 5);
}

}  // namespace
}  // namespace bluedart::server
