#pragma once
/// \file Valid UTF-8 for every message we print or send. Messages quote what they were given
/// (a glTF name, a JSON key, a command-line value), and that may be any bytes; the CLI's stderr
/// and the service's error bodies carry them through this one function.

#include <string>
#include <string_view>

namespace bluedart::proto {

/// `text` with each byte that does not belong to a well-formed UTF-8 sequence (RFC 3629: no
/// overlong forms, no surrogates, nothing past U+10FFFF, no truncated sequence) replaced by
/// U+FFFD. Valid text comes back unchanged.
std::string valid_utf8(std::string_view text);

}  // namespace bluedart::proto
