#pragma once
// Files built into bluedart-server: the page (GET /, /assets/app.js, /assets/app.css) and the
// API document (GET /openapi.json). The bytes are generated at build time by
// server/page/build.mjs (esbuild bundle of server/page/src with three.js; openapi.yaml as JSON).
// Private to server.

#include <optional>
#include <span>
#include <string_view>

namespace bluedart::server::detail {

/// One built-in file: the request path that serves it, its media type, its bytes.
struct EmbeddedFile {
  std::string_view path;
  std::string_view media_type;
  std::string_view bytes;
};

/// Every built-in file (generated).
std::span<const EmbeddedFile> embedded_files();

/// The built-in file served at `path`, or nullopt.
std::optional<EmbeddedFile> find_embedded_file(std::string_view path);

/// Content-Security-Policy of the page: everything from this server, nothing inline, nothing
/// from elsewhere (blob: and data: only for what the page makes itself: images, and the
/// textures of an uploaded glTF, which three.js's loader fetches from blob: URLs).
inline constexpr std::string_view kPageSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
    "connect-src 'self' blob:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

/// Content-Security-Policy of spectrum.svg opened as a document: its embedded PNG and inline
/// styles, nothing else (no script).
inline constexpr std::string_view kSvgSecurityPolicy =
    "default-src 'none'; img-src data:; style-src 'unsafe-inline'";

}  // namespace bluedart::server::detail
