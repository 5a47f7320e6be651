#include "bluedart/core/domain/sampling_domain.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "bluedart/core/domain/refinement.h"
#include "bluedart/core/domain/subdivision.h"
#include "common/parallel.h"

namespace bluedart::core {
namespace {

// The paper's levels. The unfolded edges need M_sub's faces: then the levels are applied in
// full, the graph built and the faces dropped; at level 0 the checked input's own faces serve.
SamplingDomain subdivision_levels(const TriangleMesh& mesh, double min_radius,
                                  const DomainOptions& options) {
  const SubdivisionOptions subdivision = subdivision_options(options);
  const SubdivisionPlan plan = plan_subdivision(mesh, min_radius, subdivision);
  SamplingDomain domain;
  if (options.unfolded_edges && plan.levels > 0) {
    SubdividedMesh full = subdivide(mesh, plan.levels, subdivision);
    domain.graph = build_unfolded_graph(full.mesh);
    domain.stats.kind = DomainKind::kSubdivisionLevels;
    domain.stats.levels = full.levels;
    domain.stats.face_count = full.mesh.faces.size();
    domain.location = std::move(full.location);
    domain.positions = std::move(full.mesh.positions);
  } else {
    domain = subdivide_to_graph(mesh, plan.levels, subdivision);
    if (options.unfolded_edges) {
      domain.graph = SurfaceGraph{};  // release the plain graph before building this one
      domain.graph = build_unfolded_graph(mesh);
    }
  }
  domain.stats.levels = plan.levels;
  domain.stats.budget_limited = plan.budget_limited;
  domain.stats.vertex_count = domain.positions.size();
  return domain;
}

}  // namespace

SubdivisionOptions subdivision_options(const DomainOptions& options) {
  SubdivisionOptions subdivision;
  subdivision.max_mean_face_area_fraction = options.max_mean_face_area_fraction;
  subdivision.min_radius_in_edges = resolved_radius_in_edges(options);
  subdivision.max_vertices = options.max_vertices;
  subdivision.max_levels = options.max_levels;
  subdivision.dithered = options.dithered;
  subdivision.dither_amount = options.dither_amount;
  subdivision.seed = options.seed;
  return subdivision;
}

Result<void> validate(const DomainOptions& options) {
  auto invalid = [](std::string field, const std::string& value, std::string range) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'domain." + field + "' = " + value + " is out of range " + range);
  };
  if (!(options.max_mean_face_area_fraction > 0 && options.max_mean_face_area_fraction <= 1)) {
    return invalid("max_mean_face_area_fraction",
                   std::to_string(options.max_mean_face_area_fraction), "(0, 1]");
  }
  if (options.radius_in_edges &&
      !(*options.radius_in_edges >= 0 && *options.radius_in_edges <= 64)) {
    return invalid("radius_in_edges", std::to_string(*options.radius_in_edges), "[0, 64]");
  }
  if (options.max_vertices < 1 || options.max_vertices >= (std::size_t{1} << 31)) {
    return invalid("max_vertices", std::to_string(options.max_vertices), "[1, 2^31)");
  }
  if (options.max_levels < 0 || options.max_levels > 12) {
    return invalid("max_levels", std::to_string(options.max_levels), "[0, 12]");
  }
  if (!(options.dither_amount >= 0 && options.dither_amount < 0.5)) {
    return invalid("dither_amount", std::to_string(options.dither_amount), "[0, 0.5)");
  }
  if (options.threads > 1024) {
    return invalid("threads", std::to_string(options.threads), "[0, 1024]");
  }
  return {};
}

double resolved_radius_in_edges(const DomainOptions& options) {
  if (options.radius_in_edges) return *options.radius_in_edges;
  return options.kind == DomainKind::kRefined ? 1.25 : 1.5;
}

RefinementOptions refinement_options(const DomainOptions& options, double surface_area,
                                     double min_radius) {
  RefinementOptions refinement;
  // The edge of an equilateral triangle of the paper's mean face area.
  const double area_edge =
      std::sqrt(4.0 / std::sqrt(3.0) * options.max_mean_face_area_fraction * surface_area);
  refinement.max_edge_length = area_edge;
  const double radius_in_edges = resolved_radius_in_edges(options);
  if (radius_in_edges > 0) {
    refinement.max_edge_length = std::min(area_edge, min_radius / radius_in_edges);
  }
  refinement.max_vertices = std::max<std::size_t>(options.max_vertices, 3);
  refinement.dither_amount = options.dithered ? options.dither_amount : 0.0;
  refinement.seed = options.seed;
  refinement.unfolded_edges = options.unfolded_edges;
  refinement.threads = detail::resolve_threads(options.threads);
  refinement.surface_area = surface_area;
  return refinement;
}

Result<SamplingDomain> build_domain(const TriangleMesh& mesh, const MeshTopology& topology,
                                    double min_radius, const DomainOptions& options,
                                    const std::function<bool(double)>& progress,
                                    double surface_area) {
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  if (options.kind == DomainKind::kSubdivisionLevels) {
    return subdivision_levels(mesh, min_radius, options);
  }
  if (!(surface_area > 0)) surface_area = core::surface_area(mesh);
  RefinementOptions refinement = refinement_options(options, surface_area, min_radius);
  refinement.progress = progress;
  return refine_domain(mesh, topology, refinement);
}

Result<SamplingDomain> build_domain(const TriangleMesh& mesh,
                                    std::shared_ptr<const MeshTopology> topology, double min_radius,
                                    const DomainOptions& options,
                                    const std::function<bool(double)>& progress,
                                    double surface_area) {
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  if (options.kind == DomainKind::kSubdivisionLevels) {
    topology.reset();  // the levels do not read it
    return subdivision_levels(mesh, min_radius, options);
  }
  if (!(surface_area > 0)) surface_area = core::surface_area(mesh);
  RefinementOptions refinement = refinement_options(options, surface_area, min_radius);
  refinement.progress = progress;
  return refine_domain(mesh, std::move(topology), refinement);
}

}  // namespace bluedart::core
