#pragma once
// A reference geodesic metric for judging the sampler's spacing, independent of core's
// refinement and graphs and finer than them: the input is refined (red-green splits of the
// edges longer than a target, written here) and its graph gains straight-line shortcuts to
// every vertex within two rings where the surface is flat (all faces around both ends within
// a few degrees; from and to boundary vertices only when the segment is checked to stay on
// faces), so that distances come within about a percent of exact geodesics. Sample
// points join the graph as extra nodes linked to the corners of the fine faces around them.
// Also the figures computed from it: rho, coverage, overlap of disks with their own radii,
// and nearest-neighbour statistics.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "sampling_checks.h"

namespace bluedart::testing {

class ReferenceMetric {
 public:
  // Refines `mesh` until no edge is longer than `max_edge`, and adds `points` as nodes.
  ReferenceMetric(const core::TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                  double max_edge)
      : mesh_(mesh) {
    parent_.resize(mesh_.faces.size());
    for (std::size_t f = 0; f < parent_.size(); ++f) parent_[f] = static_cast<int>(f);
    refine(max_edge);
    build_graph();
    add_points(points);
    pack();
  }

  std::size_t vertex_count() const { return mesh_.positions.size(); }
  std::size_t node_count() const { return offsets_.size() - 1; }
  // Node of point i.
  int point_node(std::size_t i) const { return static_cast<int>(mesh_.positions.size() + i); }

  // Distances from the given nodes (multi-source), +inf beyond `limit`.
  std::vector<double> distances(const std::vector<int>& sources, double limit) const {
    std::vector<std::pair<int, double>> labelled;
    for (const int s : sources) labelled.push_back({s, 0.0});
    return distances(labelled, limit);
  }
  // The same from (node, starting label) pairs: min over sources of label + distance.
  std::vector<double> distances(const std::vector<std::pair<int, double>>& sources,
                                double limit) const {
    std::vector<double> dist(node_count(), INFINITY);
    dijkstra(sources, limit, dist, [](int) {});
    return dist;
  }

  // Single-source search up to `limit` with a reused buffer (no pass over every node): calls
  // visit(node, distance) for each node reached within it, in no particular order.
  template <class Visit>
  void search_within(int source, double limit, Visit&& visit) const {
    if (scratch_.size() != node_count()) scratch_.assign(node_count(), INFINITY);
    touched_.clear();
    dijkstra({{source, 0.0}}, limit, scratch_, [&](int v) { touched_.push_back(v); });
    for (const int v : touched_) {
      visit(v, scratch_[v]);
      scratch_[v] = INFINITY;
    }
  }

