#include "bluedart/core/spectrum.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "bluedart/core/domain/surface_graph.h"
#include "domain/longest_edge_bisection.h"
#include "domain/morton_order.h"
#include "domain/unfolded_graph.h"

namespace bluedart::core {
namespace {

using Clock = std::chrono::steady_clock;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

double elapsed_ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string format_number(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

// Closest point on triangle abc to p (Voronoi-region walk of the vertex, edge and face
// regions).
Vector3d closest_point_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                   const Vector3d& c) {
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double denominator = d1 - d3;
    return denominator > 0 ? Vector3d(a + (d1 / denominator) * ab) : a;
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double denominator = d2 - d6;
    return denominator > 0 ? Vector3d(a + (d2 / denominator) * ac) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double denominator = (d4 - d3) + (d5 - d6);
    return denominator > 0 ? Vector3d(b + ((d4 - d3) / denominator) * (c - b)) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) return a;
  return a + ab * (vb / sum) + ac * (vc / sum);
}

// Sparse uniform grid over the faces of a mesh: (cell key, face) pairs sorted by key. Cell
// size is the smallest power-of-two multiple of the mean edge length for which the faces'
// bounding boxes cover at most about 8 cells each, so long thin faces do not blow it up.
class FaceGrid {
 public:
  FaceGrid(const TriangleMesh& mesh, double mean_edge) : mesh_(&mesh) {
    const BoundingBox box = bounding_box(mesh);
    origin_ = box.min;
    const std::size_t budget = 8 * mesh.faces.size() + 100'000;
    cell_size_ = std::max(mean_edge, box.diagonal() * 1e-6);
    if (!(cell_size_ > 0)) cell_size_ = 1;
    while (count_entries() > budget) cell_size_ *= 2;
    entries_.reserve(count_entries());
    for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
      const auto [low, high] = face_cells(f);
      for (std::int64_t x = low[0]; x <= high[0]; ++x)
        for (std::int64_t y = low[1]; y <= high[1]; ++y)
          for (std::int64_t z = low[2]; z <= high[2]; ++z) entries_.push_back({key(x, y, z), f});
    }
    std::sort(entries_.begin(), entries_.end());
  }

  // Calls visit(face) for every face whose cells meet the box [p - radius, p + radius].
  template <class Visitor>
  void query(const Vector3d& p, double radius, Visitor&& visit) const {
    const auto low = cell_of(p - Vector3d::Constant(radius));
    const auto high = cell_of(p + Vector3d::Constant(radius));
    for (std::int64_t x = low[0]; x <= high[0]; ++x)
      for (std::int64_t y = low[1]; y <= high[1]; ++y)
        for (std::int64_t z = low[2]; z <= high[2]; ++z) {
          const std::uint64_t k = key(x, y, z);
          auto it = std::lower_bound(entries_.begin(), entries_.end(),
                                     std::pair<std::uint64_t, FaceIndex>{k, 0});
          for (; it != entries_.end() && it->first == k; ++it) visit(it->second);
        }
  }

 private:
  std::array<std::int64_t, 3> cell_of(const Vector3d& p) const {
    std::array<std::int64_t, 3> cell{};
    for (int k = 0; k < 3; ++k) {
      const double t = std::floor((p[k] - origin_[k]) / cell_size_);
      cell[k] = static_cast<std::int64_t>(std::clamp(t, -1.0, double(kMaxCell)));
    }
    return cell;
  }
  std::pair<std::array<std::int64_t, 3>, std::array<std::int64_t, 3>> face_cells(
      FaceIndex f) const {
    const auto& face = mesh_->faces[f];
    Vector3d low = mesh_->positions[face[0]];
    Vector3d high = low;
    for (int k = 1; k < 3; ++k) {
      low = low.cwiseMin(mesh_->positions[face[k]]);
      high = high.cwiseMax(mesh_->positions[face[k]]);
    }
    return {cell_of(low), cell_of(high)};
  }
  std::size_t count_entries() const {
    std::size_t total = 0;
    for (FaceIndex f = 0; f < mesh_->faces.size(); ++f) {
      const auto [low, high] = face_cells(f);
      total += std::size_t(high[0] - low[0] + 1) * std::size_t(high[1] - low[1] + 1) *
               std::size_t(high[2] - low[2] + 1);
    }
    return total;
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (std::uint64_t(x + 1) << 42) | (std::uint64_t(y + 1) << 21) | std::uint64_t(z + 1);
  }
  static constexpr std::int64_t kMaxCell = (std::int64_t{1} << 21) - 3;

  const TriangleMesh* mesh_;
  Vector3d origin_;
  double cell_size_ = 1;
  std::vector<std::pair<std::uint64_t, FaceIndex>> entries_;
};

// The edge graph of M_sub with neighbours and lengths side by side, and a truncated
// Dijkstra over it with a 4-ary heap: the same search as DijkstraSearch, laid out for the
// hundreds of thousands of small searches of an analysis.
struct CompactGraph {
  struct Edge {
    std::uint32_t to;
    float length;
  };
  std::vector<std::uint32_t> offsets;
  std::vector<Edge> edges;
  std::size_t vertex_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

// The analysis graph of `mesh`: its mesh edges and, with `unfolded`, the unfolded edges
// (unfolded_graph.h), neighbours and lengths side by side.
CompactGraph analysis_graph(const TriangleMesh& mesh, bool unfolded) {
  CompactGraph out;
  out.offsets.resize(mesh.positions.size() + 1);
  out.offsets[0] = 0;
  out.edges.reserve((unfolded ? 6 : 3) * mesh.faces.size() + 16);
  detail::build_graph_rows(mesh, unfolded, [&](std::uint32_t v, std::span<const detail::RowEdge> row) {
    for (const detail::RowEdge& edge : row) out.edges.push_back({edge.to, edge.length});
    out.offsets[v + 1] = static_cast<std::uint32_t>(out.edges.size());
  });
  return out;
}

class Search {
 public:
  explicit Search(const CompactGraph& graph) : graph_(&graph), state_(graph.vertex_count()) {}

  // Settles vertices in increasing distance from `sources` up to `max_distance`, calling
  // visit(vertex, distance); visit returns false to stop.
  template <class Visitor>
  void run(std::span<const SearchSource> sources, float max_distance, Visitor&& visit) {
    if (++generation_ == 0) {
      for (State& state : state_) state.stamp = 0;
      generation_ = 1;
    }
    heap_.clear();
    for (const SearchSource& source : sources) relax(source.vertex, source.distance, max_distance);
    const std::uint32_t* offsets = graph_->offsets.data();
    const CompactGraph::Edge* edges = graph_->edges.data();
    while (!heap_.empty()) {
      const Entry top = pop();
      if (top.distance > state_[top.vertex].distance) continue;  // stale
      if (!visit(top.vertex, top.distance)) return;
      for (std::uint32_t e = offsets[top.vertex]; e < offsets[top.vertex + 1]; ++e) {
        relax(edges[e].to, top.distance + edges[e].length, max_distance);
      }
    }
  }

