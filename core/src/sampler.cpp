#include "bluedart/core/sampler.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/topology.h"
#include "common/large_array.h"
#include "common/parallel.h"
#include "features/feature_transfer.h"
#include "sampling/count_control.h"
#include "sampling/dart_thrower.h"
#include "sampling/radius_field.h"
#include "sampling/relaxation.h"
#include "sampling/throw_order.h"

namespace bluedart::core {

std::string_view to_string(Stage stage) {
  switch (stage) {
    case Stage::kCheck: return "check";
    case Stage::kRefine: return "refine";
    case Stage::kClassify: return "classify";
    case Stage::kThrow: return "throw";
    case Stage::kFill: return "fill";
    case Stage::kRelax: return "relax";
    case Stage::kRemesh: return "remesh";
    case Stage::kDone: return "done";
  }
  return "done";
}

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// Shares of the overall progress: the stages before dart throwing end at kThrowStart; the
// passes take [kThrowStart, throw_end), the relaxation the rest.
constexpr double kRefineStart = 0.05;
constexpr double kClassifyStart = 0.3;
constexpr double kThrowStart = 0.35;

// Forwards progress to the user's callback, keeping the fraction monotone, and remembers a
// cancellation so every later check returns quickly.
class ProgressReporter {
 public:
  explicit ProgressReporter(const ProgressCallback& callback) : callback_(callback) {}

  bool report(Stage stage, double fraction, int pass = 0) {
    if (cancelled_) return false;
    if (!callback_) return true;
    fraction_ = std::max(fraction_, std::clamp(fraction, 0.0, 1.0));
    if (!callback_(Progress{stage, fraction_, pass})) cancelled_ = true;
    return !cancelled_;
  }

