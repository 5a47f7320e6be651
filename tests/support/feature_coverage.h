#pragma once
// How well a sample set keeps the input's sharp features, measured with the sampler's own
// feature definitions (core's public classification API) but none of its code paths:
// - corner: an input vertex that classify_vertices classes kCorner; it is hit when a sample of
//   class kCorner lies on it (within 1e-6 of the bounding-box diagonal).
// - crease: an input edge whose faces' normal tensor (normal_tensor_eigenvalues) has
//   l2 >= sharp_threshold, the sampler's crease test (0.1: a dihedral angle of about 37 degrees).
// - crease coverage: the share of the creases' total length that lies within the conflict
//   distance 2 R_s of a sample s of class kSharp or kCorner, in the reference geodesic metric
//   (reference_metric.h). A set that is maximal on the creases scores 1: a crease point farther
//   than 2 R from every feature sample would have been a valid candidate when the sampler threw
//   the crease vertices (before any smooth one).
// With `any_class` the classes are ignored (any sample counts; for peers without classes).
//
// And the issue-20 judge's definitions (judge_corners, judge_figures), independent of the
// classification: an edge's dihedral angle is the angle between its two faces' normals
// (oriented when the faces agree across it); a judge crease is an edge above 60 degrees, a
// judge corner a vertex where three or more judge creases meet. A corner is hit when some
// sample (any class) lies within 0.25 d_max of it, a crease point is covered when some sample
// lies within 0.5 d_max of it, both in the reference geodesic metric.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "reference_metric.h"

namespace bluedart::testing {

struct FeatureFigures {
  std::size_t corners = 0;      // input corner vertices
  std::size_t corners_hit = 0;  // of them, with a corner-class sample on them
  double crease_length = 0;     // total length of the crease edges
  double crease_covered = 0;    // of it, within 2 R_s of a feature sample
  double crease_fraction() const {
    return crease_length > 0 ? crease_covered / crease_length : 1.0;
  }
};

namespace detail {

// Counts the corners of `mesh` (checked) and those hit by `points` into `figures`; returns
// the crease edges, sorted.
inline std::vector<std::pair<std::uint32_t, std::uint32_t>> feature_corners_and_creases(
    const core::TriangleMesh& mesh, const core::PointSet& points, bool any_class,
    const core::ClassificationOptions& classification, FeatureFigures& figures) {
  // Crease edges: the faces of each undirected edge, then the sampler's tensor test.
  std::unordered_map<std::uint64_t, std::vector<core::FaceIndex>> edge_faces;
  auto key = [](std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
  };
  for (core::FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k)
      edge_faces[key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3])].push_back(f);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> creases;
  for (const auto& [edge, faces] : edge_faces) {
    if (faces.size() < 2) continue;
    if (core::normal_tensor_eigenvalues(mesh, faces)[1] >= classification.sharp_threshold) {
      creases.push_back({std::uint32_t(edge >> 32), std::uint32_t(edge & 0xffffffffu)});
    }
  }
  std::sort(creases.begin(), creases.end());

  // Corners, and the samples on them by a hash of positions (cells of 4x the tolerance).
  const double tolerance = 1e-6 * core::bounding_box(mesh).diagonal();
  const core::VertexFeatures features = core::classify_vertices(mesh, classification);
  const double cell = std::max(tolerance * 4, 1e-300);
  auto cell_key = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const auto c = [&](double x, int d) {
      return std::uint64_t(std::int64_t(std::floor(x / cell)) + d) & 0x1fffff;
    };
    return (c(p.x(), dx) << 42) | (c(p.y(), dy) << 21) | c(p.z(), dz);
  };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> corner_at;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    if (features.classes[v] != core::VertexClass::kCorner) continue;
    ++figures.corners;
    corner_at[cell_key(mesh.positions[v], 0, 0, 0)].push_back(v);
  }
  std::vector<bool> hit(mesh.positions.size(), false);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool corner_class = any_class || (points.classes.size() == points.size() &&
                                            points.classes[i] == core::VertexClass::kCorner);
    if (!corner_class) continue;
    const Eigen::Vector3d& p = points.positions[i];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = corner_at.find(cell_key(p, dx, dy, dz));
          if (it == corner_at.end()) continue;
          for (const std::uint32_t v : it->second) {
            if ((mesh.positions[v] - p).norm() <= tolerance) hit[v] = true;
          }
        }
  }
  for (const bool h : hit) figures.corners_hit += h ? 1 : 0;
  return creases;
}

}  // namespace detail

