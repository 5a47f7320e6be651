#include "bluedart/core/domain/subdivision.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/topology.h"
#include "common/random.h"
#include "domain/barycentric.h"
#include "domain/graph_assembly.h"

namespace bluedart::core {
namespace {

// Element counts of a mesh and of its midpoint subdivision: each edge gains a vertex, each
// face becomes four, each edge two plus three inside every face.
struct Counts {
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t faces = 0;
  Counts next() const { return {vertices + edges, 2 * edges + 3 * faces, 4 * faces}; }
};

constexpr std::uint32_t kNoVertex = 0xffffffffu;

// Counts for planning. Edges are estimated as 3F/2 (exact for closed manifolds, a slight
// undercount with boundaries), which keeps planning O(1) instead of a pass over all edges.
Counts counts_of(const TriangleMesh& mesh) {
  return {mesh.positions.size(), (3 * mesh.faces.size() + 1) / 2, mesh.faces.size()};
}

}  // namespace

SubdivisionPlan plan_subdivision(const TriangleMesh& mesh, double min_radius,
                                 const SubdivisionOptions& options) {
  SubdivisionPlan plan;
  if (mesh.faces.empty()) return plan;
  double edge_sum = 0;
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      edge_sum += (mesh.positions[face[k]] - mesh.positions[face[(k + 1) % 3]]).norm();
    }
  }
  const double mean_edge = edge_sum / (3.0 * static_cast<double>(mesh.faces.size()));

  // Area rule (paper): mean face area |M|/F_l <= fraction * |M|, i.e. F_l >= 1 / fraction.
  // Edge rule (ours): R_min / (mean_edge / 2^l) >= min_radius_in_edges.
  auto wants_more = [&](int level, std::size_t faces) {
    const bool area_rule = static_cast<double>(faces) * options.max_mean_face_area_fraction < 1.0;
    const bool edge_rule =
        options.min_radius_in_edges > 0 && min_radius > 0 &&
        min_radius * std::ldexp(1.0, level) < options.min_radius_in_edges * mean_edge;
    return area_rule || edge_rule;
  };

  Counts counts = counts_of(mesh);
  int level = 0;
  while (level < options.max_levels && wants_more(level, counts.faces)) {
    const Counts next = counts.next();
    if (next.vertices > options.max_vertices || next.faces > (std::size_t{1} << 31)) {
      plan.budget_limited = true;
      break;
    }
    counts = next;
    ++level;
  }
  plan.levels = level;
  return plan;
}

namespace {

// Location of the input vertices: any face using each, with a unit coordinate.
std::vector<SurfaceLocation> input_locations(const TriangleMesh& mesh) {
  std::vector<SurfaceLocation> location(mesh.positions.size());
  std::vector<bool> located(mesh.positions.size(), false);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex v = mesh.faces[f][k];
      if (located[v]) continue;
      located[v] = true;
      location[v].face = static_cast<FaceIndex>(f);
      location[v].barycentric = Eigen::Vector3f::Zero();
      location[v].barycentric[k] = 1.0f;
    }
  }
  return location;
}

