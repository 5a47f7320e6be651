#include "json_reader.h"

#include <cmath>

namespace bluedart::proto::detail {

std::string describe(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

Result<void> require_object(const nlohmann::json& json, std::string_view path) {
  if (json.is_object()) return {};
  const std::string where = path.empty() ? "the document" : "field '" + std::string(path) + "'";
  return make_error(error_code::kInvalidArgument,
                    where + ": expected a JSON object, got " + describe(json));
}

ObjectReader::ObjectReader(const nlohmann::json& json, std::string path)
    : json_(json), path_(std::move(path)) {
  if (!json_.is_object()) {
    const std::string where = path_.empty() ? "the document" : "field '" + path_ + "'";
    error_ = Error{std::string(error_code::kInvalidArgument),
                   where + ": expected a JSON object, got " + describe(json_)};
  }
}

std::string ObjectReader::field(std::string_view name) const {
  return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
}

void ObjectReader::fail(std::string_view name, const std::string& what) {
  if (error_) return;
  error_ = Error{std::string(error_code::kInvalidArgument), "field '" + field(name) + "': " + what};
}

const nlohmann::json* ObjectReader::find(std::string_view name, bool required) {
  if (error_) return nullptr;
  seen_.emplace(name);
  const auto it = json_.find(std::string(name));
  if (it == json_.end()) {
    if (required) fail(name, "missing");
    return nullptr;
  }
  return &*it;
}

std::optional<std::uint64_t> ObjectReader::get_uint(std::string_view name, bool required,
                                                    std::uint64_t min, std::uint64_t max) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return std::nullopt;
  if (!value->is_number_integer() || (value->is_number_integer() && !value->is_number_unsigned() &&
                                      value->get<std::int64_t>() < 0)) {
    fail(name, "expected a non-negative integer, got " + describe(*value));
    return std::nullopt;
  }
  const auto number = value->get<std::uint64_t>();
  if (number < min || number > max) {
    fail(name, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                   std::to_string(number));
    return std::nullopt;
  }
  return number;
}

std::optional<std::int64_t> ObjectReader::get_int(std::string_view name, bool required,
                                                  std::int64_t min, std::int64_t max) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return std::nullopt;
  if (!value->is_number_integer() ||
      (value->is_number_unsigned() && value->get<std::uint64_t>() > INT64_MAX)) {
    fail(name, "expected an integer, got " + describe(*value));
    return std::nullopt;
  }
  const auto number = value->get<std::int64_t>();
  if (number < min || number > max) {
    fail(name, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                   std::to_string(number));
    return std::nullopt;
  }
  return number;
}

std::optional<double> ObjectReader::get_number(std::string_view name, bool required, double min,
                                               double max) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return std::nullopt;
  if (!value->is_number()) {
    fail(name, "expected a number, got " + describe(*value));
    return std::nullopt;
  }
  const auto number = value->get<double>();
  if (!std::isfinite(number) || number < min || number > max) {
    fail(name, "out of range, got " + describe(*value));
    return std::nullopt;
  }
  return number;
}

std::optional<bool> ObjectReader::get_bool(std::string_view name, bool required) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return std::nullopt;
  if (!value->is_boolean()) {
    fail(name, "expected true or false, got " + describe(*value));
    return std::nullopt;
  }
  return value->get<bool>();
}

std::optional<std::string> ObjectReader::get_string(std::string_view name, bool required) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return std::nullopt;
  if (!value->is_string()) {
    fail(name, "expected a string, got " + describe(*value));
    return std::nullopt;
  }
  return value->get<std::string>();
}

std::optional<std::vector<double>> ObjectReader::get_numbers(std::string_view name, bool required) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return std::nullopt;
  if (!value->is_array()) {
    fail(name, "expected an array of numbers, got " + describe(*value));
    return std::nullopt;
  }
  std::vector<double> numbers;
  numbers.reserve(value->size());
  for (std::size_t i = 0; i < value->size(); ++i) {
    const nlohmann::json& item = (*value)[i];
    if (!item.is_number() || !std::isfinite(item.get<double>())) {
      fail(std::string(name) + "[" + std::to_string(i) + "]",
           "expected a finite number, got " + describe(item));
      return std::nullopt;
    }
    numbers.push_back(item.get<double>());
  }
  return numbers;
}

const nlohmann::json* ObjectReader::get_object(std::string_view name, bool required,
                                               bool nullable) {
  const nlohmann::json* value = find(name, required);
  if (value == nullptr) return nullptr;
  if (nullable && value->is_null()) return nullptr;
  if (!value->is_object()) {
    fail(name, "expected a JSON object, got " + describe(*value));
    return nullptr;
  }
  return value;
}

Result<void> ObjectReader::finish() {
  if (error_) return std::unexpected(*error_);
  for (auto it = json_.begin(); it != json_.end(); ++it) {
    if (!seen_.contains(it.key())) {
      return make_error(error_code::kInvalidArgument,
                        "field '" + field(it.key()) + "': unknown field");
    }
  }
  return {};
}

}  // namespace bluedart::proto::detail
