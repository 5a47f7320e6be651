#include "features/crease_curves.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "features/recent_normals.h"

namespace bluedart::core::detail {
namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

// Whether face f runs from a to b (side a -> b) rather than b -> a.
bool runs_forward(const TriangleMesh& mesh, FaceIndex f, VertexIndex a, VertexIndex b) {
  const auto& face = mesh.faces[f];
  for (int k = 0; k < 3; ++k) {
    if (face[k] == a && face[(k + 1) % 3] == b) return true;
  }
  return false;
}

// The crease edges at each vertex, in compressed rows, and which are still kept.
struct CreaseGraph {
  std::vector<std::uint32_t> offsets;
  std::vector<EdgeIndex> edges;
  std::vector<std::uint32_t> degree;  // kept edges at each vertex
};

// A branch: the edges from a node (or, on a closed loop, from any vertex) to the next node.
struct Branch {
  std::vector<EdgeIndex> edges;
  std::vector<VertexIndex> vertices;  // edges.size() + 1 entries (first == last on a loop)
  double length = 0;
};

class Linker {
 public:
  Linker(const TriangleMesh& mesh, const MeshTopology& topology, std::vector<std::uint8_t>& kept)
      : mesh_(mesh), topology_(topology), kept_(kept) {
    const std::size_t vertex_count = mesh.positions.size();
    graph_.offsets.assign(vertex_count + 1, 0);
    for (EdgeIndex e = 0; e < kept.size(); ++e) {
      if (!kept[e]) continue;
      ++graph_.offsets[topology.edges[e][0] + 1];
      ++graph_.offsets[topology.edges[e][1] + 1];
    }
    for (std::size_t v = 0; v < vertex_count; ++v) graph_.offsets[v + 1] += graph_.offsets[v];
    graph_.edges.resize(graph_.offsets.back());
    graph_.degree.assign(vertex_count, 0);
    for (EdgeIndex e = 0; e < kept.size(); ++e) {
      if (!kept[e]) continue;
      for (const VertexIndex v : topology.edges[e])
        graph_.edges[graph_.offsets[v] + graph_.degree[v]++] = e;
    }
    visited_.assign(kept.size(), 0);
  }

  std::uint32_t degree(VertexIndex v) const { return graph_.degree[v]; }
  double edge_length(EdgeIndex e) const {
    return (mesh_.positions[topology_.edges[e][0]] - mesh_.positions[topology_.edges[e][1]]).norm();
  }

  // Calls visit(branch) once per branch of the kept edges: those from every node first, then
  // the closed loops.
  template <class Visit>
  void for_each_branch(Visit&& visit) {
    ++stamp_;
    const std::size_t vertex_count = mesh_.positions.size();
    for (VertexIndex v = 0; v < vertex_count; ++v) {
      if (graph_.degree[v] == 0 || graph_.degree[v] == 2) continue;
      for (std::uint32_t k = graph_.offsets[v]; k < graph_.offsets[v + 1]; ++k) {
        const EdgeIndex e = graph_.edges[k];
        if (!kept_[e] || visited_[e] == stamp_) continue;
        visit(trace(v, e));
      }
    }
    for (EdgeIndex e = 0; e < kept_.size(); ++e) {
      if (!kept_[e] || visited_[e] == stamp_) continue;
      visit(trace(topology_.edges[e][0], e));
    }
  }

  void remove(const Branch& branch) {
    for (const EdgeIndex e : branch.edges) {
      kept_[e] = 0;
      for (const VertexIndex v : topology_.edges[e]) --graph_.degree[v];
    }
  }

 private:
  Branch trace(VertexIndex from, EdgeIndex first) {
    Branch branch;
    branch.vertices.push_back(from);
    EdgeIndex e = first;
    VertexIndex at = from;
    while (true) {
      visited_[e] = stamp_;
      branch.edges.push_back(e);
      branch.length += edge_length(e);
      const auto& ends = topology_.edges[e];
      at = ends[0] == at ? ends[1] : ends[0];
      branch.vertices.push_back(at);
      if (at == from || graph_.degree[at] != 2) break;
      EdgeIndex next = kNone;
      for (std::uint32_t k = graph_.offsets[at]; k < graph_.offsets[at + 1]; ++k) {
        const EdgeIndex candidate = graph_.edges[k];
        if (kept_[candidate] && candidate != e) next = candidate;
      }
      if (next == kNone || visited_[next] == stamp_) break;
      e = next;
    }
    return branch;
  }

