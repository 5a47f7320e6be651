#pragma once
// Strict reading of JSON objects: every field typed and range-checked, unknown fields rejected,
// messages naming the full field path ("result.count"). Private to proto.

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::proto::detail {

/// Reads the fields of one JSON object. The first failure is kept; later calls are no-ops, so a
/// parser reads all fields then asks `finish()` once.
class ObjectReader {
 public:
  /// `path` prefixes field names in messages ("" at the top level).
  ObjectReader(const nlohmann::json& json, std::string path);

  /// Each getter returns the value, or nullopt when absent (and `required` sets an error) or
  /// invalid (error set). Integers must be integral JSON numbers within [min, max].
  std::optional<std::uint64_t> get_uint(std::string_view name, bool required, std::uint64_t min = 0,
                                        std::uint64_t max = UINT64_MAX);
  std::optional<std::int64_t> get_int(std::string_view name, bool required, std::int64_t min,
                                      std::int64_t max);
  std::optional<double> get_number(std::string_view name, bool required, double min = -1e308,
                                   double max = 1e308);
  std::optional<bool> get_bool(std::string_view name, bool required);
  std::optional<std::string> get_string(std::string_view name, bool required);
  std::optional<std::vector<double>> get_numbers(std::string_view name, bool required);
  /// A nested object (or null when `nullable` and the value is null: returns nullptr).
  const nlohmann::json* get_object(std::string_view name, bool required, bool nullable = false);

  /// Counts `name` as read (for fields the caller decodes itself).
  void mark_seen(std::string_view name) { seen_.emplace(name); }
  /// Records an error for `name` with `what` ("expected ..., got ...").
  void fail(std::string_view name, const std::string& what);
  /// Full path of a field for messages.
  std::string field(std::string_view name) const;
  bool ok() const { return !error_.has_value(); }

  /// Checks that no unknown field was present; returns the first error if any.
  Result<void> finish();

 private:
  const nlohmann::json* find(std::string_view name, bool required);

  const nlohmann::json& json_;
  std::string path_;
  std::set<std::string, std::less<>> seen_;
  std::optional<Error> error_;
};

/// Short rendering of a JSON value for messages (truncated to ~40 characters).
std::string describe(const nlohmann::json& value);

/// Error unless `json` is an object; names `path` ("" = "the document").
Result<void> require_object(const nlohmann::json& json, std::string_view path);

}  // namespace bluedart::proto::detail
