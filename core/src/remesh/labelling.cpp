#include "remesh/labelling.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>
#include <span>

#include "analysis/closest_point_grid.h"
#include "common/disjoint_sets.h"
#include "common/parallel.h"
#include "domain/longest_edge_bisection.h"
#include "domain/shortest_paths.h"
#include "domain/unfolded_graph.h"

namespace bluedart::core::detail {

namespace {

// Elements per task of the parallel loops (fixed, so the bytes do not depend on the threads).
constexpr std::size_t kChunk = 1 << 14;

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

// The graph of build_unfolded_graph (domain/unfolded_graph.h) of the cut mesh, the same rows
// with the same bits, built from what the cut already knows: `twin[slot]` is the slot of the one
// other cut face on that side (kNoLabel when there is none or more than one), so each unfolded
// edge is measured once instead of being searched for in the stars of both its ends.
SurfaceGraph cut_unfolded_graph(const TriangleMesh& mesh, const std::vector<std::uint32_t>& twin,
                                unsigned threads) {
  const std::size_t vertex_count = mesh.positions.size();
  const auto opposite = [&](std::uint32_t slot) { return mesh.faces[slot / 3][(slot + 2) % 3]; };
  // Twins are mutual (exactly two faces hold both cut vertices of the side), so each pair of
  // slots is measured once (by its lower slot), with the arguments in the order both ends use.
  std::vector<float> unfolded(twin.size(), -1.0f);
  parallel_for(twin.size(), kChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (auto slot = static_cast<std::uint32_t>(begin); slot < end; ++slot) {
      if (twin[slot] == kNoLabel || twin[slot] < slot) continue;
      const auto& face = mesh.faces[slot / 3];
      const VertexIndex b = face[slot % 3];
      const VertexIndex c = face[(slot + 1) % 3];
      const VertexIndex v = opposite(slot);
      const VertexIndex d = opposite(twin[slot]);
      unfolded[slot] = unfolded[twin[slot]] =
          unfolded_length(mesh, std::min(b, c), std::max(b, c), std::min(v, d), std::max(v, d));
    }
  });
  const VertexFaceTable star = build_vertex_faces(mesh);
  // Each row: the mesh neighbours (each once, in the order of the vertex's faces), then the
  // unfolded edges.
  auto emit_row = [&](std::uint32_t v, std::vector<VertexIndex>& seen, auto&& emit) {
    seen.clear();
    for (const FaceIndex f : star.faces_of(v)) {
      for (const VertexIndex w : mesh.faces[f]) {
        if (w == v || std::find(seen.begin(), seen.end(), w) != seen.end()) continue;
        seen.push_back(w);
        emit(w, static_cast<float>((mesh.positions[v] - mesh.positions[w]).norm()));
      }
    }
    for (const FaceIndex f : star.faces_of(v)) {
      const std::uint32_t slot = f * 3 + (corner_of(mesh.faces[f], v) + 1) % 3;
      if (twin[slot] == kNoLabel || !(unfolded[slot] >= 0)) continue;
      emit(opposite(twin[slot]), unfolded[slot]);
    }
  };
  // Each chunk of vertices writes its rows once into its own buffers; they are then placed in
  // chunk order.
  struct ChunkRows {
    std::vector<std::uint32_t> row_size;
    std::vector<VertexIndex> neighbors;
    std::vector<float> lengths;
  };
  constexpr std::size_t kRowReserve = 12;  // edges per row, about (6 mesh, 6 unfolded)
  std::vector<ChunkRows> chunks(chunk_count(vertex_count, kChunk));
  for_each_chunk(
      vertex_count, kChunk, threads, [&](std::size_t chunk, std::size_t begin, std::size_t end) {
        ChunkRows& rows = chunks[chunk];
        rows.row_size.reserve(end - begin);
        rows.neighbors.reserve(kRowReserve * (end - begin));
        rows.lengths.reserve(kRowReserve * (end - begin));
        std::vector<VertexIndex> seen;
        for (auto v = static_cast<std::uint32_t>(begin); v < end; ++v) {
          const std::size_t before = rows.neighbors.size();
          emit_row(v, seen, [&](VertexIndex w, float length) {
            rows.neighbors.push_back(w);
            rows.lengths.push_back(length);
          });
          rows.row_size.push_back(static_cast<std::uint32_t>(rows.neighbors.size() - before));
        }
      });
  SurfaceGraph graph;
  graph.offsets.assign(vertex_count + 1, 0);
  std::size_t total = 0;
  for (const ChunkRows& rows : chunks) total += rows.neighbors.size();
  graph.neighbors.reserve(total);
  graph.lengths.reserve(total);
  std::uint32_t v = 0;
  for (ChunkRows& rows : chunks) {
    for (const std::uint32_t size : rows.row_size) {
      graph.offsets[v + 1] = graph.offsets[v] + size;
      ++v;
    }
    graph.neighbors.insert(graph.neighbors.end(), rows.neighbors.begin(), rows.neighbors.end());
    graph.lengths.insert(graph.lengths.end(), rows.lengths.begin(), rows.lengths.end());
    rows = ChunkRows{};
  }
  return graph;
}

}  // namespace

