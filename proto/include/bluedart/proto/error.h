#pragma once
/// \file The error shape of the API: `{"error": {"code": "...", "message": "..."}}`, the closed
/// set of codes a client can meet, and the Result type of every proto parser.

#include <expected>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json_fwd.hpp>

namespace bluedart::proto {

/// Stable error codes of the wire contract (the `code` field). Each is documented in
/// proto/openapi.yaml (schema ErrorCode) with the HTTP status that carries it.
namespace error_code {
inline constexpr std::string_view kInvalidArgument = "invalid_argument";   ///< 400: an option
inline constexpr std::string_view kNotFound = "not_found";                 ///< 404
inline constexpr std::string_view kConflict = "conflict";                  ///< 409: wrong state
inline constexpr std::string_view kGone = "gone";                          ///< 410: expired
inline constexpr std::string_view kLengthRequired = "length_required";     ///< 411
inline constexpr std::string_view kPayloadTooLarge = "payload_too_large";  ///< 413
/// 415: an input format or coding; 422: a result format the job's `output` cannot take.
inline constexpr std::string_view kUnsupported = "unsupported";
inline constexpr std::string_view kBadInput = "bad_input";                       ///< 422: the mesh
inline constexpr std::string_view kLimitExceeded = "limit_exceeded";             ///< 422: a limit
inline constexpr std::string_view kQueueFull = "queue_full";                     ///< 429
inline constexpr std::string_view kDraining = "draining";                        ///< 503
inline constexpr std::string_view kTooManyConnections = "too_many_connections";  ///< 503
inline constexpr std::string_view kInternal = "internal";                        ///< 500
inline constexpr std::string_view kCancelled = "cancelled";                      ///< job error only
inline constexpr std::string_view kTimeout = "timeout";                          ///< 408; job error
inline constexpr std::string_view kUnauthorized = "unauthorized";  ///< 401: bearer token
inline constexpr std::string_view kUnavailable = "unavailable";    ///< 503: job store down
inline constexpr std::string_view kAttemptsExhausted = "attempts_exhausted";  ///< job error only
inline constexpr std::string_view kTenantLimit = "tenant_limit";  ///< 429: --tenant-max-active
/// 422: an Idempotency-Key reused with another body or options.
inline constexpr std::string_view kIdempotencyMismatch = "idempotency_mismatch";
}  // namespace error_code

/// An API error: a code from `error_code` and a message naming the field and the bad value.
struct Error {
  std::string code;
  std::string message;

  friend bool operator==(const Error&, const Error&) = default;
};

/// Result of a proto parser or of a client call's decoding step.
template <class T>
using Result = std::expected<T, Error>;

/// Shorthand for `return make_error(error_code::kInvalidArgument, "field 'x': ...")`.
inline std::unexpected<Error> make_error(std::string_view code, std::string message) {
  return std::unexpected<Error>(Error{std::string(code), std::move(message)});
}

/// Compact JSON text of `json`; invalid UTF-8 in strings is replaced, never thrown.
std::string to_text(const nlohmann::json& json);

/// `{"code": ..., "message": ...}` (the inner object); the message made valid UTF-8.
nlohmann::json to_json(const Error& error);
/// Reads the inner object; unknown fields and wrong types are errors naming the field.
Result<Error> error_from_json(const nlohmann::json& json);

/// The whole error body text: `{"error":{"code":"...","message":"..."}}`.
std::string error_body(const Error& error);
/// Decodes an error body text. Errors (kInvalidArgument) when it is not JSON of that shape.
Result<Error> parse_error_body(std::string_view body);

}  // namespace bluedart::proto