// Points along the creases every `step` or less (both ends of every crease edge included) and
// the pieces between consecutive ones.
struct CreaseProbes {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<std::uint32_t, 2>> pieces;
  std::vector<double> lengths;
};

inline CreaseProbes crease_probes(
    const core::TriangleMesh& mesh,
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& creases, double step) {
  CreaseProbes probes;
  for (const auto& [a, b] : creases) {
    const Eigen::Vector3d p = mesh.positions[a];
    const Eigen::Vector3d q = mesh.positions[b];
    const double length = (q - p).norm();
    const int count = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int k = 0; k <= count; ++k) {
      if (k > 0) {
        const auto last = static_cast<std::uint32_t>(probes.points.size());
        probes.pieces.push_back({last - 1, last});
        probes.lengths.push_back(length / count);
      }
      probes.points.push_back(p + (q - p) * (static_cast<double>(k) / count));
    }
  }
  return probes;
}

// Spacing (reference_metric.h) and feature figures of `points` from one reference metric, the
// crease probes joining it as extra point nodes. The crease coverage is measured in the
// reference metric (surface geodesics, as the sampler's disks are): starting labels -2 R_s at
// the feature samples, so a probe is covered where its label is <= 0; along a piece of length
// L with end labels a, b the label is at most min(a + s, b + L - s), so the covered length
// is min(L, max(0, -a) + max(0, -b)). Probes lie at most R_min / 4 apart.
struct QualityFigures {
  SpacingFigures spacing;
  FeatureFigures features;
};

inline QualityFigures quality_figures(const core::TriangleMesh& mesh, const core::PointSet& points,
                                      bool any_class = false, double fineness = 8.0,
                                      const core::ClassificationOptions& classification = {}) {
  QualityFigures out;
  auto checked = core::check_mesh(mesh);
  if (!checked || points.size() < 2) return out;
  const auto creases = detail::feature_corners_and_creases(checked->mesh, points, any_class,
                                                           classification, out.features);
  const double d_max = packing_distance(mesh, points.size());
  const bool with_radii = points.radii.size() == points.size();
  double smallest = INFINITY;
  if (with_radii) {
    for (const float r : points.radii) {
      if (r > 0) smallest = std::min(smallest, 0.25 * r);
    }
  }
  const double step = std::max(std::isfinite(smallest) ? smallest : d_max / 8, d_max / 32);
  const CreaseProbes probes = crease_probes(checked->mesh, creases, step);
  std::vector<Eigen::Vector3d> nodes = points.positions;
  nodes.insert(nodes.end(), probes.points.begin(), probes.points.end());
  const ReferenceMetric metric(mesh, nodes, d_max / fineness);
  out.spacing = spacing_figures(metric, mesh, points);
  for (const double length : probes.lengths) out.features.crease_length += length;
  if (!with_radii || probes.pieces.empty()) return out;
  std::vector<std::pair<int, double>> sources;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool feature = any_class || (points.classes.size() == points.size() &&
                                       points.classes[i] != core::VertexClass::kSmooth);
    if (feature && points.radii[i] > 0)
      sources.push_back({metric.point_node(i), -2.0 * points.radii[i]});
  }
  const auto label = metric.distances(sources, 0.0);
  auto reach = [&](std::uint32_t probe) {
    const double value = label[metric.point_node(points.size() + probe)];
    return std::isfinite(value) ? std::max(0.0, -value) : 0.0;
  };
  for (std::size_t k = 0; k < probes.pieces.size(); ++k) {
    out.features.crease_covered +=
        std::min(probes.lengths[k], reach(probes.pieces[k][0]) + reach(probes.pieces[k][1]));
  }
  return out;
}

// Feature figures alone (builds a reference metric; quality_figures shares it with spacing).
inline FeatureFigures feature_figures(const core::TriangleMesh& mesh, const core::PointSet& points,
                                      bool any_class = false) {
  return quality_figures(mesh, points, any_class).features;
}