 private:
  struct State {
    float distance = 0;
    std::uint32_t stamp = 0;
  };
  struct Entry {
    float distance;
    std::uint32_t vertex;
  };
  void relax(std::uint32_t vertex, float distance, float max_distance) {
    if (distance > max_distance) return;
    State& state = state_[vertex];
    if (state.stamp == generation_ && !(distance < state.distance)) return;
    state.stamp = generation_;
    state.distance = distance;
    push({distance, vertex});
  }
  void push(Entry entry) {
    std::size_t i = heap_.size();
    heap_.push_back(entry);
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (heap_[parent].distance <= entry.distance) break;
      heap_[i] = heap_[parent];
      i = parent;
    }
    heap_[i] = entry;
  }
  Entry pop() {
    const Entry top = heap_.front();
    const Entry last = heap_.back();
    heap_.pop_back();
    const std::size_t size = heap_.size();
    if (size == 0) return top;
    std::size_t i = 0;
    for (;;) {
      const std::size_t first = 4 * i + 1;
      if (first >= size) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, size);
      for (std::size_t c = first + 1; c < end; ++c) {
        if (heap_[c].distance < heap_[best].distance) best = c;
      }
      if (!(heap_[best].distance < last.distance)) break;
      heap_[i] = heap_[best];
      i = best;
    }
    heap_[i] = last;
    return top;
  }

  const CompactGraph* graph_;
  std::vector<State> state_;
  std::vector<Entry> heap_;
  std::uint32_t generation_ = 0;
};

// Exact graph distances from a few sources to every vertex within a bound, without a heap:
// tentative distances are kept in buckets of width `width` and the buckets are emptied in
// order. A vertex whose distance drops again after it was expanded is expanded again, so the
// result is the exact shortest-path distance (label correcting; with a width no longer than the
// shortest edge every vertex would be expanded once, as in Dinitz's algorithm). Labels never
// drop below the bucket being emptied, so no emptied bucket is refilled. Compared with the
// 4-ary heap of Search this removes the sift-downs that dominated the per-point searches.
class BucketSearch {
 public:
  BucketSearch(const CompactGraph& graph, float width)
      : graph_(&graph), state_(graph.vertex_count()), width_(width) {}

  // Distances up to `max_distance` (inclusive); reached() lists the vertices within it.
  void run(std::span<const SearchSource> sources, float max_distance) {
    if (++generation_ == 0) {
      for (State& state : state_) state.stamp = 0;
      generation_ = 1;
    }
    reached_.clear();
    max_distance_ = max_distance;
    const float count = std::floor(max_distance / width_) + 1.0f;
    bucket_count_ = std::isfinite(count) && count < float(kMaxBuckets)
                        ? static_cast<std::size_t>(count)
                        : kMaxBuckets;
    scale_ = float(bucket_count_) / std::max(max_distance, width_);
    if (buckets_.size() < bucket_count_) buckets_.resize(bucket_count_);
    for (const SearchSource& source : sources) relax(source.vertex, source.distance, 0);
    const std::uint32_t* offsets = graph_->offsets.data();
    const CompactGraph::Edge* edges = graph_->edges.data();
    for (std::size_t b = 0; b < bucket_count_; ++b) {
      std::vector<std::uint32_t>& bucket = buckets_[b];
      for (std::size_t k = 0; k < bucket.size(); ++k) {  // grows while it is emptied
        const std::uint32_t v = bucket[k];
        State& state = state_[v];
        if (state.expanded == state.distance) continue;  // stale or already done
        state.expanded = state.distance;
        const float base = state.distance;
        for (std::uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
          relax(edges[e].to, base + edges[e].length, b);
        }
      }
      bucket.clear();
    }
  }
  const std::vector<std::uint32_t>& reached() const { return reached_; }
  float distance(std::uint32_t v) const { return state_[v].distance; }

 private:
  static constexpr std::size_t kMaxBuckets = 4096;
  struct State {
    float distance = 0;
    float expanded = 0;
    std::uint32_t stamp = 0;
  };
  void relax(std::uint32_t vertex, float distance, std::size_t current) {
    if (!(distance <= max_distance_)) return;
    State& state = state_[vertex];
    if (state.stamp != generation_) {
      state.stamp = generation_;
      state.expanded = std::numeric_limits<float>::infinity();
      reached_.push_back(vertex);
    } else if (!(distance < state.distance)) {
      return;
    }
    state.distance = distance;
    // Never below `current` (float rounding of the product aside).
    const std::size_t b = std::min(bucket_count_ - 1,
                                   std::max(current, static_cast<std::size_t>(distance * scale_)));
    buckets_[b].push_back(vertex);
  }

  const CompactGraph* graph_;
  std::vector<State> state_;
  std::vector<std::vector<std::uint32_t>> buckets_;
  std::vector<std::uint32_t> reached_;
  float width_;
  float max_distance_ = 0;
  float scale_ = 1;
  std::size_t bucket_count_ = 0;
  std::uint32_t generation_ = 0;
};

// Everything built once per analyze() call and shared by the runs.
struct Prepared {
  TriangleMesh mesh;              // checked input M
  double area = 0;
  double diagonal = 0;
  std::size_t components = 0;
  SubdividedMesh sub;             // dithered M_sub
  CompactGraph graph;
  float shortest_edge = 0;        // of graph, the bucket width of the per-point searches
  // Position and barycentric area of each M_sub vertex, side by side for the searches.
  struct VertexRecord {
    Vector3d position;
    double area = 0;
  };
  std::vector<VertexRecord> vertices;
  std::vector<std::uint32_t> children_offset; // M_sub faces of each input face (CSR)
  std::vector<FaceIndex> children;
  std::unique_ptr<FaceGrid> grid;             // over the input faces
};

// A point inserted into M_sub.
struct LocatedPoint {
  Vector3d position;               // on the surface
  FaceIndex sub_face = 0;
  std::array<std::uint32_t, 3> corners{};
  Vector3d weights;                // barycentric coordinates in sub_face
  Vector3d tangent_u;              // tangent frame of the differentials
  Vector3d tangent_v;
};

struct LocatedRun {
  std::vector<LocatedPoint> points;
  std::vector<std::uint32_t> corner_offset;  // points having M_sub vertex v as a face corner
  std::vector<std::uint32_t> corner_points;
  double max_surface_distance = 0;
  double longest_edge = 0;                    // longest edge of the faces holding points
  // Points in the Morton order of their first corner: consecutive searches then cover
  // overlapping parts of M_sub and find them in cache.
  std::vector<std::uint32_t> order;
};

double mean_edge_length(const TriangleMesh& mesh) {
  double total = 0;
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      total += (mesh.positions[face[k]] - mesh.positions[face[(k + 1) % 3]]).norm();
    }
  }
  return mesh.faces.empty() ? 0.0 : total / (3.0 * double(mesh.faces.size()));
}