 private:
  const ProgressCallback& callback_;
  double fraction_ = 0;
  bool cancelled_ = false;
};

// The same positions and faces, bit for bit.
bool same_bytes(const TriangleMesh& a, const TriangleMesh& b) {
  return a.positions.size() == b.positions.size() && a.faces.size() == b.faces.size() &&
         std::memcmp(a.positions.data(), b.positions.data(),
                     a.positions.size() * sizeof(Eigen::Vector3d)) == 0 &&
         std::memcmp(a.faces.data(), b.faces.data(),
                     a.faces.size() * sizeof(std::array<VertexIndex, 3>)) == 0;
}

std::unexpected<Error> cancelled() {
  return make_error(ErrorCode::kCancelled, "sampling cancelled by the caller");
}

// The caller's face of checked face f: check_mesh's face map, or f itself when the map was
// freed as the identity (the check changed nothing).
FaceIndex caller_face(std::span<const FaceIndex> input_face, FaceIndex f) {
  return input_face.empty() ? f : input_face[f];
}

detail::FeatureOptions feature_options(const SampleOptions& options) {
  return {options.use_features, options.use_adaptive_radius, options.sharp_curvature_c,
          options.smooth_curvature_c, options.classification};
}

// The domain options sample() uses: the caller's, with the dithering seed combined with its
// own.
DomainOptions domain_options(const SampleOptions& options) {
  DomainOptions domain = options.domain;
  domain.seed ^= options.seed;
  domain.threads = detail::resolve_threads(options.threads);
  return domain;
}

// M_sub with its features and throw order: what the passes throw on.
struct PreparedDomain {
  SamplingDomain domain;
  detail::DomainFeatures features;
  detail::ThrowOrder order;
};

// Stage kThrow/kFill: passes with count control; the chosen pass, cut back to N when it must.
Result<detail::ThrowResult> throw_with_count_control(const TriangleMesh& input,
                                                     const PreparedDomain& prepared,
                                                     const SampleOptions& options,
                                                     ProgressReporter& progress,
                                                     SampleReport& report) {
  const bool gap_fill = options.fill_gaps && !prepared.domain.planar_faces.empty();
  // The heap's free blocks (the refinement's and the transfer's scratch) go back, consolidated,
  // before the thrower's arrays and the passes' many small allocations take from it.
  detail::release_free_heap();
  detail::DartThrower thrower(
      detail::ThrowDomain{input, prepared.domain, prepared.features.classes,
                          prepared.features.radius_factor, prepared.order.order,
                          options.use_adaptive_radius && options.use_features,
                          detail::crease_cover_distance(report.surface_area, options.target_count),
                          detail::resolve_threads(options.threads)},
      options.chord_test, gap_fill, options.seed);
  const detail::CountControlOptions count_options{options.target_count, options.exact_count,
                                                  options.count_tolerance, options.max_passes};
  const double throw_end = options.relax_sweeps > 0 ? 0.85 : 1.0;
  auto throw_pass = [&](double scale, int pass) {
    const double from = kThrowStart + (throw_end - kThrowStart) * (1 - std::pow(0.5, pass - 1));
    const double to = kThrowStart + (throw_end - kThrowStart) * (1 - std::pow(0.5, pass));
    // The gap fill takes the last tenth of the pass's progress.
    const double vertices_to = thrower.has_gap_fill() ? from + 0.9 * (to - from) : to;
    const detail::PassProgress pass_progress{
        [&](double fraction) {
          return progress.report(Stage::kThrow, from + (vertices_to - from) * fraction, pass);
        },
        [&](double fraction) {
          return progress.report(Stage::kFill, vertices_to + (to - vertices_to) * fraction, pass);
        }};
    const Clock::time_point pass_start = Clock::now();
    std::optional<detail::ThrowResult> result =
        thrower.run(report.min_radius * scale, pass_progress);
    if (result) {
      report.settled_vertices += result->settled_vertices;
      report.timings.fill_ms += result->fill_ms;
      report.timings.throw_ms += elapsed_ms(pass_start) - result->fill_ms;
    }
    return result;
  };
  const double scale = detail::first_scale(
      prepared.domain, prepared.features.classes, prepared.features.radius_factor,
      prepared.order.order, options.target_count, options.alpha, report.min_radius, gap_fill);
  auto controlled = detail::control_count<detail::ThrowResult>(count_options, scale, throw_pass);
  if (!controlled) return std::unexpected(controlled.error());
  report.passes = controlled->passes;
  report.radius_scale = controlled->scale;
  detail::ThrowResult chosen = std::move(controlled->chosen);
  report.maximal_count = chosen.size();
  const std::size_t allowed = detail::allowed_excess(count_options);
  if (chosen.size() > options.target_count &&
      (options.exact_count || chosen.size() - options.target_count > allowed)) {
    chosen.samples.resize(options.target_count);  // drop the last-thrown: spacing is kept
    report.truncated = true;
  }
  return chosen;
}

// Stage kRelax: every sample, in throw order, as a relaxation point (vertex samples and gap
// fills alike; corners and capped radii fixed), moved by the sweeps. False when cancelled.
bool relax(const TriangleMesh& input, std::span<const detail::FoldEdge> folds,
           const PreparedDomain& prepared, const SampleOptions& options, ProgressReporter& progress,
           const detail::ThrowResult& chosen, SampleReport& report,
           std::vector<detail::RelaxPoint>& relaxed) {
  const double throw_end = 0.85;
  const SamplingDomain& domain = prepared.domain;
  const auto vertex_count = static_cast<std::uint32_t>(domain.vertex_count());
  const double radius_unit = report.min_radius * report.radius_scale;
  relaxed.clear();
  relaxed.reserve(chosen.size());
  for (const std::uint32_t v : chosen.samples) {
    detail::RelaxPoint point;
    if (v >= vertex_count) {
      const detail::FillPoint& fill = chosen.fills[v - vertex_count];
      point.position = fill.position;
      point.location = fill.location;
      point.anchor = fill.anchor;
      point.radius = static_cast<float>(radius_unit * fill.radius_factor);
    } else {
      point.position = domain.positions[v];
      point.location = domain.location[v];
      point.anchor = v;
      point.point_class = prepared.features.classes[v];
      point.radius = static_cast<float>(radius_unit * prepared.features.radius_factor[v]);
      const auto capped = std::lower_bound(chosen.capped_radii.begin(), chosen.capped_radii.end(),
                                           std::pair<std::uint32_t, float>{v, -1.0f});
      if (capped != chosen.capped_radii.end() && capped->first == v) {
        point.radius = capped->second;
        point.is_fixed = true;
      }
      point.is_fixed = point.is_fixed || point.point_class == VertexClass::kCorner;
    }
    relaxed.push_back(point);
  }
  const detail::RelaxationDomain relaxation{
      input,
      folds,
      domain.graph,
      domain.positions,
      domain.location,
      prepared.features.classes,
      domain.planar_faces,
      domain.planar_face_input,
      detail::crease_cover_distance(report.surface_area, options.target_count)};
  return detail::relax_samples(
      relaxation, relaxed, options.relax_sweeps,
      [&](double fraction) {
        return progress.report(Stage::kRelax, throw_end + (1 - throw_end) * fraction);
      },
      report.relax_moves);
}

// The relaxed samples as the output's points (normals from the input faces around them).
PointSet to_point_set(const TriangleMesh& input, const std::vector<FaceIndex>& input_face,
                      std::span<const detail::RelaxPoint> relaxed, std::size_t gap_fills,
                      SampleReport& report) {
  PointSet points;
  std::vector<SurfaceLocation> locations;
  locations.reserve(relaxed.size());
  for (const detail::RelaxPoint& point : relaxed) locations.push_back(point.location);
  points.normals = detail::normals_at(input, locations);
  for (const detail::RelaxPoint& point : relaxed) {
    points.positions.push_back(point.position);
    points.classes.push_back(point.point_class);
    points.radii.push_back(point.radius);
    points.source_faces.push_back(caller_face(input_face, point.location.face));
    points.barycentrics.push_back(point.location.barycentric);
    ++report.count_per_class[static_cast<int>(point.point_class)];
  }
  report.gap_fills = gap_fills;
  return points;
}

// The samples: positions on M_sub, normals from the input faces around them, the sample
// record in the caller's face numbering (check_mesh keeps corner order, so coordinates on the
// checked face are coordinates on the caller's).
PointSet to_point_set(const TriangleMesh& input, const std::vector<FaceIndex>& input_face,
                      const PreparedDomain& prepared, const detail::ThrowResult& chosen,
                      SampleReport& report) {
  PointSet points;
  points.positions.reserve(chosen.size());
  const SamplingDomain& domain = prepared.domain;
  const auto vertex_count = static_cast<std::uint32_t>(domain.vertex_count());
  const double radius_unit = report.min_radius * report.radius_scale;
  // The normals of the vertex samples, in their order, from the faces around them.
  std::vector<SurfaceLocation> vertex_locations;
  for (const std::uint32_t v : chosen.samples) {
    if (v < vertex_count) vertex_locations.push_back(domain.location[v]);
  }
  const std::vector<Eigen::Vector3d> vertex_normals = detail::normals_at(input, vertex_locations);
  std::size_t next_normal = 0;
  for (const std::uint32_t v : chosen.samples) {
    if (v >= vertex_count) {  // a gap fill: smooth, inside one input face
      const detail::FillPoint& fill = chosen.fills[v - vertex_count];
      points.positions.push_back(fill.position);
      points.normals.push_back(
          detail::blended_normal(input, std::span<const FaceIndex>(&fill.location.face, 1)));
      points.classes.push_back(VertexClass::kSmooth);
      points.radii.push_back(static_cast<float>(radius_unit * fill.radius_factor));
      points.source_faces.push_back(caller_face(input_face, fill.location.face));
      points.barycentrics.push_back(fill.location.barycentric);
      ++report.count_per_class[static_cast<int>(VertexClass::kSmooth)];
      ++report.gap_fills;
      continue;
    }
    const SurfaceLocation& location = domain.location[v];
    const VertexClass vertex_class = prepared.features.classes[v];
    points.positions.push_back(domain.positions[v]);
    points.normals.push_back(vertex_normals[next_normal++]);
    points.classes.push_back(vertex_class);
    float radius = static_cast<float>(radius_unit * prepared.features.radius_factor[v]);
    const auto capped = std::lower_bound(chosen.capped_radii.begin(), chosen.capped_radii.end(),
                                         std::pair<std::uint32_t, float>{v, -1.0f});
    if (capped != chosen.capped_radii.end() && capped->first == v) radius = capped->second;
    points.radii.push_back(radius);
    points.source_faces.push_back(caller_face(input_face, location.face));
    points.barycentrics.push_back(location.barycentric);
    ++report.count_per_class[static_cast<int>(vertex_class)];
  }
  return points;
}

}  // namespace

