#include "remesh/dual.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_set>
#include <utility>

#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"
#include "common/disjoint_sets.h"

namespace bluedart::core::detail {

namespace {

std::uint64_t directed_key(VertexIndex a, VertexIndex b) { return (std::uint64_t(a) << 32) | b; }
std::uint64_t undirected_key(VertexIndex a, VertexIndex b) {
  return directed_key(std::min(a, b), std::max(a, b));
}

Triangle canonical(Triangle t) {
  const int first = t[0] < t[1] ? (t[0] < t[2] ? 0 : 2) : (t[1] < t[2] ? 1 : 2);
  return {t[first], t[(first + 1) % 3], t[(first + 2) % 3]};
}

// Of two cut vertices, the one farther from its sample (ties to the lower index).
VertexIndex farther(VertexIndex a, VertexIndex b, const std::vector<float>& distance) {
  if (distance[a] != distance[b]) return distance[a] > distance[b] ? a : b;
  return std::min(a, b);
}

bool has_pair(const std::vector<std::array<VertexIndex, 2>>& pairs, VertexIndex a, VertexIndex b) {
  const std::array<VertexIndex, 2> key{std::min(a, b), std::max(a, b)};
  return std::binary_search(pairs.begin(), pairs.end(), key);
}

// Smallest interior angle (radians) of the triangle abc.
double min_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  auto angle = [](const Eigen::Vector3d& at, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    const Eigen::Vector3d u = p - at;
    const Eigen::Vector3d v = q - at;
    return std::atan2(u.cross(v).norm(), u.dot(v));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// Splits a closed walk of vertices into simple loops (a vertex met again closes a loop).
void split_simple(const std::vector<VertexIndex>& walk,
                  std::vector<std::vector<VertexIndex>>& out) {
  std::vector<VertexIndex> stack;
  for (const VertexIndex v : walk) {
    const auto at = std::find(stack.begin(), stack.end(), v);
    if (at != stack.end()) {
      out.emplace_back(at, stack.end());
      stack.erase(at + 1, stack.end());
    } else {
      stack.push_back(v);
    }
  }
  if (stack.size() >= 3) out.push_back(stack);
}

// Triangulates the polygon `loop` (closed, as listed) maximising the smallest angle, with no
// diagonal that is already an edge of the mesh. Appends triangles wound against the listing
// (the loop is listed along the existing triangles' boundary edges). False when no such
// triangulation exists.
bool triangulate_loop(const std::vector<VertexIndex>& loop,
                      const std::vector<Eigen::Vector3d>& positions,
                      const std::unordered_set<std::uint64_t>& edges, bool closing_is_new,
                      std::vector<Triangle>& out) {
  const std::size_t n = loop.size();
  if (n < 3) return false;
  constexpr double kNone = -1.0;
  std::vector<double> best(n * n, kNone);
  std::vector<std::uint32_t> split(n * n, 0);
  auto allowed = [&](std::size_t i, std::size_t j) {
    if (j == i + 1) return true;  // a loop edge
    if (i == 0 && j == n - 1)
      return !closing_is_new || !edges.contains(undirected_key(loop[i], loop[j]));
    return !edges.contains(undirected_key(loop[i], loop[j]));
  };
  for (std::size_t i = 0; i + 1 < n; ++i) best[i * n + i + 1] = 4.0;  // no triangle yet
  for (std::size_t length = 2; length < n; ++length) {
    for (std::size_t i = 0; i + length < n; ++i) {
      const std::size_t j = i + length;
      if (!allowed(i, j)) continue;
      for (std::size_t m = i + 1; m < j; ++m) {
        const double left = best[i * n + m];
        const double right = best[m * n + j];
        if (left < 0 || right < 0) continue;
        const double quality = std::min(
            {left, right, min_angle(positions[loop[i]], positions[loop[m]], positions[loop[j]])});
        if (quality > best[i * n + j]) {
          best[i * n + j] = quality;
          split[i * n + j] = static_cast<std::uint32_t>(m);
        }
      }
    }
  }
  if (best[n - 1] < 0) return false;
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, n - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j <= i + 1) continue;
    const std::size_t m = split[i * n + j];
    out.push_back({loop[j], loop[m], loop[i]});
    todo.push_back({i, m});
    todo.push_back({m, j});
  }
  return true;
}

// Appends the quad a0 -> a1 -> a2 -> a3 as two triangles wound as it, split along its
// shorter diagonal (a0 a2 on a tie).
void add_quad(const std::array<VertexIndex, 4>& a, const std::vector<Eigen::Vector3d>& positions,
              std::vector<Triangle>& out) {
  if ((positions[a[0]] - positions[a[2]]).norm() <= (positions[a[1]] - positions[a[3]]).norm()) {
    out.push_back({a[0], a[1], a[2]});
    out.push_back({a[0], a[2], a[3]});
  } else {
    out.push_back({a[0], a[1], a[3]});
    out.push_back({a[1], a[2], a[3]});
  }
}

}  // namespace

