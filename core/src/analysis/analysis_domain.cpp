#include "analysis/analysis_domain.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "domain/longest_edge_bisection.h"
#include "domain/morton_order.h"

namespace bluedart::core::detail {
namespace {

double mean_edge_length(const TriangleMesh& mesh) {
  double total = 0;
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      total += (mesh.positions[face[k]] - mesh.positions[face[(k + 1) % 3]]).norm();
    }
  }
  return mesh.faces.empty() ? 0.0 : total / (3.0 * double(mesh.faces.size()));
}

// Renumbers the vertices of M_sub along a Morton curve so that the searches, which walk
// the surface locally, touch nearby memory. M_sub's vertex locations are dropped (unused).
void reorder_vertices(SubdividedMesh& sub) {
  TriangleMesh& mesh = sub.mesh;
  const std::size_t count = mesh.positions.size();
  const std::vector<std::uint32_t> new_index = morton_order(mesh.positions);
  std::vector<Eigen::Vector3d> positions(count);
  for (std::uint32_t v = 0; v < count; ++v) positions[new_index[v]] = mesh.positions[v];
  mesh.positions = std::move(positions);
  for (auto& face : mesh.faces) {
    for (VertexIndex& v : face) v = new_index[v];
  }
  sub.location.clear();
}

// M_sub: levels come in factors of 2 of the edge length: take the one whose edges per d_max
// is nearest to edges_per_dmax in ratio (within a factor sqrt(2)), not the first at or above
// it, which would often cost 4 times the searches for little accuracy.
SubdividedMesh refine(const TriangleMesh& mesh, double smallest_dmax,
                      const SpectrumOptions& options) {
  SubdivisionOptions subdivision = options.subdivision;
  if (options.domain == SpectrumDomain::kBisected) {
    // No edge longer than 2 d_max / edges_per_dmax: the mean edge comes out near
    // d_max / edges_per_dmax, as with the levels.
    BisectionOptions bisection;
    bisection.max_edge_length = 2.0 * smallest_dmax / options.edges_per_dmax;
    bisection.max_vertices = subdivision.max_vertices;
    bisection.dither_amount = subdivision.dithered ? subdivision.dither_amount : 0.0;
    bisection.seed = subdivision.seed;
    return bisect_longest_edges(mesh, bisection);
  }
  subdivision.min_radius_in_edges = options.edges_per_dmax / std::numbers::sqrt2;
  const SubdivisionPlan plan = plan_subdivision(mesh, smallest_dmax, subdivision);
  SubdividedMesh sub = subdivide(mesh, plan.levels, subdivision);
  sub.budget_limited = sub.budget_limited || plan.budget_limited;
  return sub;
}

// Bucket width: the shortest edge (every vertex expanded once), but not so short that a
// search radius of a few d_max needs more than a few thousand buckets.
float bucket_width(const CompactGraph& graph, double search_radius) {
  float shortest = std::numeric_limits<float>::infinity();
  for (const CompactGraph::Edge& edge : graph.edges) {
    if (edge.length > 0) shortest = std::min(shortest, edge.length);
  }
  return std::max(std::isfinite(shortest) ? shortest : 1.0f,
                  static_cast<float>(search_radius / 2048.0));
}

// Position and a third of each incident face's area per M_sub vertex.
std::vector<AnalysisDomain::VertexRecord> vertex_records(const TriangleMesh& sub) {
  std::vector<AnalysisDomain::VertexRecord> vertices(sub.positions.size());
  for (std::size_t v = 0; v < sub.positions.size(); ++v) vertices[v].position = sub.positions[v];
  for (FaceIndex f = 0; f < sub.faces.size(); ++f) {
    const double third = face_area(sub, f) / 3.0;
    for (VertexIndex v : sub.faces[f]) vertices[v].area += third;
  }
  return vertices;
}

// Children of each input face, by counting sort on parent_face.
void index_children(AnalysisDomain& domain) {
  const std::size_t input_faces = domain.mesh.faces.size();
  const std::size_t sub_faces = domain.sub.mesh.faces.size();
  domain.children_offset.assign(input_faces + 1, 0);
  for (FaceIndex parent : domain.sub.parent_face) ++domain.children_offset[parent + 1];
  for (std::size_t f = 0; f < input_faces; ++f) {
    domain.children_offset[f + 1] += domain.children_offset[f];
  }
  domain.children.resize(sub_faces);
  std::vector<std::uint32_t> fill(domain.children_offset.begin(), domain.children_offset.end() - 1);
  for (FaceIndex f = 0; f < sub_faces; ++f) {
    domain.children[fill[domain.sub.parent_face[f]]++] = f;
  }
}

}  // namespace

std::string format_number(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

Result<AnalysisDomain> check_input(const TriangleMesh& input, const SpectrumOptions& options) {
  auto checked = check_mesh(input, options.check);
  if (!checked) return std::unexpected(checked.error());
  AnalysisDomain domain;
  domain.mesh = std::move(checked->mesh);
  domain.components = checked->report.components;
  domain.area = surface_area(domain.mesh);
  domain.diagonal = bounding_box(domain.mesh).diagonal();
  if (!(domain.area > 0)) {
    return make_error(ErrorCode::kBadInput, "mesh: surface area is zero");
  }
  return domain;
}

void build_face_grid(AnalysisDomain& domain) {
  domain.grid = std::make_unique<FaceGrid>(domain.mesh, mean_edge_length(domain.mesh));
}

Result<void> refine_domain(AnalysisDomain& domain, std::size_t largest_count,
                           const SpectrumOptions& options) {
  const double smallest_dmax = max_packing_distance(domain.area, largest_count);
  domain.sub = refine(domain.mesh, smallest_dmax, options);
  const double sub_edge = mean_edge_length(domain.sub.mesh);
  if (!(sub_edge > 0) || smallest_dmax / sub_edge < 1.0) {
    return make_error(
        ErrorCode::kLimitExceeded,
        "subdivision.max_vertices: " + std::to_string(options.subdivision.max_vertices) +
            " vertices give a mean edge of " + format_number(sub_edge) + ", longer than d_max = " +
            format_number(smallest_dmax) + "; raise the budget or analyze fewer points");
  }
  reorder_vertices(domain.sub);
  return {};
}

void build_search_graph(AnalysisDomain& domain, std::size_t largest_count,
                        const SpectrumOptions& options) {
  const double smallest_dmax = max_packing_distance(domain.area, largest_count);
  domain.graph = analysis_graph(domain.sub.mesh, options.use_unfolded_edges);
  domain.shortest_edge = bucket_width(domain.graph, options.neighborhood_radius * smallest_dmax);
}

void index_sub_faces(AnalysisDomain& domain) {
  domain.vertices = vertex_records(domain.sub.mesh);
  index_children(domain);
}

Result<AnalysisDomain> prepare_domain(const TriangleMesh& input, std::size_t largest_count,
                                      const SpectrumOptions& options) {
  auto domain = check_input(input, options);
  if (!domain) return domain;
  if (auto refined = refine_domain(*domain, largest_count, options); !refined) {
    return std::unexpected(refined.error());
  }
  build_search_graph(*domain, largest_count, options);
  index_sub_faces(*domain);
  build_face_grid(*domain);
  return domain;
}

}  // namespace bluedart::core::detail
