// Engine value types (kept apart from core_engine.cpp so that engines other than core's link
// without the core I/O code).

#include "bluedart/server/engine.h"

namespace bluedart::server {

std::size_t JobOutput::memory_bytes() const {
  const std::size_t per_point = sizeof(Eigen::Vector3d) * 2 + sizeof(core::VertexClass) +
                                sizeof(float) + sizeof(std::uint32_t);
  std::size_t bytes = sizeof(JobOutput) + points.size() * per_point + encoded.size();
  if (spectrum_json) bytes += spectrum_json->size();
  if (spectrum_svg) bytes += spectrum_svg->size();
  for (const auto& [key, value] : metadata) bytes += key.size() + value.size();
  return bytes;
}

}  // namespace bluedart::server
