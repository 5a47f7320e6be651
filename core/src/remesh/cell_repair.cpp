#include "remesh/cell_repair.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <tuple>
#include <utility>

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

// Takes the vertices of `order` (pairs of a sort key and a vertex, in the order to take them)
// into out.at and out.owner, with their labels as owners, each unless one taken before lies
// within `spacing` times the radii (TakenPoints::near), at most `most`. Returns how many.
template <class Order>
std::size_t take_spaced(const CutTessellation& tessellation, const Labelling& labelling,
                        const std::vector<float>& radii, const Order& order, double spacing,
                        std::size_t most, CellDefects& out) {
  float max_radius = 0;
  for (const float r : radii) max_radius = std::max(max_radius, r);
  TakenPoints taken(2.0 * max_radius);
  std::size_t count = 0;
  for (const auto& [key, v] : order) {
    if (count == most) break;
    const std::uint32_t owner = labelling.label[v];
    const Eigen::Vector3d& p = tessellation.mesh.positions[v];
    if (taken.near(p, radii[owner], spacing)) continue;
    taken.add(p, radii[owner]);
    ++count;
    out.at.push_back(v);
    out.owner.push_back(owner);
  }
  return count;
}

}  // namespace

CellDefectFinder::CellDefectFinder(const CutTessellation& tessellation)
    : tessellation_(&tessellation), is_feature_(feature_vertices(tessellation)) {
  // The boundary loops: fine boundary sides joined at their fine vertices, in face order.
  const CutTessellation& t = tessellation;
  std::vector<std::array<VertexIndex, 2>> edges;  // cut vertices of the boundary sides
  for (FaceIndex f = 0; f < t.mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (t.side_kind[3 * std::size_t(f) + k] != SideKind::kBoundary) continue;
      edges.push_back({t.mesh.faces[f][k], t.mesh.faces[f][(k + 1) % 3]});
    }
  }
  if (edges.empty()) return;
  for (const auto& [a, b] : edges) {
    boundary_edges_.push_back({std::min(t.fine_vertex[a], t.fine_vertex[b]),
                               std::max(t.fine_vertex[a], t.fine_vertex[b])});
  }
  std::sort(boundary_edges_.begin(), boundary_edges_.end());
  DisjointSets loops(t.fine_vertex_count);
  for (const auto& [a, b] : edges) loops.unite(t.fine_vertex[a], t.fine_vertex[b]);
  std::map<VertexIndex, std::size_t> loop_of_root;
  for (const auto& [a, b] : edges) {
    const auto [it, is_new] = loop_of_root.try_emplace(loops.find(t.fine_vertex[a]), loops_.size());
    if (is_new) loops_.emplace_back();
    BoundaryLoop& loop = loops_[it->second];
    loop.length += (t.mesh.positions[a] - t.mesh.positions[b]).norm();
    loop.vertices.push_back(a);
    loop.vertices.push_back(b);
  }
}

