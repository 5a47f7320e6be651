#include "bluedart/core/domain/refinement.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <functional>
#include <future>
#include <limits>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>

#include "common/large_array.h"
#include "common/parallel.h"
#include "common/random.h"
#include "domain/barycentric.h"
#include "domain/graph_assembly.h"
#include "domain/longest_edge_bisection.h"
#include "domain/morton_order.h"

namespace bluedart::core {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
// Edges per task of the parallel per-edge loops (a fixed size: the same chunks for any thread
// count, common/parallel.h).
constexpr std::size_t kEdgeChunk = 4096;

// A triangulation with explicit edges: face k-th edge joins its vertices k and k+1. Edges
// keep their first two faces inline; the further faces of non-manifold edges sit in `extra_`.
// Edge lengths are stored, not recomputed from positions, so that after intrinsic flips an
// edge is the straight path over the faces it crosses.
class Triangulation {
 public:
  detail::LargeVector<Eigen::Vector3d> positions;
  detail::LargeVector<SurfaceLocation> location;
  // Plain vectors (advised as huge pages in reserve()): the planar faces of the output are
  // these tables, compacted in place.
  std::vector<std::array<std::uint32_t, 3>> face_vertex;
  detail::LargeVector<std::array<std::uint32_t, 3>> face_edge;
  // Input face holding each face; kNone once a flip lays the face across an input edge.
  std::vector<FaceIndex> face_parent;
  detail::LargeVector<std::array<std::uint32_t, 2>> edge_vertex;
  detail::LargeVector<std::array<std::uint32_t, 2>> edge_face;
  detail::LargeVector<double> edge_length;
  // expected_vertex_count of the input at the bisection's h (set by the caller, read there).
  double expected_vertices = 1;

