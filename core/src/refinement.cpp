#include "bluedart/core/refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>

#include "surface_location.h"

namespace bluedart::core {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Dither draw in [-amount, amount] from 53 random bits (same on every standard library).
double dither_shift(std::mt19937_64& random, double amount) {
  const double unit = static_cast<double>(random() >> 11) * 0x1.0p-53;
  return (2.0 * unit - 1.0) * amount;
}

// A triangulation with explicit edges: face k-th edge joins its vertices k and k+1. Edges
// keep their first two faces inline; the further faces of non-manifold edges sit in `extra_`.
// Edge lengths are stored, not recomputed from positions, so that after intrinsic flips an
// edge is the straight path over the faces it crosses.
class Triangulation {
 public:
  std::vector<Eigen::Vector3d> positions;
  std::vector<SurfaceLocation> location;
  std::vector<std::array<std::uint32_t, 3>> face_vertex;
  std::vector<std::array<std::uint32_t, 3>> face_edge;
  std::vector<FaceIndex> face_parent;  // input face holding the face (before flips)
  std::vector<std::array<std::uint32_t, 2>> edge_vertex;
  std::vector<std::array<std::uint32_t, 2>> edge_face;
  std::vector<double> edge_length;

  explicit Triangulation(const TriangleMesh& mesh) : positions(mesh.positions) {
    const std::size_t face_count = mesh.faces.size();
    location.resize(positions.size());
    std::vector<bool> located(positions.size(), false);
    face_vertex.resize(face_count);
    face_edge.resize(face_count);
    face_parent.resize(face_count);
    // Edges by sorting (smaller, larger, face, slot).
    std::vector<std::pair<std::uint64_t, std::uint32_t>> slots;
    slots.reserve(face_count * 3);
    for (std::uint32_t f = 0; f < face_count; ++f) {
      face_vertex[f] = mesh.faces[f];
      face_parent[f] = f;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = mesh.faces[f][k];
        const std::uint32_t b = mesh.faces[f][(k + 1) % 3];
        slots.emplace_back((std::uint64_t{std::min(a, b)} << 32) | std::max(a, b), f * 3 + k);
        if (!located[a]) {
          located[a] = true;
          location[a].face = f;
          location[a].barycentric = Eigen::Vector3f::Zero();
          location[a].barycentric[k] = 1.0f;
        }
      }
    }
    std::sort(slots.begin(), slots.end());
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (i == 0 || slots[i].first != slots[i - 1].first) {
        const std::uint32_t a = static_cast<std::uint32_t>(slots[i].first >> 32);
        const std::uint32_t b = static_cast<std::uint32_t>(slots[i].first & 0xffffffffu);
        edge_vertex.push_back({a, b});
        edge_face.push_back({kNone, kNone});
        edge_length.push_back((positions[a] - positions[b]).norm());
        non_manifold_.push_back(0);
      }
      const std::uint32_t e = static_cast<std::uint32_t>(edge_vertex.size() - 1);
      const std::uint32_t f = slots[i].second / 3;
      face_edge[f][slots[i].second % 3] = e;
      add_face(e, f);
    }
  }

  bool is_interior_manifold(std::uint32_t e) const {
    return edge_face[e][1] != kNone && !non_manifold_[e];
  }

  // Faces of edge e (2 inline, then the extra ones).
  void faces_of(std::uint32_t e, std::vector<std::uint32_t>& out) const {
    out.clear();
    for (const std::uint32_t f : edge_face[e]) {
      if (f != kNone) out.push_back(f);
    }
    if (const auto it = extra_.find(e); it != extra_.end()) {
      out.insert(out.end(), it->second.begin(), it->second.end());
    }
  }

  void add_face(std::uint32_t e, std::uint32_t f) {
    if (edge_face[e][0] == kNone) {
      edge_face[e][0] = f;
    } else if (edge_face[e][1] == kNone) {
      edge_face[e][1] = f;
    } else {
      extra_[e].push_back(f);
      if (non_manifold_.size() <= e) non_manifold_.resize(edge_vertex.size(), 0);
      non_manifold_[e] = 1;
    }
  }

  void replace_face(std::uint32_t e, std::uint32_t from, std::uint32_t to) {
    for (std::uint32_t& f : edge_face[e]) {
      if (f == from) {
        f = to;
        return;
      }
    }
    if (const auto it = extra_.find(e); it != extra_.end()) {
      for (std::uint32_t& f : it->second) {
        if (f == from) f = to;
      }
    }
  }

  void clear_faces(std::uint32_t e) {
    edge_face[e] = {kNone, kNone};
    if (e < non_manifold_.size() && non_manifold_[e]) {
      extra_.erase(e);
      non_manifold_[e] = 0;
    }
  }

  std::uint32_t new_edge(std::uint32_t a, std::uint32_t b, double length) {
    edge_vertex.push_back({a, b});
    edge_face.push_back({kNone, kNone});
    edge_length.push_back(length);
    non_manifold_.push_back(0);
    return static_cast<std::uint32_t>(edge_vertex.size() - 1);
  }

  // Slot k of face f holding edge e.
  int slot_of(std::uint32_t f, std::uint32_t e) const {
    return face_edge[f][0] == e ? 0 : face_edge[f][1] == e ? 1 : 2;
  }

  // Splits edge e at a + t (b - a); returns the new edges (the second half and one edge to
  // the opposite vertex of each face) so the caller can queue them.
  void split(std::uint32_t e, double t, const TriangleMesh& input,
             std::vector<std::uint32_t>& touched, std::vector<std::uint32_t>& scratch) {
    const std::uint32_t a = edge_vertex[e][0];
    const std::uint32_t b = edge_vertex[e][1];
    faces_of(e, scratch);
    const std::uint32_t m = static_cast<std::uint32_t>(positions.size());
    positions.push_back(positions[a] + t * (positions[b] - positions[a]));
    const FaceIndex parent = face_parent[scratch.front()];
    location.push_back(detail::location_between(input, location[a], location[b], t, parent));
    const double full = edge_length[e];
    edge_vertex[e] = {a, m};
    edge_length[e] = t * full;
    const std::uint32_t second = new_edge(m, b, (1.0 - t) * full);
    clear_faces(e);
    touched.clear();
    touched.push_back(e);
    touched.push_back(second);
    for (const std::uint32_t f : scratch) {
      const int k = slot_of(f, e);
      const std::uint32_t p = face_vertex[f][k];
      const std::uint32_t q = face_vertex[f][(k + 1) % 3];
      const std::uint32_t r = face_vertex[f][(k + 2) % 3];
      const std::uint32_t edge_qr = face_edge[f][(k + 1) % 3];
      const std::uint32_t edge_rp = face_edge[f][(k + 2) % 3];
      const std::uint32_t inner = new_edge(m, r, (positions[m] - positions[r]).norm());
      const std::uint32_t g = static_cast<std::uint32_t>(face_vertex.size());
      const std::uint32_t edge_pm = p == a ? e : second;
      const std::uint32_t edge_mq = p == a ? second : e;
      face_vertex[f] = {p, m, r};
      face_edge[f] = {edge_pm, inner, edge_rp};
      face_vertex.push_back({m, q, r});
      face_edge.push_back({edge_mq, edge_qr, inner});
      face_parent.push_back(face_parent[f]);
      replace_face(edge_qr, f, g);
      add_face(edge_pm, f);
      add_face(edge_mq, g);
      add_face(inner, f);
      add_face(inner, g);
      touched.push_back(inner);
    }
  }

  // Vertex of face f opposite its edge e.
  std::uint32_t opposite(std::uint32_t f, std::uint32_t e) const {
    return face_vertex[f][(slot_of(f, e) + 2) % 3];
  }

  // Edge of face f joining u and v.
  std::uint32_t edge_in(std::uint32_t f, std::uint32_t u, std::uint32_t v) const {
    for (int k = 0; k < 3; ++k) {
      const auto& ends = edge_vertex[face_edge[f][k]];
      if ((ends[0] == u && ends[1] == v) || (ends[0] == v && ends[1] == u)) {
        return face_edge[f][k];
      }
    }
    return kNone;
  }

 private:
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> extra_;
  std::vector<char> non_manifold_;  // per edge: it has faces in extra_
};

