#pragma once
/// \file Spectral analysis of point sets on surfaces (paper section 4 and appendix A): Wei &
/// Wang's differential domain analysis (DDA) with geodesic distances from Dijkstra on a
/// dithered refinement of the mesh (longest-edge bisection by default, or the paper's
/// midpoint subdivision levels: SpectrumDomain).
///
/// Method, for one run of n points on a mesh M of area |M|:
/// - d_max = sqrt(2|M| / (sqrt(3) n)), the spacing of the densest (hexagonal) packing of n
///   points; every length is measured in d_max and every frequency in 1/d_max.
/// - M_sub = a dithered refinement of M (each new vertex shifted randomly along its edge),
///   fine enough that d_max spans about `edges_per_dmax` edges: longest-edge bisection with
///   Delaunay flips inside each input face (SpectrumDomain::kBisected), or midpoint
///   subdivision levels (kSubdivisionLevels, the paper's). Its edge graph gets, across
///   every interior edge, the unfolded segment between the two opposite corners (see
///   use_unfolded_edges). Each point is located in the M_sub face holding it and linked to
///   that face's corners: D_i is a truncated Dijkstra seeded at i's face corners c with
///   |c - p_i|, and the distance to point j is the barycentric interpolation of D_i at the
///   corners of j's face (the piecewise-linear distance field). Two points in the same M_sub
///   face are joined by their segment.
/// - Differentials: for each point i and each j with d_ij <= r (r = neighborhood_radius), the
///   2-D vector of length d_ij along the projection of q_j - p_i onto i's tangent plane.
/// - Power spectrum: P(f) = 1 + (1/n) sum_i [ sum_j w(d_ij) cos(2 pi f . x_ij)
///                                          - (n-1)/|M| integral w(d_i(y)) cos(2 pi f . x_i(y)) dy ]
///   where w is a window (1 up to (1 - window_taper) r, raised cosine to 0 at r) and the
///   integral runs over the surface in the same metric and projection as the points (it is the
///   sum over M_sub vertices v reached by D_i, weighted by their areas A_v). This subtracts
///   the expected contribution of a uniform density within the truncation radius, so white
///   noise gives P = 1 in expectation at every frequency, with no ring from the truncation and
///   no bias from the Dijkstra metric, from open boundaries or from curvature (the analytic
///   disk transform would leave all three). Truncation smooths P by the transform of w.
///   The sums are accumulated in a fine 2-D histogram of differentials and transformed by a
///   separable direct Fourier sum on the frequency grid.
/// - RAPS(f) = mean of P over the annulus |f|; anisotropy(f) = 10 log10(variance / mean^2)
///   over that annulus. Several runs are averaged on the frequency grid (paper: 8 runs), and
///   the averaged RAPS and anisotropy are computed from the averaged P.
/// - Tangent frames: the normal is the (sign-aligned) sum of the normals of the input faces
///   touching the point; the first tangent is the world axis least aligned with the normal,
///   projected. So frames agree on planar regions (the 2-D spectrum of a plane is meaningful)
///   and RAPS does not depend on the frames at all.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "bluedart/core/domain/subdivision.h"

