// The default engine: the same core calls as the CLI's local mode (sample, remesh, the
// writers), nothing reimplemented.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/io/spectrum_svg.h"
#include "bluedart/core/remesh/remesh.h"
#include "bluedart/core/sampler.h"
#include "bluedart/server/attribute_wire.h"
#include "bluedart/server/engine.h"
#include "bluedart/server/spectrum_wire.h"
#include "translate.h"

namespace bluedart::server {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// Sampling takes this share of the progress bar when a spectrum follows it.
constexpr double kSampleShareWithSpectrum = 0.6;

}  // namespace

core::Result<DecodedInput> decode_input(std::string_view bytes, const DecodeLimits& limits) {
  const auto start = std::chrono::steady_clock::now();
  const core::io::Format format = core::io::sniff_format(bytes);
  if (format == core::io::Format::kUnknown || format == core::io::Format::kXyz) {
    return core::make_error(
        core::ErrorCode::kUnsupported,
        "the body is not a mesh format we read (glb, gltf, drc, obj, ply, off)");
  }
  core::io::ReadOptions options;
  options.max_input_bytes = limits.max_bytes;
  options.max_faces = limits.max_faces;
  options.format_hint = format;
  // Images decode here too, in the child process that decodes Draco, under the same limits.
  options.read_attributes = true;
  options.max_image_pixels = limits.max_image_pixels;
  options.threads = std::max(1u, limits.threads);
  auto loaded = core::io::read_mesh(bytes, options);
  if (!loaded) return std::unexpected(loaded.error());
  if (loaded->mesh.faces.size() > limits.max_faces) {
    return core::make_error(core::ErrorCode::kLimitExceeded,
                            "mesh has " + std::to_string(loaded->mesh.faces.size()) +
                                " faces, over the server limit of " +
                                std::to_string(limits.max_faces) + " (--max-faces)");
  }
  DecodedInput input;
  input.mesh = std::move(loaded->mesh);
  input.attributes = std::move(loaded->attributes);
  input.available_attributes = attribute_names(core::available_attributes(input.attributes));
  input.format = std::string(core::io::to_string(loaded->report.format));
  input.decode_ms = ms_since(start);
  return input;
}

