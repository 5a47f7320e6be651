#pragma once
/// \file Error values shared by every bluedart module: a closed set of codes plus a message
/// that names the offending field or value. Expected failures are returned, never thrown.

#include <expected>
#include <string>
#include <string_view>
#include <utility>

namespace bluedart::core {

/// What kind of failure an Error reports. Closed set; the server maps each to an HTTP status
/// and the CLI to an exit code.
enum class ErrorCode {
  kInvalidArgument,  ///< an option is out of range or inconsistent (CLI exit 1, HTTP 400)
  kBadInput,         ///< the input bytes or mesh cannot be used (CLI exit 2, HTTP 422)
  kUnsupported,      ///< a format or extension we do not decode (CLI exit 2, HTTP 415)
  kLimitExceeded,    ///< an input or work limit was exceeded (CLI exit 2, HTTP 413/422)
  kIoError,          ///< a file could not be read or written (CLI exit 2 or 4)
  kCancelled,        ///< the caller's progress callback asked to stop
  kInternal,         ///< a bug or an exception from third-party code
};

/// Stable lower-case name of a code ("invalid_argument", "bad_input", ...).
std::string_view to_string(ErrorCode code);

/// A failure: its code and a human-readable message naming the field and the bad value.
struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
};

/// Result of an operation that can fail in an expected way.
template <class T>
using Result = std::expected<T, Error>;

/// Shorthand for `return make_error(ErrorCode::kBadInput, "...")`.
inline std::unexpected<Error> make_error(ErrorCode code, std::string message) {
  return std::unexpected<Error>(Error{code, std::move(message)});
}

}  // namespace bluedart::core
