#include "analysis/point_location.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"

namespace bluedart::core::detail {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Locates one input face's points among its M_sub children: brute force for few pairs,
// else a 2-D grid over the children in the face's plane.
void locate_in_children(const AnalysisDomain& domain, FaceIndex parent,
                        const std::vector<std::uint32_t>& members,
                        std::vector<LocatedPoint>& points) {
  const TriangleMesh& sub = domain.sub.mesh;
  const std::uint32_t first = domain.children_offset[parent];
  const std::uint32_t last = domain.children_offset[parent + 1];
  const std::size_t child_count = last - first;
  auto nearest_child = [&](const Vector3d& p, const FaceIndex* begin, const FaceIndex* end) {
    double best = kInf;
    FaceIndex best_face = *begin;
    for (const FaceIndex* it = begin; it != end; ++it) {
      const double distance = (closest_point_on_face(sub, *it, p) - p).squaredNorm();
      if (distance < best) {
        best = distance;
        best_face = *it;
        if (distance == 0) break;
      }
    }
    return std::pair{best_face, best};
  };
  const FaceIndex* all_begin = domain.children.data() + first;
  const FaceIndex* all_end = domain.children.data() + last;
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
  const auto& pf = domain.mesh.faces[parent];
  const Vector3d origin = domain.mesh.positions[pf[0]];
  const Vector3d e1 = (domain.mesh.positions[pf[1]] - origin).normalized();
  const Vector3d normal = face_normal(domain.mesh, parent);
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
      for (int y = ranges[c][2]; y <= ranges[c][3]; ++y)
        ++offset[std::size_t(y) * resolution + x + 1];
  }
  for (std::size_t k = 1; k < offset.size(); ++k) offset[k] += offset[k - 1];
  std::vector<FaceIndex> binned(offset.back());
  std::vector<std::uint32_t> cursor(offset.begin(), offset.end() - 1);
  for (std::size_t c = 0; c < child_count; ++c) {
    for (int x = ranges[c][0]; x <= ranges[c][1]; ++x)
      for (int y = ranges[c][2]; y <= ranges[c][3]; ++y)
        binned[cursor[std::size_t(y) * resolution + x]++] = all_begin[c];
  }
  const double exact = 1e-20 * domain.diagonal * domain.diagonal;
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

// Normal at `point` (at `distance` from the input, nearest on `face`): the sign-aligned sum
// of the normals of the faces touching it (one inside a face, two on an edge, the fan at a
// vertex), so feature points get a mean plane.
Vector3d surface_normal(const AnalysisDomain& domain, const Vector3d& point, double distance,
                        FaceIndex face, double slack) {
  const Vector3d reference = face_normal(domain.mesh, face);
  Vector3d normal = Vector3d::Zero();
  domain.grid->query(point, distance + slack, [&](FaceIndex f) {
    if ((closest_point_on_face(domain.mesh, f, point) - point).norm() > slack) return;
    const Vector3d n_f = face_normal(domain.mesh, f);
    normal += n_f.dot(reference) < 0 ? Vector3d(-n_f) : n_f;
  });
  if (!(normal.norm() > 1e-12)) normal = reference;
  return normal;
}

// Barycentric coordinates of `point` in its M_sub face (for the interpolated distances);
// returns the face's longest edge.
double set_weights(const TriangleMesh& sub, LocatedPoint& point) {
  const Vector3d& a = sub.positions[point.corners[0]];
  const Vector3d& b = sub.positions[point.corners[1]];
  const Vector3d& c = sub.positions[point.corners[2]];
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
  return std::max({ab.norm(), ac.norm(), (c - b).norm()});
}

// Reverse index: M_sub vertex -> points whose face it is a corner of.
void index_corners(std::size_t vertex_count, LocatedRun& located) {
  located.corner_offset.assign(vertex_count + 1, 0);
  for (const LocatedPoint& point : located.points) {
    for (std::uint32_t c : point.corners) ++located.corner_offset[c + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    located.corner_offset[v + 1] += located.corner_offset[v];
  }
  located.corner_points.resize(located.corner_offset.back());
  std::vector<std::uint32_t> fill(located.corner_offset.begin(), located.corner_offset.end() - 1);
  for (std::uint32_t i = 0; i < located.points.size(); ++i) {
    for (std::uint32_t c : located.points[i].corners) located.corner_points[fill[c]++] = i;
  }
}

}  // namespace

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

Result<ProjectedRun> project_points(const AnalysisDomain& domain, const PointSet& run,
                                    std::size_t run_index, const SpectrumOptions& options) {
  ProjectedRun located;
  const std::size_t n = run.size();
  located.points.resize(n);
  const double tolerance =
      std::max(options.surface_tolerance * domain.diagonal, 1e-12 * domain.diagonal);
  const double normal_slack = 1e-7 * domain.diagonal;
  std::vector<FaceIndex>& parent = located.parent;
  parent.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d& p = run.positions[i];
    if (!p.allFinite()) {
      return make_error(ErrorCode::kBadInput, "run " + std::to_string(run_index) + ", point " +
                                                  std::to_string(i) + ": coordinate is not finite");
    }
    double best = kInf;
    FaceIndex best_face = 0;
    Vector3d best_point = p;
    domain.grid->query(p, tolerance, [&](FaceIndex f) {
      const Vector3d q = closest_point_on_face(domain.mesh, f, p);
      const double distance = (q - p).norm();
      if (distance < best) {
        best = distance;
        best_face = f;
        best_point = q;
      }
    });
    if (!(best <= tolerance)) {
      double nearest = kInf;
      for (FaceIndex f = 0; f < domain.mesh.faces.size(); ++f) {
        nearest = std::min(nearest, (closest_point_on_face(domain.mesh, f, p) - p).norm());
      }
      return make_error(ErrorCode::kBadInput,
                        "run " + std::to_string(run_index) + ", point " + std::to_string(i) + ": " +
                            format_number(nearest) +
                            " from the surface, beyond surface_tolerance (" +
                            format_number(tolerance) + " = " +
                            format_number(options.surface_tolerance) + " x bbox diagonal)");
    }
    located.max_surface_distance = std::max(located.max_surface_distance, best);
    const Vector3d normal = surface_normal(domain, best_point, best, best_face, normal_slack);
    tangent_frame(normal.normalized(), located.points[i].tangent_u, located.points[i].tangent_v);
    located.points[i].position = best_point;
    parent[i] = best_face;
  }

