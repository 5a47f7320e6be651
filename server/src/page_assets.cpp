#include "page_assets.h"

namespace bluedart::server::detail {

std::optional<EmbeddedFile> find_embedded_file(std::string_view path) {
  for (const EmbeddedFile& file : embedded_files()) {
    if (file.path == path) return file;
  }
  return std::nullopt;
}

}  // namespace bluedart::server::detail