// Renumbers the vertices of M_sub along a Morton curve so that the searches, which walk
// the surface locally, touch nearby memory. M_sub's vertex locations are dropped (unused).
void reorder_vertices(SubdividedMesh& sub) {
  TriangleMesh& mesh = sub.mesh;
  const std::size_t count = mesh.positions.size();
  const std::vector<std::uint32_t> new_index = detail::morton_order(mesh.positions);
  std::vector<Vector3d> positions(count);
  for (std::uint32_t v = 0; v < count; ++v) positions[new_index[v]] = mesh.positions[v];
  mesh.positions = std::move(positions);
  for (auto& face : mesh.faces) {
    for (VertexIndex& v : face) v = new_index[v];
  }
  sub.location.clear();
}

// `largest_count`: the size of the densest run, which sets the grid resolution.
Result<Prepared> prepare(const TriangleMesh& input, std::size_t largest_count,
                         const SpectrumOptions& options) {
  auto checked = check_mesh(input, options.check);
  if (!checked) return std::unexpected(checked.error());
  Prepared prepared;
  prepared.mesh = std::move(checked->mesh);
  prepared.components = checked->report.components;
  prepared.area = surface_area(prepared.mesh);
  prepared.diagonal = bounding_box(prepared.mesh).diagonal();
  if (!(prepared.area > 0)) {
    return make_error(ErrorCode::kBadInput, "mesh: surface area is zero");
  }
  const double smallest_dmax = max_packing_distance(prepared.area, largest_count);

  // Levels come in factors of 2 of the edge length: take the one whose edges per d_max is
  // nearest to edges_per_dmax in ratio (within a factor sqrt(2)), not the first at or above
  // it, which would often cost 4 times the searches for little accuracy.
  SubdivisionOptions subdivision = options.subdivision;
  if (options.domain == SpectrumDomain::kBisected) {
    // No edge longer than sqrt(2) d_max / edges_per_dmax: the mean edge comes out near
    // d_max / edges_per_dmax, as with the levels.
    detail::BisectionOptions bisection;
    bisection.max_edge_length = 2.0 * smallest_dmax / options.edges_per_dmax;
    bisection.max_vertices = subdivision.max_vertices;
    bisection.dither_amount = subdivision.dithered ? subdivision.dither_amount : 0.0;
    bisection.seed = subdivision.seed;
    prepared.sub = detail::bisect_longest_edges(prepared.mesh, bisection);
  } else {
    subdivision.min_radius_in_edges = options.edges_per_dmax / std::numbers::sqrt2;
    const SubdivisionPlan plan = plan_subdivision(prepared.mesh, smallest_dmax, subdivision);
    prepared.sub = subdivide(prepared.mesh, plan.levels, subdivision);
    prepared.sub.budget_limited = prepared.sub.budget_limited || plan.budget_limited;
  }
  const double sub_edge = mean_edge_length(prepared.sub.mesh);
  if (!(sub_edge > 0) || smallest_dmax / sub_edge < 1.0) {
    return make_error(ErrorCode::kLimitExceeded,
                      "subdivision.max_vertices: " + std::to_string(subdivision.max_vertices) +
                          " vertices give a mean edge of " + format_number(sub_edge) +
                          ", longer than d_max = " + format_number(smallest_dmax) +
                          "; raise the budget or analyze fewer points");
  }
  reorder_vertices(prepared.sub);
  prepared.graph = analysis_graph(prepared.sub.mesh, options.use_unfolded_edges);

  // Bucket width: the shortest edge (every vertex expanded once), but not so short that a
  // search radius of a few d_max needs more than a few thousand buckets.
  float shortest = std::numeric_limits<float>::infinity();
  for (const CompactGraph::Edge& edge : prepared.graph.edges) {
    if (edge.length > 0) shortest = std::min(shortest, edge.length);
  }
  prepared.shortest_edge = std::max(
      std::isfinite(shortest) ? shortest : 1.0f,
      static_cast<float>(options.neighborhood_radius * smallest_dmax / 2048.0));

  const TriangleMesh& sub = prepared.sub.mesh;
  prepared.vertices.resize(sub.positions.size());
  for (std::size_t v = 0; v < sub.positions.size(); ++v) {
    prepared.vertices[v].position = sub.positions[v];
  }
  for (FaceIndex f = 0; f < sub.faces.size(); ++f) {
    const double third = face_area(sub, f) / 3.0;
    for (VertexIndex v : sub.faces[f]) prepared.vertices[v].area += third;
  }

  // Children of each input face, by counting sort on parent_face.
  const std::size_t input_faces = prepared.mesh.faces.size();
  prepared.children_offset.assign(input_faces + 1, 0);
  for (FaceIndex parent : prepared.sub.parent_face) ++prepared.children_offset[parent + 1];
  for (std::size_t f = 0; f < input_faces; ++f) {
    prepared.children_offset[f + 1] += prepared.children_offset[f];
  }
  prepared.children.resize(sub.faces.size());
  std::vector<std::uint32_t> fill(prepared.children_offset.begin(),
                                  prepared.children_offset.end() - 1);
  for (FaceIndex f = 0; f < sub.faces.size(); ++f) {
    prepared.children[fill[prepared.sub.parent_face[f]]++] = f;
  }

  prepared.grid = std::make_unique<FaceGrid>(prepared.mesh, mean_edge_length(prepared.mesh));
  return prepared;
}

Vector3d face_point(const TriangleMesh& mesh, FaceIndex f, const Vector3d& p) {
  const auto& face = mesh.faces[f];
  return closest_point_on_triangle(p, mesh.positions[face[0]], mesh.positions[face[1]],
                                   mesh.positions[face[2]]);
}

// Tangent frame from a normal: first axis = the world axis least aligned with the normal,
// projected; the normal is signed so that its largest component is positive, so that frames
// agree on a plane whatever the winding.
void tangent_frame(Vector3d normal, Vector3d& u, Vector3d& v) {
  int largest = 0;
  int smallest = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(normal[k]) > std::abs(normal[largest])) largest = k;
    if (std::abs(normal[k]) < std::abs(normal[smallest])) smallest = k;
  }
  if (normal[largest] < 0) normal = -normal;
  Vector3d axis = Vector3d::Zero();
  axis[smallest] = 1;
  u = (axis - axis.dot(normal) * normal).normalized();
  v = normal.cross(u);
}

