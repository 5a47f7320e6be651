#include "bluedart/core/subdivision.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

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

// Undirected edges keyed by their smaller endpoint: edges whose smaller endpoint is v sit in
// slots [start[v], start[v+1]) with the larger endpoint and an id. Built in O(F).
class EdgeTable {
 public:
  explicit EdgeTable(const TriangleMesh& mesh) : start_(mesh.positions.size() + 1, 0) {
    for (const auto& face : mesh.faces) {
      for (int k = 0; k < 3; ++k) ++start_[std::min(face[k], face[(k + 1) % 3]) + 1];
    }
    for (std::size_t v = 0; v + 1 < start_.size(); ++v) start_[v + 1] += start_[v];
    used_.assign(start_.size() - 1, 0);
    other_.resize(start_.back());
    id_.resize(start_.back());
  }

  // Id of edge (a, b), inserting it with id `next_id` (then incremented) when new.
  std::uint32_t find_or_insert(std::uint32_t a, std::uint32_t b, std::uint32_t& next_id) {
    const std::uint32_t low = std::min(a, b);
    const std::uint32_t high = std::max(a, b);
    const std::uint32_t first = start_[low];
    const std::uint32_t last = first + used_[low];
    for (std::uint32_t slot = first; slot < last; ++slot) {
      if (other_[slot] == high) return id_[slot];
    }
    other_[last] = high;
    id_[last] = next_id;
    ++used_[low];
    return next_id++;
  }

 private:
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> used_;
  std::vector<std::uint32_t> other_;
  std::vector<std::uint32_t> id_;
};

// Barycentric coordinates of a vertex with location `location` expressed in input face
// `face`. Exact when the vertex lies on the boundary of `face` (it shares input vertices with
// it); this is always the case for the endpoints of an edge of a sub-face of `face`.
Eigen::Vector3f coordinates_in(const TriangleMesh& input, const SurfaceLocation& location,
                               FaceIndex face) {
  if (location.face == face) return location.barycentric;
  const auto& from = input.faces[location.face];
  const auto& to = input.faces[face];
  Eigen::Vector3f result = Eigen::Vector3f::Zero();
  for (int i = 0; i < 3; ++i) {
    if (location.barycentric[i] == 0.0f) continue;
    for (int j = 0; j < 3; ++j) {
      if (to[j] == from[i]) result[j] += location.barycentric[i];
    }
  }
  return result;
}

Counts counts_of(const TriangleMesh& mesh) {
  std::uint32_t edge_count = 0;
  EdgeTable table(mesh);
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) table.find_or_insert(face[k], face[(k + 1) % 3], edge_count);
  }
  return {mesh.positions.size(), edge_count, mesh.faces.size()};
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
    const bool area_rule =
        static_cast<double>(faces) * options.max_mean_face_area_fraction < 1.0;
    const bool edge_rule = options.min_radius_in_edges > 0 && min_radius > 0 &&
                           min_radius * std::ldexp(1.0, level) <
                               options.min_radius_in_edges * mean_edge;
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

SubdividedMesh subdivide(const TriangleMesh& mesh, int levels, const SubdivisionOptions& options) {
  SubdividedMesh result;
  result.mesh = mesh;
  result.levels = levels;
  result.parent_face.resize(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    result.parent_face[f] = static_cast<FaceIndex>(f);
  }
  // Input vertices: the location of each is any face using it, with a unit coordinate.
  result.location.assign(mesh.positions.size(), SurfaceLocation{});
  std::vector<bool> located(mesh.positions.size(), false);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex v = mesh.faces[f][k];
      if (located[v]) continue;
      located[v] = true;
      SurfaceLocation location;
      location.face = static_cast<FaceIndex>(f);
      location.barycentric = Eigen::Vector3f::Zero();
      location.barycentric[k] = 1.0f;
      result.location[v] = location;
    }
  }

  std::mt19937_64 random(options.seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> shift(-options.dither_amount, options.dither_amount);

  for (int level = 0; level < levels; ++level) {
    TriangleMesh& current = result.mesh;
    const std::size_t old_vertex_count = current.positions.size();
    EdgeTable table(current);
    std::uint32_t next_id = static_cast<std::uint32_t>(old_vertex_count);
    std::vector<std::array<VertexIndex, 3>> faces;
    faces.reserve(current.faces.size() * 4);
    std::vector<FaceIndex> parents;
    parents.reserve(current.faces.size() * 4);
    // Upper bound on new vertices: one per face edge.
    current.positions.reserve(old_vertex_count + current.faces.size() * 3 / 2 + 16);
    result.location.reserve(current.positions.capacity());

    for (std::size_t f = 0; f < current.faces.size(); ++f) {
      const auto corner = current.faces[f];
      const FaceIndex parent = result.parent_face[f];
      std::array<VertexIndex, 3> mid{};
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = corner[k];
        const VertexIndex b = corner[(k + 1) % 3];
        const std::uint32_t id = table.find_or_insert(a, b, next_id);
        mid[k] = id;
        if (id == current.positions.size()) {
          // New edge vertex at a + t (b - a), t = 1/2 or dithered along the edge.
          const double t = options.dithered ? 0.5 + shift(random) : 0.5;
          current.positions.push_back(current.positions[a] +
                                      t * (current.positions[b] - current.positions[a]));
          SurfaceLocation location;
          location.face = parent;
          const Eigen::Vector3f bary_a = coordinates_in(mesh, result.location[a], parent);
          const Eigen::Vector3f bary_b = coordinates_in(mesh, result.location[b], parent);
          location.barycentric = static_cast<float>(1.0 - t) * bary_a +
                                 static_cast<float>(t) * bary_b;
          // Keep exact zeros: a coordinate zero at both ends stays zero.
          for (int i = 0; i < 3; ++i) {
            if (bary_a[i] == 0.0f && bary_b[i] == 0.0f) location.barycentric[i] = 0.0f;
          }
          result.location.push_back(location);
        }
      }
      faces.push_back({corner[0], mid[0], mid[2]});
      faces.push_back({mid[0], corner[1], mid[1]});
      faces.push_back({mid[2], mid[1], corner[2]});
      faces.push_back({mid[0], mid[1], mid[2]});
      for (int i = 0; i < 4; ++i) parents.push_back(parent);
    }
    current.faces = std::move(faces);
    result.parent_face = std::move(parents);
  }
  return result;
}

}  // namespace bluedart::core