void CellDefectFinder::judge(const Labelling& labelling, const std::vector<char>& judged,
                             const std::vector<float>& radii) {
  const CutTessellation& t = *tessellation_;
  const std::size_t vertex_count = t.mesh.positions.size();
  const auto& label = labelling.label;
  auto is_judged = [&](VertexIndex v) { return label[v] != kNoLabel && judged[label[v]]; };
  // The faces with a corner in a judged cell: every side inside or on the border of one.
  std::vector<FaceIndex> faces;
  for (FaceIndex f = 0; f < t.mesh.faces.size(); ++f) {
    const auto& c = t.mesh.faces[f];
    if (is_judged(c[0]) || is_judged(c[1]) || is_judged(c[2])) faces.push_back(f);
  }

  // (2) Pieces of cells that are no disk: V - E + F < 1, on the uncut tessellation: the copies
  // of a fine vertex with one label are one vertex (a cell on both sides of a crease, or around
  // the slit of a short crease inside it, is still a disk).
  // Nodes are the distinct (fine vertex, label) pairs of the judged cut vertices, numbered in
  // that order (fine vertex, then label): the copies of each fine vertex are bucketed, and the
  // few labels of a bucket sorted. A piece's root (its smallest node) names its first fine
  // vertex and its label, the order in which the pieces are taken.
  const std::size_t fine_count = t.fine_vertex_count;
  std::vector<std::uint32_t> copies_at(fine_count + 1, 0);
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (is_judged(v)) ++copies_at[t.fine_vertex[v] + 1];
  }
  for (std::size_t x = 0; x < fine_count; ++x) copies_at[x + 1] += copies_at[x];
  std::vector<VertexIndex> copies(copies_at.back());
  {
    std::vector<std::uint32_t> fill(copies_at.begin(), copies_at.end() - 1);
    for (VertexIndex v = 0; v < vertex_count; ++v) {
      if (is_judged(v)) copies[fill[t.fine_vertex[v]]++] = v;
    }
  }
  std::vector<std::uint32_t> node(vertex_count, kNoLabel);
  std::vector<VertexIndex> node_fine;  // per node: its fine vertex
  std::vector<std::uint32_t> bucket_labels;
  for (std::size_t x = 0; x < fine_count; ++x) {
    const std::uint32_t begin = copies_at[x];
    const std::uint32_t end = copies_at[x + 1];
    if (begin == end) continue;
    const auto node_count = static_cast<std::uint32_t>(node_fine.size());
    if (end - begin == 1) {
      node[copies[begin]] = node_count;
      node_fine.push_back(static_cast<VertexIndex>(x));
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
    node_fine.resize(node_fine.size() + bucket_labels.size(), static_cast<VertexIndex>(x));
  }
  const auto node_count = static_cast<std::uint32_t>(node_fine.size());
  DisjointSets pieces(node_count);
  // The distinct node edges inside cells, bucketed by their lower node (each bucket holds the
  // few higher ends, sorted and counted once).
  auto for_each_inner_side = [&](auto&& fn) {
    for (const FaceIndex f : faces) {
      const auto& c = t.mesh.faces[f];
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = c[k];
        const VertexIndex b = c[(k + 1) % 3];
        if (is_judged(a) && label[a] == label[b]) fn(node[a], node[b]);
      }
    }
  };
  std::vector<std::uint32_t> edges_at(std::size_t(node_count) + 1, 0);
  for_each_inner_side([&](std::uint32_t a, std::uint32_t b) {
    pieces.unite(a, b);
    ++edges_at[std::size_t(std::min(a, b)) + 1];
  });
  for (std::size_t n = 0; n < node_count; ++n) edges_at[n + 1] += edges_at[n];
  std::vector<std::uint32_t> edge_ends(edges_at.back());
  {
    std::vector<std::uint32_t> fill(edges_at.begin(), edges_at.end() - 1);
    for_each_inner_side([&](std::uint32_t a, std::uint32_t b) {
      edge_ends[fill[std::min(a, b)]++] = std::max(a, b);
    });
  }
  std::vector<long long> euler(node_count, 0);  // per piece root
  for (std::uint32_t n = 0; n < node_count; ++n) {
    const auto begin = edge_ends.begin() + edges_at[n];
    const auto end = edge_ends.begin() + edges_at[n + 1];
    std::sort(begin, end);
    const long long distinct = std::unique(begin, end) - begin;
    euler[pieces.find(n)] += 1 - distinct;
  }
  for (const FaceIndex f : faces) {
    const auto& c = t.mesh.faces[f];
    if (is_judged(c[0]) && label[c[0]] == label[c[1]] && label[c[1]] == label[c[2]]) {
      ++euler[pieces.find(node[c[0]])];
    }
  }
  // Input holes too small for a sample's spacing inside a piece (boundary loops whose every
  // vertex carries the piece's root, shorter than kSmallHoleOverRadius radii of its sample):
  // capped (one face each) before the piece is judged, since no sample added elsewhere in the
  // cell restores them; never above 1 (a small open piece wholly in one cell has its outer
  // loop there too, and is a disk).
  std::map<std::uint32_t, long long> holes;  // per piece root
  for (const BoundaryLoop& loop : loops_) {
    std::uint32_t piece = kNoLabel;
    bool is_one_piece = true;
    for (const VertexIndex v : loop.vertices) {
      const std::uint32_t here = is_judged(v) ? pieces.find(node[v]) : kNoLabel;
      if (here == kNoLabel || (piece != kNoLabel && here != piece)) {
        is_one_piece = false;
        break;
      }
      piece = here;
    }
    if (!is_one_piece || piece == kNoLabel) continue;
    if (loop.length < kSmallHoleOverRadius * radii[label[loop.vertices.front()]]) ++holes[piece];
  }
  for (const auto& [root, count] : holes) {
    if (euler[root] < 1) euler[root] = std::min<long long>(1, euler[root] + count);
  }
  // Where each piece that is no disk gets its sample: at its farthest vertex, and where a
  // sample there left it no disk, once on its inner border. The piece's border is made of its
  // edges with fewer than two of its faces (along its cell's frontier, along input boundaries,
  // and those of a 1-D part of it on a crease); its connected parts are the piece's outer
  // border and the loops around what it encloses (a hole, another cell, the far side of a tube
  // it wraps). The inner vertex is the farthest vertex of the part whose farthest vertex is
  // nearest the sample: behind what the piece encloses, where the two fronts of the cell's
  // growth around it meet, which splits the loop. A part that is a boundary loop short enough
  // to be capped above is left out; a piece with one border part or none has no inner vertex.
  std::vector<VertexIndex> farthest(node_count, kNoLabel);      // per piece root
  std::vector<VertexIndex> inner_vertex(node_count, kNoLabel);  // per piece root
  std::vector<VertexIndex> node_vertex(node_count, kNoLabel);   // per node: its farthest copy
  auto is_bad = [&](VertexIndex v) { return is_judged(v) && euler[pieces.find(node[v])] != 1; };
  auto take_farther = [&](VertexIndex& best, VertexIndex v) {
    if (best == kNoLabel || labelling.distance[v] > labelling.distance[best]) best = v;
  };
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (!is_bad(v)) continue;
    take_farther(node_vertex[node[v]], v);
    take_farther(farthest[pieces.find(node[v])], v);
  }
  {
    // The faces on each edge of the pieces that are no disk.
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> faces_on;
    for (const FaceIndex f : faces) {
      const auto& c = t.mesh.faces[f];
      const bool is_inner = label[c[0]] == label[c[1]] && label[c[1]] == label[c[2]];
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = c[k];
        const VertexIndex b = c[(k + 1) % 3];
        if (!is_bad(a) || label[a] != label[b]) continue;
        faces_on[{std::min(node[a], node[b]), std::max(node[a], node[b])}] += is_inner;
      }
    }
    DisjointSets parts(node_count);
    for (const auto& [edge, count] : faces_on) {
      if (count < 2) parts.unite(edge.first, edge.second);
    }
    struct Part {
      VertexIndex farthest = kNoLabel;
      double length = 0;
      bool is_boundary = true;  // every edge on an input boundary
    };
    std::map<std::uint32_t, Part> part_of;  // per part root
    for (const auto& [edge, count] : faces_on) {
      if (count >= 2) continue;
      Part& part = part_of[parts.find(edge.first)];
      const VertexIndex a = node_vertex[edge.first];
      const VertexIndex b = node_vertex[edge.second];
      for (const VertexIndex v : {a, b}) {
        if (part.farthest == kNoLabel ||
            labelling.distance[v] > labelling.distance[part.farthest] ||
            (labelling.distance[v] == labelling.distance[part.farthest] && v < part.farthest)) {
          part.farthest = v;
        }
      }
      part.length += (t.mesh.positions[a] - t.mesh.positions[b]).norm();
      const std::array<VertexIndex, 2> fine{std::min(t.fine_vertex[a], t.fine_vertex[b]),
                                            std::max(t.fine_vertex[a], t.fine_vertex[b])};
      if (!std::binary_search(boundary_edges_.begin(), boundary_edges_.end(), fine)) {
        part.is_boundary = false;
      }
    }
    // Per piece root: how many parts, and the inner one so far.
    std::map<std::uint32_t, std::pair<int, VertexIndex>> inner;
    for (const auto& [part_root, part] : part_of) {
      const VertexIndex v = part.farthest;
      if (part.is_boundary && part.length < kSmallHoleOverRadius * radii[label[v]]) continue;
      auto& [count, best] = inner.try_emplace(pieces.find(node[v]), 0, kNoLabel).first->second;
      ++count;
      if (best == kNoLabel || labelling.distance[v] < labelling.distance[best] ||
          (labelling.distance[v] == labelling.distance[best] && v < best)) {
        best = v;
      }
    }
    for (const auto& [root, found] : inner) {
      if (found.first > 1) inner_vertex[root] = found.second;
    }
  }
  std::erase_if(pieces_, [&](const Piece& piece) { return judged[piece.label] != 0; });
  for (std::uint32_t root = 0; root < node_count; ++root) {
    if (euler[root] != 1 && pieces.find(root) == root && farthest[root] != kNoLabel) {
      pieces_.push_back({node_fine[root], label[farthest[root]], farthest[root], inner_vertex[root],
                         std::abs(1 - euler[root])});
    }
  }
  std::sort(pieces_.begin(), pieces_.end(), [](const Piece& a, const Piece& b) {
    return std::tie(a.first_fine, a.label) < std::tie(b.first_fine, b.label);
  });

  // (3) Cells away from creases and boundaries with fewer than three neighbouring cells: their
  // sample would be a dual vertex of fewer than three triangles (two cells sharing a whole
  // closed piece of the surface meet along a loop and make none).
  const std::size_t sample_count = judged.size();
  std::vector<char> touches_feature(sample_count, 0);
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (is_judged(v) && is_feature_[t.fine_vertex[v]]) touches_feature[label[v]] = 1;
  }
  // The distinct labels across the judged cells' borders, bucketed by the judged label.
  std::vector<std::uint32_t> pairs_at(sample_count + 1, 0);
  auto for_each_border = [&](auto&& fn) {
    for (const FaceIndex f : faces) {
      const auto& c = t.mesh.faces[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = label[c[k]];
        const std::uint32_t b = label[c[(k + 1) % 3]];
        if (a == kNoLabel || b == kNoLabel || a == b) continue;
        if (judged[a]) fn(a, b);
        if (judged[b]) fn(b, a);
      }
    }
  };
  for_each_border([&](std::uint32_t cell, std::uint32_t) { ++pairs_at[cell + 1]; });
  for (std::size_t l = 0; l < sample_count; ++l) pairs_at[l + 1] += pairs_at[l];
  std::vector<std::uint32_t> pair_ends(pairs_at.back());
  {
    std::vector<std::uint32_t> fill(pairs_at.begin(), pairs_at.end() - 1);
    for_each_border(
        [&](std::uint32_t cell, std::uint32_t other) { pair_ends[fill[cell]++] = other; });
  }
  std::vector<char> is_few(sample_count, 0);
  for (std::uint32_t l = 0; l < sample_count; ++l) {
    if (!judged[l]) continue;
    few_neighbour_[l] = kNoLabel;
    const auto begin = pair_ends.begin() + pairs_at[l];
    const auto end = pair_ends.begin() + pairs_at[l + 1];
    std::sort(begin, end);
    is_few[l] = !touches_feature[l] && std::unique(begin, end) - begin < 3;
  }
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (!is_judged(v) || !is_few[label[v]]) continue;
    VertexIndex& best = few_neighbour_[label[v]];
    if (best == kNoLabel || labelling.distance[v] > labelling.distance[best]) best = v;
  }
}

