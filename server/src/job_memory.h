#pragma once
// A job's memory budget (--max-job-memory, issue 19): the peak that core::sample() (or
// core::remesh() with output=mesh) is estimated to need for this mesh and these options
// (core/memory_estimate.h), checked at submission once the upload is decoded
// (both stores, service.cpp) and again by a Redis worker before it runs the job, against
// its own budget, with the threads and budget the job runs with (JobResources: they decide
// whether the input's features are computed beside the domain). Spectrum runs are sampled one
// after the other, so the estimate is one run's.

#include <cstddef>

#include "bluedart/core/error.h"
#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/proto/options.h"
#include "bluedart/server/config.h"
#include "bluedart/server/engine.h"

namespace bluedart::server::detail {

/// What each job of this process runs with: config's resolved job threads and per-job
/// memory budget.
JobResources job_resources(const ServerConfig& config);

/// The estimate for a job on `mesh` with wire `options`, run with `resources`.
core::MemoryEstimate job_memory_estimate(const core::TriangleMesh& mesh,
                                         const proto::SampleOptions& options,
                                         const JobResources& resources);

/// kLimitExceeded when the job's estimate is above `resources.memory_bytes` (none when it is
/// 0), naming the estimate, the limit (--max-job-memory, BLUEDART_MAX_JOB_MEMORY) and its
/// value; a 422 limit_exceeded.
core::Result<void> check_job_memory(const core::TriangleMesh& mesh,
                                    const proto::SampleOptions& options,
                                    const JobResources& resources);

}  // namespace bluedart::server::detail
