#include "auth.h"

#include <algorithm>
#include <cctype>
#include <fstream>

namespace bluedart::server::detail {

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Every byte of the longer string is visited whatever the contents; the lengths leak, the
  // position of the first difference does not.
  const std::size_t length = std::max(a.size(), b.size());
  unsigned difference = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < length; ++i) {
    const unsigned char left = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char right = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    difference |= static_cast<unsigned>(left ^ right);
  }
  return difference == 0;
}

std::expected<std::size_t, std::string> TokenSet::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected("cannot read the token file '" + path + "'");
  auto tokens = std::make_shared<std::vector<std::string>>();
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto last = line.find_last_not_of(" \t\r");
    std::string token = line.substr(first, last - first + 1);
    for (const char c : token) {
      if (static_cast<unsigned char>(c) <= ' ' || c == 0x7f) {
        return std::unexpected("token file '" + path + "' line " + std::to_string(number) +
                               ": a token may not contain blanks or control characters");
      }
    }
    tokens->push_back(std::move(token));
  }
  if (in.bad()) return std::unexpected("cannot read the token file '" + path + "'");
  if (tokens->empty()) {
    return std::unexpected("token file '" + path + "' holds no token (one per line)");
  }
  const std::size_t count = tokens->size();
  const std::lock_guard lock(mutex_);
  tokens_ = std::move(tokens);
  return count;
}

bool TokenSet::accepts(std::string_view authorization) const {
  constexpr std::string_view kScheme = "Bearer ";
  if (authorization.size() <= kScheme.size()) return false;
  // The scheme is case-insensitive (RFC 9110 11.1).
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) !=
        std::tolower(static_cast<unsigned char>(kScheme[i]))) {
      return false;
    }
  }
  const std::string_view given = authorization.substr(kScheme.size());
  std::shared_ptr<const std::vector<std::string>> tokens;
  {
    const std::lock_guard lock(mutex_);
    tokens = tokens_;
  }
  bool accepted = false;
  for (const std::string& token : *tokens) accepted |= constant_time_equal(given, token);
  return accepted;
}

}  // namespace bluedart::server::detail
