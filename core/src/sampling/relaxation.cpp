#include "sampling/relaxation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include "analysis/closest_point_grid.h"
#include "domain/barycentric.h"
#include "domain/shortest_paths.h"
#include "sampling/point_grid.h"

namespace bluedart::core::detail {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr float kSameSheet = 0.5f;  // cos 60 degrees
constexpr double kChordNear = 1.5;  // the dart thrower's graph reach, in R_i + R_j
constexpr double kMaxMove = 0.5;    // in the sample's radius
const double kCreaseFold = std::cos(25.0 * std::numbers::pi / 180);

// Rows of values per M_sub vertex (compressed).
template <class T>
struct Rows {
  std::vector<std::uint32_t> offsets;
  std::vector<T> values;
  std::span<const T> of(std::uint32_t v) const {
    return {values.data() + offsets[v], values.data() + offsets[v + 1]};
  }
};

template <class T>
Rows<T> make_rows(std::size_t vertex_count, const std::vector<std::pair<std::uint32_t, T>>& pairs) {
  Rows<T> rows;
  rows.offsets.assign(vertex_count + 1, 0);
  for (const auto& entry : pairs) ++rows.offsets[entry.first + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) rows.offsets[v + 1] += rows.offsets[v];
  rows.values.resize(pairs.size());
  std::vector<std::uint32_t> next(rows.offsets.begin(), rows.offsets.end() - 1);
  for (const auto& [v, value] : pairs) rows.values[next[v]++] = value;
  return rows;
}

// A crease segment at a vertex: the other end and a planar face it is a side of.
struct CreaseStep {
  std::uint32_t to;
  std::uint32_t face;
};

// Barycentric coordinates of p (on the triangle's plane) in triangle abc, clamped to it.
Eigen::Vector3d coordinates_on(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d00 = ab.dot(ab), d01 = ab.dot(ac), d11 = ac.dot(ac);
  const double d20 = ap.dot(ab), d21 = ap.dot(ac);
  const double denominator = d00 * d11 - d01 * d01;
  if (!(denominator > 0)) return {1, 0, 0};
  double v = (d11 * d20 - d01 * d21) / denominator;
  double w = (d00 * d21 - d01 * d20) / denominator;
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0 - v);
  return {1 - v - w, v, w};
}

// Where a candidate lies: its point, and either a planar face with coordinates or a crease
// segment with its parameter.
struct Place {
  Eigen::Vector3d position;
  std::uint32_t face = kNone;  // planar face
  Eigen::Vector3d coordinates{1, 0, 0};
  std::uint32_t from = kNone, to = kNone;  // crease segment (from == to: at a vertex)
  double t = 0;
  std::uint32_t vertex = kNone;  // an M_sub vertex itself
};

}  // namespace