std::vector<SupportedTriangle> dual_triangles(const CutTessellation& tessellation,
                                              const Labelling& labelling) {
  // Each fine face of three labels, with its corner farthest from its sample.
  std::vector<std::pair<Triangle, VertexIndex>> seen;
  const auto& distance = labelling.distance;
  for (const auto& face : tessellation.mesh.faces) {
    const Triangle t{labelling.label[face[0]], labelling.label[face[1]], labelling.label[face[2]]};
    if (t[0] == kNoLabel || t[1] == kNoLabel || t[2] == kNoLabel) continue;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    seen.push_back({canonical(t), farther(face[0], farther(face[1], face[2], distance), distance)});
  }
  std::sort(seen.begin(), seen.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<SupportedTriangle> out;
  for (const auto& [t, corner] : seen) {
    if (out.empty() || out.back().corners != t) out.push_back({t, 0, corner});
    ++out.back().support;
    out.back().farthest = farther(out.back().farthest, corner, distance);
  }
  return out;
}

bool CutPairs::has_crease(VertexIndex a, VertexIndex b) const { return has_pair(crease, a, b); }
bool CutPairs::has_boundary(VertexIndex a, VertexIndex b) const { return has_pair(boundary, a, b); }

CutPairs cut_pairs(const CutTessellation& tessellation, const Labelling& labelling) {
  CutPairs out;
  for (std::size_t slot = 0; slot < tessellation.side_kind.size(); ++slot) {
    const SideKind kind = tessellation.side_kind[slot];
    if (kind == SideKind::kInterior) continue;
    const auto& face = tessellation.mesh.faces[slot / 3];
    const VertexIndex a = labelling.label[face[slot % 3]];
    const VertexIndex b = labelling.label[face[(slot + 1) % 3]];
    if (a == b || a == kNoLabel || b == kNoLabel) continue;
    (kind == SideKind::kCrease ? out.crease : out.boundary)
        .push_back({std::min(a, b), std::max(a, b)});
  }
  for (auto* pairs : {&out.crease, &out.boundary}) {
    std::sort(pairs->begin(), pairs->end());
    pairs->erase(std::unique(pairs->begin(), pairs->end()), pairs->end());
  }
  return out;
}

std::vector<Triangle> select_manifold(const std::vector<SupportedTriangle>& triangles,
                                      std::size_t& dropped) {
  std::vector<std::uint32_t> order(triangles.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return triangles[a].support > triangles[b].support;
  });
  // The distinct undirected edges, numbered (each side slot 3 i + k of triangle i names its
  // edge), and per edge the directions taken so far (bit 0: low to high, bit 1: high to low).
  // A triangle fits while none of its directed edges is taken: an edge then holds at most
  // two triangles, one per direction.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sides(3 * triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const Triangle& t = triangles[i].corners;
    for (int k = 0; k < 3; ++k) {
      sides[3 * i + k] = {undirected_key(t[k], t[(k + 1) % 3]), std::uint32_t(3 * i + k)};
    }
  }
  std::sort(sides.begin(), sides.end());
  std::vector<std::uint32_t> edge_of_side(sides.size());
  std::uint32_t edge_count = 0;
  for (std::size_t s = 0; s < sides.size(); ++s) {
    if (s > 0 && sides[s].first != sides[s - 1].first) ++edge_count;
    edge_of_side[sides[s].second] = edge_count;
  }
  std::vector<std::uint8_t> taken(sides.empty() ? 0 : edge_count + 1, 0);
  auto direction = [&](const Triangle& t, int k) -> std::uint8_t {
    return t[k] < t[(k + 1) % 3] ? 1 : 2;
  };
  std::vector<std::uint32_t> kept;
  dropped = 0;
  for (const std::uint32_t index : order) {
    const Triangle& t = triangles[index].corners;
    bool fits = true;
    for (int k = 0; k < 3 && fits; ++k) {
      fits = (taken[edge_of_side[3 * index + k]] & direction(t, k)) == 0;
    }
    if (!fits) {
      ++dropped;
      continue;
    }
    for (int k = 0; k < 3; ++k) taken[edge_of_side[3 * index + k]] |= direction(t, k);
    kept.push_back(index);
  }
  std::sort(kept.begin(), kept.end());  // back in corner order
  std::vector<Triangle> out;
  out.reserve(kept.size());
  for (const std::uint32_t index : kept) out.push_back(triangles[index].corners);
  return out;
}

