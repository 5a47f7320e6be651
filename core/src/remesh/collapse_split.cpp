#include "remesh/collapse_split.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

#include "remesh/angle_repair.h"
#include "remesh/angle_repair_geometry.h"
#include "remesh/point_fields.h"

namespace bluedart::core::detail {

CollapseSplitCounts collapse_split_small_angles(
    SurfaceMover& mover, std::vector<Triangle>& triangles,
    std::vector<std::array<VertexIndex, 2>>& fixed_edges,
    std::vector<std::array<VertexIndex, 2>>& feature_edges, std::vector<char>& on_feature,
    const std::vector<char>& exempt, double min_degrees, int max_rounds, int repair_rounds,
    PointSet& points) {
  CollapseSplitCounts counts;
  const std::size_t vertex_count = points.size();
  std::vector<std::vector<std::uint32_t>> tris_of(vertex_count);
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    for (const VertexIndex v : triangles[t]) tris_of[v].push_back(t);
  }
  auto pos = [&](VertexIndex v) -> const Eigen::Vector3d& { return points.positions[v]; };
  auto key = [](VertexIndex a, VertexIndex b) {
    return std::array<VertexIndex, 2>{std::min(a, b), std::max(a, b)};
  };
  using EdgeList = std::vector<std::array<VertexIndex, 2>>;
  auto listed = [&](const EdgeList& list, VertexIndex a, VertexIndex b) {
    return std::binary_search(list.begin(), list.end(), key(a, b));
  };
  auto unlist = [&](EdgeList& list, VertexIndex a, VertexIndex b) {
    const auto it = std::lower_bound(list.begin(), list.end(), key(a, b));
    if (it != list.end() && *it == key(a, b)) list.erase(it);
  };
  auto enlist = [&](EdgeList& list, VertexIndex a, VertexIndex b) {
    const auto it = std::lower_bound(list.begin(), list.end(), key(a, b));
    if (it == list.end() || *it != key(a, b)) list.insert(it, key(a, b));
  };
  auto has = [](const Triangle& t, VertexIndex v) { return t[0] == v || t[1] == v || t[2] == v; };
  auto is_exempt = [&](const Triangle& t) { return exempt[t[0]] || exempt[t[1]] || exempt[t[2]]; };
  auto triangle_min = [&](const Triangle& t) { return min_angle(pos(t[0]), pos(t[1]), pos(t[2])); };

  // The trial's vertex sets: `inner` the bad triangle's vertices and their neighbours (where
  // the collapse and the split happen), `region` those and their neighbours (where the moves
  // run); `faces` the triangles touching the region (every region vertex's whole star), a copy
  // edited in place and written back to `slots` when the pair is kept.
  std::vector<char> in_inner(vertex_count, 0);
  std::vector<char> in_region(vertex_count, 0);
  std::vector<char> frozen(vertex_count, 1);   // exempt for the moves: outside the region
  std::vector<char> touched(vertex_count, 0);  // vertices of the triangles the pair changed
  std::vector<VertexIndex> inner;
  std::vector<VertexIndex> region;
  std::vector<VertexIndex> last_region;  // the region of the last kept pair
  std::vector<std::uint32_t> slots;
  std::vector<Triangle> faces;