 private:
  // Dijkstra into `dist` (+inf where unreached on entry); reached(v) once per node reached.
  template <class Reached>
  void dijkstra(const std::vector<std::pair<int, double>>& sources, double limit,
                std::vector<double>& dist, Reached&& reached) const {
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (const auto& [s, label] : sources) {
      if (!(label < dist[s])) continue;
      if (!std::isfinite(dist[s])) reached(s);
      dist[s] = label;
      queue.push({label, s});
    }
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > dist[v]) continue;
      for (std::uint32_t e = offsets_[v]; e < offsets_[v + 1]; ++e) {
        const int w = edges_[e].first;
        const double next = d + edges_[e].second;
        if (next <= limit && next < dist[w]) {
          if (!std::isfinite(dist[w])) reached(w);
          dist[w] = next;
          queue.push({next, w});
        }
      }
    }
  }

 public:
 private:
  // Red-green refinement: each round marks the longest edge of every face longer than
  // max_edge (and any edge longer than 1.5 max_edge), splits all marked edges at their
  // midpoints, and splits each face by its marked edges (one: two faces; two: three; three:
  // four). Conforming: an edge is split for both its faces at once.
  void refine(double max_edge) {
    for (int round = 0; round < 40; ++round) {
      std::unordered_map<std::uint64_t, int> midpoint;
      auto key = [](int a, int b) {
        return (static_cast<std::uint64_t>(std::min(a, b)) << 32) |
               static_cast<std::uint32_t>(std::max(a, b));
      };
      auto length = [&](int a, int b) { return (mesh_.positions[a] - mesh_.positions[b]).norm(); };
      // Slot of the face's longest edge (the first of equals).
      auto longest_of = [&](const std::array<core::VertexIndex, 3>& f) {
        int longest = 0;
        double longest_length = 0;
        for (int k = 0; k < 3; ++k) {
          const double l = length(f[k], f[(k + 1) % 3]);
          if (l > longest_length) {
            longest_length = l;
            longest = k;
          }
        }
        return longest;
      };
      for (const auto& f : mesh_.faces) {
        for (int k = 0; k < 3; ++k) {
          if (length(f[k], f[(k + 1) % 3]) > 1.5 * max_edge)
            midpoint.emplace(key(f[k], f[(k + 1) % 3]), -1);
        }
        const int longest = longest_of(f);
        if (length(f[longest], f[(longest + 1) % 3]) > max_edge) {
          midpoint.emplace(key(f[longest], f[(longest + 1) % 3]), -1);
        }
      }
      if (midpoint.empty()) return;
      // Close the marking: a face with marked edges also has its longest edge marked (so the
      // splits below never cut a face's longest edge last).
      bool changed = true;
      while (changed) {
        changed = false;
        for (const auto& f : mesh_.faces) {
          bool any = false;
          for (int k = 0; k < 3; ++k) any = any || midpoint.contains(key(f[k], f[(k + 1) % 3]));
          const int longest = longest_of(f);
          if (any && midpoint.emplace(key(f[longest], f[(longest + 1) % 3]), -1).second) {
            changed = true;
          }
        }
      }
      std::vector<std::array<core::VertexIndex, 3>> faces;
      std::vector<int> parents;
      auto mid = [&](int a, int b) {
        auto it = midpoint.find(key(a, b));
        if (it == midpoint.end()) return -1;
        if (it->second < 0) {
          it->second = static_cast<int>(mesh_.positions.size());
          mesh_.positions.push_back(0.5 * (mesh_.positions[a] + mesh_.positions[b]));
        }
        return it->second;
      };
      for (std::size_t fi = 0; fi < mesh_.faces.size(); ++fi) {
        const auto f = mesh_.faces[fi];
        // Rotate so that slot 0 is the longest edge (always marked when any is).
        const int longest = longest_of(f);
        const int a = f[longest], b = f[(longest + 1) % 3], c = f[(longest + 2) % 3];
        const int mab = mid(a, b), mbc = mid(b, c), mca = mid(c, a);
        auto emit = [&](int x, int y, int z) {
          faces.push_back({static_cast<core::VertexIndex>(x), static_cast<core::VertexIndex>(y),
                           static_cast<core::VertexIndex>(z)});
          parents.push_back(parent_[fi]);
        };
        if (mab < 0) {
          emit(a, b, c);
          continue;
        }
        // Bisect ab from c, then split each half by its own marked edge.
        if (mbc < 0) {
          emit(mab, b, c);
        } else {
          emit(mab, b, mbc);
          emit(mab, mbc, c);
        }
        if (mca < 0) {
          emit(a, mab, c);
        } else {
          emit(a, mab, mca);
          emit(mca, mab, c);
        }
      }
      mesh_.faces = std::move(faces);
      parent_ = std::move(parents);
    }
  }

  void build_graph() {
    const std::size_t n = mesh_.positions.size();
    adjacent_.assign(n, {});
    std::vector<std::vector<int>> ring(n);
    std::vector<std::vector<int>> star(n);
    for (std::size_t f = 0; f < mesh_.faces.size(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const int a = mesh_.faces[f][k];
        const int b = mesh_.faces[f][(k + 1) % 3];
        ring[a].push_back(b);
        ring[b].push_back(a);
        star[a].push_back(static_cast<int>(f));
      }
    }
    for (auto& r : ring) {
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
    }
    // Flat vertices: all faces around within kFlat of their first one (up to orientation).
    // Planar ones may be on the boundary, where a chord could leave the surface.
    constexpr double kFlatCos = 0.9986;  // 3 degrees
    std::vector<Eigen::Vector3d> normal(n, Eigen::Vector3d::Zero());
    std::vector<bool> flat(n, false);
    std::vector<bool> planar(n, false);
    for (std::size_t v = 0; v < n; ++v) {
      if (star[v].empty()) continue;
      const Eigen::Vector3d first = core::face_normal(mesh_, star[v][0]);
      bool is_flat = first.squaredNorm() > 0;
      for (const int f : star[v]) {
        is_flat = is_flat && std::abs(core::face_normal(mesh_, f).dot(first)) >= kFlatCos;
      }
      planar[v] = is_flat;
      // A boundary vertex is not flat: chords could leave the surface past its boundary.
      for (const int w : ring[v]) {
        int shared = 0;
        for (const int f : star[v]) {
          const auto& face = mesh_.faces[f];
          shared += (face[0] == w || face[1] == w || face[2] == w) ? 1 : 0;
        }
        is_flat = is_flat && shared == 2;
      }
      flat[v] = is_flat;
      normal[v] = first;
    }
    std::vector<int> mark(n, -1);
    std::vector<int> frontier, next;
    std::vector<int> disk;  // faces within v's two rings, for the boundary chords' check
    for (std::size_t v = 0; v < n; ++v) {
      for (const int w : ring[v]) {
        adjacent_[v].push_back({w, (mesh_.positions[v] - mesh_.positions[w]).norm()});
      }
      if (!planar[v]) continue;
      disk.clear();
      // Two rings through planar vertices only; a chord with a boundary vertex at either end
      // or in between is kept when it lies on the faces of v's two rings.
      frontier = {static_cast<int>(v)};
      mark[v] = static_cast<int>(v);
      for (int depth = 0; depth < 2; ++depth) {
        next.clear();
        for (const int u : frontier) {
          for (const int w : ring[u]) {
            if (mark[w] == static_cast<int>(v) || !planar[w]) continue;
            mark[w] = static_cast<int>(v);
            next.push_back(w);
            if (depth == 0 || std::abs(normal[w].dot(normal[v])) < kFlatCos) continue;
            if (!(flat[v] && flat[u] && flat[w])) {
              if (disk.empty()) {
                disk = star[v];
                for (const int x : ring[v]) disk.insert(disk.end(), star[x].begin(), star[x].end());
              }
              if (!segment_on_faces(mesh_.positions[v], mesh_.positions[w], disk)) continue;
            }
            adjacent_[v].push_back({w, (mesh_.positions[v] - mesh_.positions[w]).norm()});
          }
        }
        std::swap(frontier, next);
      }
    }
    star_ = std::move(star);
    ring_ = std::move(ring);
  }

  // Whether the segment from a to b lies on the union of `faces` (checked at 15 points;
  // the faces are within a few degrees of one plane).
  bool segment_on_faces(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const std::vector<int>& faces) const {
    constexpr int kChecks = 16;
    for (int k = 1; k < kChecks; ++k) {
      const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(k) / kChecks);
      bool inside = false;
      for (std::size_t i = 0; i < faces.size() && !inside; ++i) {
        const auto& face = mesh_.faces[faces[i]];
        inside = in_triangle(q, mesh_.positions[face[0]], mesh_.positions[face[1]],
                             mesh_.positions[face[2]]);
      }
      if (!inside) return false;
    }
    return true;
  }

  // q within the triangle abc, up to rounding, and within 1% of its size off its plane.
  static bool in_triangle(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d e0 = b - a, e1 = c - a, d = q - a;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
    const double d20 = d.dot(e0), d21 = d.dot(e1);
    const double det = d00 * d11 - d01 * d01;
    if (!(det > 0)) return false;
    const double y = (d11 * d20 - d01 * d21) / det;
    const double z = (d00 * d21 - d01 * d20) / det;
    constexpr double kEps = 1e-9;
    if (y < -kEps || z < -kEps || y + z > 1 + kEps) return false;
    const Eigen::Vector3d normal = e0.cross(e1);
    return std::abs(normal.dot(d)) <= 0.01 * normal.norm() * std::sqrt(std::max(d00, d11));
  }

  // Each point joins as a node linked to the corners of its nearest fine face and, by
  // straight lines, to the vertices of the faces around those corners that lie in its plane.
  void add_points(const std::vector<Eigen::Vector3d>& points) {
    // Fine faces bucketed by a grid for the nearest-face search.
    Eigen::Vector3d low = Eigen::Vector3d::Constant(1e300), high = -low;
    for (const auto& p : mesh_.positions) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
    const double cell = std::max((high - low).maxCoeff() / 64.0, 1e-12);
    auto cell_of = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d q = (p - low) / cell;
      return std::array<int, 3>{static_cast<int>(q.x()), static_cast<int>(q.y()),
                                static_cast<int>(q.z())};
    };
    auto cell_key = [](const std::array<int, 3>& c) {
      return (static_cast<std::uint64_t>(c[0] + 1) << 42) |
             (static_cast<std::uint64_t>(c[1] + 1) << 21) | static_cast<std::uint64_t>(c[2] + 1);
    };
    std::unordered_map<std::uint64_t, std::vector<int>> buckets;
    for (std::size_t f = 0; f < mesh_.faces.size(); ++f) {
      Eigen::Vector3d lo = mesh_.positions[mesh_.faces[f][0]], hi = lo;
      for (int k = 1; k < 3; ++k) {
        lo = lo.cwiseMin(mesh_.positions[mesh_.faces[f][k]]);
        hi = hi.cwiseMax(mesh_.positions[mesh_.faces[f][k]]);
      }
      const auto a = cell_of(lo), b = cell_of(hi);
      for (int x = a[0]; x <= b[0]; ++x)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int z = a[2]; z <= b[2]; ++z)
            buckets[cell_key({x, y, z})].push_back(static_cast<int>(f));
    }
    for (const auto& p : points) {
      const int node = static_cast<int>(adjacent_.size());
      adjacent_.emplace_back();
      int best_face = -1;
      double best = 1e300;
      const auto c = cell_of(p);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = buckets.find(cell_key({c[0] + dx, c[1] + dy, c[2] + dz}));
            if (it == buckets.end()) continue;
            for (const int f : it->second) {
              const auto& face = mesh_.faces[f];
              const double d = point_triangle_distance(
                  p, mesh_.positions[face[0]], mesh_.positions[face[1]], mesh_.positions[face[2]]);
              if (d < best) {
                best = d;
                best_face = f;
              }
            }
          }
      if (best_face < 0) continue;
      max_point_offset_ = std::max(max_point_offset_, best);
      const Eigen::Vector3d n = core::face_normal(mesh_, best_face);
      std::vector<int> linked;
      for (const int corner : mesh_.faces[best_face]) {
        linked.push_back(corner);
        for (const int f : star_[corner]) {
          if (std::abs(core::face_normal(mesh_, f).dot(n)) < 0.9986) continue;
          for (const int w : mesh_.faces[f]) linked.push_back(w);
        }
      }
      std::sort(linked.begin(), linked.end());
      linked.erase(std::unique(linked.begin(), linked.end()), linked.end());
      for (const int w : linked) {
        const double length = (mesh_.positions[w] - p).norm();
        adjacent_[node].push_back({w, length});
        adjacent_[w].push_back({node, length});
      }
    }
  }

  // The adjacency lists packed into one array (searches walk it; far fewer cache misses).
  void pack() {
    offsets_.assign(adjacent_.size() + 1, 0);
    for (std::size_t v = 0; v < adjacent_.size(); ++v) {
      offsets_[v + 1] = offsets_[v] + static_cast<std::uint32_t>(adjacent_[v].size());
    }
    edges_.reserve(offsets_.back());
    for (auto& row : adjacent_) edges_.insert(edges_.end(), row.begin(), row.end());
    adjacent_ = {};
  }

 public:
  double max_point_offset() const { return max_point_offset_; }
  const core::TriangleMesh& refined_mesh() const { return mesh_; }

 private:
  core::TriangleMesh mesh_;
  std::vector<int> parent_;
  std::vector<std::vector<std::pair<int, double>>> adjacent_;  // until pack()
  std::vector<std::uint32_t> offsets_;
  std::vector<std::pair<int, double>> edges_;
  std::vector<std::vector<int>> star_;
  std::vector<std::vector<int>> ring_;
  double max_point_offset_ = 0;
  mutable std::vector<double> scratch_;  // search_within's distances, +inf between searches
  mutable std::vector<int> touched_;
};

