#pragma once
// A finished job's output as one byte string, for keeping it in Redis where any API node can
// serve it: the encoded result as sent, the spectrum, the summary, the point set itself and a
// mesh job's triangles (so that GET .../points?format= and .../mesh?format= re-encode exactly
// as the embedded store would). Private to server.

#include <expected>
#include <string>
#include <string_view>

#include "bluedart/server/engine.h"

namespace bluedart::server::detail {

/// Serializes every field of `output` (little-endian, length-prefixed, versioned).
std::string encode_output(const JobOutput& output);
/// Reads what encode_output wrote. Errors: truncated, wrong version, or inconsistent lengths.
std::expected<JobOutput, std::string> decode_output(std::string_view bytes);

}  // namespace bluedart::server::detail