std::vector<Triangle> pillows(const std::vector<Triangle>& triangles) {
  std::vector<Triangle> sorted(triangles);
  for (Triangle& t : sorted) std::sort(t.begin(), t.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<Triangle> out;
  for (std::size_t i = 0; i + 1 < sorted.size(); ++i) {
    if (sorted[i] == sorted[i + 1] && (out.empty() || out.back() != sorted[i])) {
      out.push_back(sorted[i]);
    }
  }
  return out;
}

std::size_t drop_pillows(std::vector<Triangle>& triangles) {
  const std::vector<Triangle> pillow = pillows(triangles);
  if (pillow.empty()) return 0;
  const std::size_t before = triangles.size();
  std::erase_if(triangles, [&](Triangle t) {
    std::sort(t.begin(), t.end());
    return std::binary_search(pillow.begin(), pillow.end(), t);
  });
  return before - triangles.size();
}

VertexFans triangles_around(const std::vector<Triangle>& triangles, std::size_t vertex_count) {
  VertexFans fans;
  fans.offsets.assign(vertex_count + 1, 0);
  for (const Triangle& t : triangles)
    for (const VertexIndex v : t) ++fans.offsets[v + 1];
  std::partial_sum(fans.offsets.begin(), fans.offsets.end(), fans.offsets.begin());
  fans.around.resize(fans.offsets.back());
  std::vector<std::uint32_t> fill(fans.offsets.begin(), fans.offsets.end() - 1);
  for (std::uint32_t i = 0; i < triangles.size(); ++i)
    for (const VertexIndex v : triangles[i]) fans.around[fill[v]++] = i;
  return fans;
}

namespace {

// Groups the `count` triangles around[0 .. count) at one vertex into fans (joined when they
// share an edge at the vertex): group[i] becomes the root of triangle i's fan, the lowest i
// of the fan.
void group_fans(const std::vector<Triangle>& triangles, const std::uint32_t* around,
                std::uint32_t count, std::vector<std::uint32_t>& group) {
  group.resize(count);
  std::iota(group.begin(), group.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (group[x] != x) x = group[x] = group[group[x]];
    return x;
  };
  for (std::uint32_t i = 0; i < count; ++i) {
    const Triangle& ti = triangles[around[i]];
    for (std::uint32_t j = i + 1; j < count; ++j) {
      const Triangle& tj = triangles[around[j]];
      int shared = 0;
      for (const VertexIndex a : ti)
        for (const VertexIndex b : tj) shared += (a == b);
      if (shared >= 2) {
        const std::uint32_t ri = find(i);
        const std::uint32_t rj = find(j);
        if (ri != rj) group[std::max(ri, rj)] = std::min(ri, rj);
      }
    }
  }
  for (std::uint32_t i = 0; i < count; ++i) group[i] = find(i);
}

}  // namespace

std::vector<VertexIndex> pinched_vertices(const std::vector<Triangle>& triangles,
                                          std::size_t vertex_count) {
  const VertexFans fans = triangles_around(triangles, vertex_count);
  std::vector<VertexIndex> out;
  std::vector<std::uint32_t> group;
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    const std::uint32_t count = fans.offsets[v + 1] - fans.offsets[v];
    if (count < 2) continue;
    group_fans(triangles, fans.around.data() + fans.offsets[v], count, group);
    if (std::any_of(group.begin(), group.end(), [](std::uint32_t g) { return g != 0; })) {
      out.push_back(v);
    }
  }
  return out;
}