CellDefects CellDefectFinder::find(const Labelling& labelling,
                                   const std::vector<Eigen::Vector3d>& samples,
                                   const std::vector<float>& radii,
                                   const std::vector<char>& on_feature,
                                   double feature_reach_over_radius, double typical_radius) {
  const CutTessellation& t = *tessellation_;
  const std::size_t vertex_count = t.mesh.positions.size();
  const std::size_t sample_count = radii.size();
  const auto& label = labelling.label;
  const auto& distance = labelling.distance;

  // The cells to judge again: all on the first call; then the new samples' and those that a
  // vertex whose label or distance changed, or a corner of a face of one, belongs or belonged to.
  const std::size_t known = label_.size() == vertex_count ? few_neighbour_.size() : 0;
  std::vector<char> judged(sample_count, 0);
  if (known == 0 || known > sample_count) {
    judged.assign(sample_count, 1);
    pieces_.clear();
  } else {
    std::fill(judged.begin() + static_cast<std::ptrdiff_t>(known), judged.end(), 1);
    auto mark = [&](std::uint32_t l) {
      if (l != kNoLabel) judged[l] = 1;
    };
    std::vector<char> changed(vertex_count, 0);
    for (VertexIndex v = 0; v < vertex_count; ++v) {
      if (label[v] == label_[v] && distance[v] == distance_[v]) continue;
      changed[v] = 1;
      mark(label[v]);
      mark(label_[v]);
    }
    for (const auto& c : t.mesh.faces) {
      if (!changed[c[0]] && !changed[c[1]] && !changed[c[2]]) continue;
      for (const VertexIndex v : c) {
        mark(label[v]);
        mark(label_[v]);
      }
    }
  }
  few_neighbour_.resize(sample_count, kNoLabel);
  judge(labelling, judged, radii);
  label_ = label;
  distance_ = distance;

  CellDefects out;
  const auto& positions = t.mesh.positions;
  float max_radius = 0;
  for (const float r : radii) max_radius = std::max(max_radius, r);
  TakenPoints taken(2.0 * max_radius);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (on_feature[i]) taken.add(samples[i], radii[i]);
  }
  TakenPoints added(2.0 * max_radius);

  // (1) Feature vertices beyond the reach of their sample, the farthest first.
  std::vector<std::pair<float, VertexIndex>> far;
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    if (!is_feature_[t.fine_vertex[v]] || label[v] == kNoLabel) continue;
    const double radius = std::max<double>(radii[label[v]], typical_radius);
    if (distance[v] > feature_reach_over_radius * radius) far.push_back({-distance[v], v});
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

  // (2) The pieces that are no disk, unless a sample of (1) added within R repairs the cell:
  // at their farthest vertex while the cell's pieces get nearer to disks (the sum of
  // |1 - V + E - F| over them falls), once on their inner border when a sample did not bring
  // them nearer, and then no more (the residue, left to the dual's repairs): at the farthest
  // vertex alone, 2CylinderEngine at 2000 had 420-520 such pieces in each of the four rounds,
  // 70-75% of the cells that got a sample still no disk after it, and the count rounds lowered
  // the target to about 520 samples to absorb the 1100-1200 added.
  std::vector<long long> defect(sample_count, 0);
  for (const Piece& piece : pieces_) defect[piece.label] += piece.defect;
  repaired_defect_.resize(sample_count, 0);
  tried_inner_.resize(sample_count, 0);
  std::vector<char> is_repaired(sample_count, 0);
  std::vector<char> is_inner(sample_count, 0);
  for (const Piece& piece : pieces_) {
    const std::uint32_t l = piece.label;
    ++out.non_disk_cells;
    const bool is_stalled = repaired_defect_[l] != 0 && defect[l] >= repaired_defect_[l];
    VertexIndex v = piece.farthest;
    if (is_stalled) {
      if (tried_inner_[l] || piece.inner == kNoLabel) {
        ++out.non_disk_residue;
        continue;
      }
      v = piece.inner;
      is_inner[l] = 1;
    }
    if (added.near(positions[v], radii[l], 0.5)) continue;
    added.add(positions[v], radii[l]);
    out.at.push_back(v);
    out.owner.push_back(l);
    is_repaired[l] = 1;
  }
  for (std::uint32_t l = 0; l < sample_count; ++l) {
    if (!is_repaired[l]) continue;
    repaired_defect_[l] = defect[l];
    tried_inner_[l] = is_inner[l];
  }

  // (3) The cells with fewer than three neighbours, unless an added sample lies within R/2.
  for (std::uint32_t l = 0; l < sample_count; ++l) {
    const VertexIndex v = few_neighbour_[l];
    if (v == kNoLabel || added.near(positions[v], radii[l], 0.5)) continue;
    ++out.few_neighbour_cells;
    added.add(positions[v], radii[l]);
    out.at.push_back(v);
    out.owner.push_back(l);
  }
  return out;
}

CellDefects find_cell_defects(const CutTessellation& tessellation, const Labelling& labelling,
                              const std::vector<Eigen::Vector3d>& samples,
                              const std::vector<float>& radii, const std::vector<char>& on_feature,
                              double feature_reach_over_radius, double typical_radius) {
  return CellDefectFinder(tessellation)
      .find(labelling, samples, radii, on_feature, feature_reach_over_radius, typical_radius);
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
  std::vector<std::pair<float, VertexIndex>> order;  // farthest first, ties to the lower vertex
  for (const auto& [corners, v] : wanted) {
    if (v != kNoLabel) order.push_back({-labelling.distance[v], v});
  }
  std::sort(order.begin(), order.end());
  out.pinches += take_spaced(tessellation, labelling, radii, order, 0.5,
                             std::numeric_limits<std::size_t>::max(), out);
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
  for (std::uint32_t l = 0; l < radii.size(); ++l) {
    const VertexIndex v = farthest[l];
    if (v == kNoLabel || radii[l] <= 0) continue;
    order.push_back({-labelling.distance[v] / radii[l], v});
  }
  std::sort(order.begin(), order.end());
  out.count_gaps += take_spaced(tessellation, labelling, radii, order, 1.0, count, out);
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