  // The input's triangulation, its edges those of `topology` (same ids), each edge's faces
  // in increasing face order, with room for `reserve_vertices` vertices (reserve()) taken
  // before the input is copied in, so that the arrays are not copied a second time. Built on
  // `threads` threads, in chunks that each write their own elements (the pages' first touch,
  // which zeroes them, is then shared too): an edge's faces are found from its first vertex
  // (the lower, topology.edges), whose faces the vertex-face table lists in increasing order,
  // and each vertex's location is its first face's corner.
  Triangulation(const TriangleMesh& mesh, const MeshTopology& topology,
                std::size_t reserve_vertices = 0, unsigned threads = 1) {
    reserve(std::max(reserve_vertices, mesh.positions.size()));
    const std::size_t vertex_count = mesh.positions.size();
    const std::size_t face_count = mesh.faces.size();
    const std::size_t edge_count = topology.edges.size();
    face_vertex.assign(mesh.faces.begin(), mesh.faces.end());
    face_parent.resize(face_count);
    face_edge.resize(face_count);
    detail::parallel_for(face_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t f = begin; f < end; ++f) {
        face_parent[f] = static_cast<FaceIndex>(f);
        face_edge[f] = {topology.face_edge[f * 3], topology.face_edge[f * 3 + 1],
                        topology.face_edge[f * 3 + 2]};
      }
    });
    positions.resize(vertex_count);
    detail::parallel_for(vertex_count, kEdgeChunk, threads,
                         [&](std::size_t begin, std::size_t end) {
                           std::copy(mesh.positions.begin() + begin, mesh.positions.begin() + end,
                                     positions.begin() + begin);
                         });
    edge_vertex.resize(edge_count);
    edge_face.resize(edge_count);
    edge_length.resize(edge_count);
    non_manifold_.resize(edge_count);
    detail::parallel_for(edge_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t e = begin; e < end; ++e) {
        const auto ends = topology.edges[e];
        edge_vertex[e] = ends;
        edge_length[e] = (positions[ends[0]] - positions[ends[1]]).norm();
        edge_face[e] = {kNone, kNone};
        non_manifold_[e] = 0;
      }
    });
    // Each chunk of vertices fills the faces of the edges whose first vertex it holds (no
    // other chunk writes them): a face's sides at vertex a whose other end is above a.
    location.resize(vertex_count);
    detail::parallel_for(
        vertex_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
          for (std::size_t v = begin; v < end; ++v) {
            const auto a = static_cast<VertexIndex>(v);
            const std::span<const FaceIndex> faces = topology.faces_of(a);
            SurfaceLocation at;
            for (const FaceIndex f : faces) {
              const auto& corners = mesh.faces[f];
              const int k = corners[0] == a ? 0 : corners[1] == a ? 1 : 2;
              if (f == faces.front()) {
                at.face = f;
                at.barycentric = Eigen::Vector3f::Zero();
                at.barycentric[k] = 1.0f;
              }
              // Side k joins corners k and k + 1, side k + 2 corners k + 2 and k.
              for (const int side : {k, (k + 2) % 3}) {
                const VertexIndex other = corners[side == k ? (k + 1) % 3 : side];
                if (other < a) continue;
                const std::uint32_t e = topology.face_edge[std::size_t{f} * 3 + side];
                if (edge_face[e][0] == kNone) {
                  edge_face[e][0] = f;
                } else if (edge_face[e][1] == kNone) {
                  edge_face[e][1] = f;
                } else {
                  non_manifold_[e] = 1;
                }
              }
            }
            location[v] = at;
          }
        });
    // The non-manifold edges' further faces, in edge then face order (few).
    for (std::uint32_t e = 0; e < edge_count; ++e) {
      if (!non_manifold_[e]) continue;
      int count = 0;
      for (const FaceIndex f : topology.faces_of(topology.edges[e][0])) {
        const std::uint32_t* sides = &topology.face_edge[std::size_t{f} * 3];
        if ((sides[0] == e || sides[1] == e || sides[2] == e) && count++ >= 2) {
          extra_[e].push_back(f);
        }
      }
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
    if (!non_manifold_[e]) return;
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

  // Drops the non-manifold edges' extra faces: is_interior_manifold and faces_of no longer
  // answer (the refinement's output steps, which read faces, edges and lengths alone).
  void release_non_manifold() {
    decltype(extra_)().swap(extra_);
    decltype(non_manifold_)().swap(non_manifold_);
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

  // Room for about `vertices` vertices (two faces and three edges each), so that the splits
  // do not copy the arrays as they grow. Untouched capacity costs address space, not memory.
  void reserve(std::size_t vertices) {
    positions.reserve(vertices);
    location.reserve(vertices);
    face_vertex.reserve(2 * vertices);
    face_edge.reserve(2 * vertices);
    face_parent.reserve(2 * vertices);
    detail::advise_huge_pages(face_vertex);
    detail::advise_huge_pages(face_parent);
    edge_vertex.reserve(3 * vertices);
    edge_face.reserve(3 * vertices);
    edge_length.reserve(3 * vertices);
    non_manifold_.reserve(3 * vertices);
  }

  // The longest edge of the faces of e (e itself on a tie).
  std::uint32_t longest_edge_around(std::uint32_t e, std::vector<std::uint32_t>& scratch) const {
    std::uint32_t longest = e;
    faces_of(e, scratch);
    for (const std::uint32_t f : scratch) {
      for (const std::uint32_t side : face_edge[f]) {
        if (edge_length[side] > edge_length[longest]) longest = side;
      }
    }
    return longest;
  }

  // The smallest of `face_target` (per input face) over the input faces of e's faces.
  double smallest_target(std::uint32_t e, std::span<const double> face_target) const {
    double target = std::numeric_limits<double>::infinity();
    for (const std::uint32_t f : edge_face[e]) {
      if (f != kNone) target = std::min(target, face_target[face_parent[f]]);
    }
    if (non_manifold_[e]) {
      if (const auto it = extra_.find(e); it != extra_.end()) {
        for (const std::uint32_t f : it->second) {
          target = std::min(target, face_target[face_parent[f]]);
        }
      }
    }
    return target;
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
  detail::LargeVector<char> non_manifold_;  // per edge: it has faces in extra_
};

// Edges longer than their target grouped by length over target, eight groups per octave.
// Taking from the largest non-empty group gives an edge within 2^(1/8) of the largest ratio in
// O(1); last in, first out within a group keeps consecutive splits next to each other on the
// surface and in memory (a heap would visit the surface in random order).
class LengthBuckets {
 public:
  // Group of an edge of this length over its target; -1 when it is at most 1.
  static int group_of(double ratio) {
    if (!(ratio > 1.0)) return -1;
    int exponent = 0;
    const double mantissa = std::frexp(ratio, &exponent);  // ratio = mantissa 2^exponent
    return (exponent - 1) * 8 + static_cast<int>((2.0 * mantissa - 1.0) * 8.0);
  }

  void push(double ratio, std::uint32_t e) {
    const int group = group_of(ratio);
    if (group < 0) return;
    if (static_cast<std::size_t>(group) >= groups_.size()) groups_.resize(group + 1);
    groups_[group].push_back(e);
    top_ = std::max(top_, group);
  }

  // An edge of the largest group whose ratio (`ratio_of(e)`) still puts it there, or kNone
  // when none is left. Entries of edges split since they were pushed are dropped on the way.
  template <class RatioOf>
  std::uint32_t pop(const RatioOf& ratio_of) {
    while (top_ >= 0) {
      std::vector<std::uint32_t>& group = groups_[top_];
      if (group.empty()) {
        --top_;
        continue;
      }
      const std::uint32_t e = group.back();
      group.pop_back();
      if (group_of(ratio_of(e)) == top_) return e;
    }
    return kNone;
  }

 private:
  std::vector<std::vector<std::uint32_t>> groups_;
  int top_ = -1;
};

// The quad of an interior edge ab with opposite vertices c (face f) and d (face g), laid out
// in the plane with a at the origin and b on the x axis, c above and d below.
struct UnfoldedQuad {
  std::uint32_t c_vertex = kNone;
  std::uint32_t d_vertex = kNone;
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
  quad.c_vertex = c.vertex;
  quad.d_vertex = d.vertex;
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

// Phase 1 of the refinement, and the analysis grid's and the remesh's whole refinement: bisects
// every edge of t longer than h (with `face_target`, per input face: longer than the smallest
// target of its faces' input faces), always the longest edge of its faces (longest-edge
// bisection, which keeps the smallest angles bounded away from zero), within max_vertices.
// `report` (optional) gets the fraction done; false stops it (returns false).
// About how many vertices bisecting `mesh` to edges of at most h gives: 2 |M| /
// (sqrt(3)/4 (0.75 h)^2) / 2 more than it has.
double expected_vertex_count(const TriangleMesh& mesh, double h, double area = 0) {
  if (!(area > 0)) area = surface_area(mesh);
  return std::max(1.0, static_cast<double>(mesh.positions.size()) +
                           area / (std::sqrt(3.0) / 4.0 * 0.5625 * h * h) / 2.0);
}

// The same with a target per input face: each face's share at its own target.
double expected_vertex_count(const TriangleMesh& mesh, std::span<const double> face_target) {
  double faces = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const double h = face_target[f];
    faces += face_area(mesh, static_cast<FaceIndex>(f)) / (std::sqrt(3.0) / 4.0 * 0.5625 * h * h);
  }
  return std::max(1.0, static_cast<double>(mesh.positions.size()) + faces / 2.0);
}

// The room Triangulation::reserve takes for the bisection: twice the expected vertices,
// within the budget.
std::size_t bisection_reserve(double expected_vertices, std::size_t max_vertices) {
  return static_cast<std::size_t>(
      std::min(2.0 * expected_vertices, static_cast<double>(max_vertices)));
}

bool bisect_long_edges(Triangulation& t, const TriangleMesh& mesh, double h,
                       std::span<const double> face_target, std::size_t max_vertices,
                       double dither_amount, std::uint64_t seed, unsigned threads,
                       const std::function<bool(double)>& report, std::size_t& splits,
                       bool& budget_limited) {
  const bool per_face = !face_target.empty();
  auto target_of = [&](std::uint32_t e) {
    return per_face ? t.smallest_target(e, face_target) : h;
  };
  splits = 0;
  budget_limited = false;
  const double expected_vertices = t.expected_vertices;
  const std::uint64_t dither_seed = seed ^ 0x7f4a7c159e3779b9ULL;
  detail::RandomEngine random(dither_seed);
  std::vector<std::uint32_t> touched;
  std::vector<std::uint32_t> scratch;
  auto split = [&](std::uint32_t e) {  // false: cancelled
    const double shift = dither_amount > 0 ? detail::symmetric_draw(random, dither_amount) : 0;
    t.split(e, 0.5 + shift, mesh, touched, scratch);
    ++splits;
    return splits % 8192 != 0 || !report ||
           report(static_cast<double>(t.positions.size()) / expected_vertices);
  };
  // Depth first when the budget should hold: each edge's longest-edge path is split where it
  // ends, then the edges that split made, so consecutive splits are neighbours on the
  // surface and in memory (the flips, the graph and the dart thrower walk neighbourhoods).
  bool fits = expected_vertices < 0.7 * static_cast<double>(max_vertices);
  const bool depth_first = fits;  // t is split from here on only if it is
  const std::size_t room = bisection_reserve(expected_vertices, max_vertices);
  t.reserve(room);
  if (fits) {
    // Each entry: an edge and the length it must not exceed, its own target or, for an edge
    // on the longest-edge path of one that must be cut, the smaller of that edge's and its own
    // (stored only with targets per face: h otherwise).
    std::vector<std::uint32_t> stack;
    std::vector<double> stack_target;
    auto push = [&](std::uint32_t e, double target) {
      stack.push_back(e);
      if (per_face) stack_target.push_back(target);
    };
    auto pop = [&] {
      stack.pop_back();
      if (per_face) stack_target.pop_back();
    };
    for (std::uint32_t e = static_cast<std::uint32_t>(t.edge_length.size()); e-- > 0;) {
      const double target = target_of(e);
      if (t.edge_length[e] > target) push(e, target);
    }
    while (!stack.empty()) {
      const std::uint32_t e = stack.back();
      const double target = per_face ? stack_target.back() : h;
      if (!(t.edge_length[e] > target)) {
        pop();
        continue;
      }
      const std::uint32_t longest = t.longest_edge_around(e, scratch);
      if (longest != e) {  // split the longer edge first; e is looked at again after
        push(longest, std::min(target, target_of(longest)));
        continue;
      }
      pop();
      // Each split adds one vertex; a non-manifold edge adds no more.
      if (t.positions.size() + 1 > max_vertices) {
        fits = false;
        break;
      }
      if (!split(e)) return false;
      for (const std::uint32_t edge : touched) {
        const double edge_target = target_of(edge);
        if (t.edge_length[edge] > edge_target) push(edge, edge_target);
      }
    }
  }
  if (!fits) {
    // The budget binds: start again, longest edge first over the whole mesh (to within 9%),
    // so that where it stops every edge left is at most 1.09 times the last length split
    // (with targets per face: by length over target).
    // When the depth-first pass ran, the input's triangulation again from the input's tables
    // (the caller's may be released by now: the same tables); otherwise t is still it.
    if (depth_first) {
      t = Triangulation(mesh, build_topology(mesh, threads), room, threads);
      t.expected_vertices = expected_vertices;
    }
    splits = 0;
    random.seed(dither_seed);
    const double inverse_h = 1.0 / h;
    auto ratio_of = [&](std::uint32_t e) {
      return per_face ? t.edge_length[e] / target_of(e) : t.edge_length[e] * inverse_h;
    };
    LengthBuckets queue;
    for (std::uint32_t e = 0; e < t.edge_length.size(); ++e) queue.push(ratio_of(e), e);
    for (std::uint32_t e = queue.pop(ratio_of); e != kNone; e = queue.pop(ratio_of)) {
      if (t.positions.size() + 1 > max_vertices) {
        budget_limited = true;
        break;
      }
      if (!split(e)) return false;
      for (const std::uint32_t edge : touched) queue.push(ratio_of(edge), edge);
    }
  }
  return true;
}

// What the flips find when they look at an interior edge e: not to flip (kSkip: not an
// interior manifold edge, across input faces when flips stay within them, or no valid quad),
// locally Delaunay (kKeep, with its unfolded diagonal where the quad is convex), or to flip.
enum class EdgeVerdict : std::uint8_t { kSkip, kKeep, kFlip };

// The verdict on e; `diagonal_length` gets the length of e's unfolded diagonal: the straight
// path between the opposite vertices over its two triangles, where it crosses e (0: none).
EdgeVerdict judge_edge(const Triangulation& t, std::uint32_t e, bool within_input_faces,
                       UnfoldedQuad& quad, float& diagonal_length) {
  diagonal_length = 0;
  if (!t.is_interior_manifold(e)) return EdgeVerdict::kSkip;
  if (within_input_faces && t.face_parent[t.edge_face[e][0]] != t.face_parent[t.edge_face[e][1]]) {
    return EdgeVerdict::kSkip;
  }
  quad = unfold(t, e);
  if (!quad.valid) return EdgeVerdict::kSkip;
  const double at = crossing(quad);
  const bool convex = at > 1e-9 && at < 1 - 1e-9;
  // Locally Delaunay: the opposite angles sum to at most pi, cot(c) + cot(d) >= 0.
  if (apex_cotangent(quad.c, quad.length_ab) + apex_cotangent(quad.d, quad.length_ab) >= -1e-9) {
    if (convex) {
      diagonal_length = static_cast<float>((quad.c - quad.d).norm());
    }
    return EdgeVerdict::kKeep;
  }
  return convex ? EdgeVerdict::kFlip : EdgeVerdict::kSkip;  // not convex: rounding
}

// Phase 2 of the refinement: Lawson flips towards Delaunay. An interior edge whose opposite
// angles sum past pi is replaced by the other diagonal of its two triangles laid flat (always
// possible for such an edge); the four sides are then looked at again. Terminates (each flip
// lowers the Dirichlet energy); the cap only guards against rounding loops. With
// `within_input_faces` only edges between two faces of one input face flip (planar pairs: the
// faces stay flat triangles of the input, as the analysis grid needs); otherwise every
// interior edge may, intrinsically. With `diagonal_length`, the length of each edge's unfolded
// diagonal (0: none) is recorded there when the flips last look at it (its ends are then the
// vertices opposite the edge in its two faces as the flips leave them: a later change to
// either face has the edge looked at again), and `queued` ends 1 for an edge they never
// finished with (its diagonal not known). Its initial stack is a cursor over the edges, not a
// stored list.
// The first look at every edge is made beforehand on `threads` threads, on the triangulation
// as it is: the sequential loop reuses that verdict for an edge whose two faces no flip has
// touched yet (the state it was judged on), so the flips are the same for any thread count.
// `report` (optional) gets the fraction done; false stops it (returns false).
bool flip_to_delaunay(Triangulation& t, bool within_input_faces, unsigned threads,
                      const std::function<bool(double)>& report, detail::LargeVector<char>& queued,
                      detail::LargeVector<float>* diagonal_length, std::size_t& flips) {
  auto record = [&](std::uint32_t e, float length) {
    if (diagonal_length) (*diagonal_length)[e] = length;
  };
  flips = 0;
  const std::size_t edge_count = t.edge_length.size();
  detail::LargeVector<EdgeVerdict> first_verdict(edge_count);
  detail::parallel_for(edge_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
    UnfoldedQuad quad;
    float found = 0;
    for (std::size_t e = begin; e < end; ++e) {
      first_verdict[e] =
          judge_edge(t, static_cast<std::uint32_t>(e), within_input_faces, quad, found);
      record(static_cast<std::uint32_t>(e), found);
      queued[e] = t.is_interior_manifold(static_cast<std::uint32_t>(e)) ? 1 : 0;
    }
  });
  detail::LargeVector<char> face_touched(t.face_vertex.size());  // changed by a flip
  detail::parallel_for(face_touched.size(), kEdgeChunk, threads,
                       [&](std::size_t begin, std::size_t end) {
                         std::fill(face_touched.begin() + begin, face_touched.begin() + end, 0);
                       });
  // A stack: every interior edge at first, the lowest at the bottom, then the sides of each
  // flip on top. Its first part is not stored: it is the interior edges below `initial`
  // (each still queued: a queued edge is not pushed again, and flips keep the interior edges
  // interior), taken from the highest down once the stored part is empty.
  std::size_t initial = edge_count;
  std::vector<std::uint32_t> stack;
  const std::size_t flip_cap = 50 * edge_count + 1000;
  std::size_t visits = 0;
  UnfoldedQuad quad;
  float found = 0;
  while (flips < flip_cap) {
    std::uint32_t e = kNone;
    if (!stack.empty()) {
      e = stack.back();
      stack.pop_back();
    } else {
      while (initial > 0 && !queued[initial - 1]) --initial;
      if (initial == 0) break;
      e = static_cast<std::uint32_t>(--initial);
    }
    queued[e] = 0;
    if (++visits % 65536 == 0 && report &&
        !report(std::min(1.0, static_cast<double>(visits) / (2.0 * edge_count)))) {
      return false;
    }
    // The faces of an interior edge; a flip that changes either marks it touched.
    const auto& faces = t.edge_face[e];
    const bool untouched = (faces[0] == kNone || !face_touched[faces[0]]) &&
                           (faces[1] == kNone || !face_touched[faces[1]]);
    if (untouched && first_verdict[e] != EdgeVerdict::kFlip) continue;  // recorded beforehand
    const EdgeVerdict verdict = judge_edge(t, e, within_input_faces, quad, found);
    record(e, found);
    if (verdict != EdgeVerdict::kFlip) continue;
    const std::uint32_t f = t.edge_face[e][0];
    const std::uint32_t g = t.edge_face[e][1];
    const std::uint32_t c = quad.c_vertex;  // apex in f
    const std::uint32_t d = quad.d_vertex;  // apex in g
    // f runs x -> y along the edge, (x, y, c); g is (y, x, d) when the winding agrees.
    const int k = t.slot_of(f, e);
    const std::uint32_t x = t.face_vertex[f][k];
    const std::uint32_t y = t.face_vertex[f][(k + 1) % 3];
    const std::uint32_t edge_xc = t.edge_in(f, x, c);
    const std::uint32_t edge_yc = t.edge_in(f, y, c);
    const std::uint32_t edge_xd = t.edge_in(g, x, d);
    const std::uint32_t edge_yd = t.edge_in(g, y, d);
    // f becomes (x, d, c), g becomes (d, y, c): the winding is kept; the new edge is dc.
    t.face_vertex[f] = {x, d, c};
    t.face_edge[f] = {edge_xd, e, edge_xc};
    t.face_vertex[g] = {d, y, c};
    t.face_edge[g] = {edge_yd, edge_yc, e};
    t.replace_face(edge_xd, g, f);
    t.replace_face(edge_yc, f, g);
    t.edge_vertex[e] = {std::min(c, d), std::max(c, d)};
    t.edge_length[e] = (quad.c - quad.d).norm();
    if (t.face_parent[f] != t.face_parent[g]) {
      // The new faces lie across an input edge: no one input face holds them.
      t.face_parent[f] = kNone;
      t.face_parent[g] = kNone;
    }
    // The edge xy it replaced: x is the new edge's apex in f, y in g.
    record(e, static_cast<float>(quad.length_ab));
    face_touched[f] = 1;
    face_touched[g] = 1;
    ++flips;
    for (const std::uint32_t side : {edge_xc, edge_yc, edge_xd, edge_yd}) {
      if (!queued[side]) {
        queued[side] = 1;
        stack.push_back(side);
      }
    }
  }
  return true;
}

std::unexpected<Error> cancelled() {
  return make_error(ErrorCode::kCancelled, "refinement cancelled by the caller");
}

Result<void> validate_refinement(const RefinementOptions& options) {
  if (!(options.max_edge_length > 0) || !std::isfinite(options.max_edge_length)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'max_edge_length' = " + std::to_string(options.max_edge_length) +
                          " must be a positive length");
  }
  if (options.max_vertices < 3 || options.max_vertices >= (std::size_t{1} << 31)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'max_vertices' = " + std::to_string(options.max_vertices) +
                          " is out of range [3, 2^31)");
  }
  if (!(options.surface_area >= 0) || !std::isfinite(options.surface_area)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'surface_area' = " + std::to_string(options.surface_area) +
                          " must be a finite area >= 0");
  }
  if (!(options.dither_amount >= 0 && options.dither_amount < 0.5)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'dither_amount' = " + std::to_string(options.dither_amount) +
                          " is out of range [0, 0.5)");
  }
  return {};
}

