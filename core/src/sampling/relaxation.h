#pragma once
// Farthest-point relaxation of a dart-throwing result (beyond the paper; optional,
// SampleOptions::relax_sweeps). Private to core/src.
//
// Each sweep visits the samples tightest first and moves each one, but the fixed ones
// (corners, and samples whose radius the thrower capped), to the nearby point of the surface
// whose nearest other disk is farthest on the surface, when that gap beats the current one.
// The distance on the surface is the hinge distance: over the line where the two samples'
// tangent planes meet, both planes unfolded into one (exact for two points on the two faces
// of a crease; the chord where the normals are within 25 degrees), and the chord to a corner
// (which lies on every face around it). Moves are continuous
// (points between M_sub's vertices, like the gap fill's) and at most half the sample's radius:
// - a smooth sample tries steps in its tangent plane (away from its nearest disk and in eight
//   directions, five step lengths) projected onto M_sub's planar faces (flat, inside one input
//   face: a point on them is on the surface), and the free M_sub vertices of its class;
// - a crease sample (sharp class) moves along its crease only, a 1-D step: onto points of the
//   crease segments at its place (M_sub sides with both ends non-smooth whose two planar faces
//   fold by more than 25 degrees, or that lie on an input edge whose faces do), so it settles
//   between its neighbours on the crease and on both faces beside it. Where M_sub has no such
//   segment at its thrown place (the intrinsic flips left no M_sub edge along the crease, as
//   on a thin plate's rim), it walks the crease paths instead: the input's fold edges whose
//   M_sub vertices are all non-smooth, on past an end onto the paths there.
// A sample keeps its radius. The new place must be clear in straight lines of every disk near
// on the surface: |q - p_j| >= R_i + R_j (the chord bounds the geodesic from below, so no two
// disks overlap in true geodesics; the gap fill's rule). Near on the surface: within
// 0.5 R_i + 1.5 (R_i + R_j) in a straight line and, unless its normal is within 60 degrees of
// the sample's (same sheet), in the graph too, so the far side of a plate thinner than the
// radius does not steer the moves.
//
// Crease coverage is kept: probes lie along the input's crease edges (faces folding by more
// than 36.9 degrees, the classification's crease angle), cover_distance / 12 apart. A probe
// within `cover_distance` of the sample and covered by no other must stay within
// max(its distance now, 0.95 cover_distance) of the sample's new place. Another sample covers
// a probe when within 0.95 cover_distance of it and on one of the probe's two faces (on its
// plane and on its side of the fold; a corner, or a smooth sample with that face's normal),
// where the straight line is the geodesic. Likewise a corner in issue 20's judge's sense (an
// input vertex where three or more edges folding by more than 60 degrees meet) that only the
// sample hits within 0.5 cover_distance must stay within max(its distance now, 0.95 of that).
// Corners stay.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/features/classification.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"
#include "sampling/radius_field.h"

namespace bluedart::core::detail {

/// An input edge between exactly two faces whose normals are more than 25 degrees apart: the
/// folds the crease steps and the crease probes follow. `a < b`; `faces` in increasing order.
struct FoldEdge {
  VertexIndex a = 0, b = 0;
  std::array<FaceIndex, 2> faces{};
};

/// The fold edges of `input`, sorted by (a, b), read off the tables sample() built once
/// (so the relaxation needs no topology of its own). Time linear in the edge count.
std::vector<FoldEdge> fold_edges(const TriangleMesh& input, const MeshTopology& topology);

struct RelaxationDomain {
  const TriangleMesh& input;
  std::span<const FoldEdge> folds;  // fold_edges(input, its topology)
  const SurfaceGraph& graph;
  std::span<const Eigen::Vector3d> positions;  // per M_sub vertex
  std::span<const SurfaceLocation> location;   // per M_sub vertex, on the input
  std::span<const VertexClass> classes;        // per M_sub vertex
  // M_sub's faces that lie inside one input face, and that face (SamplingDomain::planar_faces).
  std::span<const std::array<std::uint32_t, 3>> planar_faces;
  std::span<const FaceIndex> planar_face_input;
  float cover_distance = 0;  // mesh units, >= 0: crease_cover_distance (radius_field.h)
};

/// A sample as the relaxation sees it.
struct RelaxPoint {
  Eigen::Vector3d position;
  SurfaceLocation location;  // on the input
  std::uint32_t anchor = 0;  // the M_sub vertex at or nearest to it
  VertexClass point_class = VertexClass::kSmooth;
  float radius = 0;       // mesh units, > 0; kept
  bool is_fixed = false;  // in: stays where it is
  bool is_moved = false;  // out: left its place
};

/// Relaxes `points` (moved in place; order kept) for `sweeps` sweeps (the header's rules).
/// `keep_going(fraction)` is asked between samples now and then; false stops (returns false).
/// Returns the number of moves made through `moves`.
bool relax_samples(const RelaxationDomain& domain, std::vector<RelaxPoint>& points, int sweeps,
                   const std::function<bool(double)>& keep_going, std::size_t& moves);

}  // namespace bluedart::core::detail
