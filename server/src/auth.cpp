#include "auth.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <set>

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

bool is_tenant_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  if (!std::isalnum(static_cast<unsigned char>(name.front()))) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t basis) {
  std::uint64_t hash = basis;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  return hash;
}

std::expected<std::size_t, std::string> TokenSet::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected("cannot read the token file '" + path + "'");
  auto tokens = std::make_shared<std::vector<NamedToken>>();
  std::set<std::string> seen;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = "token file '" + path + "' line " + std::to_string(number);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto last = line.find_last_not_of(" \t\r");
    const std::string text = line.substr(first, last - first + 1);
    std::vector<std::string> fields;
    std::size_t at = 0;
    while (at < text.size()) {
      const std::size_t end = text.find_first_of(" \t", at);
      fields.push_back(text.substr(at, end == std::string::npos ? std::string::npos : end - at));
      if (end == std::string::npos) break;
      at = text.find_first_not_of(" \t", end);
    }
    for (const std::string& field : fields) {
      for (const char c : field) {
        if (static_cast<unsigned char>(c) < ' ' || c == 0x7f) {
          return std::unexpected(where + ": a token may not contain control characters");
        }
      }
    }
    if (fields.size() > 2) {
      return std::unexpected(where + ": expected TOKEN or NAME TOKEN, found " +
                             std::to_string(fields.size()) + " fields");
    }
    NamedToken named;
    named.token = fields.back();
    if (fields.size() == 2) {
      named.name = fields.front();
      if (!is_tenant_name(named.name)) {
        return std::unexpected(where +
                               ": the name must be 1 to 64 of A-Z a-z 0-9 . _ - "
                               "starting with a letter or digit");
      }
    } else {
      char hex[17];
      std::snprintf(hex, sizeof hex, "%016llx",
                    static_cast<unsigned long long>(fnv1a64(named.token)));
      named.name = "token-" + std::string(hex, 12);
    }
    if (!seen.insert(named.token).second) {
      return std::unexpected(where + ": this token is listed twice");
    }
    tokens->push_back(std::move(named));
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

std::optional<std::string> TokenSet::identify(std::string_view authorization) const {
  constexpr std::string_view kScheme = "Bearer ";
  if (authorization.size() <= kScheme.size()) return std::nullopt;
  // The scheme is case-insensitive (RFC 9110 11.1).
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) !=
        std::tolower(static_cast<unsigned char>(kScheme[i]))) {
      return std::nullopt;
    }
  }
  const std::string_view given = authorization.substr(kScheme.size());
  std::shared_ptr<const std::vector<NamedToken>> tokens;
  {
    const std::lock_guard lock(mutex_);
    tokens = tokens_;
  }
  // Every token is compared; the match is remembered, not returned early.
  const NamedToken* match = nullptr;
  for (const NamedToken& token : *tokens) {
    if (constant_time_equal(given, token.token)) match = &token;
  }
  if (match == nullptr) return std::nullopt;
  return match->name;
}

}  // namespace bluedart::server::detail