std::size_t drop_extra_fans(std::vector<Triangle>& triangles, std::size_t vertex_count) {
  std::size_t dropped = 0;
  for (int round = 0; round < 8; ++round) {
    const VertexFans fans = triangles_around(triangles, vertex_count);
    const std::vector<std::uint32_t>& offsets = fans.offsets;
    const std::vector<std::uint32_t>& around = fans.around;

    std::vector<char> drop(triangles.size(), 0);
    bool any = false;
    std::vector<std::uint32_t> group;
    for (VertexIndex v = 0; v < vertex_count; ++v) {
      const std::uint32_t begin = offsets[v];
      const std::uint32_t count = offsets[v + 1] - begin;
      if (count < 2) continue;
      group_fans(triangles, around.data() + begin, count, group);
      std::vector<std::uint32_t> size(count, 0);
      for (std::uint32_t i = 0; i < count; ++i) ++size[group[i]];
      std::uint32_t keep = 0;
      for (std::uint32_t i = 0; i < count; ++i) {
        if (size[i] > size[keep]) keep = i;
      }
      for (std::uint32_t i = 0; i < count; ++i) {
        if (group[i] != keep) {
          drop[around[begin + i]] = 1;
          any = true;
        }
      }
    }
    if (!any) break;
    std::vector<Triangle> kept;
    for (std::uint32_t i = 0; i < triangles.size(); ++i) {
      if (drop[i]) {
        ++dropped;
      } else {
        kept.push_back(triangles[i]);
      }
    }
    triangles = std::move(kept);
  }
  return dropped;
}

std::size_t fill_holes(std::vector<Triangle>& triangles,
                       const std::vector<Eigen::Vector3d>& positions, const CutPairs& pairs,
                       std::size_t max_loop) {
  std::unordered_set<std::uint64_t> directed;
  std::unordered_set<std::uint64_t> edges;
  directed.reserve(3 * triangles.size());
  edges.reserve(2 * triangles.size());
  for (const Triangle& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      directed.insert(directed_key(t[k], t[(k + 1) % 3]));
      edges.insert(undirected_key(t[k], t[(k + 1) % 3]));
    }
  }
  // Boundary half-edges a -> b (no b -> a), sorted, with a cursor per start vertex.
  std::vector<std::array<VertexIndex, 2>> boundary;
  for (const Triangle& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = t[k];
      const VertexIndex b = t[(k + 1) % 3];
      if (!directed.contains(directed_key(b, a))) boundary.push_back({a, b});
    }
  }
  std::sort(boundary.begin(), boundary.end());
  std::vector<char> used(boundary.size(), 0);
  auto next_from = [&](VertexIndex v) -> long long {
    auto it = std::lower_bound(boundary.begin(), boundary.end(), std::array<VertexIndex, 2>{v, 0});
    for (; it != boundary.end() && (*it)[0] == v; ++it) {
      if (!used[it - boundary.begin()]) return it - boundary.begin();
    }
    return -1;
  };
  std::vector<std::vector<VertexIndex>> loops;
  for (std::size_t start = 0; start < boundary.size(); ++start) {
    if (used[start]) continue;
    std::vector<VertexIndex> walk;
    long long e = static_cast<long long>(start);
    while (e >= 0) {
      used[e] = 1;
      walk.push_back(boundary[e][0]);
      if (boundary[e][1] == boundary[start][0]) break;
      e = next_from(boundary[e][1]);
    }
    split_simple(walk, loops);
  }

  std::size_t filled = 0;
  for (const std::vector<VertexIndex>& loop : loops) {
    const std::size_t n = loop.size();
    std::vector<char> on_boundary(n);
    std::size_t boundary_edges = 0;
    for (std::size_t i = 0; i < n; ++i) {
      on_boundary[i] = pairs.has_boundary(loop[i], loop[(i + 1) % n]);
      boundary_edges += on_boundary[i];
    }
    if (boundary_edges == n) continue;  // an input boundary: stays
    std::vector<Triangle> added;
    if (boundary_edges == 0) {
      if (n > max_loop || !triangulate_loop(loop, positions, edges, false, added)) continue;
    } else {
      // A gap next to an input boundary: close each run of non-boundary edges by the chord
      // between its ends, which becomes boundary.
      std::size_t first = 0;
      while (!on_boundary[first]) ++first;
      bool ok = true;
      for (std::size_t step = 0; step < n && ok;) {
        const std::size_t i = (first + step) % n;
        if (on_boundary[i]) {
          ++step;
          continue;
        }
        std::vector<VertexIndex> chain{loop[i]};
        std::size_t j = i;
        while (!on_boundary[j % n] && step < n) {
          chain.push_back(loop[(j + 1) % n]);
          ++j;
          ++step;
        }
        if (chain.size() >= 3 && chain.size() <= max_loop) {
          ok = triangulate_loop(chain, positions, edges, true, added);
        }
      }
      if (!ok) continue;
    }
    for (const Triangle& t : added) {
      for (int k = 0; k < 3; ++k) edges.insert(undirected_key(t[k], t[(k + 1) % 3]));
    }
    if (!added.empty()) {
      triangles.insert(triangles.end(), added.begin(), added.end());
      ++filled;
    }
  }
  return filled;
}