// Locates one input face's points among its M_sub children: brute force for few pairs,
// else a 2-D grid over the children in the face's plane.
void locate_in_children(const Prepared& prepared, FaceIndex parent,
                        const std::vector<std::uint32_t>& members,
                        std::vector<LocatedPoint>& points) {
  const TriangleMesh& sub = prepared.sub.mesh;
  const std::uint32_t first = prepared.children_offset[parent];
  const std::uint32_t last = prepared.children_offset[parent + 1];
  const std::size_t child_count = last - first;
  auto nearest_child = [&](const Vector3d& p, const FaceIndex* begin, const FaceIndex* end) {
    double best = kInf;
    FaceIndex best_face = *begin;
    for (const FaceIndex* it = begin; it != end; ++it) {
      const double distance = (face_point(sub, *it, p) - p).squaredNorm();
      if (distance < best) {
        best = distance;
        best_face = *it;
        if (distance == 0) break;
      }
    }
    return std::pair{best_face, best};
  };
  const FaceIndex* all_begin = prepared.children.data() + first;
  const FaceIndex* all_end = prepared.children.data() + last;
  auto assign = [&](std::uint32_t index, FaceIndex face) {
    points[index].sub_face = face;
    for (int k = 0; k < 3; ++k) points[index].corners[k] = sub.faces[face][k];
  };
  if (child_count * members.size() <= 4096) {
    for (std::uint32_t index : members) {
      assign(index, nearest_child(points[index].position, all_begin, all_end).first);
    }
    return;
  }
  // 2-D grid in the parent's plane.
  const auto& pf = prepared.mesh.faces[parent];
  const Vector3d origin = prepared.mesh.positions[pf[0]];
  const Vector3d e1 = (prepared.mesh.positions[pf[1]] - origin).normalized();
  const Vector3d normal = face_normal(prepared.mesh, parent);
  const Vector3d e2 = normal.cross(e1);
  auto plane = [&](const Vector3d& p) {
    const Vector3d d = p - origin;
    return Vector2d(d.dot(e1), d.dot(e2));
  };
  Vector2d low = Vector2d::Constant(kInf);
  Vector2d high = -low;
  for (const FaceIndex* it = all_begin; it != all_end; ++it) {
    for (VertexIndex v : sub.faces[*it]) {
      const Vector2d q = plane(sub.positions[v]);
      low = low.cwiseMin(q);
      high = high.cwiseMax(q);
    }
  }
  const int resolution = std::max(1, int(std::sqrt(double(child_count))));
  const Vector2d extent = (high - low).cwiseMax(Vector2d::Constant(1e-300));
  auto cell = [&](const Vector2d& q, int axis) {
    const double t = (q[axis] - low[axis]) / extent[axis] * resolution;
    return std::clamp(int(std::floor(t)), 0, resolution - 1);
  };
  std::vector<std::uint32_t> offset(std::size_t(resolution) * resolution + 1, 0);
  std::vector<std::array<int, 4>> ranges(child_count);
  for (std::size_t c = 0; c < child_count; ++c) {
    Vector2d a = Vector2d::Constant(kInf);
    Vector2d b = -a;
    for (VertexIndex v : sub.faces[all_begin[c]]) {
      const Vector2d q = plane(sub.positions[v]);
      a = a.cwiseMin(q);
      b = b.cwiseMax(q);
    }
    ranges[c] = {cell(a, 0), cell(b, 0), cell(a, 1), cell(b, 1)};
    for (int x = ranges[c][0]; x <= ranges[c][1]; ++x)
      for (int y = ranges[c][2]; y <= ranges[c][3]; ++y) ++offset[std::size_t(y) * resolution + x + 1];
  }
  for (std::size_t k = 1; k < offset.size(); ++k) offset[k] += offset[k - 1];
  std::vector<FaceIndex> binned(offset.back());
  std::vector<std::uint32_t> cursor(offset.begin(), offset.end() - 1);
  for (std::size_t c = 0; c < child_count; ++c) {
    for (int x = ranges[c][0]; x <= ranges[c][1]; ++x)
      for (int y = ranges[c][2]; y <= ranges[c][3]; ++y)
        binned[cursor[std::size_t(y) * resolution + x]++] = all_begin[c];
  }
  const double exact = 1e-20 * prepared.diagonal * prepared.diagonal;
  for (std::uint32_t index : members) {
    const Vector3d& p = points[index].position;
    const Vector2d q = plane(p);
    const std::size_t slot = std::size_t(cell(q, 1)) * resolution + cell(q, 0);
    std::pair<FaceIndex, double> found{0, kInf};
    if (offset[slot + 1] > offset[slot]) {
      found = nearest_child(p, binned.data() + offset[slot], binned.data() + offset[slot + 1]);
    }
    if (found.second > exact) found = nearest_child(p, all_begin, all_end);
    assign(index, found.first);
  }
}