// Spacing figures of a point set in the reference metric.
struct SpacingFigures {
  double rho = 0;         // d_min / d_max, d_max = sqrt(2 |M| / (sqrt(3) n))
  double mean_nn = 0;     // mean nearest-neighbour distance / d_max
  double coverage = 0;    // largest distance from a surface vertex to its nearest point / d_min
  double worst_pair = 0;  // min over neighbour pairs (d < 1.3 (R_i + R_j)) of d / (R_i + R_j)
  double overlap_fraction = 0;  // neighbour pairs closer than R_i + R_j - 0.1 min(R_i, R_j)
  std::size_t neighbour_pairs = 0;
  std::size_t nodes = 0;
};

// d_max = sqrt(2 |M| / (sqrt(3) n)).
inline double packing_distance(const core::TriangleMesh& mesh, std::size_t n) {
  return std::sqrt(2.0 * core::surface_area(mesh) / (std::sqrt(3.0) * static_cast<double>(n)));
}

// Figures of `points` (with their radii) in a metric built with them as its first point nodes
// (later point nodes, probes of other measures, are ignored). Nearest neighbours are searched
// up to 1.6 d_max (a blue-noise set has all of them closer).
inline SpacingFigures spacing_figures(const ReferenceMetric& metric, const core::TriangleMesh& mesh,
                                      const core::PointSet& points) {
  SpacingFigures figures;
  const std::size_t n = points.size();
  const double d_max = packing_distance(mesh, n);
  figures.nodes = metric.node_count();
  float max_radius = 0;
  for (const float r : points.radii) max_radius = std::max(max_radius, r);
  double d_min = INFINITY;
  double nn_sum = 0;
  figures.worst_pair = INFINITY;
  std::size_t overlapping = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double reach = std::max(1.6 * d_max, 1.3 * (points.radii[i] + max_radius));
    double nearest = INFINITY;
    metric.search_within(metric.point_node(i), reach, [&](int node, double d) {
      const int first_point = metric.point_node(0);
      if (node < first_point) return;
      const std::size_t j = static_cast<std::size_t>(node - first_point);
      if (j == i || j >= n) return;
      nearest = std::min(nearest, d);
      if (j < i) return;
      const double sum = points.radii[i] + points.radii[j];
      if (d < 1.3 * sum) {
        ++figures.neighbour_pairs;
        figures.worst_pair = std::min(figures.worst_pair, d / sum);
        if (d < sum - 0.1 * std::min(points.radii[i], points.radii[j])) ++overlapping;
      }
    });
    d_min = std::min(d_min, nearest);
    nn_sum += std::isfinite(nearest) ? nearest : 0;
  }
  figures.rho = d_min / d_max;
  figures.mean_nn = nn_sum / static_cast<double>(n) / d_max;
  figures.overlap_fraction =
      figures.neighbour_pairs ? static_cast<double>(overlapping) / figures.neighbour_pairs : 0;
  std::vector<int> sources;
  for (std::size_t i = 0; i < n; ++i) sources.push_back(metric.point_node(i));
  const auto nearest = metric.distances(sources, INFINITY);
  double farthest = 0;
  for (std::size_t v = 0; v < metric.vertex_count(); ++v) farthest = std::max(farthest, nearest[v]);
  figures.coverage = farthest / d_min;
  return figures;
}

// The same on `mesh`, the reference refined to d_max / `fineness`.
inline SpacingFigures spacing_figures(const core::TriangleMesh& mesh, const core::PointSet& points,
                                      double fineness = 8.0) {
  const ReferenceMetric metric(mesh, points.positions,
                               packing_distance(mesh, points.size()) / fineness);
  return spacing_figures(metric, mesh, points);
}

}  // namespace bluedart::testing
