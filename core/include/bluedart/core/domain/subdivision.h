#pragma once
/// \file Adaptive midpoint subdivision (paper section 3.2.2 "Low-complexity Dart Throwing";
/// the grid-vs-radius rule and the dithered mode of section 4 and DESIGN.md).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core {

/// How many times to subdivide, and how.
struct SubdivisionOptions {
  /// Paper's rule: subdivide until the mean face area is at most this fraction of |M|.
  /// Range (0, 1]; the paper uses 2.5e-5.
  double max_mean_face_area_fraction = 2.5e-5;
  /// Our rule for the paper's levels: subdivide until R_min / (mean edge length) is at least
  /// this, so that patches span several grid edges. 0 disables the rule. Range [0, 64].
  double min_radius_in_edges = 1.5;
  /// Vertex budget of M_sub: no level is added that would exceed it (the report says so).
  /// Range [1, 2^31).
  std::size_t max_vertices = kDefaultMaxDomainVertices;
  /// Hard cap on levels. Range [0, 12].
  int max_levels = 10;
  /// Dithered subdivision: each new vertex moves along its edge by a uniform random fraction
  /// of the edge length in [-dither_amount, +dither_amount] around the midpoint.
  bool dithered = false;
  /// Range [0, 0.5). The sampler and the analysis both use 0.1: the shifts compound over the
  /// levels, and at 0.25 a 4-level grid's paths bend enough to skew graph distances.
  double dither_amount = 0.1;
  /// Seed of the dithering; unused when not dithered.
  std::uint64_t seed = 0;
};

/// The subdivided mesh M_sub and how it maps to the input M.
struct SubdividedMesh {
  TriangleMesh mesh;                      ///< M_sub; its first vertices are M's, same order
  std::vector<FaceIndex> parent_face;     ///< input face of each M_sub face
  std::vector<SurfaceLocation> location;  ///< input location of each M_sub vertex
  int levels = 0;                         ///< subdivisions applied
  bool budget_limited = false;            ///< a wanted level was skipped for max_vertices
};

/// The subdivision options of DomainKind::kSubdivisionLevels (radius_in_edges resolved).
SubdivisionOptions subdivision_options(const DomainOptions& options);

/// Number of levels the rules ask for on `mesh` when patches have radius `min_radius`
/// (pass 0 to apply the area rule only), and whether the vertex budget cut it.
struct SubdivisionPlan {
  int levels = 0;
  bool budget_limited = false;
};
SubdivisionPlan plan_subdivision(const TriangleMesh& mesh, double min_radius,
                                 const SubdivisionOptions& options);

/// Applies `levels` midpoint subdivisions (1-to-4 splits), dithered when asked.
/// Precondition: `mesh` passed check_mesh (valid indices).
SubdividedMesh subdivide(const TriangleMesh& mesh, int levels, const SubdivisionOptions& options);

/// M_sub as the dart thrower needs it, straight from the levels: positions, input locations
/// and the edge graph, with no face list (the last level's edges are generated directly, which
/// saves the faces' memory and the graph's deduplication). Same vertices, in the same order, as
/// subdivide(); stats.levels and stats.face_count say what it has. No vertex areas nor planar
/// faces (the gap fill does not run on the levels). \pre `mesh` passed check_mesh.
SamplingDomain subdivide_to_graph(const TriangleMesh& mesh, int levels,
                                  const SubdivisionOptions& options);

}  // namespace bluedart::core