Result<LocatedRun> locate(const Prepared& prepared, const PointSet& run, std::size_t run_index,
                          const SpectrumOptions& options) {
  LocatedRun located;
  const std::size_t n = run.size();
  located.points.resize(n);
  const double tolerance = std::max(options.surface_tolerance * prepared.diagonal,
                                    1e-12 * prepared.diagonal);
  const double normal_slack = 1e-7 * prepared.diagonal;
  std::vector<FaceIndex> parent(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d& p = run.positions[i];
    if (!p.allFinite()) {
      return make_error(ErrorCode::kBadInput, "run " + std::to_string(run_index) + ", point " +
                                                  std::to_string(i) +
                                                  ": coordinate is not finite");
    }
    double best = kInf;
    FaceIndex best_face = 0;
    Vector3d best_point = p;
    prepared.grid->query(p, tolerance, [&](FaceIndex f) {
      const Vector3d q = face_point(prepared.mesh, f, p);
      const double distance = (q - p).norm();
      if (distance < best) {
        best = distance;
        best_face = f;
        best_point = q;
      }
    });
    if (!(best <= tolerance)) {
      double nearest = kInf;
      for (FaceIndex f = 0; f < prepared.mesh.faces.size(); ++f) {
        nearest = std::min(nearest, (face_point(prepared.mesh, f, p) - p).norm());
      }
      return make_error(ErrorCode::kBadInput,
                        "run " + std::to_string(run_index) + ", point " + std::to_string(i) +
                            ": " + format_number(nearest) +
                            " from the surface, beyond surface_tolerance (" +
                            format_number(tolerance) + " = " +
                            format_number(options.surface_tolerance) + " x bbox diagonal)");
    }
    located.max_surface_distance = std::max(located.max_surface_distance, best);
    // Normal: sign-aligned sum of the normals of the faces touching the point (one inside a
    // face, two on an edge, the fan at a vertex), so feature points get a mean plane.
    const Vector3d reference = face_normal(prepared.mesh, best_face);
    Vector3d normal = Vector3d::Zero();
    prepared.grid->query(best_point, best + normal_slack, [&](FaceIndex f) {
      if ((face_point(prepared.mesh, f, best_point) - best_point).norm() > normal_slack) return;
      const Vector3d n_f = face_normal(prepared.mesh, f);
      normal += n_f.dot(reference) < 0 ? Vector3d(-n_f) : n_f;
    });
    if (!(normal.norm() > 1e-12)) normal = reference;
    tangent_frame(normal.normalized(), located.points[i].tangent_u, located.points[i].tangent_v);
    located.points[i].position = best_point;
    parent[i] = best_face;
  }

  // Group by input face, then locate in M_sub children.
  std::vector<std::uint32_t> order(n);
  for (std::uint32_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return parent[a] < parent[b]; });
  std::vector<std::uint32_t> members;
  for (std::size_t start = 0; start < n;) {
    std::size_t end = start;
    members.clear();
    while (end < n && parent[order[end]] == parent[order[start]]) members.push_back(order[end++]);
    locate_in_children(prepared, parent[order[start]], members, located.points);
    start = end;
  }

  // Barycentric coordinates in the holding face (for the interpolated distances).
  const auto& sub_positions = prepared.sub.mesh.positions;
  for (LocatedPoint& point : located.points) {
    const Vector3d& a = sub_positions[point.corners[0]];
    const Vector3d& b = sub_positions[point.corners[1]];
    const Vector3d& c = sub_positions[point.corners[2]];
    const Vector3d ab = b - a;
    const Vector3d ac = c - a;
    const Vector3d ap = point.position - a;
    const double d00 = ab.dot(ab), d01 = ab.dot(ac), d11 = ac.dot(ac);
    const double d20 = ap.dot(ab), d21 = ap.dot(ac);
    const double denominator = d00 * d11 - d01 * d01;
    double wb = denominator > 0 ? (d11 * d20 - d01 * d21) / denominator : 0.0;
    double wc = denominator > 0 ? (d00 * d21 - d01 * d20) / denominator : 0.0;
    wb = std::clamp(wb, 0.0, 1.0);
    wc = std::clamp(wc, 0.0, 1.0 - wb);
    point.weights = Vector3d(1.0 - wb - wc, wb, wc);
    located.longest_edge = std::max({located.longest_edge, ab.norm(), ac.norm(), (c - b).norm()});
  }

  located.order.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) located.order[i] = i;
  std::sort(located.order.begin(), located.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return located.points[a].corners[0] < located.points[b].corners[0];
  });

  // Reverse index: M_sub vertex -> points whose face it is a corner of.
  const std::size_t vertex_count = prepared.sub.mesh.positions.size();
  located.corner_offset.assign(vertex_count + 1, 0);
  for (const LocatedPoint& point : located.points) {
    for (std::uint32_t c : point.corners) ++located.corner_offset[c + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    located.corner_offset[v + 1] += located.corner_offset[v];
  }
  located.corner_points.resize(located.corner_offset.back());
  std::vector<std::uint32_t> fill(located.corner_offset.begin(),
                                  located.corner_offset.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t c : located.points[i].corners) located.corner_points[fill[c]++] = i;
  }
  return located;
}

// Geodesic search from one located point over M_sub with the point-to-point rule of the
// file comment: distances at the corners of j's face, interpolated barycentrically (the
// same piecewise-linear field the vertex-area quadrature of the uniform term integrates).
// Buffers are reused across points.
class PointSearch {
 public:
  PointSearch(const Prepared& prepared, const LocatedRun& run)
      : prepared_(&prepared), run_(&run), dijkstra_(prepared.graph),
        buckets_(prepared.graph, prepared.shortest_edge),
        corner_distance_(run.points.size()), stamp_(run.points.size(), 0) {}

  // Runs from point i; calls vertex(v, distance) for every M_sub vertex settled within
  // `radius` and then point(j, distance) for every other point within `radius`.
  template <class VertexVisitor, class PointVisitor>
  void run(std::uint32_t i, double radius, VertexVisitor&& vertex, PointVisitor&& point) {
    start(i);
    // Corners beyond `radius` are bounded through a settled corner (resolved()); such points
    // lie within one face of the rim, where the window is near 0.
    buckets_.run(std::span<const SearchSource>(sources_.data(), sources_.size()),
                 static_cast<float>(radius));
    for (std::uint32_t v : buckets_.reached()) {
      const double distance = buckets_.distance(v);
      vertex(v, distance);
      reach(v, distance);
    }
    for (std::uint32_t j : touched_) {
      if (j == i) continue;
      const double distance = resolved(i, j);
      if (distance <= radius) point(j, distance);
    }
  }

  // Geodesic distance from point i to its nearest other point (unbounded; +inf when none is
  // reachable).
  double nearest(std::uint32_t i) {
    start(i);
    double best = kInf;
    const double slack = run_->longest_edge;
    dijkstra_.run(std::span<const SearchSource>(sources_.data(), sources_.size()),
                  std::numeric_limits<float>::infinity(), [&](std::uint32_t v, float distance) {
                    if (double(distance) > best + slack) return false;
                    reach(v, double(distance));
                    for (std::uint32_t k = run_->corner_offset[v];
                         k < run_->corner_offset[v + 1]; ++k) {
                      const std::uint32_t j = run_->corner_points[k];
                      if (j != i) best = std::min(best, resolved(i, j));
                    }
                    return true;
                  });
    return best;
  }

 private:
  void start(std::uint32_t i) {
    if (++generation_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      generation_ = 1;
    }
    touched_.clear();
    sources_.clear();
    const LocatedPoint& point = run_->points[i];
    for (std::uint32_t c : point.corners) {
      sources_.push_back(
          {c, static_cast<float>((prepared_->sub.mesh.positions[c] - point.position).norm())});
    }
  }
  void reach(std::uint32_t v, double distance) {
    for (std::uint32_t k = run_->corner_offset[v]; k < run_->corner_offset[v + 1]; ++k) {
      const std::uint32_t j = run_->corner_points[k];
      if (stamp_[j] != generation_) {
        stamp_[j] = generation_;
        corner_distance_[j] = {kInf, kInf, kInf};
        touched_.push_back(j);
      }
      const auto& corners = run_->points[j].corners;
      for (int c = 0; c < 3; ++c) {
        if (corners[c] == v) corner_distance_[j][c] = distance;
      }
    }
  }
  double resolved(std::uint32_t i, std::uint32_t j) const {
    const LocatedPoint& a = run_->points[i];
    const LocatedPoint& b = run_->points[j];
    if (a.sub_face == b.sub_face) return (a.position - b.position).norm();
    std::array<double, 3> d = corner_distance_[j];
    const auto& positions = prepared_->sub.mesh.positions;
    // A corner not settled yet: bound it through a settled corner along the face edge.
    for (int c = 0; c < 3; ++c) {
      if (std::isfinite(d[c])) continue;
      for (int o = 0; o < 3; ++o) {
        if (o == c || !std::isfinite(corner_distance_[j][o])) continue;
        d[c] = std::min(d[c], corner_distance_[j][o] +
                                  (positions[b.corners[c]] - positions[b.corners[o]]).norm());
      }
    }
    return b.weights[0] * d[0] + b.weights[1] * d[1] + b.weights[2] * d[2];
  }