// The input's triangulation with room for the bisection of `options`.
Triangulation input_triangulation(const TriangleMesh& mesh, const MeshTopology& topology,
                                  const RefinementOptions& options) {
  const double expected_vertices =
      expected_vertex_count(mesh, options.max_edge_length, options.surface_area);
  // What the caller freed before (sample(): the input's features' scratch) goes back first.
  detail::release_free_heap();
  Triangulation t(mesh, topology, bisection_reserve(expected_vertices, options.max_vertices),
                  detail::resolve_threads(options.threads));
  t.expected_vertices = expected_vertices;
  return t;
}

Result<SamplingDomain> refine(Triangulation& t, const TriangleMesh& mesh,
                              const RefinementOptions& options);

}  // namespace

Result<SamplingDomain> refine_domain(const TriangleMesh& mesh, const RefinementOptions& options) {
  return refine_domain(mesh, build_topology(mesh, detail::resolve_threads(options.threads)),
                       options);
}

Result<SamplingDomain> refine_domain(const TriangleMesh& mesh, const MeshTopology& topology,
                                     const RefinementOptions& options) {
  if (auto valid = validate_refinement(options); !valid) return std::unexpected(valid.error());
  Triangulation t = input_triangulation(mesh, topology, options);
  return refine(t, mesh, options);
}