  auto neighbours = [&](VertexIndex v) {
    std::vector<VertexIndex> out;
    for (const Triangle& t : faces) {
      if (!has(t, v)) continue;
      for (const VertexIndex w : t) {
        if (w != v) out.push_back(w);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  auto faces_with_edge = [&](VertexIndex a, VertexIndex b) {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < faces.size(); ++k) {
      if (has(faces[k], a) && has(faces[k], b)) out.push_back(k);
    }
    return out;
  };
  // A triangle's new corners keep facing its old side and its corners' normals (those that
  // agree with the old side: a crease vertex's normal may come from the far side of it).
  auto faces_as = [&](const Triangle& t, const Eigen::Vector3d& old_normal) {
    const Eigen::Vector3d n = normal_of(pos(t[0]), pos(t[1]), pos(t[2]));
    if (!(n.norm() > 0) || !(n.dot(old_normal) > 0)) return false;
    for (const VertexIndex w : t) {
      if (points.normals[w].dot(old_normal) > 0 && !(points.normals[w].dot(n) > 0)) return false;
    }
    return true;
  };

  // Collapses u onto v in `faces`; the two freed entries are returned (empty when the collapse
  // may not be made; then nothing changed).
  auto collapse = [&](VertexIndex u, VertexIndex v) -> std::vector<std::size_t> {
    if (u == v || !in_inner[u] || !in_inner[v] || exempt[u] || exempt[v] ||
        points.classes[u] == VertexClass::kCorner) {
      return {};
    }
    const std::vector<std::size_t> shared = faces_with_edge(u, v);
    if (shared.size() != 2) return {};
    std::vector<std::size_t> star;
    for (std::size_t k = 0; k < faces.size(); ++k) {
      if (!has(faces[k], u)) continue;
      if (is_exempt(faces[k])) return {};
      if (!has(faces[k], v)) star.push_back(k);
    }
    const std::vector<VertexIndex> ring_u = neighbours(u);
    const std::vector<VertexIndex> ring_v = neighbours(v);
    std::vector<VertexIndex> chain;  // u's feature neighbours
    for (const VertexIndex x : ring_u) {
      if (faces_with_edge(u, x).size() != 2) return {};  // u on a boundary
      const bool feature = listed(feature_edges, u, x);
      if (feature != listed(fixed_edges, u, x)) return {};
      if (feature) chain.push_back(x);
    }
    VertexIndex w = v;  // the chain's other neighbour of u
    if (on_feature[u]) {
      if (chain.size() != 2 || (chain[0] != v && chain[1] != v)) return {};
      w = chain[0] == v ? chain[1] : chain[0];
      if (listed(feature_edges, v, w)) return {};
    } else if (!chain.empty()) {
      return {};
    }
    // Link condition: u and v share exactly the two opposite vertices.
    std::vector<VertexIndex> common;
    std::set_intersection(ring_u.begin(), ring_u.end(), ring_v.begin(), ring_v.end(),
                          std::back_inserter(common));
    if (common.size() != 2 || ring_u.size() < 4 || ring_v.size() < 4) return {};
    for (const VertexIndex c : common) {
      if (!in_region[c] || neighbours(c).size() < 4) return {};
    }
    for (const std::size_t k : star) {
      const Triangle& t = faces[k];
      const Eigen::Vector3d old_normal = normal_of(pos(t[0]), pos(t[1]), pos(t[2]));
      Triangle moved = t;
      for (VertexIndex& x : moved) x = x == u ? v : x;
      if (!faces_as(moved, old_normal)) return {};
    }
    for (const std::size_t k : star) {
      for (VertexIndex& x : faces[k]) x = x == u ? v : x;
    }
    for (const std::size_t k : shared) faces[k] = {u, u, u};  // freed, refilled by the split
    if (on_feature[u]) {
      for (EdgeList* list : {&fixed_edges, &feature_edges}) {
        unlist(*list, u, v);
        unlist(*list, u, w);
        enlist(*list, v, w);
      }
      for (const auto& [at, from, to] : {std::array<VertexIndex, 3>{v, u, w}, {w, u, v}}) {
        std::vector<VertexIndex> ring = mover.feature_ring(at);
        std::replace(ring.begin(), ring.end(), from, to);
        mover.set_feature_ring(at, std::move(ring));
      }
      mover.set_feature_ring(u, {});
      on_feature[u] = 0;
    }
    return shared;
  };

  // Splits edge ab in `faces` with the new vertex m (an unused index) into the freed entries.
  auto split = [&](VertexIndex a, VertexIndex b, VertexIndex m,
                   const std::vector<std::size_t>& freed) {
    if (!in_inner[a] || !in_inner[b]) return false;
    const std::vector<std::size_t> pair = faces_with_edge(a, b);
    if (pair.size() != 2) return false;
    std::size_t first = pair[0];
    std::size_t second = pair[1];
    auto oriented = [&](const Triangle& t) {  // t holds a -> b
      for (int k = 0; k < 3; ++k) {
        if (t[k] == a && t[(k + 1) % 3] == b) return true;
      }
      return false;
    };
    if (!oriented(faces[first])) std::swap(first, second);
    if (!oriented(faces[first]) || oriented(faces[second])) return false;
    if (is_exempt(faces[first]) || is_exempt(faces[second])) return false;
    auto opposite = [&](const Triangle& t) {
      for (const VertexIndex x : t) {
        if (x != a && x != b) return x;
      }
      return a;
    };
    const VertexIndex c = opposite(faces[first]);
    const VertexIndex d = opposite(faces[second]);
    const bool feature = listed(feature_edges, a, b);
    if (feature != listed(fixed_edges, a, b)) return false;
    const VertexIndex from = feature || !on_feature[a] || on_feature[b] ? a : b;
    for_each_point_field(points, points, [&](auto& field, auto&) {
      if (!field.empty()) field[m] = field[from];
    });
    const Eigen::Vector3d n1 = normal_of(pos(a), pos(b), pos(c));
    const Eigen::Vector3d n2 = normal_of(pos(b), pos(a), pos(d));
    points.radii[m] = 0.5f * (points.radii[a] + points.radii[b]);
    on_feature[m] = feature ? 1 : 0;
    points.classes[m] = feature ? VertexClass::kSharp : VertexClass::kSmooth;
    if (feature) {
      mover.set_feature_ring(m, {a, b});
    } else {
      const Eigen::Vector3d normal = n1.normalized() + n2.normalized();
      if (!(normal.norm() > 0)) return false;
      points.normals[m] = normal.normalized();
    }
    Eigen::Vector3d to;
    SurfaceLocation location;
    const Eigen::Vector3d middle = 0.5 * (pos(a) + pos(b));
    if (!mover.propose(points, on_feature, m, middle - pos(from), to, location)) {
      return false;
    }
    mover.apply(m, to, location, points);
    const std::array<Triangle, 4> made{Triangle{a, m, c}, Triangle{m, b, c}, Triangle{b, m, d},
                                       Triangle{m, a, d}};
    for (int k = 0; k < 4; ++k) {
      if (!faces_as(made[k], k < 2 ? n1 : n2)) return false;
    }
    faces[first] = made[0];
    faces[freed[0]] = made[1];
    faces[second] = made[2];
    faces[freed[1]] = made[3];
    if (feature) {
      for (EdgeList* list : {&fixed_edges, &feature_edges}) {
        unlist(*list, a, b);
        enlist(*list, a, m);
        enlist(*list, m, b);
      }
      for (const auto& [at, old_end] : {std::array<VertexIndex, 2>{a, b}, {b, a}}) {
        std::vector<VertexIndex> ring = mover.feature_ring(at);
        std::replace(ring.begin(), ring.end(), old_end, m);
        mover.set_feature_ring(at, std::move(ring));
      }
    }
    return true;
  };

  // The region's angles below the bound (in triangles without exempt vertices) and their
  // smallest angle; the farthest of the edge midpoints and centroids of the triangles at inner
  // vertices from the input (the moves bound their own rings).
  struct LocalScore {
    std::size_t below = 0;
    double smallest = std::numeric_limits<double>::infinity();
  };
  auto score_faces = [&] {
    LocalScore score;
    for (const Triangle& t : faces) {
      if (is_exempt(t) || t[0] == t[1]) continue;
      for (int k = 0; k < 3; ++k) {
        const double angle = angle_degrees(pos(t[k]), pos(t[(k + 1) % 3]), pos(t[(k + 2) % 3]));
        if (angle < min_degrees) ++score.below;
        score.smallest = std::min(score.smallest, angle);
      }
    }
    return score;
  };
  auto farthest_of = [&](const std::vector<Triangle>& list, double scale) {
    double farthest = 0;
    for (const Triangle& t : list) {
      if (!in_inner[t[0]] && !in_inner[t[1]] && !in_inner[t[2]]) continue;
      const std::array<Eigen::Vector3d, 3> p{pos(t[0]), pos(t[1]), pos(t[2])};
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d mid = 0.5 * (p[k] + p[(k + 1) % 3]);
        farthest = std::max(farthest, distance_to_input(mover, mid, scale));
      }
      farthest = std::max(farthest, distance_to_input(mover, (p[0] + p[1] + p[2]) / 3.0, scale));
    }
    return farthest;
  };

  // One trial around triangle i: `candidate` 0 and 1 collapse its shortest edge (each way) and
  // split the longest inner edge; 2 splits its longest edge after the shortest collapsible
  // inner edge.
  auto try_pair = [&](std::uint32_t i, int candidate) {
    const Triangle bad = triangles[i];
    inner.clear();
    region.clear();
    auto add = [](std::vector<VertexIndex>& list, std::vector<char>& mark, VertexIndex v) {
      if (mark[v]) return;
      mark[v] = 1;
      list.push_back(v);
    };
    for (const VertexIndex v : bad) {
      for (const std::uint32_t t : tris_of[v]) {
        for (const VertexIndex w : triangles[t]) add(inner, in_inner, w);
      }
    }
    for (const VertexIndex v : inner) add(region, in_region, v);
    for (const VertexIndex v : inner) {
      for (const std::uint32_t t : tris_of[v]) {
        for (const VertexIndex w : triangles[t]) add(region, in_region, w);
      }
    }
    slots.clear();
    for (const VertexIndex v : region)
      slots.insert(slots.end(), tris_of[v].begin(), tris_of[v].end());
    std::sort(slots.begin(), slots.end());
    slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
    faces.clear();
    for (const std::uint32_t t : slots) faces.push_back(triangles[t]);

    // What an undo restores.
    PointSet saved_points;
    for_each_point_field(saved_points, points, [&](auto& to, const auto& field) {
      for (const VertexIndex v : region) {
        if (!field.empty()) to.push_back(field[v]);
      }
    });
    const EdgeList saved_fixed = fixed_edges;
    const EdgeList saved_features = feature_edges;
    std::vector<std::vector<VertexIndex>> saved_rings;
    std::vector<char> saved_on_feature;
    for (const VertexIndex v : region) {
      saved_rings.push_back(mover.feature_ring(v));
      saved_on_feature.push_back(on_feature[v]);
    }

    double longest = 0;
    for (const Triangle& t : faces) {
      for (int k = 0; k < 3; ++k)
        longest = std::max(longest, (pos(t[k]) - pos(t[(k + 1) % 3])).norm());
    }
    const LocalScore before = score_faces();
    const std::vector<Triangle> faces_before = faces;

    std::array<std::array<VertexIndex, 2>, 3> edges{};
    for (int k = 0; k < 3; ++k) edges[k] = {bad[k], bad[(k + 1) % 3]};
    auto length = [&](const std::array<VertexIndex, 2>& e) {
      return (pos(e[0]) - pos(e[1])).norm();
    };
    std::stable_sort(edges.begin(), edges.end(),
                     [&](const auto& x, const auto& y) { return length(x) < length(y); });
    // The inner edges (both ends inner), each once.
    auto inner_edges = [&] {
      EdgeList out;
      for (const Triangle& t : faces) {
        for (int k = 0; k < 3; ++k) {
          const VertexIndex a = t[k];
          const VertexIndex b = t[(k + 1) % 3];
          if (a != b && in_inner[a] && in_inner[b]) out.push_back(key(a, b));
        }
      }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
      std::stable_sort(out.begin(), out.end(),
                       [&](const auto& x, const auto& y) { return length(x) < length(y); });
      return out;
    };
    bool made = false;
    VertexIndex removed = 0;
    if (candidate < 2) {
      const auto& e = edges[0];
      const VertexIndex u = candidate % 2 == 0 ? e[0] : e[1];
      const VertexIndex v = candidate % 2 == 0 ? e[1] : e[0];
      const std::vector<std::size_t> freed = collapse(u, v);
      removed = u;
      if (!freed.empty()) {
        const EdgeList list = inner_edges();
        for (auto it = list.rbegin(); it != list.rend() && !made; ++it) {
          if (faces_with_edge((*it)[0], (*it)[1]).size() != 2) continue;
          made = split((*it)[0], (*it)[1], u, freed);
          break;  // the longest only
        }
      }
    } else {
      const auto& e = edges[2];
      bool collapsed = false;
      for (const auto& c : inner_edges()) {
        for (const auto& [u, v] : {c, std::array<VertexIndex, 2>{c[1], c[0]}}) {
          if (collapsed || u == e[0] || u == e[1]) continue;
          const std::vector<std::size_t> freed = collapse(u, v);
          if (freed.empty()) continue;
          collapsed = true;
          removed = u;
          made = split(e[0], e[1], u, freed);
        }
        if (collapsed) break;
      }
    }
    bool keep = false;
    if (made) {
      for (const VertexIndex v : region) frozen[v] = exempt[v];
      // The moves start at the triangles the pair changed (the others were tried before).
      for (std::size_t k = 0; k < faces.size(); ++k) {
        if (faces[k] == faces_before[k]) continue;
        for (const VertexIndex v : faces[k]) touched[v] = 1;
      }
      improve_small_angles(mover, faces, fixed_edges, on_feature, frozen, min_degrees,
                           repair_rounds, points, touched);
      for (const VertexIndex v : region) {
        frozen[v] = 1;
        touched[v] = 0;
      }
      const LocalScore after = score_faces();
      keep = after.below < before.below && after.smallest >= before.smallest - 1e-9;
      if (keep) {
        const double farthest_after = farthest_of(faces, longest);
        // The positions before: the saved records of the region's vertices.
        std::vector<Eigen::Vector3d> moved(region.size());
        for (std::size_t k = 0; k < region.size(); ++k) {
          moved[k] = points.positions[region[k]];
          points.positions[region[k]] = saved_points.positions[k];
        }
        const double farthest_before = farthest_of(faces_before, longest);
        for (std::size_t k = 0; k < region.size(); ++k) points.positions[region[k]] = moved[k];
        // The other way: the collapsed vertex's spot (on the input) stays as near the mesh.
        const Eigen::Vector3d& spot =
            saved_points
                .positions[std::find(region.begin(), region.end(), removed) - region.begin()];
        double nearest = std::numeric_limits<double>::infinity();
        for (const Triangle& t : faces) {
          nearest = std::min(
              nearest,
              (closest_point_on_triangle(spot, pos(t[0]), pos(t[1]), pos(t[2])) - spot).norm());
        }
        const double bound = farthest_before * (1 + 1e-9) + 1e-12 * longest;
        keep = farthest_after <= bound && nearest <= bound;
      }
    }
    if (keep) {
      last_region = region;
      for (std::size_t k = 0; k < slots.size(); ++k) {
        const std::uint32_t t = slots[k];
        for (const VertexIndex v : triangles[t]) erase_value(tris_of[v], t);
      }
      for (std::size_t k = 0; k < slots.size(); ++k) {
        const std::uint32_t t = slots[k];
        triangles[t] = faces[k];
        for (const VertexIndex v : triangles[t]) {
          if (std::find(tris_of[v].begin(), tris_of[v].end(), t) == tris_of[v].end()) {
            insert_sorted(tris_of[v], t);
          }
        }
      }
    } else {
      for_each_point_field(points, saved_points, [&](auto& field, const auto& saved) {
        for (std::size_t k = 0; k < saved.size(); ++k) field[region[k]] = saved[k];
      });
      fixed_edges = saved_fixed;
      feature_edges = saved_features;
      for (std::size_t k = 0; k < region.size(); ++k) {
        mover.set_feature_ring(region[k], saved_rings[k]);
        on_feature[region[k]] = saved_on_feature[k];
      }
    }
    for (const VertexIndex v : inner) in_inner[v] = 0;
    for (const VertexIndex v : region) in_region[v] = 0;
    return keep;
  };

  // The trials, in order (a collapse of the middle edge was tried too and kept few pairs).
  constexpr std::array<int, 3> kCandidates{0, 1, 2};
  // A triangle whose trials all failed is tried again only once a kept pair changed one of
  // its vertices or their neighbours (`stamp`: the clock of the last kept pair around a vertex).
  std::uint64_t clock = 1;
  std::vector<std::uint64_t> stamp(vertex_count, 0);
  std::vector<std::uint64_t> failed_at(triangles.size(), 0);
  auto unchanged_since = [&](std::uint32_t i, std::uint64_t at) {
    for (const VertexIndex v : triangles[i]) {
      for (const std::uint32_t t : tris_of[v]) {
        for (const VertexIndex w : triangles[t]) {
          if (stamp[w] > at) return false;
        }
      }
    }
    return true;
  };
  for (int round = 0; round < max_rounds; ++round) {
    std::size_t changed = 0;
    for (std::uint32_t i = 0; i < triangles.size(); ++i) {
      if (is_exempt(triangles[i]) || !(triangle_min(triangles[i]) < min_degrees)) continue;
      if (failed_at[i] > 0 && unchanged_since(i, failed_at[i])) continue;
      bool kept = false;
      for (const int candidate : kCandidates) {
        if (kept) break;
        kept = try_pair(i, candidate);
      }
      if (!kept) {
        failed_at[i] = clock;
        continue;
      }
      ++clock;
      for (const VertexIndex v : last_region) stamp[v] = clock;
      ++counts.collapses;
      ++counts.splits;
      ++changed;
    }
    if (changed == 0) break;
  }
  return counts;
}

}  // namespace bluedart::core::detail
