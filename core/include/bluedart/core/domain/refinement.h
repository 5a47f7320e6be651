#pragma once
/// \file The sampling domain refined to a target edge length, independent of the input's
/// tessellation (DESIGN.md "Sampling domain"; the paper's uniform midpoint levels are
/// subdivision.h): longest-edge bisection until no edge is longer than h, then intrinsic
/// Delaunay edge flips (Bobenko & Springborn 2007; Sharp, Soliman & Crane 2019), so that the
/// graph's edges are well shaped whatever the input's triangles were (fans, strips, slivers).
/// Vertices never move off the input: each is an input vertex or a point of an input edge or
/// face, with its location. Flipped edges are straight paths over the faces they cross, so
/// graph distances remain lengths of real surface paths.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core {

/// How to refine.
struct RefinementOptions {
  /// h: no edge of the refined mesh is longer than this (mesh units), unless the vertex
  /// budget stops the refinement first (then every edge is at most the h reached). > 0.
  double max_edge_length = 0.01;
  /// Vertex budget. Range [3, 2^31).
  std::size_t max_vertices = kDefaultMaxDomainVertices;
  /// Each split point moves along its edge by a uniform random fraction in
  /// [-dither_amount, +dither_amount] of the edge around the midpoint. Range [0, 0.5).
  double dither_amount = 0.1;
  std::uint64_t seed = 0;      ///< seed of the dithering
  bool delaunay_flips = true;  ///< intrinsic Delaunay flips after the splits
  /// Graph with, for every interior edge, the straight path between the two opposite
  /// vertices over its two (intrinsic) triangles, when that path crosses the edge.
  bool unfolded_edges = true;
  /// Worker threads for the per-edge work (edge lengths, the flips' first Delaunay test of
  /// every edge); 0: every core. The domain is the same bytes for any value. Range [0, 1024].
  unsigned threads = 1;
  /// The area of the mesh to refine (mesh units squared) when the caller has measured it
  /// (surface_area(mesh), which the vertex estimate reads); 0: measured here. >= 0.
  double surface_area = 0;
  /// Progress of this stage, 0..1; return false to stop (refine_domain returns kCancelled).
  /// Called every few thousand splits or flips.
  std::function<bool(double fraction)> progress;
};

/// The refinement build_domain applies with DomainKind::kRefined to a checked mesh of area
/// `surface_area` for patches of radius `min_radius`: no edge longer than
/// min_radius / radius_in_edges nor than the edge of an equilateral triangle of the paper's
/// mean face area, within max_vertices, dithered as `options` says, with that area as its
/// surface_area. No progress callback.
RefinementOptions refinement_options(const DomainOptions& options, double surface_area,
                                     double min_radius);

/// Refines `mesh` into M_sub (stats: splits, flips, max_edge_length, budget_limited).
/// \pre `mesh` passed check_mesh. Errors: kInvalidArgument (an option, named), kCancelled (the
/// progress callback said stop).
Result<SamplingDomain> refine_domain(const TriangleMesh& mesh, const MeshTopology& topology,
                                     const RefinementOptions& options);
/// As above, dropping its reference to `topology` (not null) as soon as the refinement has
/// copied its tables, before the stage's peak of memory: the tables are freed then unless the
/// caller keeps another reference.
Result<SamplingDomain> refine_domain(const TriangleMesh& mesh,
                                     std::shared_ptr<const MeshTopology> topology,
                                     const RefinementOptions& options);
/// As above, with the topology built here (and freed as early).
Result<SamplingDomain> refine_domain(const TriangleMesh& mesh, const RefinementOptions& options);

}  // namespace bluedart::core