std::size_t drop_boundary_caps(std::vector<Triangle>& triangles, const CutPairs& pairs) {
  std::size_t dropped = 0;
  for (int round = 0; round < 4; ++round) {
    std::unordered_set<std::uint64_t> directed;
    directed.reserve(3 * triangles.size());
    for (const Triangle& t : triangles)
      for (int k = 0; k < 3; ++k) directed.insert(directed_key(t[k], t[(k + 1) % 3]));
    std::vector<Triangle> kept;
    kept.reserve(triangles.size());
    for (const Triangle& t : triangles) {
      bool cap = false;
      for (int k = 0; k < 3 && !cap; ++k) {
        const VertexIndex a = t[k];
        const VertexIndex b = t[(k + 1) % 3];
        const VertexIndex c = t[(k + 2) % 3];
        cap = !directed.contains(directed_key(b, a)) && !pairs.has_boundary(a, b) &&
              pairs.has_boundary(a, c) && pairs.has_boundary(c, b);
      }
      if (!cap) kept.push_back(t);
    }
    if (kept.size() == triangles.size()) break;
    dropped += triangles.size() - kept.size();
    triangles = std::move(kept);
  }
  return dropped;
}

std::size_t close_bare_pieces(std::vector<Triangle>& triangles,
                              const std::vector<Eigen::Vector3d>& positions,
                              const std::vector<Eigen::Vector3d>& normals,
                              const std::vector<std::uint32_t>& piece,
                              const std::vector<char>& piece_is_open) {
  if (piece.empty()) return 0;
  std::unordered_set<std::uint32_t> covered;
  for (const Triangle& t : triangles) covered.insert(piece[t[0]]);
  std::vector<std::pair<std::uint32_t, VertexIndex>> bare;  // (piece, vertex), sorted
  for (VertexIndex v = 0; v < positions.size(); ++v) {
    if (!covered.contains(piece[v])) bare.emplace_back(piece[v], v);
  }
  std::sort(bare.begin(), bare.end());
  std::size_t closed = 0;
  for (std::size_t begin = 0; begin < bare.size();) {
    std::size_t end = begin;
    while (end < bare.size() && bare[end].first == bare[begin].first) ++end;
    const bool is_open = piece_is_open[bare[begin].first] != 0;
    const std::size_t wanted = is_open ? 3 : 4;
    if (end - begin >= wanted) {
      // The vertex maximising `score` among those not chosen (ties to the first).
      std::vector<VertexIndex> chosen;
      auto take = [&](auto score) {
        VertexIndex best = bare[begin].second;
        double best_score = -1;
        for (std::size_t k = begin; k < end; ++k) {
          const VertexIndex v = bare[k].second;
          if (std::find(chosen.begin(), chosen.end(), v) != chosen.end()) continue;
          const double s = score(positions[v]);
          if (s > best_score) {
            best_score = s;
            best = v;
          }
        }
        chosen.push_back(best);
      };
      const Eigen::Vector3d first = positions[bare[begin].second];
      take([&](const Eigen::Vector3d& p) { return (p - first).squaredNorm(); });
      const Eigen::Vector3d a = positions[chosen[0]];
      take([&](const Eigen::Vector3d& p) { return (p - a).squaredNorm(); });
      const Eigen::Vector3d b = positions[chosen[1]];
      take([&](const Eigen::Vector3d& p) { return (p - a).cross(b - a).squaredNorm(); });
      const Eigen::Vector3d c = positions[chosen[2]];
      const Eigen::Vector3d normal = (b - a).cross(c - a);
      if (is_open) {
        Eigen::Vector3d facing = Eigen::Vector3d::Zero();
        for (std::size_t k = begin; k < end && !normals.empty(); ++k) {
          facing += normals[bare[k].second];
        }
        if (normal.dot(facing) < 0) std::swap(chosen[1], chosen[2]);
        triangles.push_back({chosen[0], chosen[1], chosen[2]});
      } else {
        take([&](const Eigen::Vector3d& p) { return std::abs(normal.dot(p - a)); });
        // (a, b, c) faces away from d.
        if (normal.dot(positions[chosen[3]] - a) > 0) std::swap(chosen[1], chosen[2]);
        const auto [i, j, k, l] = std::array{chosen[0], chosen[1], chosen[2], chosen[3]};
        triangles.push_back({i, j, k});
        triangles.push_back({i, k, l});
        triangles.push_back({i, l, j});
        triangles.push_back({j, l, k});
      }
      ++closed;
    }
    begin = end;
  }
  return closed;
}