// One 1-to-4 split of `current`. New edge vertices are appended to `current.positions` and
// `location`. With `graph_edges` null the new faces replace current.faces (and parents);
// otherwise the faces are not built and the new level's edges are appended to *graph_edges
// instead (each undirected edge exactly once: two halves per old edge, three per old face).
void split_level(const TriangleMesh& input, TriangleMesh& current,
                 std::vector<FaceIndex>& parent_face, std::vector<SurfaceLocation>& location,
                 detail::RandomEngine& random, const SubdivisionOptions& options,
                 std::vector<std::array<std::uint32_t, 2>>* graph_edges) {
  const std::size_t old_vertex_count = current.positions.size();
  // The new vertex of each edge of `current`, numbered in the order the faces first meet it.
  const MeshTopology topology = build_topology(current);
  std::vector<std::uint32_t> edge_vertex(topology.edges.size(), kNoVertex);
  std::uint32_t next_id = static_cast<std::uint32_t>(old_vertex_count);
  std::vector<std::array<VertexIndex, 3>> faces;
  std::vector<FaceIndex> parents;
  if (graph_edges == nullptr) {
    faces.reserve(current.faces.size() * 4);
    parents.reserve(current.faces.size() * 4);
  } else {
    graph_edges->reserve(current.faces.size() * 9 / 2 + 16);
  }
  const std::size_t new_vertex_bound = old_vertex_count + current.faces.size() * 3 / 2 + 16;
  current.positions.reserve(new_vertex_bound);
  location.reserve(new_vertex_bound);

  for (std::size_t f = 0; f < current.faces.size(); ++f) {
    const auto corner = current.faces[f];
    const FaceIndex parent = parent_face[f];
    std::array<VertexIndex, 3> mid{};
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = corner[k];
      const VertexIndex b = corner[(k + 1) % 3];
      std::uint32_t& id = edge_vertex[topology.face_edge[f * 3 + k]];
      const bool is_new = id == kNoVertex;
      if (is_new) id = next_id++;
      mid[k] = id;
      if (!is_new) continue;
      // New edge vertex at a + t (b - a), t = 1/2 or dithered along the edge.
      const double t =
          options.dithered ? 0.5 + detail::symmetric_draw(random, options.dither_amount) : 0.5;
      current.positions.push_back(current.positions[a] +
                                  t * (current.positions[b] - current.positions[a]));
      const SurfaceLocation vertex_location =
          detail::location_between(input, location[a], location[b], t, parent);
      location.push_back(vertex_location);
      if (graph_edges != nullptr) {
        graph_edges->push_back({a, id});
        graph_edges->push_back({id, b});
      }
    }
    if (graph_edges == nullptr) {
      faces.push_back({corner[0], mid[0], mid[2]});
      faces.push_back({mid[0], corner[1], mid[1]});
      faces.push_back({mid[2], mid[1], corner[2]});
      faces.push_back({mid[0], mid[1], mid[2]});
      for (int i = 0; i < 4; ++i) parents.push_back(parent);
    } else {
      graph_edges->push_back({mid[0], mid[1]});
      graph_edges->push_back({mid[1], mid[2]});
      graph_edges->push_back({mid[2], mid[0]});
    }
  }
  if (graph_edges == nullptr) {
    current.faces = std::move(faces);
    parent_face = std::move(parents);
  }
}

detail::RandomEngine dither_random(const SubdivisionOptions& options) {
  return detail::RandomEngine(options.seed ^ 0x9e3779b97f4a7c15ULL);
}

}  // namespace

SubdividedMesh subdivide(const TriangleMesh& mesh, int levels, const SubdivisionOptions& options) {
  SubdividedMesh result;
  result.mesh = mesh;
  result.levels = levels;
  result.parent_face.resize(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    result.parent_face[f] = static_cast<FaceIndex>(f);
  }
  result.location = input_locations(mesh);
  detail::RandomEngine random = dither_random(options);
  for (int level = 0; level < levels; ++level) {
    split_level(mesh, result.mesh, result.parent_face, result.location, random, options, nullptr);
  }
  return result;
}

SamplingDomain subdivide_to_graph(const TriangleMesh& mesh, int levels,
                                  const SubdivisionOptions& options) {
  SamplingDomain result;
  result.stats.kind = DomainKind::kSubdivisionLevels;
  result.stats.levels = levels;
  result.stats.face_count = mesh.faces.size() << (2 * levels);
  if (levels == 0) {
    result.positions = mesh.positions;
    result.location = input_locations(mesh);
    result.graph = build_graph(mesh);
    result.stats.vertex_count = result.positions.size();
    return result;
  }
  // All but the last level as faces; the last one straight into graph edges (same order of
  // dither draws as subdivide(), so both give the same vertices).
  TriangleMesh current = mesh;
  std::vector<FaceIndex> parent_face(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) parent_face[f] = static_cast<FaceIndex>(f);
  result.location = input_locations(mesh);
  detail::RandomEngine random = dither_random(options);
  for (int level = 0; level + 1 < levels; ++level) {
    split_level(mesh, current, parent_face, result.location, random, options, nullptr);
  }
  std::vector<std::array<std::uint32_t, 2>> edges;
  split_level(mesh, current, parent_face, result.location, random, options, &edges);
  current.faces = {};
  parent_face = {};
  result.positions = std::move(current.positions);
  const auto& positions = result.positions;
  result.graph = detail::graph_from_edges(positions.size(), [&](const auto& emit) {
    for (const auto& [a, b] : edges)
      emit(a, b, static_cast<float>((positions[a] - positions[b]).norm()));
  });
  result.stats.vertex_count = result.positions.size();
  return result;
}

}  // namespace bluedart::core