  const TriangleMesh& mesh_;
  const MeshTopology& topology_;
  std::vector<std::uint8_t>& kept_;
  CreaseGraph graph_;
  std::vector<std::uint32_t> visited_;
  std::uint32_t stamp_ = 0;
};

// The point at arc length `distance` from vertex index i of the branch's vertex sequence,
// walking in `step` (+1 or -1) direction; stops at the branch's ends (wrapping on a loop).
Eigen::Vector3d point_along(const TriangleMesh& mesh, const Branch& branch, bool is_loop,
                            std::size_t i, int step, double distance) {
  const std::size_t count = branch.vertices.size() - (is_loop ? 1 : 0);  // distinct vertices
  std::size_t at = i;
  double left = distance;
  constexpr int kMaxSteps = 64;
  for (int s = 0; s < kMaxSteps; ++s) {
    std::size_t next;
    if (is_loop) {
      next = step > 0 ? (at + 1) % count : (at + count - 1) % count;
    } else {
      if ((step < 0 && at == 0) || (step > 0 && at + 1 >= branch.vertices.size())) break;
      next = step > 0 ? at + 1 : at - 1;
    }
    const Eigen::Vector3d& p = mesh.positions[branch.vertices[at]];
    const Eigen::Vector3d& q = mesh.positions[branch.vertices[next]];
    const double length = (q - p).norm();
    if (length >= left) return p + (q - p) * (length > 0 ? left / length : 0.0);
    left -= length;
    at = next;
    if (is_loop && at == i) break;
  }
  return mesh.positions[branch.vertices[at]];
}

// The cosine the crease test compares for an edge of two faces, given whether each runs
// along it from its smaller vertex to its larger: that of their normals when they are
// consistently oriented (one each way), else 1 - 2 l2 of their normal tensor.
double pair_cosine(const TriangleMesh& mesh, FaceIndex f0, bool forward0, FaceIndex f1,
                   bool forward1, RecentNormals& normals) {
  if (forward0 != forward1) {
    const Eigen::Vector3d n0 = normals.of(f0);
    const Eigen::Vector3d n1 = normals.of(f1);
    if (n0.squaredNorm() == 0 || n1.squaredNorm() == 0) return 1.0;
    return n0.dot(n1);
  }
  return 1.0 - 2.0 * normal_tensor_eigenvalues(mesh, {f0, f1})[1];
}

// The cosine the crease test compares (see find_crease_curves) for the edge (a, b), a < b,
// of these faces: pair_cosine for two, else 1 - 2 l2 of the fan's normal tensor; 1 on a
// boundary.
double crease_cosine(const TriangleMesh& mesh, VertexIndex a, VertexIndex b,
                     const std::vector<FaceIndex>& faces, RecentNormals& normals) {
  if (faces.size() < 2) return 1.0;
  if (faces.size() == 2) {
    return pair_cosine(mesh, faces[0], runs_forward(mesh, faces[0], a, b), faces[1],
                       runs_forward(mesh, faces[1], a, b), normals);
  }
  return 1.0 - 2.0 * normal_tensor_eigenvalues(mesh, faces)[1];
}

// The length of edge number edges.size() / 2 in increasing order of length (what
// nth_element finds in a table of them), without that table: the squared lengths order as
// the lengths do (norm() is the square root of squaredNorm()) and, being non-negative doubles,
// as their bit patterns, so a histogram of their top bits finds the bin that holds it and a
// second scan keeps that bin's alone. With a NaN among them, from the table.
double median_edge_length(const TriangleMesh& mesh, const MeshTopology& topology) {
  const std::size_t edge_count = topology.edges.size();
  auto squared_length = [&](EdgeIndex e) {
    const auto [a, b] = topology.edges[e];
    return (mesh.positions[a] - mesh.positions[b]).squaredNorm();
  };
  const std::size_t rank = edge_count / 2;
  constexpr int kBinShift = 64 - 20;
  std::vector<std::uint32_t> histogram(std::size_t{1} << (64 - kBinShift), 0);
  bool has_nan = false;
  for (EdgeIndex e = 0; e < edge_count; ++e) {
    const double squared = squared_length(e);
    has_nan = has_nan || std::isnan(squared);
    ++histogram[std::bit_cast<std::uint64_t>(squared) >> kBinShift];
  }
  if (has_nan) {
    std::vector<double> lengths(edge_count);
    for (EdgeIndex e = 0; e < edge_count; ++e) lengths[e] = std::sqrt(squared_length(e));
    std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(rank),
                     lengths.end());
    return lengths[rank];
  }
  std::size_t bin = 0;
  std::size_t below = 0;  // squared lengths in the bins before `bin`
  while (below + histogram[bin] <= rank) below += histogram[bin++];
  std::vector<double> in_bin;
  in_bin.reserve(histogram[bin]);
  for (EdgeIndex e = 0; e < edge_count; ++e) {
    const double squared = squared_length(e);
    if (std::bit_cast<std::uint64_t>(squared) >> kBinShift == bin) in_bin.push_back(squared);
  }
  std::nth_element(in_bin.begin(), in_bin.begin() + static_cast<std::ptrdiff_t>(rank - below),
                   in_bin.end());
  return std::sqrt(in_bin[rank - below]);
}

}  // namespace

