#pragma once
// The points of one run placed in the analysis domain: each point projected onto M, given a
// tangent frame, and located in the M_sub face that holds it (its corners and barycentric
// coordinates), plus the reverse index from M_sub vertices to the points whose face they are
// a corner of. Private to core/src.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "analysis/analysis_domain.h"
#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/error.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core::detail {

/// A point inserted into M_sub.
struct LocatedPoint {
  Eigen::Vector3d position;  ///< on the surface
  FaceIndex sub_face = 0;
  std::array<std::uint32_t, 3> corners{};  ///< of sub_face
  Eigen::Vector3d weights;                 ///< barycentric coordinates in sub_face
  Eigen::Vector3d tangent_u;               ///< tangent frame of the differentials
  Eigen::Vector3d tangent_v;
};

struct LocatedRun {
  std::vector<LocatedPoint> points;
  std::vector<std::uint32_t> corner_offset;  ///< points having M_sub vertex v as a face corner
  std::vector<std::uint32_t> corner_points;
  double max_surface_distance = 0;
  double longest_edge = 0;  ///< longest edge of the faces holding points
  /// Points in the Morton order of their first corner: consecutive searches then cover
  /// overlapping parts of M_sub and find them in cache.
  std::vector<std::uint32_t> order;
};

/// Tangent frame (u, v) from a unit normal: u = the world axis least aligned with the normal,
/// projected; the normal is signed so that its largest component is positive, so that frames
/// agree on a plane whatever the winding.
void tangent_frame(Eigen::Vector3d normal, Eigen::Vector3d& u, Eigen::Vector3d& v);

/// A run projected onto M (positions and tangent frames set, faces not yet located in M_sub).
struct ProjectedRun {
  std::vector<LocatedPoint> points;
  std::vector<FaceIndex> parent;  ///< input face holding each point
  double max_surface_distance = 0;
};

/// Projects run `run_index` onto the checked input with domain.grid (needs neither sub nor
/// graph). The normal of a point is the sign-aligned sum of the normals of the input faces
/// touching it.
/// Errors: kBadInput naming the run and point (non-finite coordinate; farther from M than
/// options.surface_tolerance x the bounding-box diagonal).
Result<ProjectedRun> project_points(const AnalysisDomain& domain, const PointSet& run,
                                    std::size_t run_index, const SpectrumOptions& options);

/// Locates a projected run in M_sub (needs sub and children, not graph): faces, barycentric
/// coordinates, search order, corner index.
LocatedRun locate_projected(const AnalysisDomain& domain, ProjectedRun projected);

/// project_points, then locate_projected.
Result<LocatedRun> locate_points(const AnalysisDomain& domain, const PointSet& run,
                                 std::size_t run_index, const SpectrumOptions& options);

}  // namespace bluedart::core::detail