bool relax_samples(const RelaxationDomain& domain, std::vector<RelaxPoint>& points, int sweeps,
                   const std::function<bool(double)>& keep_going, std::size_t& moves) {
  moves = 0;
  if (points.empty() || sweeps <= 0) return true;
  const std::size_t vertex_count = domain.graph.vertex_count();
  const std::size_t count = points.size();
  auto is_feature = [&](std::uint32_t v) { return domain.classes[v] != VertexClass::kSmooth; };

  // The planar faces at each vertex, and the crease segments: planar-face sides with both
  // ends non-smooth whose two faces fold.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> face_pairs;
  std::vector<std::array<std::uint32_t, 3>> sides;  // (low end, high end, face)
  for (std::uint32_t f = 0; f < domain.planar_faces.size(); ++f) {
    const auto& corners = domain.planar_faces[f];
    for (int k = 0; k < 3; ++k) {
      face_pairs.push_back({corners[k], f});
      const std::uint32_t a = corners[k], b = corners[(k + 1) % 3];
      if (is_feature(a) && is_feature(b)) sides.push_back({std::min(a, b), std::max(a, b), f});
    }
  }
  const Rows<std::uint32_t> faces_at = make_rows(vertex_count, face_pairs);
  std::vector<Eigen::Vector3d> face_normals(domain.planar_faces.size());
  for (std::uint32_t f = 0; f < domain.planar_faces.size(); ++f) {
    const auto& c = domain.planar_faces[f];
    face_normals[f] = (domain.positions[c[1]] - domain.positions[c[0]])
                          .cross(domain.positions[c[2]] - domain.positions[c[0]])
                          .normalized();
  }
  std::sort(sides.begin(), sides.end());
  std::vector<std::pair<std::uint32_t, CreaseStep>> step_pairs;
  for (std::size_t k = 0; k < sides.size();) {
    std::size_t end = k + 1;
    while (end < sides.size() && sides[end][0] == sides[k][0] && sides[end][1] == sides[k][1])
      ++end;
    bool folds = false;
    for (std::size_t x = k; x < end; ++x) {
      for (std::size_t y = x + 1; y < end; ++y) {
        folds = folds || face_normals[sides[x][2]].dot(face_normals[sides[y][2]]) < kCreaseFold;
      }
    }
    if (folds) {
      step_pairs.push_back({sides[k][0], {sides[k][1], sides[k][2]}});
      step_pairs.push_back({sides[k][1], {sides[k][0], sides[k][2]}});
    }
    k = end;
  }
  const Rows<CreaseStep> crease_at = make_rows(vertex_count, step_pairs);

  // Per sample: normal (of its input face), its offset from its anchor.
  double max_radius = 0;
  for (const RelaxPoint& p : points) max_radius = std::max<double>(max_radius, p.radius);
  std::vector<Eigen::Vector3f> normals(count);
  std::vector<Place> spot(count);  // crease samples: where on their crease
  std::vector<double> offset(count, 0.0);
  for (std::size_t i = 0; i < count; ++i) {
    normals[i] = face_normal(domain.input, points[i].location.face).cast<float>();
    spot[i].from = spot[i].to = points[i].anchor;
    offset[i] = (points[i].position - domain.positions[points[i].anchor]).norm();
  }
  std::vector<std::uint32_t> sample_at(vertex_count, kNone);  // a sample anchored there
  std::vector<std::array<std::uint32_t, 2>> anchored;         // (vertex, sample) beyond the first
  auto anchor_add = [&](std::uint32_t i) {
    const std::uint32_t v = points[i].anchor;
    if (sample_at[v] == kNone) {
      sample_at[v] = i;
      return;
    }
    anchored.push_back({v, i});
  };
  for (std::uint32_t i = 0; i < count; ++i) anchor_add(i);
  auto anchor_remove = [&](std::uint32_t i) {
    const std::uint32_t v = points[i].anchor;
    for (auto it = anchored.begin(); it != anchored.end(); ++it) {
      if ((*it)[0] == v && (*it)[1] == i) {
        anchored.erase(it);
        return;
      }
    }
    sample_at[v] = kNone;
    for (auto it = anchored.begin(); it != anchored.end(); ++it) {
      if ((*it)[0] == v) {
        sample_at[v] = (*it)[1];
        anchored.erase(it);
        return;
      }
    }
  };
  auto for_each_anchored = [&](std::uint32_t v, auto&& visit) {
    if (sample_at[v] == kNone) return;
    visit(sample_at[v]);
    for (const auto& entry : anchored) {
      if (entry[0] == v) visit(entry[1]);
    }
  };

  // Every neighbour that can matter lies within 0.5 R + 1.5 (R_i + R_j) <= 3.5 R_max.
  PointGrid grid(3.5 * max_radius);
  for (std::uint32_t i = 0; i < count; ++i) grid.insert(i, points[i].position);

  ShortestPaths<StampedLabels> search(StampedLabels(domain.graph.vertex_count()));
  // The samples near a feature vertex check the crease coverage: one search from all of them.
  std::vector<std::uint8_t> near_feature(count, 0);
  if (domain.cover_distance > 0) {
    std::vector<SearchSource> features;
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
      if (is_feature(v)) features.push_back({v, 0.0f});
    }
    if (!features.empty()) {
      search.run(domain.graph, std::span<const SearchSource>(features),
                 static_cast<float>(domain.cover_distance + 1.5 * max_radius),
                 [&](std::uint32_t v, float) {
                   for_each_anchored(v, [&](std::uint32_t i) { near_feature[i] = 1; });
                   return true;
                 });
    }
  }

  // The disks near sample i on the surface (the header's rule).
  std::vector<std::uint32_t> near;
  std::vector<double> reach_of(count, -1.0);  // per pending candidate; -1: none
  std::vector<std::uint32_t> pending;
  auto gather = [&](std::uint32_t i) {
    near.clear();
    pending.clear();
    const RelaxPoint& self = points[i];
    double radius = 0;
    grid.around(self.position, [&](std::uint32_t j) {
      const double reach = 0.5 * self.radius + kChordNear * (self.radius + points[j].radius);
      if (j == i || (points[j].position - self.position).norm() >= reach) return;
      if (normals[i].dot(normals[j]) >= kSameSheet) {
        near.push_back(j);
        return;
      }
      reach_of[j] = reach + offset[j] + offset[i];
      pending.push_back(j);
      radius = std::max(radius, reach_of[j]);
    });
    std::size_t remaining = pending.size();
    if (remaining == 0) return;
    search.run(domain.graph, self.anchor, static_cast<float>(radius),
               [&](std::uint32_t w, float distance) {
                 for_each_anchored(w, [&](std::uint32_t j) {
                   if (reach_of[j] >= 0 && distance <= reach_of[j]) {
                     near.push_back(j);
                     reach_of[j] = -1.0;
                     --remaining;
                   }
                 });
                 return remaining > 0;
               });
    for (const std::uint32_t j : pending) reach_of[j] = -1.0;
  };
  // Straight-line gap of point q, standing for sample i, to the near disks.
  auto gap_of = [&](std::uint32_t i, const Eigen::Vector3d& q) {
    double smallest = std::numeric_limits<double>::infinity();
    for (const std::uint32_t j : near) {
      smallest = std::min(smallest, (q - points[j].position).norm() - points[j].radius);
    }
    return smallest - points[i].radius;
  };

  // The crease probes sample i alone covers (near features only), and the planar faces and
  // free vertices of its class within its reach.
  std::vector<Eigen::Vector3d> probes;
  std::vector<std::uint32_t> faces;
  std::vector<std::uint32_t> vertices;
  std::vector<std::uint8_t> face_seen(domain.planar_faces.size(), 0);
  auto surroundings = [&](std::uint32_t i) {
    probes.clear();
    faces.clear();
    vertices.clear();
    const RelaxPoint& self = points[i];
    const double cover = domain.cover_distance;
    const double move = kMaxMove * self.radius;
    // Probes within `cover` of the sample in a straight line lie up to about 1.5 times as far
    // in the graph across a fold.
    const double limit = offset[i] + std::max(move, near_feature[i] ? 1.5 * cover : 0.0);
    search.run(domain.graph, self.anchor, static_cast<float>(limit),
               [&](std::uint32_t v, float distance) {
                 if (distance <= move + offset[i]) {
                   for (const std::uint32_t f : faces_at.of(v)) {
                     if (!face_seen[f]) {
                       face_seen[f] = 1;
                       faces.push_back(f);
                     }
                   }
                   if (domain.classes[v] == self.point_class && sample_at[v] == kNone)
                     vertices.push_back(v);
                 }
                 if (!near_feature[i] || !is_feature(v)) return true;
                 auto alone = [&](const Eigen::Vector3d& probe) {
                   if ((probe - self.position).norm() > cover) return;
                   for (const std::uint32_t j : near) {
                     if ((probe - points[j].position).norm() <= cover) return;
                   }
                   probes.push_back(probe);
                 };
                 alone(domain.positions[v]);
                 for (const CreaseStep& step : crease_at.of(v)) {
                   alone(0.5 * (domain.positions[v] + domain.positions[step.to]));
                 }
                 return true;
               });
    for (const std::uint32_t f : faces) face_seen[f] = 0;
  };
  auto keeps_cover = [&](const Eigen::Vector3d& q) {
    for (const Eigen::Vector3d& probe : probes) {
      if ((probe - q).norm() > domain.cover_distance) return false;
    }
    return true;
  };

  // The candidate places of sample i.
  std::vector<Place> places;
  // Crease samples walk along the crease segments, from their spot towards either end and
  // on past a vertex onto the segments there, by a step length.
  auto crease_places = [&](std::uint32_t i) {
    const Place& at = spot[i];
    auto walk = [&](std::uint32_t a, std::uint32_t b, std::uint32_t face, double t, double length) {
      const Eigen::Vector3d& pa = domain.positions[a];
      const Eigen::Vector3d& pb = domain.positions[b];
      const double side = (pb - pa).norm();
      if (!(side > 0)) return;
      const double rest = (1 - t) * side;
      auto put = [&](std::uint32_t from, std::uint32_t to, std::uint32_t on, double along) {
        Place place;
        place.from = from;
        place.to = to;
        place.face = on;
        place.t = along;
        place.position =
            domain.positions[from] + along * (domain.positions[to] - domain.positions[from]);
        places.push_back(place);
      };
      if (length <= rest) {
        put(a, b, face, t + length / side);
        return;
      }
      const double left = length - rest;
      for (const CreaseStep& step : crease_at.of(b)) {
        if (step.to == a) continue;
        const double next = (domain.positions[step.to] - pb).norm();
        if (next > 0) put(b, step.to, step.face, std::min(1.0, left / next));
      }
    };
    const double radius = points[i].radius;
    for (const double step : {0.25, 0.125, 0.0625, 0.03125, 0.015625}) {
      const double length = step * radius;
      if (at.from == at.to) {
        for (const CreaseStep& next : crease_at.of(at.from)) {
          walk(at.from, next.to, next.face, 0.0, length);
        }
      } else {
        walk(at.from, at.to, at.face, at.t, length);
        walk(at.to, at.from, at.face, 1.0 - at.t, length);
      }
    }
  };
  auto smooth_places = [&](std::uint32_t i) {
    const RelaxPoint& self = points[i];
    const Eigen::Vector3d normal = normals[i].cast<double>();
    // Away from the nearest disk, in the tangent plane; any tangent when there is none.
    Eigen::Vector3d away = Eigen::Vector3d::Zero();
    double nearest = std::numeric_limits<double>::infinity();
    for (const std::uint32_t j : near) {
      const double d = (self.position - points[j].position).norm() - points[j].radius;
      if (d < nearest) {
        nearest = d;
        away = self.position - points[j].position;
      }
    }
    away -= away.dot(normal) * normal;
    if (away.squaredNorm() < 1e-24) away = normal.unitOrthogonal();
    away.normalize();
    const Eigen::Vector3d side = normal.cross(away);
    for (const double step : {0.25, 0.125, 0.0625, 0.03125, 0.015625}) {
      for (int k = 0; k < 8; ++k) {
        const double angle = k * std::numbers::pi / 4;
        const Eigen::Vector3d target =
            self.position + step * self.radius * (std::cos(angle) * away + std::sin(angle) * side);
        Place place;
        double best = std::numeric_limits<double>::infinity();
        for (const std::uint32_t f : faces) {
          const auto& c = domain.planar_faces[f];
          const Eigen::Vector3d q = closest_point_on_triangle(
              target, domain.positions[c[0]], domain.positions[c[1]], domain.positions[c[2]]);
          const double d = (q - target).squaredNorm();
          if (d < best) {
            best = d;
            place.position = q;
            place.face = f;
          }
        }
        if (place.face == kNone) break;
        const auto& c = domain.planar_faces[place.face];
        place.coordinates = coordinates_on(place.position, domain.positions[c[0]],
                                           domain.positions[c[1]], domain.positions[c[2]]);
        places.push_back(place);
      }
    }
    for (const std::uint32_t v : vertices) {
      Place place;
      place.position = domain.positions[v];
      place.vertex = v;
      places.push_back(place);
    }
  };
  // Moves sample i to `place`: position, location, anchor, normal, crease spot.
  auto move_to = [&](std::uint32_t i, const Place& place) {
    RelaxPoint& self = points[i];
    grid.erase(i, self.position);
    anchor_remove(i);
    self.position = place.position;
    if (place.vertex != kNone) {
      self.location = domain.location[place.vertex];
      self.anchor = place.vertex;
    } else if (place.from != kNone) {
      const FaceIndex face = domain.planar_face_input[place.face];
      self.location = location_between(domain.input, domain.location[place.from],
                                       domain.location[place.to], place.t, face);
      self.anchor = place.t < 0.5 ? place.from : place.to;
      spot[i] = place;
      if (place.t == 0 || place.t == 1) spot[i].from = spot[i].to = self.anchor;
    } else {
      const auto& c = domain.planar_faces[place.face];
      const FaceIndex face = domain.planar_face_input[place.face];
      self.location.face = face;
      self.location.barycentric = Eigen::Vector3f::Zero();
      int nearest = 0;
      for (int k = 0; k < 3; ++k) {
        self.location.barycentric += static_cast<float>(place.coordinates[k]) *
                                     coordinates_in(domain.input, domain.location[c[k]], face);
        if (place.coordinates[k] > place.coordinates[nearest]) nearest = k;
      }
      self.anchor = c[nearest];
    }
    normals[i] = face_normal(domain.input, self.location.face).cast<float>();
    offset[i] = (self.position - domain.positions[self.anchor]).norm();
    self.is_moved = true;
    grid.insert(i, self.position);
    anchor_add(i);
    ++moves;
  };

  std::vector<std::pair<double, std::uint32_t>> by_gap(count);
  const std::size_t total = count * static_cast<std::size_t>(sweeps);
  std::size_t visited = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    // Tightest samples first: they decide rho, and they move before their neighbours settle.
    for (std::uint32_t i = 0; i < count; ++i) {
      gather(i);
      by_gap[i] = {gap_of(i, points[i].position), i};
    }
    std::sort(by_gap.begin(), by_gap.end());
    for (std::size_t rank = 0; rank < count; ++rank, ++visited) {
      const std::uint32_t i = by_gap[rank].second;
      if (visited % 1024 == 0 && keep_going && !keep_going(static_cast<double>(visited) / total)) {
        return false;
      }
      RelaxPoint& self = points[i];
      if (self.is_fixed || self.point_class == VertexClass::kCorner) continue;
      gather(i);
      surroundings(i);
      places.clear();
      if (self.point_class == VertexClass::kSharp) {
        crease_places(i);
      } else {
        smooth_places(i);
      }
      const double current = gap_of(i, self.position);
      const double limit = kMaxMove * self.radius;
      double best = std::max(current, 0.0) + 1e-6 * self.radius;
      const Place* chosen = nullptr;
      for (const Place& place : places) {
        if ((place.position - self.position).norm() > limit) continue;
        const double gap = gap_of(i, place.position);
        if (gap > best && keeps_cover(place.position)) {
          best = gap;
          chosen = &place;
        }
      }
      if (chosen) move_to(i, *chosen);
    }
  }
  return true;
}

}  // namespace bluedart::core::detail
