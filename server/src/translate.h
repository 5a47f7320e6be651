#pragma once
// The one place core and proto types meet: options, summaries, errors, and the one function
// mapping core error codes to HTTP statuses. Private to server. (Spectra: spectrum_wire.h,
// shared with the CLI.)

#include <string>
#include <string_view>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/error.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/remesh/remesh.h"
#include "bluedart/core/sampler.h"
#include "bluedart/proto/error.h"
#include "bluedart/proto/job.h"
#include "bluedart/proto/options.h"
#include "bluedart/server/engine.h"

namespace bluedart::server::detail {

/// The HTTP status that answers a core error: kInvalidArgument 400, kBadInput 422,
/// kUnsupported 415, kLimitExceeded 422, kCancelled 409, kIoError and kInternal 500.
int http_status_for(core::ErrorCode code);

/// Wire error of a core error: same message, code from proto::error_code.
proto::Error to_proto(const core::Error& error);

/// core::SampleOptions of wire options (count, seed, features, adaptive radius, exact count)
/// run with `resources` (threads, max_memory_bytes): what the job runs and what its memory
/// check estimates, alike.
core::SampleOptions to_core(const proto::SampleOptions& options, const JobResources& resources);

/// core::RemeshOptions of wire options: the sampling as to_core, flip sweeps, smoothing
/// iterations; the Hausdorff distance is measured (the report carries it).
core::RemeshOptions to_core_remesh(const proto::SampleOptions& options,
                                   const JobResources& resources);

/// core::io format of a wire format.
core::io::Format to_core(proto::OutputFormat format);

/// The remesh report's figures (RemeshReport minus the sampling report, which to_summary
/// reads); `format` and `bytes` are left for the engine.
proto::MeshSummary to_mesh_summary(const core::RemeshReport& report);

/// Result summary of a finished sample() call and its attribute stage: counts and figures,
/// the attributes written, the texture lookups, and the warnings (made valid UTF-8, at most
/// kMaxSummaryWarnings, the last saying how many more there were).
proto::ResultSummary to_summary(const core::SampleReport& report, const core::PointSet& points,
                                const std::string& input_format,
                                const core::AttributeReport& attributes);
inline constexpr std::size_t kMaxSummaryWarnings = 32;

/// The request of a wire `attributes` list (canonical or not). Errors: kInvalidArgument naming
/// the field.
core::Result<core::AttributeRequest> to_core_attributes(std::string_view attributes);

/// Metadata written beside the points or the mesh (glTF extras / PLY, OBJ, OFF comments): run
/// parameters and quality figures, as JSON texts (with output=mesh also the remesh options
/// and the mesh's vertex and face counts and angles); the attribute entries
/// (attribute_wire.h) are added by the engine.
core::io::Metadata to_metadata(const proto::SampleOptions& options,
                               const proto::ResultSummary& summary);

/// The wire name of each core stage: the one table of them (proto/openapi.yaml's JobStatus
/// stage enum lists these besides the service's own stages: queued, decode, attributes,
/// spectrum, encode, running).
struct StageName {
  core::Stage stage;
  std::string_view wire;
};
inline constexpr StageName kStageNames[] = {
    {core::Stage::kCheck, "check"},       {core::Stage::kRefine, "refine"},
    {core::Stage::kClassify, "classify"}, {core::Stage::kThrow, "throw"},
    {core::Stage::kFill, "fill"},         {core::Stage::kRelax, "relax"},
    {core::Stage::kRemesh, "remesh"},     {core::Stage::kDone, "done"},
};

/// Wire stage name of a core stage (kStageNames), "running" for none.
std::string stage_name(core::Stage stage);

}  // namespace bluedart::server::detail
