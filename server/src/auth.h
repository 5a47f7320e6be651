#pragma once
// Bearer tokens of the /v1/ API (--auth-token-file): the accepted set, loaded from a file of
// one token per line ("TOKEN" or "NAME TOKEN") and replaced whole on reload (SIGHUP). The name
// is the tenant that owns the jobs a token submits; it, never the token, appears in the access
// log and in /metrics. Private to server.

#include <cstdint>
#include <expected>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bluedart::server::detail {

/// One accepted token and the tenant it speaks for.
struct NamedToken {
  std::string name;  ///< [A-Za-z0-9][A-Za-z0-9._-]{0,63}; for a bare token "token-" + 12 hex
  std::string token;
};

/// The accepted tokens. Thread-safe; a reload swaps the whole set at once.
class TokenSet {
 public:
  /// Reads `path`: one "TOKEN" or "NAME TOKEN" per line; surrounding blanks, empty lines and
  /// lines starting with '#' are ignored. Several tokens may share a name (one tenant, e.g. a
  /// token being rotated). A bare token is named "token-" and 12 hex digits of a 64-bit hash
  /// of it (stable across reloads and nodes; the token cannot be read back from it). Errors
  /// (the set is left unchanged): the file cannot be read, holds no token, a line has more
  /// than two fields or a control character, a name is not of the form above, or a token is
  /// listed twice. Messages name the file and the line, never a token.
  std::expected<std::size_t, std::string> load(const std::string& path);
  /// The tenant name when `authorization` is "Bearer <token>" for an accepted token, else
  /// nullopt. Compares in time independent of where the given token differs from the
  /// accepted ones.
  std::optional<std::string> identify(std::string_view authorization) const;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const std::vector<NamedToken>> tokens_ =
      std::make_shared<const std::vector<NamedToken>>();
};

/// Compares two strings in time that depends on their lengths only.
bool constant_time_equal(std::string_view a, std::string_view b);

/// True when `name` may name a tenant: [A-Za-z0-9][A-Za-z0-9._-]{0,63}.
bool is_tenant_name(std::string_view name);

/// 64-bit FNV-1a of `bytes` (fingerprints and derived names; not a cryptographic hash).
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t basis = 14695981039346656037ull);

}  // namespace bluedart::server::detail
