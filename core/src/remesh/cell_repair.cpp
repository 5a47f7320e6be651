#include "remesh/cell_repair.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <Eigen/Geometry>

#include "bluedart/core/domain/surface_location.h"
#include "common/disjoint_sets.h"
#include "features/feature_transfer.h"
#include "remesh/dual.h"
#include "remesh/taken_points.h"

namespace bluedart::core::detail {

namespace {

// A sample is added on a feature no closer than this times the sum of the radii to another on
// a feature (as feature_snap.h moves samples onto features).
constexpr double kMinSpacing = 1.0;
constexpr double kMinSpacingToFeatureSamples = 0.5;
// A boundary loop shorter than this many radii of the sample whose cell holds it all cannot
// carry three samples spaced as the sampler spaces them (about 2 R apart).
constexpr double kSmallHoleOverRadius = 6.0;

std::vector<char> feature_vertices(const CutTessellation& t) {
  std::vector<char> out(t.fine_vertex_count, 0);
  for (const auto& [a, b] : t.feature_edges) out[a] = out[b] = 1;
  return out;
}

// The boundary loops of the uncut tessellation (fine boundary edges joined at their fine
// vertices) that lie wholly in one piece of a cell (every vertex on the loop carries the piece's
// node root) and are shorter than kSmallHoleOverRadius times the radius of the cell's sample:
// holes that cannot carry the three samples a boundary loop of the dual needs. Returns (piece
// root, how many), sorted by root.
std::vector<std::pair<std::uint32_t, long long>> small_holes_inside(
    const CutTessellation& t, const std::vector<std::uint32_t>& label,
    const std::vector<std::uint32_t>& node, DisjointSets& pieces, const std::vector<float>& radii) {
  std::vector<std::array<VertexIndex, 2>> edges;  // cut vertices of the boundary sides
  for (FaceIndex f = 0; f < t.mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (t.side_kind[3 * std::size_t(f) + k] != SideKind::kBoundary) continue;
      edges.push_back({t.mesh.faces[f][k], t.mesh.faces[f][(k + 1) % 3]});
    }
  }
  if (edges.empty()) return {};
  DisjointSets loops(t.fine_vertex_count);
  for (const auto& [a, b] : edges) loops.unite(t.fine_vertex[a], t.fine_vertex[b]);
  // Per loop (its root fine vertex): the piece root, or kMixed; its length; the label of its
  // first vertex (the cell's sample, when the loop lies in one piece).
  constexpr std::uint32_t kUnset = kNoLabel;
  constexpr std::uint32_t kMixed = kNoLabel - 1;
  struct Loop {
    std::uint32_t piece = kUnset;
    double length = 0;
    std::uint32_t label = kNoLabel;
  };
  std::map<VertexIndex, Loop> loop;  // by root
  for (const auto& [a, b] : edges) {
    Loop& entry = loop[loops.find(t.fine_vertex[a])];
    entry.length += (t.mesh.positions[a] - t.mesh.positions[b]).norm();
    for (const VertexIndex v : {a, b}) {
      const std::uint32_t here = label[v] == kNoLabel ? kMixed : pieces.find(node[v]);
      if (entry.piece == kUnset) {
        entry.piece = here;
        entry.label = label[v];
      } else if (entry.piece != here) {
        entry.piece = kMixed;
      }
    }
  }
  std::map<std::uint32_t, long long> holes;
  for (const auto& [root, entry] : loop) {
    if (entry.piece == kUnset || entry.piece == kMixed) continue;
    if (entry.length < kSmallHoleOverRadius * radii[entry.label]) ++holes[entry.piece];
  }
  return {holes.begin(), holes.end()};
}

}  // namespace