  return located;
}

LocatedRun locate_projected(const AnalysisDomain& domain, ProjectedRun projected) {
  LocatedRun located;
  located.points = std::move(projected.points);
  located.max_surface_distance = projected.max_surface_distance;
  const std::vector<FaceIndex>& parent = projected.parent;
  const std::size_t n = located.points.size();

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
    locate_in_children(domain, parent[order[start]], members, located.points);
    start = end;
  }

  for (LocatedPoint& point : located.points) {
    located.longest_edge = std::max(located.longest_edge, set_weights(domain.sub.mesh, point));
  }

  // Search order: the Morton order of the first corner.
  located.order.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) located.order[i] = i;
  std::sort(located.order.begin(), located.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t ca = located.points[a].corners[0];
    const std::uint32_t cb = located.points[b].corners[0];
    return ca != cb ? ca < cb : a < b;  // ties by index: the same order on any library
  });

  index_corners(domain.sub.mesh.positions.size(), located);
  return located;
}

Result<LocatedRun> locate_points(const AnalysisDomain& domain, const PointSet& run,
                                 std::size_t run_index, const SpectrumOptions& options) {
  auto projected = project_points(domain, run, run_index, options);
  if (!projected) return std::unexpected(projected.error());
  return locate_projected(domain, std::move(*projected));
}

}  // namespace bluedart::core::detail