// The quad of an interior edge ab with opposite vertices c (face f) and d (face g), laid out
// in the plane with a at the origin and b on the x axis, c above and d below.
struct UnfoldedQuad {
  double length_ab = 0;
  Eigen::Vector2d c{0, 0};
  Eigen::Vector2d d{0, 0};
  bool valid = false;
};

Eigen::Vector2d apex(double base, double from_a, double from_b, double side) {
  const double x = (from_a * from_a - from_b * from_b + base * base) / (2 * base);
  const double y = std::sqrt(std::max(0.0, from_a * from_a - x * x));
  return {x, side * y};
}

// Opposite vertex of face f across its edge e, and the lengths of f's sides from the edge's
// endpoints a (edge_vertex[e][0]) and b to it.
struct Apex {
  std::uint32_t vertex;
  double from_a;
  double from_b;
};

Apex apex_of(const Triangulation& t, std::uint32_t f, std::uint32_t e) {
  const int k = t.slot_of(f, e);
  const auto& vertices = t.face_vertex[f];
  const auto& edges = t.face_edge[f];
  // Side k+1 joins vertices k+1 and k+2, side k+2 joins k+2 and k.
  const double from_next = t.edge_length[edges[(k + 1) % 3]];
  const double from_this = t.edge_length[edges[(k + 2) % 3]];
  const bool a_first = vertices[k] == t.edge_vertex[e][0];
  return {vertices[(k + 2) % 3], a_first ? from_this : from_next, a_first ? from_next : from_this};
}

