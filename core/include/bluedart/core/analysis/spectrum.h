#pragma once
/// \file Spectral analysis of point sets on surfaces (paper section 4 and appendix A): Wei &
/// Wang's differential domain analysis (DDA) with geodesic distances measured on a dithered
/// refinement M_sub of the mesh (SpectrumDomain).
///
/// Contract, for one run of n points on a mesh M of area |M|:
/// - Lengths are in units of d_max = sqrt(2|M| / (sqrt(3) n)) (max_packing_distance) and
///   frequencies in 1/d_max, unless a field says otherwise.
/// - Geodesics are shortest paths on M_sub's edge graph (plus unfolded edges, see
///   use_unfolded_edges): upper bounds of the true geodesic, never crossing between
///   components. A point may lie anywhere on the surface (within surface_tolerance); the
///   distance between two points interpolates the distances at the corners of their faces.
/// - P(f) = 1 + (1/n) sum_i [ sum_{d_ij <= r} w(d_ij) cos(2 pi f . x_ij) - (the same sum for
///   a uniform density of n - 1 points) ], x_ij the differential of length d_ij in i's tangent
///   plane and w the window of neighborhood_radius r and window_taper: white noise gives
///   P = 1 in expectation at every frequency. RAPS and anisotropy are the mean and the
///   variance / mean^2 (dB) of P over annuli; runs are averaged on the frequency grid.
/// - The same mesh, points and options give the same bytes (the dither is seeded), whatever
///   the thread count.
/// The method, its reasons and its measurements: docs/spectral_analysis.md.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core {

/// Subdivision settings used by the analysis by default: dithered (section 4) by +-10% of
/// each edge, levels set by SpectrumOptions::edges_per_dmax alone (max_mean_face_area_fraction
/// = 1), a vertex budget of 4 million. Why these values: docs/spectral_analysis.md.
inline SubdivisionOptions analysis_subdivision_defaults() {
  SubdivisionOptions options;
  options.dithered = true;
  options.dither_amount = 0.1;
  options.max_mean_face_area_fraction = 1.0;
  options.max_vertices = 4'000'000;
  return options;
}

/// The grid the analysis measures geodesics on (docs/spectral_analysis.md compares them).
enum class SpectrumDomain {
  /// Longest-edge bisection of M (Rivara) until no edge is longer than
  /// 2 d_max / edges_per_dmax, each cut point dithered along its edge as `subdivision`
  /// says, with Delaunay flips inside each input face: faces of about the same size and shape
  /// whatever M's tessellation.
  kBisected,
  /// The paper's section 4: dithered midpoint subdivision levels of M, the level whose
  /// d_max / (mean edge) is nearest to edges_per_dmax. Inherits M's triangle shapes and sizes.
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
  /// opposite corners of its faces unfolded into one plane (when it crosses the edge): a real
  /// surface path, so distances stay upper bounds, with less directional bias than the plain
  /// edge graph. false = the paper's plain edge graph.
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
  /// Worker threads of the per-point searches and of the setup (the closest-point grid and
  /// the points' projection beside the refinement). 0: every core the system reports. The
  /// results are the same bytes for any value. Range [0, 1024].
  unsigned threads = 0;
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
  std::vector<double> raps;           ///< per radial bin (Spectrum::frequencies)
  std::vector<double> anisotropy_db;  ///< per radial bin, clamped to [-100, 100] dB
  /// Scalars. For the average: rho, mean_nn_distance, coverage_ratio, min_distance, d_max and
  /// point_count are means over the runs; the spectral scalars come from the averaged curves.
  SpectrumStats stats;
};

/// What the analysis ran on, for reports and benchmarks.
struct SpectrumReport {
  double surface_area = 0;     ///< |M|
  int subdivision_levels = 0;  ///< kSubdivisionLevels only (0 with kBisected)
  bool subdivision_budget_limited = false;
  std::size_t sub_vertices = 0;
  std::size_t sub_faces = 0;
  std::size_t components = 0;       ///< connected components of the input (check_mesh)
  double max_surface_distance = 0;  ///< largest point-to-surface distance met (mesh units)
  double setup_ms = 0;              ///< check, subdivision, graph, point location
  double analysis_ms = 0;           ///< searches, histograms, transforms
};

/// Result of analyze().
struct Spectrum {
  int grid_size = 0;
  double max_frequency = 0;         ///< 1/d_max
  std::vector<double> frequencies;  ///< radial bin centres k * step, k = 1..(grid_size-1)/2
  std::vector<RunSpectrum> runs;    ///< one per input run, in order
  RunSpectrum average;              ///< the runs averaged (equal to runs[0] for one run)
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
  std::uint32_t first = 0;  ///< index in the point set, first < second
  std::uint32_t second = 0;
  double distance = 0;  ///< mesh units
};

/// Every pair of `points` within `max_distance` (mesh units) with its geodesic distance,
/// measured exactly as analyze() does (same subdivision rule for this point count, same
/// seed). For tests of the metric against analytic geodesics and for tools. Errors as
/// analyze().
Result<std::vector<PointDistance>> measure_distances(const TriangleMesh& mesh,
                                                     const PointSet& points, double max_distance,
                                                     const SpectrumOptions& options = {});

}  // namespace bluedart::core