core::Result<JobOutput> run_job(const DecodedInput& input, const proto::SampleOptions& options,
                                const JobResources& resources, const ProgressSink& progress) {
  if (auto suits = proto::check_output_format(options); !suits) {
    return core::make_error(core::ErrorCode::kUnsupported, suits.error().message);
  }
  const bool is_mesh = options.output == proto::OutputKind::kMesh;
  // Progress shares: the job's own run, then (with a spectrum) the extra runs and the analysis.
  const double sample_end = options.spectrum ? kSampleShareWithSpectrum / 2 : 0.95;
  const double runs_end = kSampleShareWithSpectrum;
  const double analysis_end = 0.95;
  const auto request = detail::to_core_attributes(options.attributes);
  if (!request) return std::unexpected(request.error());
  const auto report_progress = [&](const core::Progress& step) {
    return progress(detail::stage_name(step.stage), step.fraction * sample_end);
  };
  JobOutput output;
  output.output = options.output;
  auto start = std::chrono::steady_clock::now();
  // The samples, or the remesh whose vertices they are: either way a point set with the
  // sampler's fields, which the attribute stage and the spectrum take alike.
  core::SampleReport sample_report;
  std::optional<proto::MeshSummary> mesh_summary;
  if (is_mesh) {
    core::RemeshOptions remesh_options = detail::to_core_remesh(options, resources);
    remesh_options.sampling.progress = report_progress;
    auto remeshed = core::remesh(input.mesh, remesh_options);
    if (!remeshed) return std::unexpected(remeshed.error());
    sample_report = remeshed->report.sampling;
    mesh_summary = detail::to_mesh_summary(remeshed->report);
    output.points = std::move(remeshed->mesh.vertices);
    output.faces = std::move(remeshed->mesh.faces);
  } else {
    core::SampleOptions core_options = detail::to_core(options, resources);
    core_options.progress = report_progress;
    auto sampled = core::sample(input.mesh, core_options);
    if (!sampled) return std::unexpected(sampled.error());
    sample_report = sampled->report;
    output.points = std::move(sampled->points);
  }
  output.timings.sample_ms = ms_since(start);

  if (!progress("attributes", sample_end)) {
    return core::make_error(core::ErrorCode::kCancelled, "stopped before the attribute stage");
  }
  start = std::chrono::steady_clock::now();
  auto transferred =
      core::transfer_attributes(input.mesh, input.attributes, *request, output.points);
  if (!transferred) return std::unexpected(transferred.error());
  output.timings.attributes_ms = ms_since(start);
  output.summary = detail::to_summary(sample_report, output.points, input.format, *transferred);
  output.summary.output = options.output;
  output.summary.mesh = std::move(mesh_summary);

  if (options.spectrum) {
    // As `bluedart sample --spectrum K` does locally: run k has seed + k, run 0 is the output
    // (with output=mesh: the mesh's vertices).
    start = std::chrono::steady_clock::now();
    std::vector<core::PointSet> runs;
    runs.push_back(output.points);
    for (int k = 1; k < options.runs; ++k) {
      const double from = sample_end + (runs_end - sample_end) * (k - 1) / (options.runs - 1);
      const double to = sample_end + (runs_end - sample_end) * k / (options.runs - 1);
      core::SampleOptions run_options = detail::to_core(options, resources);
      run_options.seed = options.seed + static_cast<std::uint64_t>(k);
      run_options.progress = [&](const core::Progress& step) {
        return progress("spectrum", from + (to - from) * step.fraction);
      };
      auto run = core::sample(input.mesh, run_options);
      if (!run) return std::unexpected(run.error());
      runs.push_back(std::move(run->points));
    }
    core::SpectrumOptions spectrum_options;
    spectrum_options.threads = resources.threads;
    spectrum_options.progress = [&](double fraction) {
      return progress("spectrum", runs_end + (analysis_end - runs_end) * fraction);
    };
    auto spectrum = core::analyze(input.mesh, runs, spectrum_options);
    if (!spectrum) return std::unexpected(spectrum.error());
    output.spectrum_json = proto::to_text(proto::to_json(to_wire(*spectrum)));
    // The figure `bluedart sample --spectrum K --svg` draws, titled as the CLI titles it.
    core::io::SpectrumSvgOptions svg;
    svg.title = input.format + " upload, " + std::to_string(output.points.size()) +
                (is_mesh ? " mesh vertices, " : " samples, ") + std::to_string(options.runs) +
                " run(s)";
    output.spectrum_svg = core::io::render_spectrum_svg(*spectrum, svg);
    const double rho = spectrum->average.stats.rho;
    if (std::isfinite(rho)) output.summary.rho = rho;
    output.timings.spectrum_ms = ms_since(start);
  }

  if (!progress("encode", analysis_end)) {
    return core::make_error(core::ErrorCode::kCancelled, "stopped before encoding");
  }
  start = std::chrono::steady_clock::now();
  output.metadata = detail::to_metadata(options, output.summary);
  output.metadata.merge(attribute_metadata(*transferred, input.attributes));
  output.format = options.format;
  auto encoded = encode_result(output, options.output, options.format);
  if (!encoded) return std::unexpected(encoded.error());
  output.encoded = std::move(*encoded);
  output.timings.encode_ms = ms_since(start);
  if (is_mesh) {
    // The points of a mesh job are its vertices, encoded when GET .../points asks for them.
    output.summary.points_format = std::string(proto::to_string(proto::OutputFormat::kGlb));
    output.summary.points_bytes = 0;
    output.summary.mesh->format = std::string(proto::to_string(options.format));
    output.summary.mesh->bytes = output.encoded.size();
  } else {
    output.summary.points_format = std::string(proto::to_string(options.format));
    output.summary.points_bytes = output.encoded.size();
  }
  output.summary.has_spectrum = output.spectrum_json.has_value();
  return output;
}

core::Result<std::string> encode_result(const JobOutput& output, proto::OutputKind kind,
                                        proto::OutputFormat format) {
  if (!proto::can_encode(kind, format)) {
    proto::SampleOptions asked;
    asked.output = kind;
    asked.format = format;
    return core::make_error(core::ErrorCode::kUnsupported,
                            proto::check_output_format(asked).error().message);
  }
  if (kind == proto::OutputKind::kPoints) {
    return core::io::write_points(output.points, detail::to_core(format), output.metadata);
  }
  if (output.output != proto::OutputKind::kMesh) {
    return core::make_error(core::ErrorCode::kUnsupported,
                            "this job was submitted with output=points: it has no mesh");
  }
  core::AttributedMesh mesh;
  mesh.vertices = output.points;
  mesh.faces = output.faces;
  return core::io::write_mesh(mesh, detail::to_core(format), output.metadata);
}

Engine core_engine() {
  Engine engine;
  engine.decode = decode_input;
  engine.run = run_job;
  engine.encode = encode_result;
  return engine;
}

}  // namespace bluedart::server
