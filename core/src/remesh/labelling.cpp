#include "remesh/labelling.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <span>

#include "analysis/closest_point_grid.h"
#include "domain/longest_edge_bisection.h"
#include "domain/shortest_paths.h"

namespace bluedart::core::detail {

namespace {

// Union-find over face corners (slot f * 3 + k), smaller root wins so roots are deterministic.
class Corners {
 public:
  explicit Corners(std::size_t count) : parent_(count) {
    std::iota(parent_.begin(), parent_.end(), 0u);
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

int corner_of(const std::array<VertexIndex, 3>& face, VertexIndex v) {
  return face[0] == v ? 0 : face[1] == v ? 1 : 2;
}

// The input edge shared by two input faces, as an index into `topology.edges`, or -1.
long long shared_input_edge(const TriangleMesh& input, const MeshTopology& topology, FaceIndex p,
                            FaceIndex q) {
  std::array<VertexIndex, 2> common{};
  int found = 0;
  for (const VertexIndex a : input.faces[p]) {
    for (const VertexIndex b : input.faces[q]) {
      if (a == b && found < 2) common[found++] = a;
    }
  }
  if (found != 2) return -1;
  const std::array<VertexIndex, 2> key{std::min(common[0], common[1]),
                                       std::max(common[0], common[1])};
  const auto it = std::lower_bound(topology.edges.begin(), topology.edges.end(), key);
  if (it == topology.edges.end() || *it != key) return -1;
  return it - topology.edges.begin();
}

}  // namespace

CutTessellation build_cut_tessellation(const TriangleMesh& input, const MeshTopology& topology,
                                       const std::vector<std::uint8_t>& edge_is_crease,
                                       const TessellationOptions& options) {
  BisectionOptions bisection;
  bisection.max_edge_length = options.max_edge_length;
  bisection.max_vertices = options.max_vertices;
  SubdividedMesh fine = bisect_longest_edges(input, bisection);
  const MeshTopology fine_topology = build_topology(fine.mesh);
  const std::size_t face_count = fine.mesh.faces.size();
  const std::size_t edge_count = fine_topology.edges.size();

  // Faces of every fine edge: the count and the first two.
  std::vector<std::uint32_t> edge_faces(edge_count, 0);
  std::vector<std::array<FaceIndex, 2>> first_faces(edge_count);
  for (std::size_t slot = 0; slot < 3 * face_count; ++slot) {
    const EdgeIndex e = fine_topology.face_edge[slot];
    if (edge_faces[e] < 2) first_faces[e][edge_faces[e]] = static_cast<FaceIndex>(slot / 3);
    ++edge_faces[e];
  }

  CutTessellation out;
  out.budget_limited = fine.budget_limited;
  out.side_kind.assign(3 * face_count, SideKind::kInterior);
  Corners corners(3 * face_count);
  for (std::size_t slot = 0; slot < 3 * face_count; ++slot) {
    const EdgeIndex e = fine_topology.face_edge[slot];
    const auto f = static_cast<FaceIndex>(slot / 3);
    if (edge_faces[e] == 1) {
      out.side_kind[slot] = SideKind::kBoundary;
      continue;
    }
    if (edge_faces[e] > 2) {
      out.side_kind[slot] = SideKind::kCrease;
      continue;
    }
    const FaceIndex g = first_faces[e][0] == f ? first_faces[e][1] : first_faces[e][0];
    const FaceIndex p = fine.parent_face[f];
    const FaceIndex q = fine.parent_face[g];
    if (p != q) {
      const long long input_edge = shared_input_edge(input, topology, p, q);
      if (input_edge < 0 ||
          (!edge_is_crease.empty() && edge_is_crease[static_cast<std::size_t>(input_edge)])) {
        out.side_kind[slot] = SideKind::kCrease;
        continue;
      }
    }
    if (g < f) continue;  // each interior edge joined once
    const auto& face_f = fine.mesh.faces[f];
    const auto& face_g = fine.mesh.faces[g];
    const int k = static_cast<int>(slot % 3);
    for (const VertexIndex v : {face_f[k], face_f[(k + 1) % 3]}) {
      corners.unite(f * 3 + corner_of(face_f, v), g * 3 + corner_of(face_g, v));
    }
  }

  // One cut vertex per class of corners, numbered in corner order.
  std::vector<std::uint32_t> vertex_of_root(3 * face_count, kNoLabel);
  out.mesh.faces.resize(face_count);
  for (std::uint32_t corner = 0; corner < 3 * face_count; ++corner) {
    const std::uint32_t root = corners.find(corner);
    if (vertex_of_root[root] == kNoLabel) {
      vertex_of_root[root] = static_cast<std::uint32_t>(out.mesh.positions.size());
      out.mesh.positions.push_back(fine.mesh.positions[fine.mesh.faces[corner / 3][corner % 3]]);
    }
    out.mesh.faces[corner / 3][corner % 3] = vertex_of_root[root];
  }
  out.parent_face = std::move(fine.parent_face);
  out.graph = build_unfolded_graph(out.mesh);
  double total = 0;
  for (const auto& [a, b] : fine_topology.edges) {
    total += (fine.mesh.positions[a] - fine.mesh.positions[b]).norm();
  }
  out.mean_edge_length = edge_count > 0 ? total / static_cast<double>(edge_count) : 0.0;
  return out;
}

struct FineFaceLocator::Impl {
  explicit Impl(const CutTessellation& t) : grid(t.mesh, std::max(t.mean_edge_length, 1e-300)) {}
  FaceGrid grid;
};

FineFaceLocator::FineFaceLocator(const CutTessellation& tessellation)
    : tessellation_(&tessellation), impl_(std::make_unique<Impl>(tessellation)) {}
FineFaceLocator::~FineFaceLocator() = default;

std::uint32_t FineFaceLocator::nearest_face(const Eigen::Vector3d& p, FaceIndex input_face,
                                            double max_distance) const {
  std::uint32_t best = kNoLabel;
  double best_distance = max_distance;
  impl_->grid.query(p, max_distance, [&](FaceIndex f) {
    if (tessellation_->parent_face[f] != input_face) return;
    const double d = (closest_point_on_face(tessellation_->mesh, f, p) - p).norm();
    if (d < best_distance || (d == best_distance && f < best)) {
      best_distance = d;
      best = f;
    }
  });
  return best;
}

Labelling label_vertices(const CutTessellation& tessellation, const FineFaceLocator& locator,
                         const std::vector<LabelSeed>& seeds) {
  const std::size_t vertex_count = tessellation.mesh.positions.size();
  Labelling out;
  out.label.assign(vertex_count, kNoLabel);
  out.distance.assign(vertex_count, std::numeric_limits<float>::infinity());
  out.seed_faces.resize(seeds.size());

  // Sources: the corners of the fine faces holding each sample, at their Euclidean distance.
  struct Seeded {
    std::uint32_t vertex;
    float distance;
    std::uint32_t sample;
  };
  std::vector<Seeded> seeded;
  const double search = 2.0 * tessellation.mean_edge_length;
  for (std::uint32_t i = 0; i < seeds.size(); ++i) {
    for (const FaceIndex input_face : seeds[i].input_faces) {
      std::uint32_t f = locator.nearest_face(seeds[i].position, input_face,
                                             1e-6 * tessellation.mean_edge_length);
      if (f == kNoLabel) f = locator.nearest_face(seeds[i].position, input_face, search);
      if (f == kNoLabel) continue;
      out.seed_faces[i].push_back(f);
      for (const VertexIndex v : tessellation.mesh.faces[f]) {
        const auto d =
            static_cast<float>((tessellation.mesh.positions[v] - seeds[i].position).norm());
        seeded.push_back({v, d, i});
      }
    }
  }
  std::sort(seeded.begin(), seeded.end(), [](const Seeded& a, const Seeded& b) {
    return a.vertex != b.vertex ? a.vertex < b.vertex
                                : a.distance != b.distance ? a.distance < b.distance
                                                           : a.sample < b.sample;
  });
  std::vector<SearchSource> sources;
  for (std::size_t i = 0; i < seeded.size(); ++i) {
    if (i == 0 || seeded[i].vertex != seeded[i - 1].vertex) {
      sources.push_back({seeded[i].vertex, seeded[i].distance});
    }
  }

  // One multi-source run; a vertex takes the lowest sample index among the seeds and the
  // settled neighbours that give its distance exactly (the kernel sums floats the same way).
  ShortestPaths<StampedLabels> search_paths{StampedLabels(vertex_count)};
  auto seed_range = [&](std::uint32_t v) {
    const auto it = std::lower_bound(
        seeded.begin(), seeded.end(), v,
        [](const Seeded& s, std::uint32_t vertex) { return s.vertex < vertex; });
    return it;
  };
  search_paths.run(tessellation.graph, std::span<const SearchSource>(sources),
                   std::numeric_limits<float>::infinity(), [&](std::uint32_t v, float d) {
                     std::uint32_t label = kNoLabel;
                     for (auto it = seed_range(v); it != seeded.end() && it->vertex == v; ++it) {
                       if (it->distance == d) label = std::min(label, it->sample);
                     }
                     for_each_out_edge(tessellation.graph, v, [&](std::uint32_t u, float length) {
                       if (out.label[u] != kNoLabel && out.distance[u] + length == d) {
                         label = std::min(label, out.label[u]);
                       }
                     });
                     out.label[v] = label;
                     out.distance[v] = d;
                     return true;
                   });
  return out;
}

}  // namespace bluedart::core::detail
