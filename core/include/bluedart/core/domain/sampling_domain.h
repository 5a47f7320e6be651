#pragma once
/// \file M_sub, the sampling domain: the candidate positions of the dart thrower, where each lies
/// on the input, and the graph whose distances stand for geodesics (paper section 3.2.2).
/// Both builders produce it directly: refine_domain (refinement.h: longest-edge bisection and
/// intrinsic Delaunay flips, the default) and subdivide_to_graph (subdivision.h: the paper's
/// uniform midpoint levels). build_domain picks one from DomainOptions.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/domain/surface_location.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core {

/// The default vertex budget of M_sub (DomainOptions, RefinementOptions, SubdivisionOptions).
inline constexpr std::size_t kDefaultMaxDomainVertices = 100'000'000;

/// How M_sub is built.
enum class DomainKind {
  /// refine_domain: longest-edge bisection to an edge length set by R_min, then intrinsic
  /// Delaunay flips. Independent of the input's tessellation (fans, strips, slivers).
  kRefined,
  /// The paper's uniform midpoint levels (subdivide_to_graph): M_sub inherits the input's
  /// triangle shapes and sizes. Kept to compare against.
  kSubdivisionLevels,
};

/// Options of the sampling domain. Every field has a working default.
struct DomainOptions {
  DomainKind kind = DomainKind::kRefined;
  /// R_min over the grid's edge length: kRefined, no edge longer than R_min / this; levels,
  /// subdivide until R_min / (mean edge length) is at least this. Absent: the kind's default
  /// (kRefined 1.25, which with the gap fill keeps the spacing of 1.5 at about 0.65 of the
  /// size of M_sub, README "Spacing"; levels 1.5). 0: the area rule alone. Range [0, 64].
  std::optional<double> radius_in_edges;
  /// The paper's area rule: no edge longer than that of an equilateral triangle of this
  /// fraction of |M| (kRefined), or levels until the mean face area is at most it. (0, 1].
  double max_mean_face_area_fraction = 2.5e-5;
  /// Vertex budget of M_sub; the report says when it bound. Range [1, 2^31) (the refinement
  /// uses at least 3). The default holds a 50M-face scan at a million samples; its peak is
  /// about 250 B per M_sub vertex (README, "Scan-sized jobs"), so callers without that much
  /// memory set SampleOptions::max_memory_bytes (the CLI and the service do).
  std::size_t max_vertices = kDefaultMaxDomainVertices;
  /// Levels only: hard cap on levels. Range [0, 12].
  int max_levels = 10;
  /// Dithering (on by default, +-10% of each split edge): on regular grids undithered
  /// Dijkstra distances take few distinct values, which aligns the pattern with the grid.
  /// Larger shifts bend the graph's paths (README, "How it works").
  bool dithered = true;
  double dither_amount = 0.1;  ///< Range [0, 0.5).
  std::uint64_t seed = 0;      ///< dithering seed (sample() combines it with its own by xor)
  /// Graph with unfolded edges (the straight path between the opposite vertices of each
  /// interior edge's two triangles) besides its edges: distances come within a few percent of
  /// geodesics instead of up to ~40% over them along a grid's missing diagonals. About twice
  /// the graph edges (README, "Benchmark").
  bool unfolded_edges = true;
  /// Worker threads of the refinement's per-edge work; 0: every core. The domain is the same
  /// bytes for any value. sample() sets it from SampleOptions::threads. Range [0, 1024].
  unsigned threads = 1;
};

/// Checks the options alone (build_domain and sample() call it). Errors: kInvalidArgument,
/// naming the field ("domain.<field>") and its range.
Result<void> validate(const DomainOptions& options);

/// radius_in_edges, or the default of `kind` when absent.
double resolved_radius_in_edges(const DomainOptions& options);

/// What building the domain did.
struct DomainStats {
  DomainKind kind = DomainKind::kRefined;
  int levels = 0;                ///< levels: subdivisions applied
  bool budget_limited = false;   ///< the vertex budget stopped the refinement or a level
  double max_edge_length = 0;    ///< kRefined: longest edge before the flips (the h reached)
  std::size_t splits = 0;        ///< kRefined: edges bisected
  std::size_t flips = 0;         ///< kRefined: intrinsic Delaunay flips
  std::size_t vertex_count = 0;  ///< |V(M_sub)|
  std::size_t face_count = 0;    ///< |F(M_sub)| (levels: faces it has, the last level unstored)
};

/// M_sub as the dart thrower needs it.
struct SamplingDomain {
  /// Vertex positions. kRefined numbers them along a space-filling curve (neighbours get
  /// nearby indices); levels keep the input's vertices first, in their order.
  std::vector<Eigen::Vector3d> positions;
  std::vector<SurfaceLocation> location;  ///< input face and barycentrics of each vertex
  SurfaceGraph graph;                     ///< edges (and unfolded edges) with their lengths
  /// kRefined: a third of the area of the faces around each vertex; levels: empty.
  std::vector<float> vertex_area;
  /// kRefined: the faces that lie inside one input face (flat: points between their corners
  /// are on the surface), with that face and their longest side; the faces that intrinsic
  /// flips laid across an input edge are left out. Levels: empty.
  std::vector<std::array<std::uint32_t, 3>> planar_faces;
  std::vector<FaceIndex> planar_face_input;
  std::vector<float> planar_face_longest_side;
  DomainStats stats;
  std::size_t vertex_count() const { return positions.size(); }
};

/// Builds M_sub on `mesh` (whose tables `topology` holds) for patches of radius `min_radius`
/// (eq. 3's R_min; mesh units, > 0). `progress(fraction)` (optional) is called now and then;
/// false stops. `surface_area` (optional): surface_area(mesh) when the caller has it, 0 to
/// measure it here. \pre `mesh` passed check_mesh. Errors: kInvalidArgument (an option,
/// named), kCancelled.
Result<SamplingDomain> build_domain(const TriangleMesh& mesh, const MeshTopology& topology,
                                    double min_radius, const DomainOptions& options,
                                    const std::function<bool(double)>& progress = {},
                                    double surface_area = 0);
/// As above, dropping its reference to `topology` (not null) once the refinement has copied
/// its tables (the levels do not read it), so that the tables are not resident at the
/// domain's peak of memory unless the caller keeps another reference.
Result<SamplingDomain> build_domain(const TriangleMesh& mesh,
                                    std::shared_ptr<const MeshTopology> topology, double min_radius,
                                    const DomainOptions& options,
                                    const std::function<bool(double)>& progress = {},
                                    double surface_area = 0);

}  // namespace bluedart::core