namespace bluedart::core {

/// Subdivision settings used by the analysis by default: dithered (section 4) by +-10% of
/// each edge (dithering compounds over the levels: +-25% distorts a 3-level grid enough to
/// add about 2% to the mean distance error, +-10% spreads the directional bias as well; both
/// measured in spectrum_test), levels set by SpectrumOptions::edges_per_dmax alone (the accuracy of the
/// distances depends on the edges per d_max, so the paper's area rule is relaxed to 1), and
/// a vertex budget of 4 million.
inline SubdivisionOptions analysis_subdivision_defaults() {
  SubdivisionOptions options;
  options.dithered = true;
  options.dither_amount = 0.1;
  options.max_mean_face_area_fraction = 1.0;
  options.max_vertices = 4'000'000;
  return options;
}

/// The grid the analysis measures geodesics on.
enum class SpectrumDomain {
  /// Longest-edge bisection of M (Rivara) until no edge is longer than
  /// sqrt(2) d_max / edges_per_dmax, each cut point dithered along its edge as
  /// `subdivision` says: well-shaped faces of about the same size whatever M's tessellation
  /// (fans, slivers, faces varying 10^5x in area), only the faces that are too long cut.
  kBisected,
  /// The paper's section 4: dithered midpoint subdivision levels of M, the level whose
  /// d_max / (mean edge) is nearest to edges_per_dmax. Inherits M's triangle shapes and
  /// sizes: on sliver or fan tessellations the graph is anisotropic and distances run long.
  kSubdivisionLevels,
};

/// Options of analyze(). Every field has a working default.
struct SpectrumOptions {
  /// Geodesic grid (M_sub below is this grid).
  SpectrumDomain domain = SpectrumDomain::kBisected;
  /// Frequency samples per axis of the 2-D spectrum image (odd: the centre is f = 0).
  /// Range [17, 513].
  int grid_size = 129;
  /// Largest frequency on each axis, in units of 1/d_max. Range (0, 16].
  double max_frequency = 3.0;
  /// Truncation radius r of the neighbourhoods, in units of d_max. Range [1, 12].
  double neighborhood_radius = 3.0;
  /// Fraction of r over which the window falls from 1 to 0 by a raised cosine. Range [0, 1].
  double window_taper = 0.5;
  /// Histogram bins of the differentials per d_max. Range [8, 256].
  int bins_per_dmax = 48;
  /// M_sub resolution for the geodesics: the subdivision level whose d_max / (mean edge) is
  /// nearest to this (within a factor sqrt(2); the densest run's d_max). Range [1, 32].
  double edges_per_dmax = 5.0;
  /// Add to the M_sub edge graph, for every interior edge, the segment joining the two
  /// opposite corners of its faces unfolded into one plane (when it crosses the edge). A real
  /// surface path, so distances stay upper bounds, but the graph gains the directions between
  /// its edges: the directional bias of Dijkstra on a regular grid drops from up to 40% to a
  /// few percent (spectrum_test measures it). false = the paper's plain edge graph.
  bool use_unfolded_edges = true;
  /// Subdivision settings (levels rule, vertex budget). The paper's area rule applies too;
  /// `dithered` defaults to true here, as section 4 asks; `seed` is the dither seed.
  SubdivisionOptions subdivision = analysis_subdivision_defaults();
  /// Points farther than this from the surface, as a fraction of the bounding-box diagonal,
  /// are an error (kBadInput naming the point); nearer points are projected onto it.
  /// Range [0, 0.1].
  double surface_tolerance = 1e-4;
  /// Low-frequency energy is the mean RAPS of the bins below this frequency (1/d_max).
  /// Range (0, max_frequency).
  double low_frequency_limit = 0.5;
  /// The main peak is searched among bins at or above this frequency (1/d_max). Range
  /// [0, max_frequency).
  double peak_min_frequency = 0.25;
  /// Mean anisotropy is averaged over bins at or above this frequency (1/d_max), where the
  /// spectrum of a blue-noise set is no longer near 0. Range [0, max_frequency).
  double anisotropy_min_frequency = 0.75;
  /// Input check before the analysis.
  MeshCheckOptions check;
  /// Called with the overall progress 0..1; return false to cancel (kCancelled). Optional.
  std::function<bool(double)> progress;
};

/// Scalar figures of one spectrum. Lengths in units of d_max unless said otherwise.
struct SpectrumStats {
  std::size_t point_count = 0;
  double d_max = 0;                 ///< mesh units
  double min_distance = 0;          ///< geodesic d_min, mesh units (+inf with < 2 reachable)
  double rho = 0;                   ///< d_min / d_max
  double mean_nn_distance = 0;      ///< mean geodesic nearest-neighbour distance / d_max
  double low_frequency_energy = 0;  ///< mean RAPS below low_frequency_limit (white noise: 1)
  double peak_frequency = 0;        ///< frequency of the RAPS maximum (1/d_max)
  double peak_height = 0;           ///< RAPS at the peak
  double anisotropy_mean_db = 0;    ///< mean anisotropy at or above anisotropy_min_frequency
  /// Largest geodesic distance from an M_sub vertex to its nearest point, over d_min; +inf
  /// when some component holds no point. About 1 or less for a maximal Poisson-disk set.
  double coverage_ratio = 0;
  std::size_t isolated_points = 0;  ///< points with no neighbour within the radius r
};

/// Spectrum and curves of one run, or of the average of the runs.
struct RunSpectrum {
  /// P on the grid, row-major: power[iy * grid_size + ix] at f = (freq(ix), freq(iy)),
  /// freq(k) = (k - (grid_size - 1) / 2) * max_frequency / ((grid_size - 1) / 2).
  std::vector<double> power;
  std::vector<double> raps;            ///< per radial bin (Spectrum::frequencies)
  std::vector<double> anisotropy_db;   ///< per radial bin, clamped to [-100, 100] dB
  /// Scalars. For the average: rho, mean_nn_distance, coverage_ratio, min_distance, d_max and
  /// point_count are means over the runs; the spectral scalars come from the averaged curves.
  SpectrumStats stats;
};

/// What the analysis ran on, for reports and benchmarks.
struct SpectrumReport {
  double surface_area = 0;            ///< |M|
  int subdivision_levels = 0;         ///< kSubdivisionLevels only (0 with kBisected)
  bool subdivision_budget_limited = false;
  std::size_t sub_vertices = 0;
  std::size_t sub_faces = 0;
  std::size_t components = 0;         ///< connected components of the input (check_mesh)
  double max_surface_distance = 0;    ///< largest point-to-surface distance met (mesh units)
  double setup_ms = 0;                ///< check, subdivision, graph, point location
  double analysis_ms = 0;             ///< searches, histograms, transforms
};

/// Result of analyze().
struct Spectrum {
  int grid_size = 0;
  double max_frequency = 0;          ///< 1/d_max
  std::vector<double> frequencies;   ///< radial bin centres k * step, k = 1..(grid_size-1)/2
  std::vector<RunSpectrum> runs;     ///< one per input run, in order
  RunSpectrum average;               ///< the runs averaged (equal to runs[0] for one run)
  SpectrumReport report;
};

/// Analyzes one or more point sets on `mesh` (paper section 4; K runs averaged as in 5.2).
/// Points need not be mesh vertices. Each run needs at least 2 points. Runs may differ in
/// size (each is measured in its own d_max). A mesh with several components is accepted:
/// geodesics do not cross between components, d_max uses the total area, and the coverage
/// ratio is +inf if a component holds no point. Coincident points give rho = 0 and a coverage
/// ratio of +inf.
/// Errors: kInvalidArgument (an option, named; no run), kBadInput (the mesh; a run with fewer
/// than 2 points; a point off the surface, named with its run, index and distance; a
/// non-finite coordinate), kLimitExceeded (the vertex budget gives no usable grid),
/// kCancelled.
Result<Spectrum> analyze(const TriangleMesh& mesh, std::span<const PointSet> runs,
                         const SpectrumOptions& options = {});

/// Checks the options alone; analyze() calls it first.
Result<void> validate(const SpectrumOptions& options);

/// d_max = sqrt(2 area / (sqrt(3) count)): the nearest-neighbour distance of a hexagonal
/// packing of `count` points on `area`. Precondition: count > 0.
double max_packing_distance(double area, std::size_t count);

/// One pair of points and their geodesic distance as the analysis measures it.
struct PointDistance {
  std::uint32_t first = 0;   ///< index in the point set, first < second
  std::uint32_t second = 0;
  double distance = 0;       ///< mesh units
};

/// Every pair of `points` within `max_distance` (mesh units) with its geodesic distance,
/// measured exactly as analyze() does (same subdivision rule for this point count, same
/// seed). For tests of the metric against analytic geodesics and for tools. Errors as
/// analyze().
Result<std::vector<PointDistance>> measure_distances(const TriangleMesh& mesh,
                                                     const PointSet& points,
                                                     double max_distance,
                                                     const SpectrumOptions& options = {});

}  // namespace bluedart::core
