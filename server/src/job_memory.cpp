#include "job_memory.h"

#include <string>

#include "translate.h"

namespace bluedart::server::detail {

core::MemoryEstimate job_memory_estimate(const core::TriangleMesh& mesh,
                                         const proto::SampleOptions& options) {
  if (options.output == proto::OutputKind::kMesh) {
    return core::estimate_remesh_memory(mesh, to_core_remesh(options));
  }
  return core::estimate_sample_memory(mesh, to_core(options));
}

core::Result<void> check_job_memory(const core::TriangleMesh& mesh,
                                    const proto::SampleOptions& options, std::size_t budget_bytes) {
  const core::MemoryEstimate estimate = job_memory_estimate(mesh, options);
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