std::size_t insert_unused_vertices(std::vector<Triangle>& triangles,
                                   const std::vector<Eigen::Vector3d>& positions,
                                   const std::vector<float>& max_distance,
                                   const std::vector<std::uint32_t>& piece) {
  std::vector<char> used(positions.size(), 0);
  for (const Triangle& t : triangles)
    for (const VertexIndex v : t) used[v] = 1;
  std::size_t inserted = 0;
  for (VertexIndex v = 0; v < positions.size(); ++v) {
    if (used[v] || triangles.empty()) continue;
    const Eigen::Vector3d& p = positions[v];
    std::size_t best = 0;
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      const Triangle& t = triangles[i];
      if (!piece.empty() && piece[t[0]] != piece[v]) continue;
      const double d =
          (closest_point_on_triangle(p, positions[t[0]], positions[t[1]], positions[t[2]]) - p)
              .norm();
      if (d < best_distance) {
        best_distance = d;
        best = i;
      }
    }
    if (!std::isfinite(best_distance) || best_distance > max_distance[v]) continue;
    const Triangle t = triangles[best];
    // Barycentric coordinates of the projection onto the triangle's plane.
    const Eigen::Vector3d& a = positions[t[0]];
    const Eigen::Vector3d normal = (positions[t[1]] - a).cross(positions[t[2]] - a);
    Eigen::Vector3d bary = Eigen::Vector3d::Constant(1.0 / 3.0);
    if (normal.squaredNorm() > 0) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& q = positions[t[(k + 1) % 3]];
        const Eigen::Vector3d& r = positions[t[(k + 2) % 3]];
        bary[k] = (q - p).cross(r - p).dot(normal) / normal.squaredNorm();
      }
    }
    int smallest = 0;
    for (int k = 1; k < 3; ++k) {
      if (bary[k] < bary[smallest]) smallest = k;
    }
    // The edge opposite the smallest coordinate, and the triangle across it.
    const VertexIndex ea = t[(smallest + 1) % 3];
    const VertexIndex eb = t[(smallest + 2) % 3];
    const VertexIndex c = t[smallest];
    std::size_t twin = triangles.size();
    for (std::size_t i = 0; i < triangles.size() && bary[smallest] < 0.15; ++i) {
      const Triangle& u = triangles[i];
      for (int k = 0; k < 3; ++k) {
        if (u[k] == eb && u[(k + 1) % 3] == ea) twin = i;
      }
    }
    if (twin < triangles.size()) {
      const Triangle u = triangles[twin];
      int k = 0;
      while (!(u[k] == eb && u[(k + 1) % 3] == ea)) ++k;
      const VertexIndex d = u[(k + 2) % 3];
      triangles[best] = {ea, v, c};
      triangles.push_back({v, eb, c});
      triangles[twin] = {eb, v, d};
      triangles.push_back({v, ea, d});
    } else {
      triangles[best] = {t[0], t[1], v};
      triangles.push_back({t[1], t[2], v});
      triangles.push_back({t[2], t[0], v});
    }
    ++inserted;
  }
  return inserted;
}