Result<SamplingDomain> refine_domain(const TriangleMesh& mesh,
                                     std::shared_ptr<const MeshTopology> topology,
                                     const RefinementOptions& options) {
  if (auto valid = validate_refinement(options); !valid) return std::unexpected(valid.error());
  Triangulation t = input_triangulation(mesh, *topology, options);
  topology.reset();  // freed before the peak, unless the caller holds it too
  detail::release_free_heap();
  return refine(t, mesh, options);
}

namespace {

Result<SamplingDomain> refine(Triangulation& t, const TriangleMesh& mesh,
                              const RefinementOptions& options) {
  auto report = [&](double fraction) {
    return !options.progress || options.progress(std::clamp(fraction, 0.0, 1.0));
  };
  const unsigned threads = detail::resolve_threads(options.threads);
  SamplingDomain result;
  result.stats.kind = DomainKind::kRefined;
  // Phase 1 takes the first 80% of the progress.
  const bool finished = bisect_long_edges(
      t, mesh, options.max_edge_length, {}, options.max_vertices, options.dither_amount,
      options.seed, threads, [&](double fraction) { return report(0.8 * fraction); },
      result.stats.splits, result.stats.budget_limited);
  if (!finished) return cancelled();
  for (const double length : t.edge_length) {
    result.stats.max_edge_length = std::max(result.stats.max_edge_length, length);
  }
  if (!report(0.8)) return cancelled();

  // What the input's features freed on their thread meanwhile (sample()) goes back too.
  detail::release_free_heap();

  // The input's vertices are the first of the triangulation's and keep the caller's positions
  // (the mesh holds them until the end): only the splits' are kept until M_sub's positions
  // are written, last, so that the flips and the graph do not hold a second copy of them.
  const std::size_t input_vertex_count = mesh.positions.size();
  detail::LargeVector<Eigen::Vector3d> split_positions(t.positions.size() - input_vertex_count);
  std::copy(t.positions.begin() + input_vertex_count, t.positions.end(), split_positions.begin());
  decltype(t.positions)().swap(t.positions);

  // Phase 2: intrinsic Delaunay flips. Each edge's unfolded diagonal is recorded when the
  // flips last look at it (a later change to its two triangles queues it again), so the graph
  // below need not unfold it once more.
  const std::size_t edge_count = t.edge_length.size();
  // The flips leave the vertices where they are: their new numbering is found meanwhile.
  std::future<std::vector<std::uint32_t>> numbering = std::async(
      std::launch::async,
      [&mesh, &split_positions] { return detail::morton_order(mesh.positions, split_positions); });
  // Written in full by the flips (their first look at every edge); without flips every
  // diagonal is unknown.
  const bool use_diagonals = options.unfolded_edges;
  detail::LargeVector<char> queued(edge_count);  // diagonal not known yet
  detail::LargeVector<float> diagonal_length(edge_count);
  if (!options.delaunay_flips) {
    std::fill(queued.begin(), queued.end(), char{1});
    std::fill(diagonal_length.begin(), diagonal_length.end(), 0.0f);
  }
  if (options.delaunay_flips &&
      !flip_to_delaunay(
          t, false, threads, [&](double fraction) { return report(0.8 + 0.15 * fraction); }, queued,
          &diagonal_length, result.stats.flips)) {
    return cancelled();
  }
  if (!report(0.95)) return cancelled();

  // The graph: every edge, and with unfolded edges the other diagonal of each interior
  // edge's two triangles where it crosses the edge (a straight path over both).
  if (use_diagonals) {
    for (std::uint32_t e = 0; e < edge_count; ++e) {
      if (!queued[e]) continue;
      diagonal_length[e] = 0.0f;
      if (!t.is_interior_manifold(e)) continue;
      const UnfoldedQuad quad = unfold(t, e);
      if (!quad.valid) continue;
      const double at = crossing(quad);
      if (!(at > 1e-9 && at < 1 - 1e-9)) continue;
      diagonal_length[e] = static_cast<float>((quad.c - quad.d).norm());
    }
  }
  decltype(queued)().swap(queued);
  // A diagonal joins the vertices opposite its edge in the edge's two faces as the flips left
  // them: written over the edges' faces, which are read no more (the faces' edges are), so
  // that the diagonals' ends take no table of their own.
  auto has_diagonal = [&](std::size_t e) { return use_diagonals && diagonal_length[e] > 0; };
  detail::parallel_for(edge_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t e = begin; e < end; ++e) {
      if (!has_diagonal(e)) continue;
      const auto edge = static_cast<std::uint32_t>(e);
      t.edge_face[e] = {t.opposite(t.edge_face[e][0], edge), t.opposite(t.edge_face[e][1], edge)};
    }
  });
  detail::LargeVector<std::array<std::uint32_t, 2>>& diagonal_ends = t.edge_face;
  t.release_non_manifold();
  std::vector<std::uint32_t> new_index = numbering.get();
  const std::size_t vertex_count = new_index.size();
  // The output in Morton order, each triangulation table released as soon as the output no
  // longer needs it.
  result.location.resize(vertex_count);
  detail::parallel_for(vertex_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) result.location[new_index[v]] = t.location[v];
  });
  decltype(t.location)().swap(t.location);
  // Face areas (Heron's formula on the intrinsic edge lengths) and longest sides, in chunks
  // of faces.
  const std::size_t face_count = t.face_vertex.size();
  detail::LargeVector<float> area_third(face_count);  // a third of each face's area
  std::vector<float> longest_side(face_count);
  detail::parallel_for(face_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      const auto& sides = t.face_edge[f];
      const double a = t.edge_length[sides[0]];
      const double b = t.edge_length[sides[1]];
      const double c = t.edge_length[sides[2]];
      const double s = 0.5 * (a + b + c);
      const double area = std::sqrt(std::max(0.0, s * (s - a) * (s - b) * (s - c)));
      area_third[f] = static_cast<float>(area / 3.0);
      longest_side[f] = static_cast<float>(std::max({a, b, c}));
    }
  });
  decltype(t.face_edge)().swap(t.face_edge);
  // Each vertex's area: its faces' thirds added in face order (the same float sums for any
  // thread count), in the triangulation's numbering, where faces and their corners are near
  // in memory, then moved to the output's.
  {
    detail::LargeVector<float> vertex_area(vertex_count, 0.0f);
    for (std::size_t f = 0; f < face_count; ++f) {
      for (const std::uint32_t v : t.face_vertex[f]) vertex_area[v] += area_third[f];
    }
    decltype(area_third)().swap(area_third);
    result.vertex_area.resize(vertex_count);
    detail::parallel_for(vertex_count, kEdgeChunk, threads,
                         [&](std::size_t begin, std::size_t end) {
                           for (std::size_t v = begin; v < end; ++v) {
                             result.vertex_area[new_index[v]] = vertex_area[v];
                           }
                         });
  }
  // The planar faces, in face order, their corners in the output's numbering: compacted in
  // place, so that the triangulation's face tables become the output's (no second copy).
  std::size_t planar = 0;
  for (std::size_t f = 0; f < face_count; ++f) {
    if (t.face_parent[f] == kNone) continue;
    const std::array<std::uint32_t, 3> corners = t.face_vertex[f];
    t.face_vertex[planar] = {new_index[corners[0]], new_index[corners[1]], new_index[corners[2]]};
    t.face_parent[planar] = t.face_parent[f];
    longest_side[planar++] = longest_side[f];
  }
  // The faces a flip laid across an input edge leave their written tail resident: copied
  // out to the planar count here, below the graph's peak, which then does not hold them.
  t.face_vertex.resize(planar);
  t.face_parent.resize(planar);
  longest_side.resize(planar);
  t.face_vertex.shrink_to_fit();
  t.face_parent.shrink_to_fit();
  longest_side.shrink_to_fit();
  result.planar_faces = std::move(t.face_vertex);
  result.planar_face_input = std::move(t.face_parent);
  result.planar_face_longest_side = std::move(longest_side);
  result.stats.face_count = face_count;
  // The graph last: every edge, and with unfolded edges each interior edge's diagonal.
  // Slot 2e is edge e, slot 2e + 1 its diagonal (the order graph_from_edges would emit them).
  // Its input is made as small as each step allows (slot_rows in graph_assembly.h): the ends
  // in M_sub's numbering in place and the lengths as the floats the graph stores; the ends
  // are dropped once the rows hold slots, the lengths once the graph has them, and the far
  // ends are then found from the rows themselves.
  detail::LargeVector<float> edge_length(edge_count);
  detail::parallel_for(edge_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t e = begin; e < end; ++e) {
      edge_length[e] = static_cast<float>(t.edge_length[e]);
      t.edge_vertex[e] = {new_index[t.edge_vertex[e][0]], new_index[t.edge_vertex[e][1]]};
      if (has_diagonal(e)) {
        diagonal_ends[e] = {new_index[diagonal_ends[e][0]], new_index[diagonal_ends[e][1]]};
      }
    }
  });
  decltype(t.edge_length)().swap(t.edge_length);
  result.graph = detail::slot_rows(vertex_count, 2 * edge_count, threads,
                                   [&](std::size_t slot) -> detail::SlotEnds {
                                     const std::size_t e = slot / 2;
                                     if (slot % 2 == 0)
                                       return {t.edge_vertex[e][0], t.edge_vertex[e][1], true};
                                     if (!has_diagonal(e)) return {};
                                     return {diagonal_ends[e][0], diagonal_ends[e][1], true};
                                   });
  decltype(t.edge_vertex)().swap(t.edge_vertex);
  decltype(t.edge_face)().swap(t.edge_face);  // the diagonals' ends
  detail::release_free_heap();
  detail::fill_slot_lengths(result.graph, threads, [&](std::uint32_t slot) {
    return slot % 2 == 0 ? edge_length[slot / 2] : diagonal_length[slot / 2];
  });
  decltype(edge_length)().swap(edge_length);
  decltype(diagonal_length)().swap(diagonal_length);
  detail::resolve_slot_ends(result.graph, 2 * edge_count, threads);
  // M_sub's positions: the input's vertices from the caller's mesh, then the splits'.
  result.positions.resize(vertex_count);
  detail::parallel_for(vertex_count, kEdgeChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      result.positions[new_index[v]] =
          v < input_vertex_count ? mesh.positions[v] : split_positions[v - input_vertex_count];
    }
  });
  decltype(split_positions)().swap(split_positions);
  decltype(new_index)().swap(new_index);
  result.stats.vertex_count = result.positions.size();
  if (!report(1.0)) return cancelled();
  return result;
}

}  // namespace