std::vector<double> smallest_value_per_face(const TriangleMesh& input, const MeshTopology& topology,
                                            const std::vector<Eigen::Vector3d>& positions,
                                            const std::vector<double>& reach,
                                            const std::vector<double>& value,
                                            const std::vector<FaceIndex>& start_face,
                                            double fallback) {
  assert(positions.size() == reach.size() && positions.size() == value.size() &&
         positions.size() == start_face.size());
  const std::size_t face_count = input.faces.size();
  constexpr double kUnreached = std::numeric_limits<double>::infinity();
  std::vector<double> smallest(face_count, kUnreached);
  // A breadth-first walk per sample over the faces within reach; `visited_by` holds the last
  // sample (plus one) that looked at each face, so nothing is cleared between samples.
  std::vector<std::uint32_t> visited_by(face_count, 0);
  std::vector<FaceIndex> queue;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const auto stamp = static_cast<std::uint32_t>(i + 1);
    queue.assign(1, start_face[i]);
    visited_by[start_face[i]] = stamp;
    for (std::size_t next = 0; next < queue.size(); ++next) {
      const FaceIndex f = queue[next];
      smallest[f] = std::min(smallest[f], value[i]);
      for (const VertexIndex corner : input.faces[f]) {
        for (const FaceIndex g : topology.faces_of(corner)) {
          if (visited_by[g] == stamp) continue;
          visited_by[g] = stamp;
          if ((closest_point_on_face(input, g, positions[i]) - positions[i]).norm() <= reach[i]) {
            queue.push_back(g);
          }
        }
      }
    }
  }
  for (double& v : smallest) {
    if (v == kUnreached) v = fallback;
  }
  return smallest;
}