RefinementOptions refinement_for(const SampleOptions& options, double surface_area) {
  return refinement_options(domain_options(options), surface_area,
                            detail::min_radius(surface_area, options.target_count, options.alpha));
}

Result<void> validate(const SampleOptions& options) {
  auto invalid = [](std::string field, const std::string& value, std::string range) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option '" + field + "' = " + value + " is out of range " + range);
  };
  if (options.target_count < 1 || options.target_count > 10'000'000) {
    return invalid("target_count", std::to_string(options.target_count), "[1, 10000000]");
  }
  if (!(options.count_tolerance >= 0 && options.count_tolerance <= 0.5)) {
    return invalid("count_tolerance", std::to_string(options.count_tolerance), "[0, 0.5]");
  }
  if (options.max_passes < 1 || options.max_passes > 64) {
    return invalid("max_passes", std::to_string(options.max_passes), "[1, 64]");
  }
  if (options.relax_sweeps < 0 || options.relax_sweeps > 20) {
    return invalid("relax_sweeps", std::to_string(options.relax_sweeps), "[0, 20]");
  }
  if (!(options.alpha > 0 && options.alpha <= 1)) {
    return invalid("alpha", std::to_string(options.alpha), "(0, 1]");
  }
  if (!(options.sharp_curvature_c >= -100 && options.sharp_curvature_c <= 0)) {
    return invalid("sharp_curvature_c", std::to_string(options.sharp_curvature_c), "[-100, 0]");
  }
  if (!(options.smooth_curvature_c >= -100 && options.smooth_curvature_c <= 0)) {
    return invalid("smooth_curvature_c", std::to_string(options.smooth_curvature_c), "[-100, 0]");
  }
  if (options.threads > 1024) {
    return invalid("threads", std::to_string(options.threads), "[0, 1024]");
  }
  if (auto valid = validate(options.domain); !valid) return std::unexpected(valid.error());
  const ClassificationOptions& cls = options.classification;
  if (!(cls.sharp_threshold > 0 && cls.sharp_threshold <= 0.5)) {
    return invalid("classification.sharp_threshold", std::to_string(cls.sharp_threshold),
                   "(0, 0.5]");
  }
  if (!(cls.corner_threshold > 0 && cls.corner_threshold <= 1.0 / 3.0)) {
    return invalid("classification.corner_threshold", std::to_string(cls.corner_threshold),
                   "(0, 1/3]");
  }
  if (!(cls.corner_turning_degrees > 0 && cls.corner_turning_degrees <= 180)) {
    return invalid("classification.corner_turning_degrees",
                   std::to_string(cls.corner_turning_degrees), "(0, 180]");
  }
  if (!(cls.min_crease_length >= 0 && cls.min_crease_length <= 1000)) {
    return invalid("classification.min_crease_length", std::to_string(cls.min_crease_length),
                   "[0, 1000]");
  }
  if (!(cls.strong_crease_degrees >= 0 && cls.strong_crease_degrees < 180)) {
    return invalid("classification.strong_crease_degrees",
                   std::to_string(cls.strong_crease_degrees), "[0, 180)");
  }
  return {};
}