UnfoldedQuad unfold(const Triangulation& t, std::uint32_t e) {
  UnfoldedQuad quad;
  const Apex c = apex_of(t, t.edge_face[e][0], e);
  const Apex d = apex_of(t, t.edge_face[e][1], e);
  if (c.vertex == d.vertex) return quad;
  quad.length_ab = t.edge_length[e];
  if (!(quad.length_ab > 0)) return quad;
  quad.c = apex(quad.length_ab, c.from_a, c.from_b, 1.0);
  quad.d = apex(quad.length_ab, d.from_a, d.from_b, -1.0);
  quad.valid = true;
  return quad;
}

// Where segment cd crosses the line of ab, as a fraction of ab; outside (0, 1) it does not
// cross the edge itself.
double crossing(const UnfoldedQuad& quad) {
  const double height = quad.c.y() - quad.d.y();
  if (!(height > 0)) return -1;
  const double x = quad.c.x() + quad.c.y() / height * (quad.d.x() - quad.c.x());
  return x / quad.length_ab;
}

// Cotangent of the angle at apex p of the triangle (a, b, p) laid out as in UnfoldedQuad.
double apex_cotangent(const Eigen::Vector2d& p, double length_ab) {
  const Eigen::Vector2d to_a = -p;
  const Eigen::Vector2d to_b = Eigen::Vector2d(length_ab, 0) - p;
  const double cross = std::abs(to_a.x() * to_b.y() - to_a.y() * to_b.x());
  return to_a.dot(to_b) / std::max(cross, 1e-300);
}

std::unexpected<Error> cancelled() {
  return make_error(ErrorCode::kCancelled, "refinement cancelled by the caller");
}

}  // namespace

