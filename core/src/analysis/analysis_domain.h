#pragma once
// The grid the analysis measures geodesics on (paper section 4): the checked input M, its
// dithered refinement M_sub (longest-edge bisection or the paper's subdivision levels), the
// edge graph of M_sub with its unfolded edges, the vertex areas of the uniform term and the
// closest-point grid over M. Built once per analyze() call and shared by the runs. Private
// to core/src.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/closest_point_grid.h"
#include "analysis/graph_search.h"
#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core::detail {

struct AnalysisDomain {
  TriangleMesh mesh;    ///< checked input M
  double area = 0;      ///< |M|
  double diagonal = 0;  ///< of M's bounding box
  std::size_t components = 0;
  SubdividedMesh sub;       ///< dithered M_sub, vertices in Morton order
  CompactGraph graph;       ///< of M_sub
  float shortest_edge = 0;  ///< of graph, the bucket width of the per-point searches
  /// Position and barycentric area of each M_sub vertex, side by side for the searches.
  struct VertexRecord {
    Eigen::Vector3d position;
    double area = 0;
  };
  std::vector<VertexRecord> vertices;
  std::vector<std::uint32_t> children_offset;  ///< M_sub faces of each input face (CSR)
  std::vector<FaceIndex> children;
  std::unique_ptr<FaceGrid> grid;  ///< over the input faces
};

/// The steps of prepare_domain, for callers that run some of them side by side. Each writes
/// only the members it names, so steps of different groups below may run at once:
/// {build_face_grid, point projection} beside refine_domain, then build_search_graph beside
/// index_sub_faces and the location of points in M_sub.

/// Checks `input`: mesh, area, diagonal, components. Errors: those of check_mesh, kBadInput
/// (zero area).
Result<AnalysisDomain> check_input(const TriangleMesh& input, const SpectrumOptions& options);

/// grid, over the checked input.
void build_face_grid(AnalysisDomain& domain);

/// sub, for runs of at most `largest_count` points (the densest run sets the resolution:
/// d_max spans about options.edges_per_dmax edges), its vertices in Morton order.
/// Errors: kLimitExceeded (the vertex budget gives edges longer than d_max).
Result<void> refine_domain(AnalysisDomain& domain, std::size_t largest_count,
                           const SpectrumOptions& options);

/// graph and shortest_edge, from sub.
void build_search_graph(AnalysisDomain& domain, std::size_t largest_count,
                        const SpectrumOptions& options);

/// vertices and children, from sub.
void index_sub_faces(AnalysisDomain& domain);

/// All the steps above in order: the domain for runs of at most `largest_count` points.
Result<AnalysisDomain> prepare_domain(const TriangleMesh& input, std::size_t largest_count,
                                      const SpectrumOptions& options);

/// `value` with 6 significant digits, for error messages.
std::string format_number(double value);

}  // namespace bluedart::core::detail