EdgeSides edge_sides(const MeshTopology& topology) {
  EdgeSides sides;
  sides.count.assign(topology.edges.size(), 0);
  sides.first_two.resize(topology.edges.size());
  for (std::size_t slot = 0; slot < topology.face_edge.size(); ++slot) {
    const EdgeIndex e = topology.face_edge[slot];
    if (sides.count[e] < 2) sides.first_two[e][sides.count[e]] = static_cast<FaceIndex>(slot / 3);
    ++sides.count[e];
  }
  return sides;
}

CreaseCurves find_crease_curves(const TriangleMesh& mesh, const MeshTopology& topology,
                                const ClassificationOptions& options) {
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t edge_count = topology.edges.size();
  CreaseCurves curves;
  curves.edge_is_crease.assign(edge_count, 0);
  curves.vertex_degree.assign(vertex_count, 0);
  curves.strong_degree.assign(vertex_count, 0);
  curves.touched_by_noise.assign(vertex_count, 0);
  curves.is_turning_corner.assign(vertex_count, 0);
  if (edge_count == 0) return curves;

  // Crease edges, in one scan of the faces in order: an edge's first side records its face
  // and the side's direction, its second decides the test (an edge's first two faces in face
  // order, as faces_of_edge lists them, the directions from the sides themselves); the edges
  // of three or more faces are decided again after, from all their faces. Each face's normal
  // is computed when its turn comes, for the edges it is the second face of then and those
  // it is the first face of, later, from the cache.
  std::vector<std::uint8_t> is_strong(edge_count, 0);
  {
    const double strong_cosine = std::cos(options.strong_crease_degrees * std::numbers::pi / 180);
    auto decide = [&](EdgeIndex e, double cosine) {
      curves.edge_is_crease[e] = cosine <= 1.0 - 2.0 * options.sharp_threshold ? 1 : 0;
      is_strong[e] = cosine < strong_cosine ? 1 : 0;
    };
    RecentNormals normals(mesh);
    // Per edge: the sides seen (bits 0-1, capped at 3) and whether the first runs from the
    // smaller vertex to the larger (bit 2); the first side's face.
    constexpr std::uint8_t kFirstForward = 4;
    std::vector<std::uint8_t> side_state(edge_count, 0);
    std::vector<FaceIndex> first_face(edge_count);
    for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
      const auto& face = mesh.faces[f];
      normals.of(f);
      for (int k = 0; k < 3; ++k) {
        const EdgeIndex e = topology.face_edge[3 * std::size_t{f} + k];
        const bool forward = face[k] < face[(k + 1) % 3];
        std::uint8_t& state = side_state[e];
        const int seen = state & 3;
        if (seen == 0) {
          first_face[e] = f;
          state = forward ? 1 | kFirstForward : 1;
          continue;
        }
        if (seen == 1) {
          decide(e, pair_cosine(mesh, first_face[e], (state & kFirstForward) != 0, f, forward,
                                normals));
        }
        if (seen < 3) ++state;
      }
    }
    std::vector<FaceIndex> faces;
    for (EdgeIndex e = 0; e < edge_count; ++e) {
      if ((side_state[e] & 3) < 3) continue;
      const auto [a, b] = topology.edges[e];
      faces = topology.faces_of_edge(mesh, a, b);
      decide(e, crease_cosine(mesh, a, b, faces, normals));
    }
  }
  const double median_edge = median_edge_length(mesh, topology);
  const double min_length = options.min_crease_length * median_edge;

  // Pruning: a branch that ends inside a smooth region (an end point of degree 1) or closes
  // on itself, shorter than min_length, is noise; removing one can leave another dangling,
  // hence the rounds (a handful in practice).
  Linker linker(mesh, topology, curves.edge_is_crease);
  constexpr int kMaxRounds = 16;
  for (int round = 0; round < kMaxRounds; ++round) {
    std::vector<Branch> noise;
    linker.for_each_branch([&](Branch branch) {
      const VertexIndex first = branch.vertices.front();
      const VertexIndex last = branch.vertices.back();
      const bool dangling = linker.degree(first) == 1 || linker.degree(last) == 1 ||
                            (first == last && linker.degree(first) == 2);
      if (dangling && branch.length < min_length) noise.push_back(std::move(branch));
    });
    if (noise.empty()) break;
    for (const Branch& branch : noise) {
      linker.remove(branch);
      for (const VertexIndex v : branch.vertices) curves.touched_by_noise[v] = 1;
    }
  }
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    curves.vertex_degree[v] =
        static_cast<std::uint8_t>(std::min<std::uint32_t>(255, linker.degree(v)));
  }
  for (EdgeIndex e = 0; e < edge_count; ++e) {
    if (!curves.edge_is_crease[e] || !is_strong[e]) continue;
    for (const VertexIndex v : topology.edges[e]) {
      if (curves.strong_degree[v] < 255) ++curves.strong_degree[v];
    }
  }

  // Turning corners: along each kept branch, the turn at a vertex of degree 2 between the
  // chords to the curve points one window back and one window ahead; a corner where it
  // exceeds the threshold and is the largest turn within the window.
  std::vector<double> crease_lengths;
  for (EdgeIndex e = 0; e < edge_count; ++e) {
    if (curves.edge_is_crease[e]) crease_lengths.push_back(linker.edge_length(e));
  }
  if (crease_lengths.empty()) return curves;
  std::nth_element(crease_lengths.begin(),
                   crease_lengths.begin() + static_cast<std::ptrdiff_t>(crease_lengths.size() / 2),
                   crease_lengths.end());
  const double window = crease_lengths[crease_lengths.size() / 2];
  const double min_turn = options.corner_turning_degrees * std::numbers::pi / 180;
  std::vector<double> turn;
  std::vector<double> arc;
  linker.for_each_branch([&](const Branch& branch) {
    const bool is_loop = branch.vertices.front() == branch.vertices.back();
    const std::size_t count = branch.vertices.size() - (is_loop ? 1 : 0);
    turn.assign(count, 0.0);
    arc.assign(count + 1, 0.0);
    for (std::size_t i = 0; i + 1 < branch.vertices.size(); ++i) {
      arc[i + 1] = arc[i] + linker.edge_length(branch.edges[i]);
    }
    for (std::size_t i = 0; i < count; ++i) {
      if (!is_loop && (i == 0 || i + 1 == branch.vertices.size())) continue;
      if (curves.strong_degree[branch.vertices[i]] < 2) continue;
      const Eigen::Vector3d& p = mesh.positions[branch.vertices[i]];
      const Eigen::Vector3d back = p - point_along(mesh, branch, is_loop, i, -1, window);
      const Eigen::Vector3d ahead = point_along(mesh, branch, is_loop, i, +1, window) - p;
      if (back.squaredNorm() == 0 || ahead.squaredNorm() == 0) continue;
      turn[i] = std::atan2(back.cross(ahead).norm(), back.dot(ahead));
    }
    const double total = arc[count];
    // Within the window: the vertices j = i +- 1, 2, ... while their arc distance is at most
    // the window (linear in the branch for a window of a few edges).
    auto apart = [&](std::size_t j, std::size_t i) {
      const double d = std::abs(arc[j] - arc[i]);
      return is_loop ? std::min(d, total - d) : d;
    };
    for (std::size_t i = 0; i < count; ++i) {
      if (!(turn[i] > min_turn)) continue;
      bool largest = true;
      for (const int step : {-1, +1}) {
        for (std::size_t s = 1; s < count && largest; ++s) {
          std::size_t j;
          if (is_loop) {
            j = step > 0 ? (i + s) % count : (i + count - s % count) % count;
          } else {
            if (step < 0 && s > i) break;
            if (step > 0 && i + s >= count) break;
            j = step < 0 ? i - s : i + s;
          }
          if (apart(j, i) > window) break;
          if (turn[j] > turn[i] || (turn[j] == turn[i] && j < i)) largest = false;
        }
      }
      if (largest) curves.is_turning_corner[branch.vertices[i]] = 1;
    }
  });
  return curves;
}

}  // namespace bluedart::core::detail
