#pragma once
// Small helpers shared by the text readers (OBJ, OFF, XYZ, ASCII PLY): line iteration with
// line numbers, whitespace tokens, strict number parsing, and quoting of bad tokens for error
// messages. Private to core/src/io.

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

#include "bluedart/core/error.h"

namespace bluedart::core::io::detail {

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Splits bytes into lines ('\n', with a trailing '\r' removed); counts lines from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view bytes) : bytes_(bytes) {}

  bool next(std::string_view& line) {
    if (position_ >= bytes_.size()) return false;
    const std::size_t end = bytes_.find('\n', position_);
    const std::size_t stop = end == std::string_view::npos ? bytes_.size() : end;
    line = bytes_.substr(position_, stop - position_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    position_ = stop + 1;
    ++line_number_;
    return true;
  }
  std::size_t line_number() const { return line_number_; }
  // Byte offset just after the last line returned.
  std::size_t position() const { return position_ > bytes_.size() ? bytes_.size() : position_; }

 private:
  std::string_view bytes_;
  std::size_t position_ = 0;
  std::size_t line_number_ = 0;
};

// Next whitespace-separated token of `rest` (consumed from it); empty at the end.
inline std::string_view next_token(std::string_view& rest) {
  std::size_t begin = 0;
  while (begin < rest.size() && is_space(rest[begin])) ++begin;
  std::size_t end = begin;
  while (end < rest.size() && !is_space(rest[end])) ++end;
  const std::string_view token = rest.substr(begin, end - begin);
  rest.remove_prefix(end);
  return token;
}

// Parses the whole token as a double ("1e-3", "+2", "nan" and "inf" included).
inline bool parse_double(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  return error == std::errc{} && end == token.data() + token.size();
}

// Parses the whole token as a signed 64-bit integer.
inline bool parse_int64(std::string_view token, std::int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  return error == std::errc{} && end == token.data() + token.size();
}

// A token for an error message: at most 40 characters, non-printable bytes as \xNN.
inline std::string quote(std::string_view token) {
  std::string out = "'";
  const std::size_t shown = token.size() > 40 ? 40 : token.size();
  for (std::size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (shown < token.size()) out += "...";
  out += "'";
  return out;
}

// A number for an error message, shortest form ("7", "0.25", "nan").
inline std::string format_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

inline std::unexpected<Error> line_error(std::string_view format, std::size_t line,
                                         const std::string& message) {
  return make_error(ErrorCode::kBadInput,
                    std::string(format) + " line " + std::to_string(line) + ": " + message);
}

inline std::unexpected<Error> limit_error(std::string_view limit, std::size_t value,
                                          std::string_view what) {
  return make_error(ErrorCode::kLimitExceeded, std::string(what) + " exceeds " +
                                                   std::string(limit) + " = " +
                                                   std::to_string(value));
}

}  // namespace bluedart::core::io::detail