Result<SampleSet> sample(const TriangleMesh& mesh, const SampleOptions& options) {
  const Clock::time_point start = Clock::now();
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  ProgressReporter progress(options.progress);
  SampleSet result;
  SampleReport& report = result.report;
  report.requested_count = options.target_count;

  // kCheck: check and clean the input; its connectivity, once for every stage.
  if (!progress.report(Stage::kCheck, 0.0)) return cancelled();
  // A job over its memory budget is refused before it allocates: estimated on the caller's
  // mesh (check_mesh only removes), from the counts and the domain the options ask for. With
  // a budget that holds the job only when its input's features are not computed beside the
  // domain, they are computed before it, on every thread (the estimate decides).
  bool features_beside_domain = detail::resolve_threads(options.threads) > 1;
  if (options.max_memory_bytes > 0) {
    const MemoryEstimate estimate = estimate_sample_memory(mesh, options);
    auto fits = check_memory_budget(estimate, options.max_memory_bytes);
    if (!fits) return std::unexpected(fits.error());
    features_beside_domain = estimate.features_beside_domain;
  }
  Clock::time_point stage_start = Clock::now();
  MeshCheckOptions check_options = options.check;
  check_options.threads = detail::resolve_threads(options.threads);
  check_options.keep_vertex_faces = true;  // the topology's first table, built by the check
  auto checked = check_mesh(mesh, check_options);
  if (!checked) return std::unexpected(checked.error());
  // When the check changed nothing (the same bytes), the caller's mesh serves every stage and
  // the copy is freed: one input-sized table fewer at the domain's peak of memory.
  // Its face map is then the identity, freed too (an empty map: caller_face).
  const bool unchanged = same_bytes(checked->mesh, mesh);
  if (unchanged) {
    checked->mesh = TriangleMesh{};
    std::vector<FaceIndex>().swap(checked->input_face);
  }
  const TriangleMesh& input = unchanged ? mesh : checked->mesh;
  report.check = checked->report;
  report.surface_area = surface_area(input);
  if (!(report.surface_area > 0) || !std::isfinite(report.surface_area)) {
    return make_error(ErrorCode::kBadInput, "mesh has no surface area to sample");
  }
  report.min_radius = detail::min_radius(report.surface_area, options.target_count, options.alpha);
  // Jobs the vertex budget cannot hold are refused before any work: M_sub keeps every input
  // vertex, and each sample but the gap fills is one of its vertices.
  const std::size_t budget = options.domain.max_vertices;
  if (input.positions.size() > budget) {
    return make_error(ErrorCode::kLimitExceeded,
                      "the mesh has " + std::to_string(input.positions.size()) +
                          " vertices, more than the sampling domain's vertex budget "
                          "(domain.max_vertices = " +
                          std::to_string(budget) + ")");
  }
  if (options.target_count > budget) {
    return make_error(ErrorCode::kLimitExceeded,
                      "target_count " + std::to_string(options.target_count) +
                          " exceeds the sampling domain's vertex budget (domain.max_vertices = " +
                          std::to_string(budget) + ")");
  }
  auto topology = std::make_shared<const MeshTopology>(
      build_topology(input, check_options.threads, std::move(checked->vertex_faces)));
  // The relaxation's fold edges, read off the tables before the refinement drops them.
  std::vector<detail::FoldEdge> folds;
  if (options.relax_sweeps > 0) folds = detail::fold_edges(input, *topology);
  report.timings.check_ms = elapsed_ms(stage_start);

  // The input's features: on a second thread while the domain is built (its reference to the
  // input's tables dropped when it returns: they and the features' scratch are then resident
  // beside the bisection and the flips), or now on every thread (one thread, or a budget that
  // holds the job only so: the domain's peak is then one thread's). The refinement drops its
  // own reference to the tables once it has copied them. The transfer reads the creases as face
  // sides and the output gathers the faces around its samples' input vertices, so the tables
  // are not built again.
  const DomainOptions domain_opts = domain_options(options);
  const detail::FeatureOptions features = feature_options(options);
  stage_start = Clock::now();
  std::optional<detail::InputFeatures> input_features;
  std::future<detail::InputFeatures> input_features_future;
  if (features_beside_domain) {
    input_features_future =
        std::async(std::launch::async, [&input, &features, tables = topology]() mutable {
          detail::InputFeatures computed = detail::input_features_of(input, *tables, features);
          tables.reset();
          return computed;
        });
  } else {
    input_features = detail::input_features_of(input, *topology, features, domain_opts.threads);
  }
  const double features_ms = elapsed_ms(stage_start);

  // kRefine: M_sub.
  if (!progress.report(Stage::kRefine, kRefineStart)) return cancelled();
  stage_start = Clock::now();
  PreparedDomain prepared;
  {
    auto domain = build_domain(
        input, std::move(topology), report.min_radius, domain_opts,
        [&progress](double fraction) {
          return progress.report(Stage::kRefine,
                                 kRefineStart + (kClassifyStart - kRefineStart) * fraction);
        },
        report.surface_area);
    if (!domain) return std::unexpected(domain.error());
    prepared.domain = std::move(*domain);
  }
  report.domain = prepared.domain.stats;
  report.timings.refine_ms = elapsed_ms(stage_start);

  // kClassify: classes and radius factors of M_sub's vertices, and the throw order.
  if (!progress.report(Stage::kClassify, kClassifyStart)) return cancelled();
  stage_start = Clock::now();
  if (!input_features) input_features = input_features_future.get();
  prepared.features = detail::transfer_features(input, *input_features, prepared.domain.location,
                                                features, domain_opts.threads);
  input_features.reset();
  prepared.order =
      detail::build_throw_order(prepared.features.classes, prepared.domain.graph, options.seed);
  report.candidates_per_class = prepared.order.per_class;
  report.timings.classify_ms = elapsed_ms(stage_start) + features_ms;
  if (options.target_count > prepared.order.order.size()) {
    return make_error(ErrorCode::kLimitExceeded,
                      "target_count " + std::to_string(options.target_count) + " exceeds the " +
                          std::to_string(prepared.order.order.size()) +
                          " candidate vertices of the subdivided mesh (vertex budget " +
                          std::to_string(options.domain.max_vertices) + ")");
  }

  // kThrow and kFill: dart throwing with count control, the gap fill after each pass.
  auto chosen = throw_with_count_control(input, prepared, options, progress, report);
  if (!chosen) return std::unexpected(chosen.error());
  detail::release_free_heap();  // the thrower's arrays, before the output's

  // kRelax.
  if (options.relax_sweeps > 0) {
    stage_start = Clock::now();
    std::vector<detail::RelaxPoint> relaxed;
    if (!relax(input, folds, prepared, options, progress, *chosen, report, relaxed))
      return cancelled();
    report.timings.relax_ms = elapsed_ms(stage_start);
    const auto vertex_count = static_cast<std::uint32_t>(prepared.domain.vertex_count());
    const auto gap_fills =
        static_cast<std::size_t>(std::count_if(chosen->samples.begin(), chosen->samples.end(),
                                               [&](std::uint32_t v) { return v >= vertex_count; }));
    result.points = to_point_set(input, checked->input_face, relaxed, gap_fills, report);
  } else {
    result.points = to_point_set(input, checked->input_face, prepared, *chosen, report);
  }
  report.output_count = result.points.size();
  report.timings.total_ms = elapsed_ms(start);
  progress.report(Stage::kDone, 1.0);
  return result;
}

}  // namespace bluedart::core