CellDefects find_cell_defects(const CutTessellation& tessellation, const Labelling& labelling,
                              const std::vector<Eigen::Vector3d>& samples,
                              const std::vector<float>& radii, const std::vector<char>& on_feature,
                              double feature_reach_over_radius, double typical_radius) {
  CellDefects out;
  const std::size_t vertex_count = tessellation.mesh.positions.size();
  const auto& positions = tessellation.mesh.positions;
  const auto& label = labelling.label;
  float max_radius = 0;
  for (const float r : radii) max_radius = std::max(max_radius, r);
  TakenPoints taken(2.0 * max_radius);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (on_feature[i]) taken.add(samples[i], radii[i]);
  }
  TakenPoints added(2.0 * max_radius);

  // (1) Feature vertices beyond the reach of their sample, the farthest first.
  const std::vector<char> is_feature = feature_vertices(tessellation);
  std::vector<std::pair<float, VertexIndex>> far;
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (!is_feature[tessellation.fine_vertex[v]] || label[v] == kNoLabel) continue;
    const double radius = std::max<double>(radii[label[v]], typical_radius);
    if (labelling.distance[v] > feature_reach_over_radius * radius) {
      far.push_back({-labelling.distance[v], v});
    }
  }
  std::sort(far.begin(), far.end());
  for (const auto& [negative, v] : far) {
    const float r = radii[label[v]];
    if (taken.near(positions[v], r, kMinSpacingToFeatureSamples) ||
        added.near(positions[v], r, kMinSpacing))
      continue;
    added.add(positions[v], r);
    out.at.push_back(v);
    out.owner.push_back(label[v]);
    ++out.stretched_features;
  }

  // (2) Pieces of cells that are no disk: V - E + F < 1, on the uncut tessellation: the copies
  // of a fine vertex with one label are one vertex (a cell on both sides of a crease, or around
  // the slit of a short crease inside it, is still a disk).
  // Nodes are the distinct (fine vertex, label) pairs of the labelled cut vertices, numbered in
  // that order (fine vertex, then label): the copies of each fine vertex are bucketed, and the
  // few labels of a bucket sorted.
  const std::size_t fine_count = tessellation.fine_vertex_count;
  std::vector<std::uint32_t> copies_at(fine_count + 1, 0);
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (label[v] != kNoLabel) ++copies_at[tessellation.fine_vertex[v] + 1];
  }
  for (std::size_t x = 0; x < fine_count; ++x) copies_at[x + 1] += copies_at[x];
  std::vector<VertexIndex> copies(copies_at.back());
  {
    std::vector<std::uint32_t> fill(copies_at.begin(), copies_at.end() - 1);
    for (VertexIndex v = 0; v < vertex_count; ++v) {
      if (label[v] != kNoLabel) copies[fill[tessellation.fine_vertex[v]]++] = v;
    }
  }
  std::vector<std::uint32_t> node(vertex_count, kNoLabel);
  std::uint32_t node_count = 0;
  std::vector<std::uint32_t> bucket_labels;
  for (std::size_t x = 0; x < fine_count; ++x) {
    const std::uint32_t begin = copies_at[x];
    const std::uint32_t end = copies_at[x + 1];
    if (end - begin == 1) {
      node[copies[begin]] = node_count++;
      continue;
    }
    bucket_labels.clear();
    for (std::uint32_t k = begin; k < end; ++k) bucket_labels.push_back(label[copies[k]]);
    std::sort(bucket_labels.begin(), bucket_labels.end());
    bucket_labels.erase(std::unique(bucket_labels.begin(), bucket_labels.end()),
                        bucket_labels.end());
    for (std::uint32_t k = begin; k < end; ++k) {
      const auto at =
          std::lower_bound(bucket_labels.begin(), bucket_labels.end(), label[copies[k]]);
      node[copies[k]] = node_count + static_cast<std::uint32_t>(at - bucket_labels.begin());
    }
    node_count += static_cast<std::uint32_t>(bucket_labels.size());
  }
  DisjointSets pieces(node_count);
  // The distinct node edges inside cells, bucketed by their lower node (each bucket holds the
  // few higher ends, sorted and counted once).
  std::vector<std::uint32_t> edges_at(std::size_t(node_count) + 1, 0);
  for (const auto& f : tessellation.mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = f[k];
      const VertexIndex b = f[(k + 1) % 3];
      if (label[a] == kNoLabel || label[a] != label[b]) continue;
      pieces.unite(node[a], node[b]);
      ++edges_at[std::size_t(std::min(node[a], node[b])) + 1];
    }
  }
  for (std::size_t n = 0; n < node_count; ++n) edges_at[n + 1] += edges_at[n];
  std::vector<std::uint32_t> edge_ends(edges_at.back());
  {
    std::vector<std::uint32_t> fill(edges_at.begin(), edges_at.end() - 1);
    for (const auto& f : tessellation.mesh.faces) {
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = f[k];
        const VertexIndex b = f[(k + 1) % 3];
        if (label[a] == kNoLabel || label[a] != label[b]) continue;
        edge_ends[fill[std::min(node[a], node[b])]++] = std::max(node[a], node[b]);
      }
    }
  }
  std::vector<long long> euler(node_count, 0);  // per piece root
  for (std::uint32_t n = 0; n < node_count; ++n) {
    const auto begin = edge_ends.begin() + edges_at[n];
    const auto end = edge_ends.begin() + edges_at[n + 1];
    std::sort(begin, end);
    const long long distinct = std::unique(begin, end) - begin;
    euler[pieces.find(n)] += 1 - distinct;
  }
  for (const auto& f : tessellation.mesh.faces) {
    if (label[f[0]] != kNoLabel && label[f[0]] == label[f[1]] && label[f[1]] == label[f[2]]) {
      ++euler[pieces.find(node[f[0]])];
    }
  }
  // Input holes too small for a sample's spacing inside a piece: capped (one face each) before
  // the piece is judged, since no sample added elsewhere in the cell restores them; never above
  // 1 (a small open piece wholly in one cell has its outer loop there too, and is a disk).
  for (const auto& [root, holes] : small_holes_inside(tessellation, label, node, pieces, radii)) {
    if (euler[root] < 1) euler[root] = std::min<long long>(1, euler[root] + holes);
  }
  // The farthest vertex of each piece that is no disk (ties to the lower index).
  std::vector<VertexIndex> farthest(node_count, kNoLabel);
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (label[v] == kNoLabel) continue;
    const std::uint32_t root = pieces.find(node[v]);
    if (euler[root] == 1) continue;
    VertexIndex& best = farthest[root];
    if (best == kNoLabel || labelling.distance[v] > labelling.distance[best]) best = v;
  }
  for (std::uint32_t root = 0; root < node_count; ++root) {
    const VertexIndex v = farthest[root];
    if (v == kNoLabel) continue;
    ++out.non_disk_cells;
    // A feature sample added within R: that one repairs the cell.
    if (added.near(positions[v], radii[label[v]], 0.5)) continue;
    added.add(positions[v], radii[label[v]]);
    out.at.push_back(v);
    out.owner.push_back(label[v]);
  }

  // (3) Cells away from creases and boundaries with fewer than three neighbouring cells: their
  // sample would be a dual vertex of fewer than three triangles (two cells sharing a whole
  // closed piece of the surface meet along a loop and make none).
  const std::size_t sample_count = radii.size();
  std::vector<char> touches_feature(sample_count, 0);
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (label[v] != kNoLabel && is_feature[tessellation.fine_vertex[v]])
      touches_feature[label[v]] = 1;
  }
  // The distinct pairs of labels across the cells' borders, bucketed by the lower label.
  std::vector<std::uint32_t> pairs_at(sample_count + 1, 0);
  auto for_each_border = [&](auto&& fn) {
    for (const auto& f : tessellation.mesh.faces) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = label[f[k]];
        const std::uint32_t b = label[f[(k + 1) % 3]];
        if (a == kNoLabel || b == kNoLabel || a == b) continue;
        fn(std::min(a, b), std::max(a, b));
      }
    }
  };
  for_each_border([&](std::uint32_t low, std::uint32_t) { ++pairs_at[low + 1]; });
  for (std::size_t l = 0; l < sample_count; ++l) pairs_at[l + 1] += pairs_at[l];
  std::vector<std::uint32_t> pair_ends(pairs_at.back());
  {
    std::vector<std::uint32_t> fill(pairs_at.begin(), pairs_at.end() - 1);
    for_each_border([&](std::uint32_t low, std::uint32_t high) { pair_ends[fill[low]++] = high; });
  }
  std::vector<int> neighbour_count(sample_count, 0);
  for (std::uint32_t l = 0; l < sample_count; ++l) {
    const auto begin = pair_ends.begin() + pairs_at[l];
    std::sort(begin, pair_ends.begin() + pairs_at[l + 1]);
    const auto end = std::unique(begin, pair_ends.begin() + pairs_at[l + 1]);
    neighbour_count[l] += static_cast<int>(end - begin);
    for (auto it = begin; it != end; ++it) ++neighbour_count[*it];
  }
  std::vector<VertexIndex> farthest_in_cell(sample_count, kNoLabel);
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    const std::uint32_t l = label[v];
    if (l == kNoLabel || touches_feature[l] || neighbour_count[l] >= 3) continue;
    VertexIndex& best = farthest_in_cell[l];
    if (best == kNoLabel || labelling.distance[v] > labelling.distance[best]) best = v;
  }
  for (std::uint32_t l = 0; l < sample_count; ++l) {
    const VertexIndex v = farthest_in_cell[l];
    if (v == kNoLabel || added.near(positions[v], radii[l], 0.5)) continue;
    ++out.few_neighbour_cells;
    added.add(positions[v], radii[l]);
    out.at.push_back(v);
    out.owner.push_back(l);
  }
  return out;
}

