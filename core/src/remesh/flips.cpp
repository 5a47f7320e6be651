#include "remesh/flips.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <Eigen/Geometry>

namespace bluedart::core::detail {

namespace {

std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

double angle_at(const Eigen::Vector3d& at, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d u = p - at;
  const Eigen::Vector3d v = q - at;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

int slot_of(const Triangle& t, VertexIndex a, VertexIndex b) {
  for (int k = 0; k < 3; ++k) {
    if (t[k] == a && t[(k + 1) % 3] == b) return k;
  }
  return -1;
}

}  // namespace

std::size_t delaunay_flips(std::vector<Triangle>& triangles,
                           const std::vector<Eigen::Vector3d>& positions,
                           const std::vector<Eigen::Vector3d>& normals,
                           const std::vector<std::array<VertexIndex, 2>>& fixed_edges,
                           int max_sweeps) {
  // Undirected edge -> its (at most two) triangles; the map is only looked up, never walked.
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::unordered_map<std::uint64_t, std::array<std::uint32_t, 2>> edge_triangles;
  edge_triangles.reserve(triangles.size() * 2);
  for (std::uint32_t i = 0; i < triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] =
          edge_triangles.try_emplace(edge_key(triangles[i][k], triangles[i][(k + 1) % 3]),
                                     std::array<std::uint32_t, 2>{kNone, kNone});
      (it->second[0] == kNone ? it->second[0] : it->second[1]) = i;
    }
  }
  auto is_fixed = [&](VertexIndex a, VertexIndex b) {
    const std::array<VertexIndex, 2> key{std::min(a, b), std::max(a, b)};
    return std::binary_search(fixed_edges.begin(), fixed_edges.end(), key);
  };
  auto replace = [&](VertexIndex a, VertexIndex b, std::uint32_t from, std::uint32_t to) {
    auto& pair = edge_triangles.at(edge_key(a, b));
    (pair[0] == from ? pair[0] : pair[1]) = to;
  };
  const double limit = std::numbers::pi + 1e-9;
  std::size_t flips = 0;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    std::size_t flipped = 0;
    for (std::uint32_t i = 0; i < triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const Triangle ti = triangles[i];
        const VertexIndex a = ti[k];
        const VertexIndex b = ti[(k + 1) % 3];
        const VertexIndex c = ti[(k + 2) % 3];
        const auto it = edge_triangles.find(edge_key(a, b));
        if (it == edge_triangles.end() || it->second[1] == kNone) continue;
        const std::uint32_t j = it->second[0] == i ? it->second[1] : it->second[0];
        const Triangle tj = triangles[j];
        const int sj = slot_of(tj, b, a);
        if (sj < 0) continue;  // inconsistent orientation: leave it
        const VertexIndex d = tj[(sj + 2) % 3];
        if (c == d || is_fixed(a, b) || edge_triangles.contains(edge_key(c, d))) continue;
        const Eigen::Vector3d& pa = positions[a];
        const Eigen::Vector3d& pb = positions[b];
        const Eigen::Vector3d& pc = positions[c];
        const Eigen::Vector3d& pd = positions[d];
        if (!(angle_at(pc, pa, pb) + angle_at(pd, pb, pa) > limit)) continue;
        // Area-weighted: a degenerate old triangle (three collinear boundary vertices) has no
        // direction of its own and must not veto the flip that removes it.
        const Eigen::Vector3d old_normal = (pb - pa).cross(pc - pa) + (pa - pb).cross(pd - pb);
        const Eigen::Vector3d n1 = (pd - pa).cross(pc - pa);  // (a, d, c)
        const Eigen::Vector3d n2 = (pb - pd).cross(pc - pd);  // (d, b, c)
        if (!(n1.norm() > 0 && n2.norm() > 0)) continue;
        bool folds = n1.dot(n2) <= 0 || n1.dot(old_normal) <= 0 || n2.dot(old_normal) <= 0;
        for (const VertexIndex v : {a, b, c, d}) {
          // A corner whose normal already disagrees with the two old triangles (a crease
          // sample's normal from the far side of its crease) cannot tell a fold: it would veto
          // every flip there, also the one removing a needle along the crease.
          const Eigen::Vector3d& normal = normals[v];
          if (!(normal.dot(old_normal) > 0)) continue;
          if (v != b) folds = folds || n1.dot(normal) <= 0;
          if (v != a) folds = folds || n2.dot(normal) <= 0;
        }
        if (folds) continue;
        triangles[i] = {a, d, c};
        triangles[j] = {d, b, c};
        edge_triangles.erase(edge_key(a, b));
        edge_triangles[edge_key(c, d)] = {i, j};
        replace(a, d, j, i);
        replace(b, c, i, j);
        ++flipped;
      }
    }
    flips += flipped;
    if (flipped == 0) break;
  }
  return flips;
}

}  // namespace bluedart::core::detail
