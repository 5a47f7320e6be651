#pragma once
// Bearer tokens of the /v1/ API (--auth-token-file): the accepted set, loaded from a file of
// one token per line and replaced whole on reload (SIGHUP). Private to server.

#include <expected>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace bluedart::server::detail {

/// The accepted tokens. Thread-safe; a reload swaps the whole set at once.
class TokenSet {
 public:
  /// Reads `path`: one token per line; surrounding blanks, empty lines and lines starting with
  /// '#' are ignored. Errors (the set is left unchanged): the file cannot be read, holds no
  /// token, or a token contains a blank or a control character. Messages name the file and the
  /// line, never a token.
  std::expected<std::size_t, std::string> load(const std::string& path);
  /// True when `authorization` is "Bearer <token>" for an accepted token. Compares in time
  /// independent of where the given token differs from the accepted ones.
  bool accepts(std::string_view authorization) const;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const std::vector<std::string>> tokens_ =
      std::make_shared<const std::vector<std::string>>();
};

/// Compares two strings in time that depends on their lengths only.
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace bluedart::server::detail