CellDefects find_dual_pinches(const CutTessellation& tessellation, const Labelling& labelling,
                              const std::vector<SupportedTriangle>& dual,
                              const std::vector<float>& radii,
                              const std::vector<char>& on_feature) {
  CellDefects out;
  std::size_t dropped = 0;
  std::vector<Triangle> triangles = select_manifold(dual, dropped);
  auto sorted = [](Triangle t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  // By their sorted corners: the pillows' triangles and those at a pinched vertex.
  std::map<Triangle, VertexIndex> wanted;  // -> the cut vertex chosen so far
  for (const Triangle& t : pillows(triangles)) wanted[t] = kNoLabel;
  drop_pillows(triangles);
  const std::vector<VertexIndex> pinched = pinched_vertices(triangles, radii.size());
  for (const Triangle& t : triangles) {
    for (const VertexIndex v : t) {
      if (!on_feature[v] && std::binary_search(pinched.begin(), pinched.end(), v)) {
        wanted[sorted(t)] = kNoLabel;
      }
    }
  }
  if (wanted.empty()) return out;
  // Each wanted triple's farthest corner, over both windings.
  for (const SupportedTriangle& t : dual) {
    const auto it = wanted.find(sorted(t.corners));
    if (it == wanted.end()) continue;
    const VertexIndex v = t.farthest;
    if (it->second == kNoLabel || labelling.distance[v] > labelling.distance[it->second] ||
        (labelling.distance[v] == labelling.distance[it->second] && v < it->second)) {
      it->second = v;
    }
  }
  const auto& label = labelling.label;
  std::vector<std::pair<float, VertexIndex>> order;  // farthest first, ties to the lower vertex
  for (const auto& [corners, v] : wanted) {
    if (v != kNoLabel) order.push_back({-labelling.distance[v], v});
  }
  std::sort(order.begin(), order.end());
  float max_radius = 0;
  for (const float r : radii) max_radius = std::max(max_radius, r);
  TakenPoints taken(2.0 * max_radius);
  for (const auto& [minus_distance, v] : order) {
    const std::uint32_t owner = label[v];
    const Eigen::Vector3d& p = tessellation.mesh.positions[v];
    if (taken.near(p, radii[owner], 0.5)) continue;
    taken.add(p, radii[owner]);
    ++out.pinches;
    out.at.push_back(v);
    out.owner.push_back(owner);
  }
  return out;
}

CellDefects find_unsampled_pieces(const CutTessellation& tessellation, const Labelling& labelling,
                                  const std::vector<std::uint32_t>& vertex_piece,
                                  const std::vector<Eigen::Vector3d>& samples) {
  CellDefects out;
  if (samples.empty()) return out;
  const auto& label = labelling.label;
  const std::vector<char> is_feature = feature_vertices(tessellation);
  // Per piece: whether a sample reaches it, and its first vertex off the features and overall.
  struct Piece {
    bool is_reached = false;
    VertexIndex smooth = kNoLabel;
    VertexIndex any = kNoLabel;
  };
  std::map<std::uint32_t, Piece> pieces;
  for (VertexIndex v = 0; v < label.size(); ++v) {
    Piece& piece = pieces[vertex_piece[v]];
    if (label[v] != kNoLabel) piece.is_reached = true;
    if (piece.any == kNoLabel) piece.any = v;
    if (piece.smooth == kNoLabel && !is_feature[tessellation.fine_vertex[v]]) piece.smooth = v;
  }
  for (const auto& [root, piece] : pieces) {
    if (piece.is_reached) continue;
    const VertexIndex v = piece.smooth != kNoLabel ? piece.smooth : piece.any;
    const Eigen::Vector3d& p = tessellation.mesh.positions[v];
    std::uint32_t nearest = 0;
    for (std::uint32_t i = 1; i < samples.size(); ++i) {
      if ((samples[i] - p).squaredNorm() < (samples[nearest] - p).squaredNorm()) nearest = i;
    }
    ++out.unsampled_pieces;
    out.at.push_back(v);
    out.owner.push_back(nearest);
  }
  return out;
}

CellDefects find_count_gaps(const CutTessellation& tessellation, const Labelling& labelling,
                            const std::vector<float>& radii, std::size_t count) {
  CellDefects out;
  if (count == 0) return out;
  const auto& label = labelling.label;
  const std::vector<char> is_feature = feature_vertices(tessellation);
  std::vector<VertexIndex> farthest(radii.size(), kNoLabel);
  for (VertexIndex v = 0; v < label.size(); ++v) {
    const std::uint32_t l = label[v];
    if (l == kNoLabel || is_feature[tessellation.fine_vertex[v]]) continue;
    VertexIndex& best = farthest[l];
    if (best == kNoLabel || labelling.distance[v] > labelling.distance[best]) best = v;
  }
  std::vector<std::pair<double, VertexIndex>> order;  // largest gap first, ties to the lower vertex
  float max_radius = 0;
  for (std::uint32_t l = 0; l < radii.size(); ++l) {
    max_radius = std::max(max_radius, radii[l]);
    const VertexIndex v = farthest[l];
    if (v == kNoLabel || radii[l] <= 0) continue;
    order.push_back({-labelling.distance[v] / radii[l], v});
  }
  std::sort(order.begin(), order.end());
  TakenPoints taken(2.0 * max_radius);
  for (const auto& [minus_gap, v] : order) {
    if (out.at.size() == count) break;
    const std::uint32_t owner = label[v];
    const Eigen::Vector3d& p = tessellation.mesh.positions[v];
    if (taken.near(p, radii[owner], 1.0)) continue;
    taken.add(p, radii[owner]);
    ++out.count_gaps;
    out.at.push_back(v);
    out.owner.push_back(owner);
  }
  return out;
}

std::size_t add_samples(const CutTessellation& tessellation, const CellDefects& defects,
                        const TriangleMesh& input, const MeshTopology& topology,
                        const std::vector<FaceIndex>& input_face, PointSet& points) {
  if (defects.at.empty()) return 0;
  // A fine face at each wanted vertex.
  std::map<VertexIndex, FaceIndex> face_at;
  for (const VertexIndex v : defects.at) face_at[v] = kNoLabel;
  for (FaceIndex f = 0; f < tessellation.mesh.faces.size(); ++f) {
    for (const VertexIndex v : tessellation.mesh.faces[f]) {
      const auto it = face_at.find(v);
      if (it != face_at.end() && it->second == kNoLabel) it->second = f;
    }
  }
  const std::vector<char> is_feature = feature_vertices(tessellation);
  std::size_t added = 0;
  for (std::size_t i = 0; i < defects.at.size(); ++i) {
    const VertexIndex v = defects.at[i];
    const FaceIndex fine_face = face_at[v];
    if (fine_face == kNoLabel) continue;
    const FaceIndex face = tessellation.parent_face[fine_face];
    const auto& corners = input.faces[face];
    const Eigen::Vector3d& p = tessellation.mesh.positions[v];
    std::array<Eigen::Vector3d, 3> c{input.positions[corners[0]], input.positions[corners[1]],
                                     input.positions[corners[2]]};
    SurfaceLocation location;
    location.face = face;
    const bool on_feature = is_feature[tessellation.fine_vertex[v]];
    if (on_feature) {
      // On the input edge of this face nearest to p (a fine vertex on a feature lies on one),
      // its coordinate off the edge exactly 0.
      int best_k = 0;
      double best_distance = std::numeric_limits<double>::infinity();
      double best_t = 0;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d ab = c[(k + 1) % 3] - c[k];
        const double t =
            std::clamp((p - c[k]).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
        const double d = (c[k] + t * ab - p).norm();
        if (d < best_distance) std::tie(best_k, best_distance, best_t) = std::tuple{k, d, t};
      }
      location.barycentric = Eigen::Vector3f::Zero();
      location.barycentric[best_k] = static_cast<float>(1.0 - best_t);
      location.barycentric[(best_k + 1) % 3] = static_cast<float>(best_t);
    } else {
      const Eigen::Vector3d normal = (c[1] - c[0]).cross(c[2] - c[0]);
      Eigen::Vector3d bary = Eigen::Vector3d::Constant(1.0 / 3.0);
      if (normal.squaredNorm() > 0) {
        for (int k = 0; k < 3; ++k) {
          bary[k] = std::max(0.0, (c[(k + 1) % 3] - p).cross(c[(k + 2) % 3] - p).dot(normal) /
                                      normal.squaredNorm());
        }
        bary /= std::max(bary.sum(), 1e-300);
      }
      location.barycentric = bary.cast<float>();
    }
    const Eigen::Vector3d position = location.barycentric[0] * c[0] +
                                     location.barycentric[1] * c[1] +
                                     location.barycentric[2] * c[2];
    points.positions.push_back(position);
    points.normals.push_back(normal_at(input, topology, location));
    points.classes.push_back(on_feature ? VertexClass::kSharp : VertexClass::kSmooth);
    points.radii.push_back(points.radii[defects.owner[i]]);
    points.source_faces.push_back(input_face[face]);
    points.barycentrics.push_back(location.barycentric);
    if (!points.texcoords.empty()) points.texcoords.push_back(points.texcoords[defects.owner[i]]);
    if (!points.colors.empty()) points.colors.push_back(points.colors[defects.owner[i]]);
    if (!points.materials.empty()) points.materials.push_back(points.materials[defects.owner[i]]);
    ++added;
  }
  return added;
}

}  // namespace bluedart::core::detail