// Edges (a < b) whose dihedral angle exceeds `min_degrees`, sorted.
inline std::vector<std::pair<std::uint32_t, std::uint32_t>> judge_creases(
    const core::TriangleMesh& mesh, double min_degrees = 60.0) {
  std::unordered_map<std::uint64_t, std::vector<std::pair<core::FaceIndex, bool>>> edge_faces;
  for (core::FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.faces[f][k];
      const std::uint32_t b = mesh.faces[f][(k + 1) % 3];
      edge_faces[(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b)].push_back({f, a < b});
    }
  }
  const double min_cos = std::cos(min_degrees * 3.14159265358979323846 / 180);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> creases;
  for (const auto& [edge, faces] : edge_faces) {
    if (faces.size() != 2) continue;
    double cosine =
        core::face_normal(mesh, faces[0].first).dot(core::face_normal(mesh, faces[1].first));
    if (faces[0].second == faces[1].second) cosine = std::abs(cosine);  // orientations disagree
    if (cosine < min_cos)
      creases.push_back({std::uint32_t(edge >> 32), std::uint32_t(edge & 0xffffffffu)});
  }
  std::sort(creases.begin(), creases.end());
  return creases;
}

// Vertices where three or more judge creases meet, in increasing order.
inline std::vector<std::uint32_t> judge_corners(const core::TriangleMesh& mesh,
                                                double min_degrees = 60.0) {
  std::vector<int> count(mesh.positions.size(), 0);
  for (const auto& [a, b] : judge_creases(mesh, min_degrees)) {
    ++count[a];
    ++count[b];
  }
  std::vector<std::uint32_t> corners;
  for (std::uint32_t v = 0; v < count.size(); ++v) {
    if (count[v] >= 3) corners.push_back(v);
  }
  return corners;
}

struct JudgeFigures {
  std::size_t corners = 0;
  std::size_t corners_hit = 0;  // a sample within 0.25 d_max
  double crease_length = 0;
  double crease_covered = 0;  // within 0.5 d_max of a sample
  double worst_corner = 0;    // largest corner-to-nearest-sample distance / d_max
  double crease_fraction() const {
    return crease_length > 0 ? crease_covered / crease_length : 1.0;
  }
};

// The judge's figures of `points` on `mesh` (checked here) in the reference metric.
inline JudgeFigures judge_figures(const core::TriangleMesh& mesh, const core::PointSet& points,
                                  double fineness = 8.0) {
  JudgeFigures out;
  auto checked = core::check_mesh(mesh);
  if (!checked || points.size() < 2) return out;
  const core::TriangleMesh& clean = checked->mesh;
  const double d_max = packing_distance(mesh, points.size());
  const auto corners = judge_corners(clean);
  const CreaseProbes probes = crease_probes(clean, judge_creases(clean), d_max / 16);
  std::vector<Eigen::Vector3d> nodes = points.positions;
  for (const std::uint32_t v : corners) nodes.push_back(clean.positions[v]);
  nodes.insert(nodes.end(), probes.points.begin(), probes.points.end());
  const ReferenceMetric metric(mesh, nodes, d_max / fineness);
  std::vector<int> sources;
  for (std::size_t i = 0; i < points.size(); ++i) sources.push_back(metric.point_node(i));
  const auto distance = metric.distances(sources, 2.0 * d_max);
  out.corners = corners.size();
  for (std::size_t c = 0; c < corners.size(); ++c) {
    const double d = distance[metric.point_node(points.size() + c)];
    if (d <= 0.25 * d_max) ++out.corners_hit;
    out.worst_corner = std::max(out.worst_corner, std::isfinite(d) ? d / d_max : 2.0);
  }
  const std::size_t first_probe = points.size() + corners.size();
  auto reach = [&](std::uint32_t probe) {
    const double d = distance[metric.point_node(first_probe + probe)];
    return std::isfinite(d) ? std::max(0.0, 0.5 * d_max - d) : 0.0;
  };
  for (std::size_t k = 0; k < probes.pieces.size(); ++k) {
    out.crease_length += probes.lengths[k];
    out.crease_covered +=
        std::min(probes.lengths[k], reach(probes.pieces[k][0]) + reach(probes.pieces[k][1]));
  }
  return out;
}

}  // namespace bluedart::testing