CutTessellation build_cut_tessellation(const TriangleMesh& input, const MeshTopology& topology,
                                       const std::vector<std::uint8_t>& edge_is_crease,
                                       const TessellationOptions& options) {
  BisectionOptions bisection;
  bisection.max_edge_length = options.max_edge_length;
  bisection.face_max_edge_length = options.face_max_edge_length;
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
  DisjointSets corners(3 * face_count);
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
  out.fine_vertex.resize(out.mesh.positions.size());
  for (std::uint32_t corner = 0; corner < 3 * face_count; ++corner) {
    out.fine_vertex[out.mesh.faces[corner / 3][corner % 3]] =
        fine.mesh.faces[corner / 3][corner % 3];
  }
  out.fine_vertex_count = fine.mesh.positions.size();
  for (std::size_t slot = 0; slot < 3 * face_count; ++slot) {
    if (out.side_kind[slot] == SideKind::kInterior) continue;
    const auto& face = fine.mesh.faces[slot / 3];
    const VertexIndex a = face[slot % 3];
    const VertexIndex b = face[(slot + 1) % 3];
    out.feature_edges.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(out.feature_edges.begin(), out.feature_edges.end());
  out.feature_edges.erase(std::unique(out.feature_edges.begin(), out.feature_edges.end()),
                          out.feature_edges.end());
  // The one other cut face on each side, as build_unfolded_graph would find it: among the fine
  // faces on that fine edge, those holding both cut vertices of the side.
  std::vector<std::pair<EdgeIndex, FaceIndex>> crowded;  // faces of edges with more than two
  for (std::size_t slot = 0; slot < 3 * face_count; ++slot) {
    const EdgeIndex e = fine_topology.face_edge[slot];
    if (edge_faces[e] > 2) crowded.push_back({e, static_cast<FaceIndex>(slot / 3)});
  }
  std::sort(crowded.begin(), crowded.end());
  std::vector<std::uint32_t> twin(3 * face_count, kNoLabel);
  parallel_for(3 * face_count, kChunk, options.threads, [&](std::size_t begin, std::size_t end) {
    for (auto slot = static_cast<std::uint32_t>(begin); slot < end; ++slot) {
      const EdgeIndex e = fine_topology.face_edge[slot];
      if (edge_faces[e] < 2) continue;
      const auto f = static_cast<FaceIndex>(slot / 3);
      const VertexIndex b = out.mesh.faces[f][slot % 3];
      const VertexIndex c = out.mesh.faces[f][(slot + 1) % 3];
      auto side_of = [&](FaceIndex g) -> std::uint32_t {
        const auto& face = out.mesh.faces[g];
        for (std::uint32_t k = 0; k < 3; ++k) {
          const VertexIndex x = face[k];
          const VertexIndex y = face[(k + 1) % 3];
          if ((x == b && y == c) || (x == c && y == b)) return g * 3 + k;
        }
        return kNoLabel;
      };
      if (edge_faces[e] == 2) {
        twin[slot] = side_of(first_faces[e][0] == f ? first_faces[e][1] : first_faces[e][0]);
        continue;
      }
      int found = 0;
      auto it =
          std::lower_bound(crowded.begin(), crowded.end(), std::pair<EdgeIndex, FaceIndex>{e, 0});
      for (; it != crowded.end() && it->first == e; ++it) {
        if (it->second == f) continue;
        const std::uint32_t other = side_of(it->second);
        if (other == kNoLabel) continue;
        twin[slot] = other;
        ++found;
      }
      if (found != 1) twin[slot] = kNoLabel;
    }
  });
  out.parent_face = std::move(fine.parent_face);
  out.graph = cut_unfolded_graph(out.mesh, twin, options.threads);
  double total = 0;
  for (const auto& [a, b] : fine_topology.edges) {
    total += (fine.mesh.positions[a] - fine.mesh.positions[b]).norm();
  }
  out.mean_edge_length = edge_count > 0 ? total / static_cast<double>(edge_count) : 0.0;
  return out;
}

// The fine faces of each input face in compressed rows; a grid over all fine faces only when
// some input face holds more than kScanLimit of them (a coarse input), where a scan would be
// slow.
constexpr std::uint32_t kScanLimit = 1024;

struct FineFaceLocator::Impl {
  explicit Impl(const CutTessellation& t) {
    FaceIndex parents = 0;
    for (const FaceIndex p : t.parent_face) parents = std::max(parents, p + 1);
    offsets.assign(parents + 1, 0);
    for (const FaceIndex p : t.parent_face) ++offsets[p + 1];
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    faces.resize(t.parent_face.size());
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (FaceIndex f = 0; f < t.parent_face.size(); ++f) faces[fill[t.parent_face[f]]++] = f;
    // The grid holds only the fine faces of the large input faces (their own mesh over the
    // tessellation's positions): those are the only ones it is asked about.
    for (FaceIndex p = 0; p < parents; ++p) {
      if (offsets[p + 1] - offsets[p] <= kScanLimit) continue;
      for (std::uint32_t k = offsets[p]; k < offsets[p + 1]; ++k) {
        large.faces.push_back(t.mesh.faces[faces[k]]);
        large_face.push_back(faces[k]);
      }
    }
    if (!large.faces.empty()) {
      large.positions = t.mesh.positions;
      grid.emplace(large, std::max(t.mean_edge_length, 1e-300));
    }
  }
  std::vector<std::uint32_t> offsets;
  std::vector<FaceIndex> faces;
  TriangleMesh large;                 // the fine faces of input faces over kScanLimit
  std::vector<FaceIndex> large_face;  // their index in the tessellation
  std::optional<FaceGrid> grid;
};

FineFaceLocator::FineFaceLocator(const CutTessellation& tessellation)
    : tessellation_(&tessellation), impl_(std::make_unique<Impl>(tessellation)) {}
FineFaceLocator::~FineFaceLocator() = default;

std::uint32_t FineFaceLocator::nearest_face(const Eigen::Vector3d& p, FaceIndex input_face,
                                            double max_distance) const {
  std::uint32_t best = kNoLabel;
  double best_distance = max_distance;
  const TriangleMesh& mesh = tessellation_->mesh;
  auto consider = [&](FaceIndex f) {
    if (tessellation_->parent_face[f] != input_face) return;
    // A face whose bounding box lies farther than the best distance (with a margin far above
    // the closest point's rounding) cannot be nearer: skipped without its closest point.
    const auto& corners = mesh.faces[f];
    const Eigen::Vector3d& a = mesh.positions[corners[0]];
    const Eigen::Vector3d& b = mesh.positions[corners[1]];
    const Eigen::Vector3d& c = mesh.positions[corners[2]];
    const Eigen::Vector3d low = a.cwiseMin(b).cwiseMin(c);
    const Eigen::Vector3d high = a.cwiseMax(b).cwiseMax(c);
    const double outside = (low - p).cwiseMax(p - high).cwiseMax(0.0).norm();
    const double margin = 1e-9 * (p.cwiseAbs().maxCoeff() + (high - low).maxCoeff());
    if (outside > best_distance + margin) return;
    const double d = (closest_point_on_face(mesh, f, p) - p).norm();
    if (d < best_distance || (d == best_distance && f < best)) {
      best_distance = d;
      best = f;
    }
  };
  if (input_face + 1 >= impl_->offsets.size()) return kNoLabel;
  const std::uint32_t begin = impl_->offsets[input_face];
  const std::uint32_t end = impl_->offsets[input_face + 1];
  if (end - begin <= kScanLimit || !impl_->grid) {
    for (std::uint32_t k = begin; k < end; ++k) consider(impl_->faces[k]);
  } else {
    impl_->grid->query(p, max_distance, [&](FaceIndex g) { consider(impl_->large_face[g]); });
  }
  return best;
}

namespace {

// The labels of a multi-source search, decided while it runs: every vertex keeps the smallest
// distance offered to it so far (by its seeds, then by each settled neighbour relaxing the edge
// to it, summed as the kernel sums it) and the lowest sample among the offers at that distance.
// When the kernel settles a vertex at d, its smallest offer is d, so its label is the lowest
// sample among its seeds at d and its settled neighbours that give d exactly.
struct Offers {
  std::vector<float> distance;
  std::vector<std::uint32_t> label;
  void offer(std::uint32_t vertex, float d, std::uint32_t sample) {
    if (d < distance[vertex]) {
      distance[vertex] = d;
      label[vertex] = sample;
    } else if (d == distance[vertex] && sample < label[vertex]) {
      label[vertex] = sample;
    }
  }
};

// A graph searched by `propagate`: its edges offer the settled vertex's label to their ends,
// and the edges into locked vertices (`locked`, when set) are left out of the search (a locked
// vertex is reached only as a source, at its seed's distance, so no other cell can take it);
// they offer only ties at that distance.
template <class Graph>
struct OfferingGraph {
  const Graph& graph;
  const std::vector<char>* locked;
  const std::vector<std::uint32_t>& label;  // of the settled vertices
  const std::vector<float>& distance;       // of the settled vertices
  Offers& offers;
};

template <class Graph, class Fn>
void for_each_out_edge(const OfferingGraph<Graph>& g, std::uint32_t vertex, Fn&& fn) {
  const float from = g.distance[vertex];
  const std::uint32_t sample = g.label[vertex];
  detail::for_each_out_edge(g.graph, vertex, [&](std::uint32_t to, float length) {
    if (g.locked == nullptr || !(*g.locked)[to]) {
      g.offers.offer(to, from + length, sample);
      fn(to, length);
    } else if (from + length == g.offers.distance[to]) {
      g.offers.offer(to, from + length, sample);  // a tie only: a locked vertex keeps its distance
    }
  });
}

struct Seeded {
  std::uint32_t vertex;
  float distance;
  std::uint32_t sample;
};

// Multi-source labelling over `graph` (with `locked` vertices, or none): each settled vertex
// takes the lowest sample among its seeds at its distance and its settled neighbours that give
// its distance exactly (the kernel sums floats the same way), whatever the order of the search.
void propagate(const SurfaceGraph& graph, const std::vector<char>* locked,
               const std::vector<Seeded>& seeded, std::vector<std::uint32_t>& label,
               std::vector<float>& distance) {
  Offers offers{std::vector<float>(label.size(), std::numeric_limits<float>::infinity()),
                std::vector<std::uint32_t>(label.size(), kNoLabel)};
  for (const Seeded& s : seeded) offers.offer(s.vertex, s.distance, s.sample);
  std::vector<SearchSource> sources;
  for (std::uint32_t v = 0; v < label.size(); ++v) {
    if (offers.label[v] != kNoLabel) sources.push_back({v, offers.distance[v]});
  }
  ShortestPaths<StampedLabels> search{StampedLabels(label.size())};
  const OfferingGraph<SurfaceGraph> offering{graph, locked, label, distance, offers};
  search.run(offering, std::span<const SearchSource>(sources),
             std::numeric_limits<float>::infinity(), [&](std::uint32_t v, float d) {
               label[v] = offers.label[v];
               distance[v] = d;
               return true;
             });
}

// The graph of the crease and boundary edges over the uncut fine vertices.
SurfaceGraph feature_graph(const CutTessellation& t) {
  SurfaceGraph graph;
  graph.offsets.assign(t.fine_vertex_count + 1, 0);
  for (const auto& [a, b] : t.feature_edges) {
    ++graph.offsets[a + 1];
    ++graph.offsets[b + 1];
  }
  std::partial_sum(graph.offsets.begin(), graph.offsets.end(), graph.offsets.begin());
  graph.neighbors.resize(graph.offsets.back());
  graph.lengths.resize(graph.offsets.back());
  std::vector<std::uint32_t> fill(graph.offsets.begin(), graph.offsets.end() - 1);
  std::vector<Eigen::Vector3d> position(t.fine_vertex_count);
  for (std::size_t v = 0; v < t.fine_vertex.size(); ++v)
    position[t.fine_vertex[v]] = t.mesh.positions[v];
  for (const auto& [a, b] : t.feature_edges) {
    const auto length = static_cast<float>((position[a] - position[b]).norm());
    graph.neighbors[fill[a]] = b;
    graph.lengths[fill[a]++] = length;
    graph.neighbors[fill[b]] = a;
    graph.lengths[fill[b]++] = length;
  }
  return graph;
}

// The offers of the seeds, per vertex: the smallest seed distance and the lowest sample at it.
Offers seed_offers(std::size_t vertex_count, const std::vector<Seeded>& seeded) {
  Offers out{std::vector<float>(vertex_count, std::numeric_limits<float>::infinity()),
             std::vector<std::uint32_t>(vertex_count, kNoLabel)};
  for (const Seeded& s : seeded) out.offer(s.vertex, s.distance, s.sample);
  return out;
}

// What `propagate` gives vertex v, from its seeds and its neighbours' current values: the
// smallest of its seed distance and (unless v is locked) the neighbours' distances plus the
// edge, and the lowest label among the seeds at that distance and the neighbours u closer than
// it that give it exactly. `exact` is cleared when a neighbour at v's own distance gives it too
// (a tie whose outcome depends on the order of the search: not decided here).
struct Recomputed {
  float distance;
  std::uint32_t label;
};
Recomputed recompute(const SurfaceGraph& graph, const std::vector<char>& locked,
                     const Offers& seeds, const std::vector<std::uint32_t>& label,
                     const std::vector<float>& distance, std::uint32_t v, bool& exact) {
  const std::uint32_t end = graph.offsets[v + 1];
  float best = seeds.distance[v];
  if (!locked[v]) {
    for (std::uint32_t e = graph.offsets[v]; e < end; ++e) {
      best = std::min(best, distance[graph.neighbors[e]] + graph.lengths[e]);
    }
  }
  if (best == std::numeric_limits<float>::infinity()) return {best, kNoLabel};
  std::uint32_t lowest = seeds.distance[v] == best ? seeds.label[v] : kNoLabel;
  for (std::uint32_t e = graph.offsets[v]; e < end; ++e) {
    const std::uint32_t u = graph.neighbors[e];
    if (distance[u] + graph.lengths[e] != best) continue;
    if (distance[u] == best) exact = false;
    lowest = std::min(lowest, label[u]);
  }
  return {best, lowest};
}

// Updates `label` and `distance` (a labelling by `propagate` over the same graph with fewer
// seeds and fewer locked vertices) to the labelling by `seeds` with `locked`: a search in
// increasing distance from the vertices whose seeds may have changed (`changed`), where each
// vertex it reaches is recomputed from its neighbours and passes the search on only when its
// value changes. Then every vertex is checked against recompute(). False (the arrays then
// undefined) when a value would rise (a newly locked vertex) or a check fails: the caller
// labels from scratch.
bool update_labels(const SurfaceGraph& graph, const std::vector<char>& locked, const Offers& seeds,
                   const std::vector<std::uint32_t>& changed, std::vector<std::uint32_t>& label,
                   std::vector<float>& distance) {
  struct Entry {
    float key;
    std::uint32_t vertex;
    bool operator>(const Entry& other) const {
      return key > other.key || (key == other.key && vertex > other.vertex);
    }
  };
  std::vector<Entry> heap;
  auto push = [&](float key, std::uint32_t v) {
    heap.push_back({key, v});
    std::push_heap(heap.begin(), heap.end(), std::greater<>{});
  };
  for (const std::uint32_t v : changed) push(std::min(seeds.distance[v], distance[v]), v);
  bool exact = true;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<>{});
    const Entry top = heap.back();
    heap.pop_back();
    const Recomputed now = recompute(graph, locked, seeds, label, distance, top.vertex, exact);
    if (!exact || now.distance > distance[top.vertex]) return false;
    if (now.distance == distance[top.vertex] && now.label == label[top.vertex]) continue;
    distance[top.vertex] = now.distance;
    label[top.vertex] = now.label;
    for (std::uint32_t e = graph.offsets[top.vertex]; e < graph.offsets[top.vertex + 1]; ++e) {
      const std::uint32_t w = graph.neighbors[e];
      const float offered = locked[w] ? distance[w] : now.distance + graph.lengths[e];
      push(std::min(offered, distance[w]), w);
    }
  }
  for (std::uint32_t v = 0; v < label.size(); ++v) {
    const Recomputed check = recompute(graph, locked, seeds, label, distance, v, exact);
    if (!exact || check.distance != distance[v] || check.label != label[v]) return false;
  }
  return true;
}

}  // namespace