Result<RefinedDomain> refine_domain(const TriangleMesh& mesh, const RefinementOptions& options) {
  if (!(options.max_edge_length > 0) || !std::isfinite(options.max_edge_length)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'max_edge_length' = " + std::to_string(options.max_edge_length) +
                          " must be a positive length");
  }
  if (options.max_vertices < 3 || options.max_vertices >= (std::size_t{1} << 31)) {
    return make_error(ErrorCode::kInvalidArgument, "option 'max_vertices' = " +
                                                       std::to_string(options.max_vertices) +
                                                       " is out of range [3, 2^31)");
  }
  if (!(options.dither_amount >= 0 && options.dither_amount < 0.5)) {
    return make_error(ErrorCode::kInvalidArgument, "option 'dither_amount' = " +
                                                       std::to_string(options.dither_amount) +
                                                       " is out of range [0, 0.5)");
  }
  auto report = [&](double fraction) {
    return !options.progress || options.progress(std::clamp(fraction, 0.0, 1.0));
  };
  Triangulation t(mesh);
  RefinedDomain result;

  // Phase 1: longest edge first, bisect every edge longer than h. Taking the longest first
  // keeps the result even when the budget stops it: every edge left is at most the last
  // length split.
  const double h = options.max_edge_length;
  const double area = surface_area(mesh);
  // About 2 |M| / (sqrt(3)/4 (0.75 h)^2) / 2 vertices once every edge is below h.
  const double expected_vertices =
      std::max(1.0, static_cast<double>(mesh.positions.size()) +
                        area / (std::sqrt(3.0) / 4.0 * 0.5625 * h * h) / 2.0);
  std::mt19937_64 random(options.seed ^ 0x7f4a7c159e3779b9ULL);
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry> queue;
  for (std::uint32_t e = 0; e < t.edge_length.size(); ++e) {
    if (t.edge_length[e] > h) queue.push({t.edge_length[e], e});
  }
  std::vector<std::uint32_t> touched;
  std::vector<std::uint32_t> scratch;
  result.max_edge_length = 0;
  for (const double length : t.edge_length) result.max_edge_length = std::max(result.max_edge_length, length);
  while (!queue.empty()) {
    const auto [length, e] = queue.top();
    if (length != t.edge_length[e]) {
      queue.pop();
      continue;
    }
    // Each split adds one vertex; a non-manifold edge adds no more.
    if (t.positions.size() + 1 > options.max_vertices) {
      result.budget_limited = true;
      break;
    }
    queue.pop();
    const double shift = options.dither_amount > 0 ? dither_shift(random, options.dither_amount) : 0;
    t.split(e, 0.5 + shift, mesh, touched, scratch);
    ++result.splits;
    for (const std::uint32_t edge : touched) {
      if (t.edge_length[edge] > h) queue.push({t.edge_length[edge], edge});
    }
    if (result.splits % 8192 == 0 &&
        !report(0.8 * static_cast<double>(t.positions.size()) / expected_vertices)) {
      return cancelled();
    }
  }
  result.max_edge_length = 0;
  for (const double length : t.edge_length) result.max_edge_length = std::max(result.max_edge_length, length);
  if (!report(0.8)) return cancelled();

  // Phase 2: intrinsic Delaunay flips. An interior edge whose opposite angles sum past pi is
  // replaced by the other diagonal of its two triangles laid flat (always possible for such an
  // edge); the queue then revisits the four sides. Terminates (each flip lowers the Dirichlet
  // energy); the cap only guards against rounding loops.
  if (options.delaunay_flips) {
    const std::size_t edge_count = t.edge_length.size();
    std::vector<std::uint32_t> stack;
    std::vector<char> queued(edge_count, 0);
    for (std::uint32_t e = 0; e < edge_count; ++e) {
      if (t.is_interior_manifold(e)) {
        stack.push_back(e);
        queued[e] = 1;
      }
    }
    const std::size_t flip_cap = 50 * edge_count + 1000;
    std::size_t visits = 0;
    while (!stack.empty() && result.flips < flip_cap) {
      const std::uint32_t e = stack.back();
      stack.pop_back();
      queued[e] = 0;
      if (++visits % 65536 == 0 && !report(0.8 + 0.15 * std::min(1.0, static_cast<double>(visits) /
                                                                         (2.0 * edge_count)))) {
        return cancelled();
      }
      if (!t.is_interior_manifold(e)) continue;
      const UnfoldedQuad quad = unfold(t, e);
      if (!quad.valid) continue;
      // Locally Delaunay: the opposite angles sum to at most pi, cot(c) + cot(d) >= 0.
      if (apex_cotangent(quad.c, quad.length_ab) + apex_cotangent(quad.d, quad.length_ab) >= -1e-9) {
        continue;
      }
      const double at = crossing(quad);
      if (!(at > 1e-9 && at < 1 - 1e-9)) continue;  // rounding: not a convex quad after all
      const std::uint32_t f = t.edge_face[e][0];
      const std::uint32_t g = t.edge_face[e][1];
      const std::uint32_t a = t.edge_vertex[e][0];
      const std::uint32_t b = t.edge_vertex[e][1];
      const std::uint32_t c = t.opposite(f, e);
      const std::uint32_t d = t.opposite(g, e);
      const std::uint32_t edge_ac = t.edge_in(f, a, c);
      const std::uint32_t edge_bc = t.edge_in(f, b, c);
      const std::uint32_t edge_ad = t.edge_in(g, a, d);
      const std::uint32_t edge_bd = t.edge_in(g, b, d);
      // f becomes (c, a, d), g becomes (d, b, c); the new edge is cd.
      t.face_vertex[f] = {c, a, d};
      t.face_edge[f] = {edge_ac, edge_ad, e};
      t.face_vertex[g] = {d, b, c};
      t.face_edge[g] = {edge_bd, edge_bc, e};
      t.replace_face(edge_ad, g, f);
      t.replace_face(edge_bc, f, g);
      t.edge_vertex[e] = {std::min(c, d), std::max(c, d)};
      t.edge_length[e] = (quad.c - quad.d).norm();
      ++result.flips;
      for (const std::uint32_t side : {edge_ac, edge_bc, edge_ad, edge_bd}) {
        if (!queued[side]) {
          queued[side] = 1;
          stack.push_back(side);
        }
      }
    }
  }
  if (!report(0.95)) return cancelled();

  // The graph: every edge, and with unfolded edges the other diagonal of each interior
  // edge's two triangles where it crosses the edge (a straight path over both).
  std::vector<std::array<std::uint32_t, 2>> ends;
  std::vector<float> lengths;
  ends.reserve(t.edge_length.size() * 2);
  lengths.reserve(t.edge_length.size() * 2);
  for (std::uint32_t e = 0; e < t.edge_length.size(); ++e) {
    if (t.edge_face[e][0] == kNone) continue;  // cannot happen: every edge has a face
    ends.push_back(t.edge_vertex[e]);
    lengths.push_back(static_cast<float>(t.edge_length[e]));
    if (!options.unfolded_edges || !t.is_interior_manifold(e)) continue;
    const UnfoldedQuad quad = unfold(t, e);
    if (!quad.valid) continue;
    const double at = crossing(quad);
    if (!(at > 1e-9 && at < 1 - 1e-9)) continue;
    const std::uint32_t c = t.opposite(t.edge_face[e][0], e);
    const std::uint32_t d = t.opposite(t.edge_face[e][1], e);
    ends.push_back({std::min(c, d), std::max(c, d)});
    lengths.push_back(static_cast<float>((quad.c - quad.d).norm()));
  }
  SurfaceGraph& graph = result.graph;
  graph.offsets.assign(t.positions.size() + 1, 0);
  for (const auto& [a, b] : ends) {
    ++graph.offsets[a + 1];
    ++graph.offsets[b + 1];
  }
  for (std::size_t v = 0; v < t.positions.size(); ++v) graph.offsets[v + 1] += graph.offsets[v];
  graph.neighbors.resize(graph.offsets.back());
  graph.lengths.resize(graph.offsets.back());
  {
    std::vector<std::uint32_t> fill(graph.offsets.begin(), graph.offsets.end() - 1);
    for (std::size_t i = 0; i < ends.size(); ++i) {
      const auto [a, b] = ends[i];
      graph.neighbors[fill[a]] = b;
      graph.lengths[fill[a]++] = lengths[i];
      graph.neighbors[fill[b]] = a;
      graph.lengths[fill[b]++] = lengths[i];
    }
  }
  result.face_count = t.face_vertex.size();
  result.positions = std::move(t.positions);
  result.location = std::move(t.location);
  if (!report(1.0)) return cancelled();
  return result;
}

}  // namespace bluedart::core
