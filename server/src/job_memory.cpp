#include "job_memory.h"

#include <string>

#include "translate.h"

namespace bluedart::server::detail {

JobResources job_resources(const ServerConfig& config) {
  JobResources resources;
  resources.threads = static_cast<unsigned>(config.resolved_job_threads());
  resources.memory_bytes = config.resolved_max_job_memory();
  return resources;
}

core::MemoryEstimate job_memory_estimate(const core::TriangleMesh& mesh,
                                         const proto::SampleOptions& options,
                                         const JobResources& resources) {
  if (options.output == proto::OutputKind::kMesh) {
    return core::estimate_remesh_memory(mesh, to_core_remesh(options, resources));
  }
  return core::estimate_sample_memory(mesh, to_core(options, resources));
}

core::Result<void> check_job_memory(const core::TriangleMesh& mesh,
                                    const proto::SampleOptions& options,
                                    const JobResources& resources) {
  const std::size_t budget_bytes = resources.memory_bytes;
  if (budget_bytes == 0) return {};
  const core::MemoryEstimate estimate = job_memory_estimate(mesh, options, resources);
  if (estimate.peak_bytes <= budget_bytes) return {};
  return core::make_error(
      core::ErrorCode::kLimitExceeded,
      "the job needs about " + core::format_bytes(estimate.peak_bytes) + " (" +
          std::to_string(estimate.input_faces) + " faces, " + std::to_string(options.samples) +
          " samples, about " + std::to_string(estimate.domain_vertices) +
          " sampling-domain vertices), over the per-job memory limit of " +
          core::format_bytes(budget_bytes) + " (" + std::to_string(budget_bytes) +
          " bytes, --max-job-memory, BLUEDART_MAX_JOB_MEMORY)");
}

}  // namespace bluedart::server::detail