std::size_t join_split_pieces(std::vector<Triangle>& triangles,
                              const std::vector<Eigen::Vector3d>& positions,
                              const std::vector<std::uint32_t>& piece) {
  if (piece.empty()) return 0;
  std::size_t joins = 0;
  for (;;) {
    // The components (through shared vertices) and, per piece, its components' triangle
    // counts; the first piece of several components (lowest root) is joined below.
    DisjointSets sets(positions.size());
    for (const Triangle& t : triangles) {
      sets.unite(t[0], t[1]);
      sets.unite(t[1], t[2]);
    }
    std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> components;
    for (const Triangle& t : triangles) ++components[piece[t[0]]][sets.find(t[0])];
    const auto split = std::find_if(components.begin(), components.end(),
                                    [](const auto& entry) { return entry.second.size() > 1; });
    if (split == components.end()) break;
    const std::uint32_t split_piece = split->first;
    std::uint32_t smallest = split->second.begin()->first;
    for (const auto& [root, count] : split->second) {
      if (count < split->second.at(smallest)) smallest = root;
    }
    // The piece's triangles, in the smallest component and in the others, and their boundary
    // half-edges (no twin).
    std::unordered_set<std::uint64_t> directed;
    for (const Triangle& t : triangles) {
      if (piece[t[0]] != split_piece) continue;
      for (int k = 0; k < 3; ++k) directed.insert(directed_key(t[k], t[(k + 1) % 3]));
    }
    std::vector<std::uint32_t> inside;
    std::vector<std::uint32_t> outside;
    std::vector<std::array<VertexIndex, 2>> inside_boundary;
    std::vector<std::array<VertexIndex, 2>> outside_boundary;
    for (std::uint32_t i = 0; i < triangles.size(); ++i) {
      const Triangle& t = triangles[i];
      if (piece[t[0]] != split_piece) continue;
      const bool is_inside = sets.find(t[0]) == smallest;
      (is_inside ? inside : outside).push_back(i);
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = t[k];
        const VertexIndex b = t[(k + 1) % 3];
        if (!directed.contains(directed_key(b, a))) {
          (is_inside ? inside_boundary : outside_boundary).push_back({a, b});
        }
      }
    }
    const auto distance = [&](VertexIndex p, VertexIndex q) {
      return (positions[p] - positions[q]).norm();
    };
    double best = std::numeric_limits<double>::infinity();
    if (!inside_boundary.empty() && !outside_boundary.empty()) {
      // A bridge: the boundary half-edges a -> b and d -> e with a nearest e and b nearest d
      // get the quad b, a, e, d (its shorter diagonal), which joins their boundaries.
      std::array<VertexIndex, 4> quad{};
      for (const auto& [a, b] : inside_boundary) {
        for (const auto& [d, e] : outside_boundary) {
          const double length = distance(a, e) + distance(b, d);
          if (length < best) {
            best = length;
            quad = {b, a, e, d};
          }
        }
      }
      add_quad(quad, positions, triangles);
    } else {
      // A tube: the triangles (p0, p1, p2) and (d, e, f) are replaced by the three quads
      // between their edges, p_i matched to q_i with q the other triangle listed backwards
      // (so each quad p_i, p_(i+1), q_(i+1), q_i has the removed triangles' directed edges).
      std::uint32_t best_inside = 0;
      std::uint32_t best_outside = 0;
      int best_shift = 0;
      for (const std::uint32_t i : inside) {
        const Triangle& p = triangles[i];
        const Eigen::Vector3d p_centre = positions[p[0]] + positions[p[1]] + positions[p[2]];
        for (const std::uint32_t j : outside) {
          const Triangle& q = triangles[j];
          const Eigen::Vector3d q_centre = positions[q[0]] + positions[q[1]] + positions[q[2]];
          if ((p_centre - q_centre).norm() >= best) continue;  // the sum is at least this
          for (int shift = 0; shift < 3; ++shift) {
            double length = 0;
            for (int k = 0; k < 3; ++k) length += distance(p[k], q[(shift + 3 - k) % 3]);
            if (length < best) {
              best = length;
              best_inside = i;
              best_outside = j;
              best_shift = shift;
            }
          }
        }
      }
      const Triangle p = triangles[best_inside];
      const Triangle other = triangles[best_outside];
      Triangle q;
      for (int k = 0; k < 3; ++k) q[k] = other[(best_shift + 3 - k) % 3];
      triangles.erase(triangles.begin() + std::max(best_inside, best_outside));
      triangles.erase(triangles.begin() + std::min(best_inside, best_outside));
      for (int k = 0; k < 3; ++k) {
        add_quad({p[k], p[(k + 1) % 3], q[(k + 1) % 3], q[k]}, positions, triangles);
      }
    }
    ++joins;
  }
  return joins;
}

}  // namespace bluedart::core::detail
