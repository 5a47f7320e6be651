#pragma once
/// \file What the server does with a job, behind three functions: decode the uploaded bytes
/// (on the HTTP thread, so a bad upload is answered at once with 415/422), run the job (on a
/// worker), encode the points or the mesh in another format (GET .../points?format=,
/// GET .../mesh?format=). The default engine calls the same core code as the CLI:
/// core::io::read_mesh, core::sample or core::remesh (output=mesh), core::io::write_points or
/// write_mesh and the spectral analysis. Tests substitute slow or failing engines to drive
/// the queue machinery.

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/error.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "bluedart/proto/job.h"
#include "bluedart/proto/options.h"
#include "bluedart/proto/spectrum.h"

namespace bluedart::server {

/// Limits applied while decoding an upload.
struct DecodeLimits {
  std::size_t max_bytes = std::size_t{64} << 20;  ///< body bytes (413 above)
  std::size_t max_faces = 4'000'000;              ///< faces (422 above, limit_exceeded)
  /// Pixels (width x height) of the largest texture image decoded; a larger one is not
  /// decoded and its material falls back to its factor, with a warning naming the image.
  std::size_t max_image_pixels = std::size_t{8192} * 8192;
  /// Threads the reader may decode on (core::io::ReadOptions::threads; the service passes
  /// --job-threads); the mesh read is the same for any count.
  unsigned threads = 1;
};

/// What one job may use while it runs: the threads of its parallel stages
/// (ServerConfig::resolved_job_threads; the output is the same bytes for any value) and its
/// memory budget (ServerConfig::resolved_max_job_memory, 0 = none), which core::sample() and
/// core::remesh() get as SampleOptions::max_memory_bytes: they refuse a job over it and, when
/// only that fits, compute the input's features before the domain rather than beside it.
struct JobResources {
  unsigned threads = 1;
  std::size_t memory_bytes = 0;
};

/// An upload decoded into a mesh, ready to sample.
struct DecodedInput {
  core::TriangleMesh mesh;
  /// What the mesh carries besides triangles (UVs, vertex colours, materials with their
  /// decoded images, glTF origins), in the numbering of `mesh`. Queued jobs of the embedded
  /// store hold it, decoded images included (at most max_image_pixels x 4 bytes each).
  core::SurfaceAttributes attributes;
  std::string format;    ///< sniffed input format ("glb", "obj", ...)
  double decode_ms = 0;  ///< wall time of the decode
  /// The `attributes` items this input can give (core::available_attributes), in
  /// proto::kAttributeItems order: the service refuses an explicit list asking for more.
  std::vector<std::string> available_attributes;
};

/// Everything a finished job keeps for its GET endpoints.
struct JobOutput {
  /// The samples, for re-encoding in another format; with output=mesh the mesh's vertices
  /// with their fields (core::AttributedMesh::vertices).
  core::PointSet points;
  /// With output=mesh: the triangles over `points` (counter-clockwise from outside); empty
  /// for a point-set job.
  std::vector<std::array<core::VertexIndex, 3>> faces;
  proto::OutputKind output = proto::OutputKind::kPoints;  ///< what `encoded` holds
  core::io::Metadata metadata;  ///< run parameters written beside the points or the mesh
  proto::OutputFormat format = proto::OutputFormat::kGlb;  ///< encoding of `encoded`
  /// The job's result in `format`: the points, or with output=mesh the mesh.
  std::string encoded;
  proto::ResultSummary summary;
  std::optional<std::string> spectrum_json;  ///< spectrum document, when asked
  std::optional<std::string> spectrum_svg;   ///< its SVG figure (render_spectrum_svg), when asked
  proto::JobTimings timings;                 ///< sample/spectrum/encode parts

  /// Approximate bytes held (for the result memory budget).
  std::size_t memory_bytes() const;
};

/// Receives the stage name and overall progress 0..1; returns false to stop the job
/// (cancellation or deadline). Called from the worker thread.
using ProgressSink = std::function<bool(std::string_view stage, double fraction)>;

/// The three operations of a job. Each returns core errors; the server maps their codes to
/// HTTP statuses (http_status_for) and wire codes.
struct Engine {
  std::function<core::Result<DecodedInput>(std::string_view bytes, const DecodeLimits& limits)>
      decode;
  /// `resources`: the job's threads and memory budget.
  std::function<core::Result<JobOutput>(
      const DecodedInput& input, const proto::SampleOptions& options, const JobResources& resources,
      const ProgressSink& progress)>
      run;
  /// Encodes the points (kPoints) or the mesh (kMesh, only for a mesh job) of `output`.
  std::function<core::Result<std::string>(const JobOutput& output, proto::OutputKind kind,
                                          proto::OutputFormat format)>
      encode;
};

/// Calls engine.run, turning an exception into a kInternal error that says so: the job fails,
/// the worker lives on. Every job store runs jobs through it.
core::Result<JobOutput> run_guarded(const Engine& engine, const DecodedInput& input,
                                    const proto::SampleOptions& options,
                                    const JobResources& resources, const ProgressSink& progress);

/// Decodes an upload with core::io (format sniffed from the bytes). Errors: kUnsupported
/// (unknown format, 415), kBadInput (malformed, 422), kLimitExceeded (faces, 422, naming the
/// limit).
core::Result<DecodedInput> decode_input(std::string_view bytes, const DecodeLimits& limits);

/// Runs one job with core: sample() (or with output=mesh core::remesh(), the sampling options
/// becoming RemeshOptions::sampling), the attribute stage (core::transfer_attributes onto the
/// points or the mesh's vertices, as `options.attributes` asks), then the spectrum when asked
/// (of the points or the vertices), then write_points or write_mesh. The progress sink feeds
/// the job status and can stop the run (core returns kCancelled). Every core stage runs on
/// `resources.threads` threads (SampleOptions::threads, SpectrumOptions::threads), and sampling
/// under `resources.memory_bytes` (SampleOptions::max_memory_bytes). Errors: core's; an
/// `output` and `format` that do not go together (proto::check_output_format) kUnsupported.
core::Result<JobOutput> run_job(const DecodedInput& input, const proto::SampleOptions& options,
                                const JobResources& resources, const ProgressSink& progress);

/// Encodes a finished job's points (kPoints, core::io::write_points) or mesh (kMesh,
/// core::io::write_mesh) in `format`. Errors: kUnsupported when the kind cannot take the
/// format (proto::can_encode) or a point-set job is asked for its mesh; the writers' errors.
core::Result<std::string> encode_result(const JobOutput& output, proto::OutputKind kind,
                                        proto::OutputFormat format);

/// decode_input + run_job + encode_result.
Engine core_engine();

}  // namespace bluedart::server
