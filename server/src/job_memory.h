#pragma once
// A job's memory budget (--max-job-memory, issue 19): the peak that core::sample() (or
// core::remesh() with output=mesh) is estimated to need for this mesh and these options
// (core/memory_estimate.h), checked at submission once the upload is decoded
// (both stores, service.cpp) and again by a Redis worker before it runs the job, against
// its own budget. Spectrum runs are sampled one after the other, so the estimate is one run's.

#include <cstddef>

#include "bluedart/core/error.h"
#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/proto/options.h"

namespace bluedart::server::detail {

/// The estimate for a job on `mesh` with wire `options`.
core::MemoryEstimate job_memory_estimate(const core::TriangleMesh& mesh,
                                         const proto::SampleOptions& options);

/// kLimitExceeded when the job's estimate is above `budget_bytes`, naming the estimate, the
/// limit (--max-job-memory, BLUEDART_MAX_JOB_MEMORY) and its value; a 422 limit_exceeded.
core::Result<void> check_job_memory(const core::TriangleMesh& mesh,
                                    const proto::SampleOptions& options, std::size_t budget_bytes);

}  // namespace bluedart::server::detail