  const Prepared* prepared_;
  const LocatedRun* run_;
  Search dijkstra_;        // nearest(): needs the settling order
  BucketSearch buckets_;   // run(): needs only the distances
  std::vector<SearchSource> sources_;
  std::vector<std::array<double, 3>> corner_distance_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint32_t> touched_;
  std::uint32_t generation_ = 0;
};

// Frequency of grid index k (units 1/d_max).
double grid_frequency(int k, int grid_size, double max_frequency) {
  const int centre = (grid_size - 1) / 2;
  return double(k - centre) * max_frequency / double(centre);
}

// Radial curves and spectral scalars from a power grid.
void radial_curves(const std::vector<double>& power, int grid_size,
                   const std::vector<double>& frequencies, const SpectrumOptions& options,
                   RunSpectrum& out) {
  const int centre = (grid_size - 1) / 2;
  std::vector<double> sum(centre + 1, 0.0);
  std::vector<double> sum_squares(centre + 1, 0.0);
  std::vector<int> count(centre + 1, 0);
  for (int y = 0; y < grid_size; ++y) {
    for (int x = 0; x < grid_size; ++x) {
      const double radius = std::hypot(double(x - centre), double(y - centre));
      const int bin = int(std::lround(radius));
      if (bin < 1 || bin > centre) continue;
      const double value = power[std::size_t(y) * grid_size + x];
      sum[bin] += value;
      sum_squares[bin] += value * value;
      ++count[bin];
    }
  }
  out.raps.assign(centre, 0.0);
  out.anisotropy_db.assign(centre, 0.0);
  for (int bin = 1; bin <= centre; ++bin) {
    const double mean = sum[bin] / count[bin];
    const double variance = std::max(0.0, sum_squares[bin] / count[bin] - mean * mean);
    out.raps[bin - 1] = mean;
    double ratio = variance / (mean * mean);
    double db = ratio > 0 ? 10.0 * std::log10(ratio) : -100.0;
    if (!std::isfinite(db)) db = db > 0 ? 100.0 : -100.0;
    out.anisotropy_db[bin - 1] = std::clamp(db, -100.0, 100.0);
  }
  SpectrumStats& stats = out.stats;
  double low_sum = 0;
  int low_count = 0;
  double anisotropy_sum = 0;
  int anisotropy_count = 0;
  int peak = -1;
  for (std::size_t k = 0; k < frequencies.size(); ++k) {
    if (frequencies[k] < options.low_frequency_limit) {
      low_sum += out.raps[k];
      ++low_count;
    }
    if (frequencies[k] >= options.anisotropy_min_frequency) {
      anisotropy_sum += out.anisotropy_db[k];
      ++anisotropy_count;
    }
    if (frequencies[k] >= options.peak_min_frequency &&
        (peak < 0 || out.raps[k] > out.raps[std::size_t(peak)])) {
      peak = int(k);
    }
  }
  if (low_count == 0) {
    low_sum = out.raps.front();
    low_count = 1;
  }
  if (peak < 0) peak = int(frequencies.size()) - 1;
  stats.low_frequency_energy = low_sum / low_count;
  stats.anisotropy_mean_db = anisotropy_count > 0 ? anisotropy_sum / anisotropy_count : 0.0;
  stats.peak_frequency = frequencies[std::size_t(peak)];
  stats.peak_height = out.raps[std::size_t(peak)];
}

// Separable direct Fourier sum of a differential histogram on the frequency grid:
// P(fx, fy) = 1 + (1/n) sum_b H_b cos(2 pi (fx x_b + fy y_b)).
std::vector<double> transform(const std::vector<float>& histogram, int bins, double bin_width,
                              double n, int grid_size, double max_frequency) {
  using Complex = std::complex<double>;
  // phase[b * grid + k] = exp(2 pi i f_k x_b), x_b the centre of bin b (d_max units).
  std::vector<Complex> phase(std::size_t(bins) * grid_size);
  for (int b = 0; b < bins; ++b) {
    const double x = (double(b) - bins / 2.0 + 0.5) * bin_width;
    for (int k = 0; k < grid_size; ++k) {
      const double angle = 2.0 * std::numbers::pi * grid_frequency(k, grid_size, max_frequency) * x;
      phase[std::size_t(b) * grid_size + k] = Complex(std::cos(angle), std::sin(angle));
    }
  }
  // Row transform: T[bx][ky] = sum_by H[bx][by] phase[by][ky].
  std::vector<Complex> row(std::size_t(bins) * grid_size, Complex(0, 0));
  for (int bx = 0; bx < bins; ++bx) {
    Complex* out = row.data() + std::size_t(bx) * grid_size;
    for (int by = 0; by < bins; ++by) {
      const double h = histogram[std::size_t(bx) * bins + by];
      if (h == 0) continue;
      const Complex* p = phase.data() + std::size_t(by) * grid_size;
      for (int k = 0; k < grid_size; ++k) out[k] += h * p[k];
    }
  }
  // Column transform, real part: P[ky][kx] = 1 + Re(sum_bx phase[bx][kx] T[bx][ky]) / n.
  std::vector<double> power(std::size_t(grid_size) * grid_size, 0.0);
  for (int bx = 0; bx < bins; ++bx) {
    const Complex* t = row.data() + std::size_t(bx) * grid_size;
    const Complex* p = phase.data() + std::size_t(bx) * grid_size;
    for (int ky = 0; ky < grid_size; ++ky) {
      double* out = power.data() + std::size_t(ky) * grid_size;
      const double tr = t[ky].real();
      const double ti = t[ky].imag();
      for (int kx = 0; kx < grid_size; ++kx) out[kx] += p[kx].real() * tr - p[kx].imag() * ti;
    }
  }
  for (double& value : power) value = 1.0 + value / n;
  return power;
}

struct RunProgress {
  const SpectrumOptions* options;
  std::size_t total_points;
  std::size_t done = 0;
  std::size_t next_report = 0;
  bool step(std::size_t count = 1) {
    done += count;
    if (!options->progress || done < next_report) return true;
    next_report = done + std::max<std::size_t>(1, total_points / 100);
    return options->progress(0.05 + 0.95 * double(done) / double(std::max<std::size_t>(1, total_points)));
  }
};

