#pragma once
// The gap fill of a dart-throwing pass (SampleOptions::fill_gaps; beyond the paper). Private
// to core/src.
//
// A set maximal over M_sub's vertices leaves gaps where no vertex is free but a point between
// vertices is. After every vertex has been tried, this turns such points into smooth samples:
// a point p counts as free when its chord to every kept sample s is at least R(s) + R(p); the
// chord bounds the geodesic from below, so no two disks overlap in true geodesics either.
// A kept sample whose surface normal is more than 120 degrees from the point's (a fold or a
// thin wall) blocks it by chord only when the graph also reaches it within 1.5
// (R(s) + R(p)) of the point (the dart thrower's chord test): the far side of a plate thinner
// than the radius is close in space only, and blocked every point of it. That search reads
// and, where it proves expensive, builds the pass's distance fields (distance_fields.h).

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/features/classification.h"
#include "bluedart/core/mesh/mesh.h"
#include "domain/shortest_paths.h"
#include "sampling/distance_fields.h"
#include "sampling/point_grid.h"
#include "sampling/radius_field.h"
#include "sampling/target_search.h"

namespace bluedart::core::detail {

// A sample placed between M_sub's vertices: smooth, inside one input face.
struct FillPoint {
  Eigen::Vector3d position;
  SurfaceLocation location;
  float radius_factor = 1.0f;
  std::uint32_t anchor = 0;  // the M_sub vertex nearest to it among its face's corners
};

// M_sub as the fill sees it: per vertex its position, input location, class and radius
// factor (R(v) = unit * factor), and the faces that lie inside one input face, with it and
// their longest side.
struct GapFillDomain {
  const TriangleMesh& input;
  std::span<const Eigen::Vector3d> positions;
  std::span<const SurfaceLocation> location;
  std::span<const VertexClass> classes;
  std::span<const float> radius_factor;
  std::span<const std::array<std::uint32_t, 3>> planar_faces;
  std::span<const FaceIndex> planar_face_input;
  std::span<const float> planar_face_longest_side;
  const SurfaceGraph& graph;  // M_sub's graph (the far-side test)
  // Trial points per face: the centroid and trials - 1 random ones, in [1, kUniformTrials].
  // The free regions a maximal vertex set leaves are often a small part of a face: with 7, a
  // maximal set in the reference metric still took 2-3% more samples on rocker_arm and
  // spot_quadrangulated in uniform mode. The dart thrower passes kUniformTrials when the
  // radius field is uniform (has_uniform_radius: --uniform, or a flat input; rho
  // +0.005-0.007 at 1500 samples), else kTrials (the adaptive mode's rho is set by the corner and crease
  // caps; its samples stay as they were).
  static constexpr int kTrials = 7;
  static constexpr int kUniformTrials = 24;
  int trials = kTrials;
};

// Whether every point of the triangle with corners *corner[k] lies inside one of the disks of
// radius short_of[k] around them (a disk with short_of[k] <= 0 covers nothing), by a margin of
// 1e-6 of the largest squared radius in power distance (|p - c_k|^2 - short_of[k]^2): when true,
// no point p of it has |p - c_k| >= short_of[k] for every k, so no trial point of the face can
// reach the radius (short_of[k] = radius - clearance(corner k)). False when undecided (a
// sliver). The lowest power distance is a minimum of convex functions, so its maximum over the
// triangle lies at a vertex of a power cell restricted to it: a corner, a point of a side
// where two power distances are equal, or the point where all three are; only those are
// tested.
bool corner_disks_cover(const std::array<const Eigen::Vector3d*, 3>& corner,
                        const std::array<double, 3>& short_of);

class GapFill {
 public:
  // Keeps references to `domain`'s arrays; `seed` draws the face order and the trial points.
  GapFill(const GapFillDomain& domain, std::uint64_t seed);

  // Fills one pass's gaps. `clearance`: per vertex, the graph distance from it to the nearest
  // kept disk (exact below the largest radius). `kept`: the kept samples by position, in cells
  // of side at least 2 R_max; ids below the vertex count are vertices, the others
  // vertex count + an index into `fills`. New fills are appended to `samples`, `fills` and
  // `kept`. `keep_going(fraction)` is asked now and then; false stops (returns false).
  // `fields`: the pass's distance fields (their reach covers the far-side bounds), which the
  // far-side test reads and adds to.
  bool run(double radius_unit, std::span<const float> clearance, PointGrid& kept,
           std::vector<std::uint32_t>& samples, std::vector<FillPoint>& fills,
           const std::function<bool(double)>& keep_going, DistanceFields& fields);

  // Vertices expanded by the last run's far-side searches and the fields they built.
  std::size_t far_side_vertices() const { return far_side_vertices_; }

 private:
  GapFillDomain domain_;
  std::uint64_t seed_;
  float min_factor_ = std::numeric_limits<float>::infinity();  // over every vertex
  std::vector<std::uint32_t> candidates_;                      // faces tried, in random order
  StampedLabels far_labels_;  // the far-side test's graph search: its labels,
  TargetSearch far_search_;   // and the search (target_search.h)
  std::size_t far_side_vertices_ = 0;
  std::vector<std::pair<std::uint32_t, float>> across_;  // chord-close, other sheet: (id, sum)
  // The far-side answers that hold for every point of one face (see the .cpp): per target
  // (anchor vertex, bound), 1 within the bound, 0 beyond it, 2 neither, for face memo_face_.
  struct FaceVerdict {
    std::pair<std::uint32_t, float> target;
    std::uint8_t verdict;
  };
  std::uint32_t memo_face_ = std::numeric_limits<std::uint32_t>::max();
  std::vector<FaceVerdict> memo_;
  // Each corner of memo_face_ started at its farthest corner's distance (slack included).
  std::array<float, 3> memo_start_{};
  std::vector<std::pair<std::uint32_t, float>> undecided_;
  std::vector<std::pair<Eigen::Vector3d, double>> near_;  // near a face: (position, sum^2)
};

}  // namespace bluedart::core::detail
