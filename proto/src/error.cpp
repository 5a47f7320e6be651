#include "bluedart/proto/error.h"

#include <nlohmann/json.hpp>

#include "bluedart/proto/utf8.h"
#include "json_reader.h"

namespace bluedart::proto {

std::string to_text(const nlohmann::json& json) {
  return json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json to_json(const Error& error) {
  return nlohmann::json{{"code", error.code}, {"message", valid_utf8(error.message)}};
}

Result<Error> error_from_json(const nlohmann::json& json) {
  detail::ObjectReader reader(json, "error");
  Error error;
  error.code = reader.get_string("code", true).value_or("");
  error.message = reader.get_string("message", true).value_or("");
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  return error;
}

std::string error_body(const Error& error) {
  return to_text(nlohmann::json{{"error", to_json(error)}});
}

Result<Error> parse_error_body(std::string_view body) {
  const nlohmann::json json = nlohmann::json::parse(body, nullptr, false);
  if (json.is_discarded()) {
    return make_error(error_code::kInvalidArgument, "error body is not JSON");
  }
  detail::ObjectReader reader(json, "");
  const nlohmann::json* inner = reader.get_object("error", true);
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  return error_from_json(*inner);
}

}  // namespace bluedart::proto
