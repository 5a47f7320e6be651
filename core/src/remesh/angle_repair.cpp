#include "remesh/angle_repair.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include "remesh/angle_repair_geometry.h"

namespace bluedart::core::detail {

namespace {

// Steps of the directional probes, in mean edge lengths of the vertex's ring, and how many
// directions (evenly spread in the tangent plane).
constexpr double kProbeSteps[] = {0.25, 0.1, 0.04};
constexpr int kProbeDirections = 8;
// A change must raise the smallest angle by more than this (degrees): no endless tiny moves.
constexpr double kMinGain = 1e-3;

}  // namespace

AngleRepairCounts improve_small_angles(const SurfaceMover& mover, std::vector<Triangle>& triangles,
                                       const std::vector<std::array<VertexIndex, 2>>& fixed_edges,
                                       const std::vector<char>& on_feature,
                                       const std::vector<char>& exempt, double min_degrees,
                                       int max_rounds, PointSet& points,
                                       const std::vector<char>& touched) {
  AngleRepairCounts counts;
  const std::size_t vertex_count = points.size();
  std::vector<std::vector<std::uint32_t>> tris_of(vertex_count);
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    for (const VertexIndex v : triangles[t]) tris_of[v].push_back(t);
  }
  // Change stamps: `stamp[v]` is the clock at the last move or flip that changed what a move
  // of v or a flip at v reads (v's ring, its vertices' positions and normals); `clean_at[i]` the
  // clock when triangle i was last tried and nothing changed. A triangle none of whose
  // vertices changed since then would fail again (the tries read nothing else), so it is
  // skipped: the same result as trying it, without the cost.
  std::uint64_t clock = 1;
  std::vector<std::uint64_t> stamp(vertex_count, 0);
  std::vector<std::uint64_t> clean_at(triangles.size(), 0);
  if (!touched.empty()) {
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      const Triangle& t = triangles[i];
      if (!touched[t[0]] && !touched[t[1]] && !touched[t[2]]) clean_at[i] = clock;
    }
  }
  auto pos = [&](VertexIndex v) -> const Eigen::Vector3d& { return points.positions[v]; };
  auto is_exempt = [&](const Triangle& t) { return exempt[t[0]] || exempt[t[1]] || exempt[t[2]]; };
  auto triangle_min = [&](const Triangle& t) { return min_angle(pos(t[0]), pos(t[1]), pos(t[2])); };
  auto is_fixed = [&](VertexIndex a, VertexIndex b) {
    const std::array<VertexIndex, 2> key{std::min(a, b), std::max(a, b)};
    return std::binary_search(fixed_edges.begin(), fixed_edges.end(), key);
  };

  // The score of vertex v at `at`: the smallest angle of its non-exempt triangles (infinity if
  // none) and their shortfall, the sum of (min_degrees - angle)^2 over their angles below
  // min_degrees; the smallest angle -infinity when the spot folds a triangle or spoils an
  // exempt one.
  struct Score {
    double smallest = std::numeric_limits<double>::infinity();
    double shortfall = 0;
  };
  auto ring_score = [&](VertexIndex v, const Eigen::Vector3d& at) {
    Score score;
    for (const std::uint32_t k : tris_of[v]) {
      const Triangle& t = triangles[k];
      std::array<Eigen::Vector3d, 3> p{pos(t[0]), pos(t[1]), pos(t[2])};
      const Eigen::Vector3d old_normal = normal_of(p[0], p[1], p[2]);
      for (int i = 0; i < 3; ++i) {
        if (t[i] == v) p[i] = at;
      }
      const Eigen::Vector3d normal = normal_of(p[0], p[1], p[2]);
      bool folds = !(normal.dot(old_normal) > 0);
      for (const VertexIndex w : t) folds = folds || !(normal.dot(points.normals[w]) > 0);
      if (folds) return Score{-std::numeric_limits<double>::infinity(), 0};
      const std::array<double, 3> angles{angle_degrees(p[0], p[1], p[2]),
                                         angle_degrees(p[1], p[2], p[0]),
                                         angle_degrees(p[2], p[0], p[1])};
      const double m = std::min({angles[0], angles[1], angles[2]});
      if (is_exempt(t)) {
        if (m < std::min(triangle_min(t), min_degrees) - 1e-9) {
          return Score{-std::numeric_limits<double>::infinity(), 0};
        }
        continue;
      }
      score.smallest = std::min(score.smallest, m);
      for (const double a : angles) {
        if (a < min_degrees) score.shortfall += (min_degrees - a) * (min_degrees - a);
      }
    }
    return score;
  };
  // Better: a larger smallest angle, or the same (within kMinGain) and less shortfall.
  auto better = [](const Score& candidate, const Score& than) {
    if (candidate.smallest > than.smallest + kMinGain) return true;
    return candidate.smallest >= than.smallest - 1e-9 &&
           candidate.shortfall < than.shortfall - kMinGain;
  };

  auto try_move = [&](VertexIndex v) {
    if (exempt[v] || tris_of[v].empty() || !mover.movable(points, on_feature, v)) return false;
    const Eigen::Vector3d p = pos(v);
    const Score before = ring_score(v, p);
    Eigen::Vector3d uniform = Eigen::Vector3d::Zero();
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    double area_total = 0;
    double edge_total = 0;
    int corners = 0;
    for (const std::uint32_t k : tris_of[v]) {
      const Triangle& t = triangles[k];
      const double area = 0.5 * normal_of(pos(t[0]), pos(t[1]), pos(t[2])).norm();
      weighted += area * (pos(t[0]) + pos(t[1]) + pos(t[2])) / 3.0;
      area_total += area;
      for (const VertexIndex w : t) {
        if (w == v) continue;
        uniform += pos(w);
        edge_total += (pos(w) - p).norm();
        ++corners;
      }
    }
    if (corners == 0 || !(edge_total > 0)) return false;
    uniform /= corners;
    const double step = edge_total / corners;
    std::vector<Eigen::Vector3d> moves{uniform - p, 0.5 * (uniform - p)};
    if (area_total > 0) {
      weighted /= area_total;
      moves.push_back(weighted - p);
      moves.push_back(0.5 * (weighted - p));
    }
    const Eigen::Vector3d& n = points.normals[v];
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d w = n.cross(u);
    for (const double s : kProbeSteps) {
      for (int d = 0; d < kProbeDirections; ++d) {
        const double phi = 2 * std::numbers::pi * d / kProbeDirections;
        moves.push_back(s * step * (std::cos(phi) * u + std::sin(phi) * w));
      }
    }
    Score best = before;
    Eigen::Vector3d best_to = p;
    SurfaceLocation best_location;
    bool found = false;
    // The ring may not move farther from the input: the largest distance of the midpoints of
    // v's edges and the centroids of v's triangles to the input must not grow (measured:
    // camelhead at 20000, Hausdorff +10% without this bound, on curved parts).
    double longest = 0;
    for (const std::uint32_t k : tris_of[v]) {
      for (const VertexIndex w : triangles[k]) longest = std::max(longest, (pos(w) - p).norm());
    }
    // The points whose distance to the input is bounded: v's edges' midpoints and its
    // triangles' centroids, with v at `at`.
    auto for_each_probe = [&](const Eigen::Vector3d& at, auto&& visit) {
      for (const std::uint32_t k : tris_of[v]) {
        Eigen::Vector3d centroid = at;
        for (const VertexIndex w : triangles[k]) {
          if (w == v) continue;
          centroid += pos(w);
          if (!visit(Eigen::Vector3d(0.5 * (at + pos(w))))) return false;
        }
        if (!visit(Eigen::Vector3d(centroid / 3.0))) return false;
      }
      return true;
    };
    // Now: each probe's distance, searched in growing radii (a query's cost grows with it);
    // measured when a spot first scores better.
    double allowed = -1;
    auto close_enough = [&](const Eigen::Vector3d& at) {
      if (allowed < 0) {
        allowed = 0;
        for_each_probe(p, [&](const Eigen::Vector3d& q) {
          allowed = std::max(allowed, distance_to_input(mover, q, longest));
          return true;
        });
        allowed += 1e-9 * longest;
      }
      return for_each_probe(at, [&](const Eigen::Vector3d& q) {
        // Searched just past `allowed`: the same answer as any larger radius, at less cost.
        return mover.distance_to_input(q, allowed * (1 + 1e-6)) <= allowed;
      });
    };
    for (const Eigen::Vector3d& move : moves) {
      Eigen::Vector3d to;
      SurfaceLocation location;
      if (!mover.propose(points, on_feature, v, move, to, location)) continue;
      const Score score = ring_score(v, to);
      if (better(score, best) && close_enough(to)) {
        best = score;
        best_to = to;
        best_location = location;
        found = true;
      }
    }
    if (!found) return false;
    mover.apply(v, best_to, best_location, points);
    ++clock;
    for (const std::uint32_t k : tris_of[v]) {
      for (const VertexIndex w : triangles[k]) stamp[w] = clock;
    }
    return true;
  };

  // Flips edge k -> k+1 of triangle i when that raises the two triangles' smallest angle.
  auto try_flip = [&](std::uint32_t i, int k) {
    const Triangle ti = triangles[i];
    const VertexIndex a = ti[k];
    const VertexIndex b = ti[(k + 1) % 3];
    const VertexIndex c = ti[(k + 2) % 3];
    if (is_fixed(a, b)) return false;
    std::uint32_t j = std::numeric_limits<std::uint32_t>::max();
    int found = 0;
    for (const std::uint32_t t : tris_of[a]) {
      if (t == i) continue;
      const Triangle& tt = triangles[t];
      if (std::find(tt.begin(), tt.end(), b) == tt.end()) continue;
      j = t;
      ++found;
    }
    if (found != 1) return false;
    const Triangle tj = triangles[j];
    int sj = -1;
    for (int s = 0; s < 3; ++s) {
      if (tj[s] == b && tj[(s + 1) % 3] == a) sj = s;
    }
    if (sj < 0) return false;
    const VertexIndex d = tj[(sj + 2) % 3];
    if (c == d) return false;
    for (const std::uint32_t t : tris_of[c]) {
      const Triangle& tt = triangles[t];
      if (std::find(tt.begin(), tt.end(), d) != tt.end()) return false;  // cd exists
    }
    const Eigen::Vector3d& pa = pos(a);
    const Eigen::Vector3d& pb = pos(b);
    const Eigen::Vector3d& pc = pos(c);
    const Eigen::Vector3d& pd = pos(d);
    const double before = std::min(triangle_min(ti), triangle_min(tj));
    const double after = std::min(min_angle(pa, pd, pc), min_angle(pd, pb, pc));
    if (!(after > before + kMinGain)) return false;
    const Eigen::Vector3d old_normal = normal_of(pa, pb, pc) + normal_of(pb, pa, pd);
    const Eigen::Vector3d n1 = normal_of(pa, pd, pc);
    const Eigen::Vector3d n2 = normal_of(pd, pb, pc);
    bool folds = n1.dot(n2) <= 0 || n1.dot(old_normal) <= 0 || n2.dot(old_normal) <= 0;
    for (const VertexIndex v : {a, b, c, d}) {
      if (v != b) folds = folds || n1.dot(points.normals[v]) <= 0;
      if (v != a) folds = folds || n2.dot(points.normals[v]) <= 0;
    }
    if (folds) return false;
    triangles[i] = {a, d, c};
    triangles[j] = {d, b, c};
    erase_value(tris_of[a], j);
    erase_value(tris_of[b], i);
    insert_sorted(tris_of[c], j);
    insert_sorted(tris_of[d], i);
    ++clock;
    for (const VertexIndex v : {a, b, c, d}) stamp[v] = clock;
    return true;
  };

  for (int round = 0; round < max_rounds; ++round) {
    std::size_t changed = 0;
    for (std::uint32_t i = 0; i < triangles.size(); ++i) {
      if (is_exempt(triangles[i]) || !(triangle_min(triangles[i]) < min_degrees)) continue;
      const Triangle& t = triangles[i];
      if (clean_at[i] > 0 && stamp[t[0]] <= clean_at[i] && stamp[t[1]] <= clean_at[i] &&
          stamp[t[2]] <= clean_at[i]) {
        continue;
      }
      const std::size_t changed_before = changed;
      for (int k = 0; k < 3; ++k) {
        if (!(triangle_min(triangles[i]) < min_degrees)) break;
        if (try_move(triangles[i][k])) {
          ++counts.moves;
          ++changed;
        }
      }
      for (int k = 0; k < 3; ++k) {
        if (!(triangle_min(triangles[i]) < min_degrees)) break;
        if (try_flip(i, k)) {
          ++counts.flips;
          ++changed;
        }
      }
      if (changed == changed_before) clean_at[i] = clock;
    }
    ++counts.rounds;
    if (changed == 0) break;
  }
  return counts;
}

}  // namespace bluedart::core::detail