Result<RunSpectrum> analyze_run(const Prepared& prepared, const LocatedRun& run,
                                const SpectrumOptions& options,
                                const std::vector<double>& frequencies, RunProgress& progress) {
  const std::size_t n = run.points.size();
  const double d_max = max_packing_distance(prepared.area, n);
  const double radius = options.neighborhood_radius;  // d_max units
  const double radius_abs = radius * d_max;
  const double flat = radius * (1.0 - options.window_taper);
  // Window, tabulated over the taper (linear interpolation between 1024 samples).
  constexpr int kTaperSamples = 1024;
  std::vector<double> taper(kTaperSamples + 2);
  for (int k = 0; k <= kTaperSamples + 1; ++k) {
    const double t = std::min(1.0, double(k) / kTaperSamples);
    taper[k] = 0.5 * (1.0 + std::cos(std::numbers::pi * t));
  }
  const double taper_scale = radius > flat ? kTaperSamples / (radius - flat) : 0.0;
  auto window = [&](double d) {  // d in d_max units
    if (d <= flat) return 1.0;
    if (d >= radius) return 0.0;
    const double t = (d - flat) * taper_scale;
    const int k = int(t);
    return taper[k] + (t - k) * (taper[k + 1] - taper[k]);
  };
  const double bin_width = 1.0 / options.bins_per_dmax;  // d_max units
  const int half_bins = int(std::ceil(radius * options.bins_per_dmax));
  const int bins = 2 * half_bins;
  std::vector<float> histogram(std::size_t(bins) * bins, 0.0f);
  const double uniform_density = double(n - 1) / prepared.area;
  const double inverse_dmax = 1.0 / d_max;
  const double bins_per_unit = 1.0 / bin_width;
  auto add = [&](double x, double y, double weight) {  // x, y in d_max units
    const int bx = std::clamp(int(std::floor(x * bins_per_unit)) + half_bins, 0, bins - 1);
    const int by = std::clamp(int(std::floor(y * bins_per_unit)) + half_bins, 0, bins - 1);
    histogram[std::size_t(bx) * bins + by] += static_cast<float>(weight);
  };
  // 2-D differential in i's tangent frame: direction projected, length geodesic.
  auto differential = [&](const LocatedPoint& from, const Vector3d& to, double length,
                          double weight) {
    const Vector3d delta = to - from.position;
    const double x = delta.dot(from.tangent_u);
    const double y = delta.dot(from.tangent_v);
    const double norm_squared = x * x + y * y;
    const double scaled = length * inverse_dmax;
    if (norm_squared > 0) {
      const double factor = scaled / std::sqrt(norm_squared);
      add(x * factor, y * factor, weight);
    } else {
      add(scaled, 0.0, weight);
    }
  };

  PointSearch search(prepared, run);
  double min_distance = kInf;
  double nn_sum = 0;
  std::size_t nn_count = 0;
  std::size_t isolated = 0;
  const auto& positions = prepared.sub.mesh.positions;
  for (std::uint32_t i : run.order) {
    const LocatedPoint& point = run.points[i];
    double nearest = kInf;
    search.run(
        i, radius_abs,
        [&](std::uint32_t v, double distance) {
          const double w = window(distance * inverse_dmax);
          if (w > 0) {
            const auto& record = prepared.vertices[v];
            differential(point, record.position, distance, -uniform_density * record.area * w);
          }
        },
        [&](std::uint32_t j, double distance) {
          nearest = std::min(nearest, distance);
          const double w = window(distance * inverse_dmax);
          if (w > 0) differential(point, run.points[j].position, distance, w);
        });
    if (!std::isfinite(nearest)) {
      ++isolated;
      nearest = search.nearest(i);
    }
    if (std::isfinite(nearest)) {
      min_distance = std::min(min_distance, nearest);
      nn_sum += nearest;
      ++nn_count;
    }
    if (!progress.step()) return make_error(ErrorCode::kCancelled, "analysis cancelled");
  }

  RunSpectrum out;
  out.power = transform(histogram, bins, bin_width, double(n), options.grid_size,
                        options.max_frequency);
  radial_curves(out.power, options.grid_size, frequencies, options, out);

  // Coverage: one multi-source search from every point.
  std::vector<SearchSource> sources;
  sources.reserve(3 * n);
  for (const LocatedPoint& point : run.points) {
    for (std::uint32_t c : point.corners) {
      sources.push_back({c, static_cast<float>((positions[c] - point.position).norm())});
    }
  }
  // First within 2 r with buckets; only when some vertex lies farther (or in a component
  // with no point) the unbounded heap search.
  double farthest = 0;
  std::size_t reached = 0;
  {
    BucketSearch bounded(prepared.graph, prepared.shortest_edge);
    bounded.run(std::span<const SearchSource>(sources), static_cast<float>(2.0 * radius_abs));
    reached = bounded.reached().size();
    for (std::uint32_t v : bounded.reached()) {
      farthest = std::max(farthest, double(bounded.distance(v)));
    }
  }
  if (reached < prepared.graph.vertex_count()) {
    Search coverage(prepared.graph);
    farthest = 0;
    reached = 0;
    coverage.run(std::span<const SearchSource>(sources), std::numeric_limits<float>::infinity(),
                 [&](std::uint32_t, float distance) {
                   farthest = std::max(farthest, double(distance));
                   ++reached;
                   return true;
                 });
  }

  SpectrumStats& stats = out.stats;
  stats.point_count = n;
  stats.d_max = d_max;
  stats.min_distance = min_distance;
  stats.rho = min_distance / d_max;
  stats.mean_nn_distance = nn_count > 0 ? nn_sum / double(nn_count) / d_max : kInf;
  stats.coverage_ratio = reached < prepared.graph.vertex_count() ? kInf : farthest / min_distance;
  stats.isolated_points = isolated;
  return out;
}

}  // namespace

double max_packing_distance(double area, std::size_t count) {
  return std::sqrt(2.0 * area / (std::sqrt(3.0) * double(count)));
}

Result<void> validate(const SpectrumOptions& options) {
  auto bad = [](const std::string& field, double value, const std::string& range) {
    return make_error(ErrorCode::kInvalidArgument,
                      "field '" + field + "': " + format_number(value) + " is outside " + range);
  };
  if (options.grid_size < 17 || options.grid_size > 513 || options.grid_size % 2 == 0) {
    return bad("grid_size", options.grid_size, "the odd numbers in [17, 513]");
  }
  if (!(options.max_frequency > 0 && options.max_frequency <= 16)) {
    return bad("max_frequency", options.max_frequency, "(0, 16]");
  }
  if (!(options.neighborhood_radius >= 1 && options.neighborhood_radius <= 12)) {
    return bad("neighborhood_radius", options.neighborhood_radius, "[1, 12]");
  }
  if (!(options.window_taper >= 0 && options.window_taper <= 1)) {
    return bad("window_taper", options.window_taper, "[0, 1]");
  }
  if (options.bins_per_dmax < 8 || options.bins_per_dmax > 256) {
    return bad("bins_per_dmax", options.bins_per_dmax, "[8, 256]");
  }
  if (!(options.edges_per_dmax >= 1 && options.edges_per_dmax <= 32)) {
    return bad("edges_per_dmax", options.edges_per_dmax, "[1, 32]");
  }
  if (!(options.surface_tolerance >= 0 && options.surface_tolerance <= 0.1)) {
    return bad("surface_tolerance", options.surface_tolerance, "[0, 0.1]");
  }
  if (!(options.low_frequency_limit > 0 && options.low_frequency_limit < options.max_frequency)) {
    return bad("low_frequency_limit", options.low_frequency_limit, "(0, max_frequency)");
  }
  if (!(options.peak_min_frequency >= 0 && options.peak_min_frequency < options.max_frequency)) {
    return bad("peak_min_frequency", options.peak_min_frequency, "[0, max_frequency)");
  }
  if (!(options.anisotropy_min_frequency >= 0 &&
        options.anisotropy_min_frequency < options.max_frequency)) {
    return bad("anisotropy_min_frequency", options.anisotropy_min_frequency,
               "[0, max_frequency)");
  }
  const SubdivisionOptions& sub = options.subdivision;
  if (!(sub.dither_amount >= 0 && sub.dither_amount < 0.5)) {
    return bad("subdivision.dither_amount", sub.dither_amount, "[0, 0.5)");
  }
  if (sub.max_levels < 0 || sub.max_levels > 12) {
    return bad("subdivision.max_levels", sub.max_levels, "[0, 12]");
  }
  if (sub.max_vertices < 1 || sub.max_vertices >= (std::size_t{1} << 31)) {
    return bad("subdivision.max_vertices", double(sub.max_vertices), "[1, 2^31)");
  }
  if (!(sub.max_mean_face_area_fraction > 0 && sub.max_mean_face_area_fraction <= 1)) {
    return bad("subdivision.max_mean_face_area_fraction", sub.max_mean_face_area_fraction,
               "(0, 1]");
  }
  return {};
}