Labelling label_vertices(const CutTessellation& tessellation, const FineFaceLocator& locator,
                         const std::vector<LabelSeed>& seeds, const std::vector<char>& on_feature,
                         unsigned threads, const Labelling* previous) {
  const std::size_t vertex_count = tessellation.mesh.positions.size();
  Labelling out;
  out.label.assign(vertex_count, kNoLabel);
  out.distance.assign(vertex_count, std::numeric_limits<float>::infinity());
  const std::size_t known = previous != nullptr ? previous->seed_faces.size() : 0;
  assert(known <= seeds.size());
  assert(previous == nullptr || previous->label.size() == vertex_count);
  out.seed_faces.resize(seeds.size());
  if (previous != nullptr) {
    std::copy(previous->seed_faces.begin(), previous->seed_faces.end(), out.seed_faces.begin());
  }

  // The fine faces holding each sample not located before.
  const double search = 2.0 * tessellation.mean_edge_length;
  parallel_for(seeds.size() - known, 256, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = known + begin; i < known + end; ++i) {
      for (const FaceIndex input_face : seeds[i].input_faces) {
        std::uint32_t f = locator.nearest_face(seeds[i].position, input_face,
                                               1e-6 * tessellation.mean_edge_length);
        if (f == kNoLabel) f = locator.nearest_face(seeds[i].position, input_face, search);
        if (f != kNoLabel) out.seed_faces[i].push_back(f);
      }
    }
  });

  // Phase 1: creases and boundaries, from the samples on them, along their edges only.
  std::vector<char> is_feature_vertex(tessellation.fine_vertex_count, 0);
  for (const auto& [a, b] : tessellation.feature_edges)
    is_feature_vertex[a] = is_feature_vertex[b] = 1;
  std::vector<std::uint32_t> feature_label(tessellation.fine_vertex_count, kNoLabel);
  std::vector<float> feature_distance(tessellation.fine_vertex_count,
                                      std::numeric_limits<float>::infinity());
  if (!tessellation.feature_edges.empty()) {
    std::vector<Seeded> seeded;
    for (std::uint32_t i = 0; i < seeds.size(); ++i) {
      if (!on_feature[i]) continue;
      for (const FaceIndex f : out.seed_faces[i]) {
        for (const VertexIndex v : tessellation.mesh.faces[f]) {
          const VertexIndex fine = tessellation.fine_vertex[v];
          if (!is_feature_vertex[fine]) continue;
          seeded.push_back(
              {fine,
               static_cast<float>((tessellation.mesh.positions[v] - seeds[i].position).norm()), i});
        }
      }
    }
    propagate(feature_graph(tessellation), nullptr, seeded, feature_label, feature_distance);
  }

  // Phase 2: the surface, with the labelled feature vertices locked.
  std::vector<char> locked(vertex_count, 0);
  std::vector<Seeded> seeded;
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    const VertexIndex fine = tessellation.fine_vertex[v];
    if (feature_label[fine] == kNoLabel) continue;
    locked[v] = 1;
    seeded.push_back({v, feature_distance[fine], feature_label[fine]});
  }
  for (std::uint32_t i = 0; i < seeds.size(); ++i) {
    for (const FaceIndex f : out.seed_faces[i]) {
      for (const VertexIndex v : tessellation.mesh.faces[f]) {
        if (locked[v]) continue;
        seeded.push_back(
            {v, static_cast<float>((tessellation.mesh.positions[v] - seeds[i].position).norm()),
             i});
      }
    }
  }
  if (previous != nullptr) {
    // The previous labelling changes only around the new samples and the locked vertices
    // (whose feature labels the new samples may change).
    const Offers offers = seed_offers(vertex_count, seeded);
    std::vector<std::uint32_t> changed;
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
      if (locked[v]) changed.push_back(v);
    }
    for (std::size_t i = known; i < seeds.size(); ++i) {
      for (const FaceIndex f : out.seed_faces[i]) {
        for (const VertexIndex v : tessellation.mesh.faces[f]) changed.push_back(v);
      }
    }
    out.label = previous->label;
    out.distance = previous->distance;
    if (update_labels(tessellation.graph, locked, offers, changed, out.label, out.distance)) {
      out.is_update = true;
      return out;
    }
    out.label.assign(vertex_count, kNoLabel);
    out.distance.assign(vertex_count, std::numeric_limits<float>::infinity());
  }
  propagate(tessellation.graph, &locked, seeded, out.label, out.distance);
  return out;
}

}  // namespace bluedart::core::detail
