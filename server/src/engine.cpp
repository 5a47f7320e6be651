// Engine value types (kept apart from core_engine.cpp so that engines other than core's link
// without the core I/O code).

#include "bluedart/server/engine.h"

#include <exception>
#include <string>

namespace bluedart::server {

std::size_t JobOutput::memory_bytes() const {
  const auto held = [](const auto& values) { return values.size() * sizeof(values[0]); };
  std::size_t bytes = sizeof(JobOutput) + held(points.positions) + held(points.normals) +
                      held(points.classes) + held(points.radii) + held(points.source_faces) +
                      held(points.barycentrics) + held(points.texcoords) + held(points.colors) +
                      held(points.materials) + held(faces) + encoded.size();
  if (spectrum_json) bytes += spectrum_json->size();
  if (spectrum_svg) bytes += spectrum_svg->size();
  for (const auto& [key, value] : metadata) bytes += key.size() + value.size();
  return bytes;
}

core::Result<JobOutput> run_guarded(const Engine& engine, const DecodedInput& input,
                                    const proto::SampleOptions& options,
                                    const JobResources& resources, const ProgressSink& progress) {
  try {
    return engine.run(input, options, resources, progress);
  } catch (const std::exception& error) {
    return core::make_error(core::ErrorCode::kInternal,
                            std::string("job failed with an exception: ") + error.what());
  } catch (...) {
    return core::make_error(core::ErrorCode::kInternal, "job failed with an unknown exception");
  }
}

}  // namespace bluedart::server