namespace {

Result<void> check_runs(std::span<const PointSet> runs) {
  if (runs.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "runs: no point set given");
  }
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (runs[r].size() < 2) {
      return make_error(ErrorCode::kBadInput,
                        "run " + std::to_string(r) + ": " + std::to_string(runs[r].size()) +
                            " point(s); the analysis needs at least 2");
    }
    if (runs[r].size() >= (std::size_t{1} << 31)) {
      return make_error(ErrorCode::kLimitExceeded,
                        "run " + std::to_string(r) + ": too many points");
    }
  }
  return {};
}

}  // namespace

Result<Spectrum> analyze(const TriangleMesh& mesh, std::span<const PointSet> runs,
                         const SpectrumOptions& options) {
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  if (auto valid = check_runs(runs); !valid) return std::unexpected(valid.error());
  const auto setup_start = Clock::now();
  if (options.progress && !options.progress(0.0)) {
    return make_error(ErrorCode::kCancelled, "analysis cancelled");
  }

  std::size_t largest = 0;
  std::size_t total_points = 0;
  for (const PointSet& run : runs) {
    largest = std::max(largest, run.size());
    total_points += run.size();
  }
  auto prepared = prepare(mesh, largest, options);
  if (!prepared) return std::unexpected(prepared.error());

  Spectrum spectrum;
  spectrum.grid_size = options.grid_size;
  spectrum.max_frequency = options.max_frequency;
  const int centre = (options.grid_size - 1) / 2;
  for (int k = 1; k <= centre; ++k) {
    spectrum.frequencies.push_back(grid_frequency(centre + k, options.grid_size,
                                                  options.max_frequency));
  }
  SpectrumReport& report = spectrum.report;
  report.surface_area = prepared->area;
  report.subdivision_levels = prepared->sub.levels;
  report.subdivision_budget_limited = prepared->sub.budget_limited;
  report.sub_vertices = prepared->sub.mesh.positions.size();
  report.sub_faces = prepared->sub.mesh.faces.size();
  report.components = prepared->components;

  std::vector<LocatedRun> located;
  located.reserve(runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r) {
    auto run = locate(*prepared, runs[r], r, options);
    if (!run) return std::unexpected(run.error());
    report.max_surface_distance = std::max(report.max_surface_distance, run->max_surface_distance);
    located.push_back(std::move(*run));
  }
  report.setup_ms = elapsed_ms(setup_start);
  if (options.progress && !options.progress(0.05)) {
    return make_error(ErrorCode::kCancelled, "analysis cancelled");
  }

  const auto analysis_start = Clock::now();
  RunProgress progress{&options, total_points};
  for (const LocatedRun& run : located) {
    auto result = analyze_run(*prepared, run, options, spectrum.frequencies, progress);
    if (!result) return std::unexpected(result.error());
    spectrum.runs.push_back(std::move(*result));
  }

  // Average on the frequency grid; scalars of the point sets are run means.
  RunSpectrum& average = spectrum.average;
  average.power.assign(spectrum.runs.front().power.size(), 0.0);
  SpectrumStats means;
  for (const RunSpectrum& run : spectrum.runs) {
    for (std::size_t k = 0; k < average.power.size(); ++k) average.power[k] += run.power[k];
    means.point_count += run.stats.point_count;
    means.d_max += run.stats.d_max;
    means.min_distance += run.stats.min_distance;
    means.rho += run.stats.rho;
    means.mean_nn_distance += run.stats.mean_nn_distance;
    means.coverage_ratio += run.stats.coverage_ratio;
    means.isolated_points += run.stats.isolated_points;
  }
  const double count = double(spectrum.runs.size());
  for (double& value : average.power) value /= count;
  radial_curves(average.power, options.grid_size, spectrum.frequencies, options, average);
  average.stats.point_count = std::size_t(std::llround(double(means.point_count) / count));
  average.stats.d_max = means.d_max / count;
  average.stats.min_distance = means.min_distance / count;
  average.stats.rho = means.rho / count;
  average.stats.mean_nn_distance = means.mean_nn_distance / count;
  average.stats.coverage_ratio = means.coverage_ratio / count;
  average.stats.isolated_points = means.isolated_points;
  report.analysis_ms = elapsed_ms(analysis_start);
  if (options.progress) options.progress(1.0);
  return spectrum;
}

Result<std::vector<PointDistance>> measure_distances(const TriangleMesh& mesh,
                                                     const PointSet& points,
                                                     double max_distance,
                                                     const SpectrumOptions& options) {
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  if (auto valid = check_runs(std::span<const PointSet>(&points, 1)); !valid) {
    return std::unexpected(valid.error());
  }
  if (!(max_distance >= 0) || !std::isfinite(max_distance)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "max_distance: " + format_number(max_distance) +
                          " is not a finite, non-negative length");
  }
  auto prepared = prepare(mesh, points.size(), options);
  if (!prepared) return std::unexpected(prepared.error());
  auto run = locate(*prepared, points, 0, options);
  if (!run) return std::unexpected(run.error());
  std::vector<PointDistance> pairs;
  PointSearch search(*prepared, *run);
  for (std::uint32_t i : run->order) {
    search.run(
        i, max_distance, [](std::uint32_t, double) {},
        [&](std::uint32_t j, double distance) {
          if (j > i) pairs.push_back({i, j, distance});
        });
  }
  return pairs;
}

}  // namespace bluedart::core