namespace detail {

SubdividedMesh bisect_longest_edges(const TriangleMesh& mesh, const BisectionOptions& options) {
  const MeshTopology topology = build_topology(mesh);
  const std::span<const double> face_target = options.face_max_edge_length;
  assert(face_target.empty() || face_target.size() == mesh.faces.size());
  const double expected_vertices = face_target.empty()
                                       ? expected_vertex_count(mesh, options.max_edge_length)
                                       : expected_vertex_count(mesh, face_target);
  Triangulation t(
      mesh, topology,
      bisection_reserve(expected_vertices, std::clamp<std::size_t>(options.max_vertices, 3,
                                                                   (std::size_t{1} << 31) - 1)));
  t.expected_vertices = expected_vertices;
  SubdividedMesh out;
  std::size_t splits = 0;
  bisect_long_edges(t, mesh, options.max_edge_length, face_target,
                    std::clamp<std::size_t>(options.max_vertices, 3, (std::size_t{1} << 31) - 1),
                    options.dither_amount, options.seed, 1, {}, splits, out.budget_limited);
  detail::LargeVector<char> queued(t.edge_length.size(), 1);
  std::size_t flips = 0;
  flip_to_delaunay(t, true, 1, {}, queued, nullptr, flips);
  out.mesh.positions.assign(t.positions.begin(), t.positions.end());
  out.mesh.faces.assign(t.face_vertex.begin(), t.face_vertex.end());
  out.parent_face.assign(t.face_parent.begin(), t.face_parent.end());
  return out;
}

}  // namespace detail
}  // namespace bluedart::core
