// Properties of the spectral analysis (paper section 4, appendix A): white noise is flat at 1,
// blue noise has an empty low band and a peak near 1/d_max, a lattice is spiky, dithering
// removes the directional bias of a regular grid, geodesics match analytic values, and bad
// inputs give clear errors.
#include "bluedart/core/analysis/spectrum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "test_data.h"

namespace bluedart::core {
namespace {

using Eigen::Vector3d;

// Uniform random points by area (white noise on the surface).
PointSet white_noise(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<double> cumulative;
  double total = 0;
  for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    total += face_area(mesh, f);
    cumulative.push_back(total);
  }
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  PointSet points;
  for (std::size_t i = 0; i < count; ++i) {
    const double pick = uniform(random) * total;
    const std::size_t f = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        cumulative.size() - 1);
    double a = uniform(random);
    double b = uniform(random);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const auto& face = mesh.faces[f];
    const Vector3d& p0 = mesh.positions[face[0]];
    points.positions.push_back(p0 + a * (mesh.positions[face[1]] - p0) +
                               b * (mesh.positions[face[2]] - p0));
  }
  return points;
}

// Euclidean dart throwing in the unit square [-0.5, 0.5]^2 (z = 0), near-maximal: an
// isotropic blue-noise reference whose geometry does not depend on any mesh.
PointSet poisson_disk_square(double min_distance, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  const int cells = std::max(1, int(1.0 / min_distance));
  std::vector<std::vector<int>> grid(std::size_t(cells) * cells);
  auto cell = [&](double t) { return std::clamp(int((t + 0.5) * cells), 0, cells - 1); };
  PointSet points;
  for (int misses = 0; misses < 30000;) {
    const Vector3d p(uniform(random), uniform(random), 0.0);
    const int cx = cell(p.x());
    const int cy = cell(p.y());
    bool free = true;
    for (int x = std::max(0, cx - 1); free && x <= std::min(cells - 1, cx + 1); ++x) {
      for (int y = std::max(0, cy - 1); free && y <= std::min(cells - 1, cy + 1); ++y) {
        for (int index : grid[std::size_t(x) * cells + y]) {
          if ((points.positions[index] - p).norm() < min_distance) {
            free = false;
            break;
          }
        }
      }
    }
    if (!free) {
      ++misses;
      continue;
    }
    misses = 0;
    grid[std::size_t(cx) * cells + cy].push_back(int(points.size()));
    points.positions.push_back(p);
  }
  return points;
}

TriangleMesh shape(const char* name, int resolution) {
  auto mesh = make_shape(name, resolution);
  EXPECT_TRUE(mesh.has_value());
  return *mesh;
}

// Largest |RAPS - 1| over the bins at or above `from` (1/d_max).
double raps_deviation(const Spectrum& spectrum, double from) {
  double deviation = 0;
  for (std::size_t k = 0; k < spectrum.frequencies.size(); ++k) {
    if (spectrum.frequencies[k] >= from) {
      deviation = std::max(deviation, std::abs(spectrum.average.raps[k] - 1.0));
    }
  }
  return deviation;
}

// White noise: RAPS flat at 1 within +-0.1 above 0.5/d_max, low-frequency energy within
// 0.1 of 1 (4 runs of 1500 points averaged).
constexpr double kWhiteBand = 0.1;
constexpr double kWhiteLowBand = 0.1;

void expect_white(const TriangleMesh& mesh, std::size_t count) {
  std::vector<PointSet> runs;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) runs.push_back(white_noise(mesh, count, seed));
  auto spectrum = analyze(mesh, runs);
  ASSERT_TRUE(spectrum.has_value()) << spectrum.error().message;
  const double deviation = raps_deviation(*spectrum, 0.5);
  const double low = spectrum->average.stats.low_frequency_energy;
  EXPECT_LT(deviation, kWhiteBand);
  EXPECT_NEAR(low, 1.0, kWhiteLowBand);
  for (const RunSpectrum& run : spectrum->runs) {
    EXPECT_NEAR(run.stats.low_frequency_energy, 1.0, 2 * kWhiteLowBand);
  }
  std::printf("white: max |RAPS - 1| above 0.5/d_max %.3f, low-frequency energy %.3f, levels %d\n",
              deviation, low, spectrum->report.subdivision_levels);
  ::testing::Test::RecordProperty("raps_max_deviation", std::to_string(deviation));
  ::testing::Test::RecordProperty("low_frequency_energy", std::to_string(low));
}

TEST(SpectrumWhiteNoise, PlaneIsFlatAtOne) { expect_white(shape("plane", 24), 1500); }

// Eight triangles subdivided 6 times: points are located through the per-face 2-D grid.
TEST(SpectrumWhiteNoise, CoarsePlaneIsFlatAtOne) { expect_white(shape("plane", 2), 800); }

TEST(SpectrumWhiteNoise, SphereIsFlatAtOne) { expect_white(shape("sphere", 16), 1500); }

TEST(SpectrumWhiteNoise, RealMeshIsFlatAtOne) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/eight.off");
  auto loaded = io::read_mesh_file(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  expect_white(loaded->mesh, 1500);
}

// Mean of a curve over the bins with frequency in [from, to] (1/d_max).
double band_mean(const Spectrum& spectrum, const std::vector<double>& curve, double from,
                 double to) {
  double sum = 0;
  int count = 0;
  for (std::size_t k = 0; k < spectrum.frequencies.size(); ++k) {
    if (spectrum.frequencies[k] >= from && spectrum.frequencies[k] <= to) {
      sum += curve[k];
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

// Our blue-noise sets from sample(), 3 runs of 800 points averaged. Uniform radius: low-
// frequency energy below 0.2, the main RAPS peak within [0.9, 1.4] / d_max above 1.3, rho of
// every run within [0.58, 1.0] (measured 0.62-0.72; the dart thrower's 2 R_min is 0.683 d_max
// in its own metric, Dijkstra on its M_sub, which overestimates geodesics by 10-35% in the
// worst directions; before its disks were compared by centre distance and its dither cut to
// +-10%, runs gave 0.5-0.6), coverage ratio below 1.6 (measured 1.16-1.39). Adaptive radius on the cube (points lined up along the creases,
// radii shrunk by count control), a weaker pattern: low-frequency energy below 0.6, a peak
// within [0.9, 1.4] above 1.15, and every pair at least 0.5 (R_a + R_b) apart (the patch
// promise less the same overestimate).
struct BlueBounds {
  double max_low_frequency_energy;
  double min_peak_height;
  bool check_rho;
};

Spectrum expect_blue(const TriangleMesh& mesh, bool uniform, BlueBounds bounds) {
  std::vector<PointSet> runs;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SampleOptions options;
    options.target_count = 800;
    options.seed = seed;
    options.use_adaptive_radius = !uniform;
    auto sampled = sample(mesh, options);
    EXPECT_TRUE(sampled.has_value()) << sampled.error().message;
    if (!sampled) return {};
    runs.push_back(sampled->points);
  }
  auto spectrum = analyze(mesh, runs);
  EXPECT_TRUE(spectrum.has_value()) << spectrum.error().message;
  if (!spectrum) return {};
  const SpectrumStats& stats = spectrum->average.stats;
  std::printf("blue: lfe %.3f peak %.3f at %.3f rho %.3f nn %.3f coverage %.3f aniso %.2f\n",
              stats.low_frequency_energy, stats.peak_height, stats.peak_frequency, stats.rho,
              stats.mean_nn_distance, stats.coverage_ratio, stats.anisotropy_mean_db);
  EXPECT_LT(stats.low_frequency_energy, bounds.max_low_frequency_energy);
  EXPECT_GE(stats.peak_frequency, 0.9);
  EXPECT_LE(stats.peak_frequency, 1.4);
  EXPECT_GT(stats.peak_height, bounds.min_peak_height);
  for (const RunSpectrum& run : spectrum->runs) {
    std::printf("  run: rho %.3f coverage %.3f\n", run.stats.rho, run.stats.coverage_ratio);
    if (bounds.check_rho) {
      EXPECT_GE(run.stats.rho, 0.58);
      EXPECT_LE(run.stats.rho, 1.0);
      EXPECT_LT(run.stats.coverage_ratio, 1.6);
    }
  }
  if (!bounds.check_rho) {
    const PointSet& points = runs.front();
    const double d_max = max_packing_distance(surface_area(mesh), points.size());
    auto pairs = measure_distances(mesh, points, 2 * d_max);
    EXPECT_TRUE(pairs.has_value());
    for (const PointDistance& pair : *pairs) {
      EXPECT_GE(pair.distance, 0.5 * (points.radii[pair.first] + points.radii[pair.second]));
    }
  }
  return *spectrum;
}

TEST(SpectrumBlueNoise, UniformSamplerOnSphere) {
  expect_blue(shape("sphere", 16), true, {0.2, 1.3, true});
}
TEST(SpectrumBlueNoise, UniformSamplerOnTorus) {
  expect_blue(shape("torus", 12), true, {0.2, 1.3, true});
}
TEST(SpectrumBlueNoise, AdaptiveSamplerOnCube) {
  expect_blue(shape("cube", 12), false, {0.6, 1.15, false});
}

// A hexagonal lattice of spacing a fills the unit square: d_max = a, so rho is about 1; its
// spectrum is a few spikes (huge maxima against the annulus mean) and its anisotropy is far
// above that of white noise.
TEST(SpectrumLattice, HexagonalLatticeIsSpiky) {
  const TriangleMesh plane = shape("plane", 16);
  const double spacing = 0.025;
  PointSet lattice;
  for (int row = 0;; ++row) {
    const double y = -0.5 + spacing / 2 + row * spacing * std::sqrt(3.0) / 2;
    if (y > 0.5) break;
    for (int column = 0;; ++column) {
      const double x = -0.5 + spacing / 4 + column * spacing + (row % 2) * spacing / 2;
      if (x > 0.5) break;
      lattice.positions.emplace_back(x, y, 0.0);
    }
  }
  auto spectrum = analyze(plane, std::vector<PointSet>{lattice});
  ASSERT_TRUE(spectrum.has_value()) << spectrum.error().message;
  auto white = analyze(plane, std::vector<PointSet>{white_noise(plane, lattice.size(), 3)});
  ASSERT_TRUE(white.has_value()) << white.error().message;
  const SpectrumStats& stats = spectrum->average.stats;
  const double spike =
      *std::max_element(spectrum->average.power.begin(), spectrum->average.power.end());
  const double white_spike =
      *std::max_element(white->average.power.begin(), white->average.power.end());
  std::printf(
      "lattice: n %zu rho %.3f nn %.3f spike %.2f (white %.2f) aniso %.2f (white %.2f) peak %.2f at %.3f\n",
      lattice.size(), stats.rho, stats.mean_nn_distance, spike, white_spike,
      stats.anisotropy_mean_db, white->average.stats.anisotropy_mean_db, stats.peak_height,
      stats.peak_frequency);
  EXPECT_NEAR(stats.rho, 1.0, 0.1);
  EXPECT_NEAR(stats.mean_nn_distance, 1.0, 0.1);
  EXPECT_GT(spike, 10.0);
  EXPECT_LT(white_spike, 1.5);
  EXPECT_GT(stats.anisotropy_mean_db, white->average.stats.anisotropy_mean_db + 20.0);
  EXPECT_GT(stats.anisotropy_mean_db, 0.0);
}

// Directional bias of the metric: mean measured/true distance of white-noise pairs (0.5 to 3
// d_max apart) in 12 direction bins over 180 degrees; returns max - min over the bins.
double directional_spread(const TriangleMesh& plane, const PointSet& points,
                          const SpectrumOptions& options, double* mean_ratio = nullptr) {
  const double d_max = max_packing_distance(surface_area(plane), points.size());
  auto pairs = measure_distances(plane, points, 3 * d_max, options);
  EXPECT_TRUE(pairs.has_value());
  constexpr int kBins = 12;
  std::vector<double> sum(kBins, 0.0);
  std::vector<int> count(kBins, 0);
  double total = 0;
  for (const PointDistance& pair : *pairs) {
    const Vector3d delta = points.positions[pair.second] - points.positions[pair.first];
    const double truth = delta.norm();
    if (truth < 0.5 * d_max) continue;
    double angle = std::atan2(delta.y(), delta.x());
    if (angle < 0) angle += std::numbers::pi;
    const int bin = std::min(kBins - 1, int(angle / std::numbers::pi * kBins));
    sum[bin] += pair.distance / truth;
    ++count[bin];
    total += pair.distance / truth;
  }
  double low = 1e9, high = 0;
  int all = 0;
  for (int b = 0; b < kBins; ++b) {
    EXPECT_GT(count[b], 100);
    low = std::min(low, sum[b] / count[b]);
    high = std::max(high, sum[b] / count[b]);
    all += count[b];
  }
  if (mean_ratio != nullptr) *mean_ratio = total / all;
  return high - low;
}

// Table 1 of the paper: on a regularly triangulated plane, plain midpoint subdivision keeps
// the grid's directions and Dijkstra's quantization bias shows as a direction-dependent
// distance error (40% along the direction with no grid edge); dithering spreads it. Checked
// on the paper's plain edge graph and on ours with unfolded edges, and on the spectrum of an
// isotropic (Euclidean) Poisson-disk set, whose anisotropy around the peak drops.
TEST(SpectrumDithering, DitheredSubdivisionRemovesDirectionalBias) {
  const TriangleMesh plane = shape("plane", 16);
  const PointSet points = white_noise(plane, 800, 7);
  for (bool unfolded : {false, true}) {
    SpectrumOptions plain;
    plain.domain = SpectrumDomain::kSubdivisionLevels;
    plain.use_unfolded_edges = unfolded;
    plain.subdivision.dithered = false;
    SpectrumOptions dithered = plain;
    dithered.subdivision.dithered = true;
    double plain_mean = 0, dithered_mean = 0;
    const double plain_spread = directional_spread(plane, points, plain, &plain_mean);
    const double dithered_spread = directional_spread(plane, points, dithered, &dithered_mean);
    std::printf("unfolded %d: spread plain %.4f dithered %.4f; mean plain %.4f dithered %.4f\n",
                unfolded, plain_spread, dithered_spread, plain_mean, dithered_mean);
    EXPECT_LT(dithered_spread, 0.7 * plain_spread);
    EXPECT_LT(dithered_mean, plain_mean + 0.01);
    if (unfolded) {
      // The analysis default of +-10%, against the +-25% dithering of the sampler: stronger
      // dithering compounds over the levels into worse faces and a larger mean error.
      SpectrumOptions strong = dithered;
      strong.subdivision.dither_amount = 0.25;
      double strong_mean = 0;
      const double strong_spread = directional_spread(plane, points, strong, &strong_mean);
      std::printf("dither 0.25: spread %.4f mean %.4f\n", strong_spread, strong_mean);
      EXPECT_LT(dithered_mean, strong_mean);
    }
  }
  std::vector<PointSet> runs;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) runs.push_back(poisson_disk_square(0.03, seed));
  SpectrumOptions plain;
  plain.domain = SpectrumDomain::kSubdivisionLevels;
  plain.use_unfolded_edges = false;
  plain.subdivision.dithered = false;
  SpectrumOptions dithered = plain;
  dithered.subdivision.dithered = true;
  auto plain_spectrum = analyze(plane, runs, plain);
  auto dithered_spectrum = analyze(plane, runs, dithered);
  auto ours = analyze(plane, runs);
  ASSERT_TRUE(plain_spectrum && dithered_spectrum && ours);
  const double plain_peak =
      band_mean(*plain_spectrum, plain_spectrum->average.anisotropy_db, 0.8, 1.6);
  const double dithered_peak =
      band_mean(*dithered_spectrum, dithered_spectrum->average.anisotropy_db, 0.8, 1.6);
  const double our_peak = band_mean(*ours, ours->average.anisotropy_db, 0.8, 1.6);
  std::printf("PD anisotropy 0.8-1.6: plain %.2f dithered %.2f ours %.2f; rho %.3f %.3f %.3f\n",
              plain_peak, dithered_peak, our_peak, plain_spectrum->average.stats.rho,
              dithered_spectrum->average.stats.rho, ours->average.stats.rho);
  EXPECT_LT(dithered_peak, plain_peak - 1.0);
  EXPECT_LT(our_peak, plain_peak - 1.0);
}

// Relative errors of measured against analytic geodesics over all pairs 0.5 to 3 d_max
// apart (the range the spectrum uses).
struct GeodesicError {
  double mean = 0;
  double max = 0;
  double mean_signed = 0;
  double p99 = 0;  ///< 99th percentile of |relative error|
};

template <class Truth>
GeodesicError geodesic_error(const TriangleMesh& mesh, const PointSet& points, Truth truth,
                             const SpectrumOptions& options = {}) {
  const double d_max = max_packing_distance(surface_area(mesh), points.size());
  auto pairs = measure_distances(mesh, points, 3.5 * d_max, options);
  EXPECT_TRUE(pairs.has_value());
  GeodesicError error;
  int count = 0;
  std::vector<double> magnitudes;
  for (const PointDistance& pair : *pairs) {
    const double exact = truth(points.positions[pair.first], points.positions[pair.second]);
    if (exact < 0.5 * d_max || exact > 3 * d_max) continue;
    const double relative = (pair.distance - exact) / exact;
    error.mean += std::abs(relative);
    error.mean_signed += relative;
    error.max = std::max(error.max, std::abs(relative));
    magnitudes.push_back(std::abs(relative));
    ++count;
  }
  std::sort(magnitudes.begin(), magnitudes.end());
  if (!magnitudes.empty()) error.p99 = magnitudes[magnitudes.size() * 99 / 100];
  EXPECT_GT(count, 1000);
  error.mean /= count;
  error.mean_signed /= count;
  return error;
}

// Stated accuracy of the analysis metric (defaults: bisected grid, unfolded edges, dithered,
// about 5 grid edges per d_max; measured means 3.1-3.3%, p99 10%, max 28%) for pairs 0.5 to 3 d_max apart: mean relative error below 6%, 99th
// percentile below 25%, largest below 45% (the largest errors are the shortest pairs, 2-3
// edges apart) on the plane (Euclidean distance; the built-in plane's one-diagonal grid is the
// worst grid), the sphere (great circles) and the side of a cylinder (helices on the unrolled
// side); an overestimate on average. The paper's plain edge graph is measured too: worse.
void expect_stated_accuracy(const GeodesicError& error) {
  EXPECT_LT(error.mean, 0.06);
  EXPECT_LT(error.p99, 0.25);
  EXPECT_LT(error.max, 0.45);
}

TEST(SpectrumGeodesics, PlaneMatchesEuclidean) {
  const TriangleMesh plane = shape("plane", 16);
  const PointSet points = white_noise(plane, 800, 11);
  auto euclidean = [](const Vector3d& a, const Vector3d& b) { return (a - b).norm(); };
  const GeodesicError ours = geodesic_error(plane, points, euclidean);
  SpectrumOptions paper;
  paper.use_unfolded_edges = false;
  const GeodesicError plain = geodesic_error(plane, points, euclidean, paper);
  std::printf("plane: mean %.4f p99 %.4f max %.4f signed %.4f; plain graph mean %.4f max %.4f\n",
              ours.mean, ours.p99, ours.max, ours.mean_signed, plain.mean, plain.max);
  expect_stated_accuracy(ours);
  EXPECT_GT(ours.mean_signed, 0.0);
  EXPECT_LT(ours.mean, plain.mean);
}

TEST(SpectrumGeodesics, SphereMatchesGreatCircles) {
  const TriangleMesh sphere = shape("sphere", 24);
  PointSet points = white_noise(sphere, 800, 12);
  auto great_circle = [](const Vector3d& a, const Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  };
  const GeodesicError ours = geodesic_error(sphere, points, great_circle);
  std::printf("sphere: mean %.4f p99 %.4f max %.4f signed %.4f\n", ours.mean, ours.p99, ours.max,
              ours.mean_signed);
  expect_stated_accuracy(ours);
}

TEST(SpectrumGeodesics, CylinderMatchesUnrolledSide) {
  const TriangleMesh cylinder = shape("cylinder", 24);
  // Points on the side, away from the caps so that no shortest path crosses a rim.
  PointSet side;
  for (const Vector3d& p : white_noise(cylinder, 4000, 13).positions) {
    if (std::abs(p.z()) < 0.2 && std::hypot(p.x(), p.y()) > 0.49) side.positions.push_back(p);
  }
  ASSERT_GT(side.size(), 300u);
  // The analysis uses |M| for d_max; pairs are compared up to 3 d_max of that count.
  auto helix = [](const Vector3d& a, const Vector3d& b) {
    double angle = std::abs(std::atan2(a.y(), a.x()) - std::atan2(b.y(), b.x()));
    angle = std::min(angle, 2 * std::numbers::pi - angle);
    return std::hypot(0.5 * angle, a.z() - b.z());
  };
  const GeodesicError ours = geodesic_error(cylinder, side, helix);
  std::printf("cylinder: mean %.4f p99 %.4f max %.4f signed %.4f\n", ours.mean, ours.p99, ours.max,
              ours.mean_signed);
  expect_stated_accuracy(ours);
}

// A CAD export's cylinder (builtin cad_cylinder: 51 side quads of two full-height slivers,
// aspect 45, fan caps): on the side, the exact geodesic is the straight line on the unrolled
// polygonal strip. The default bisected grid cuts the slivers into well-shaped faces and
// keeps the accuracy stated above; the paper's subdivision levels keep the slivers' shape,
// their graph is anisotropic and distances run long (measured: bisected mean 3.6%, p99 10%;
// levels mean 74%, p99 466%: points in 0.04 x 0.0009 sliver faces interpolate far corners).
TEST(SpectrumGeodesics, CadCylinderSlivers) {
  const TriangleMesh cylinder = shape("cad_cylinder", 24);
  const int segments = 51;
  const double side = 2 * 0.49 * std::sin(std::numbers::pi / segments);
  PointSet points;
  for (const Vector3d& p : white_noise(cylinder, 4000, 14).positions) {
    if (p.z() > 0.4 && p.z() < 2.35 && std::hypot(p.x(), p.y()) > 0.48)
      points.positions.push_back(p);
  }
  ASSERT_GT(points.size(), 1500u);
  // Unrolled abscissa: facet index times its width plus the offset from the facet's first corner.
  auto unrolled = [&](const Vector3d& p) {
    double angle = std::atan2(p.y(), p.x());
    if (angle < 0) angle += 2 * std::numbers::pi;
    const int facet = std::min(segments - 1, int(angle / (2 * std::numbers::pi / segments)));
    const double start = 2 * std::numbers::pi * facet / segments;
    const Vector3d corner(0.49 * std::cos(start), 0.49 * std::sin(start), p.z());
    return facet * side + (p - corner).norm();
  };
  auto strip = [&](const Vector3d& a, const Vector3d& b) {
    double ds = std::abs(unrolled(a) - unrolled(b));
    ds = std::min(ds, segments * side - ds);
    return std::hypot(ds, a.z() - b.z());
  };
  const GeodesicError ours = geodesic_error(cylinder, points, strip);
  SpectrumOptions levels;
  levels.domain = SpectrumDomain::kSubdivisionLevels;
  const GeodesicError paper = geodesic_error(cylinder, points, strip, levels);
  std::printf(
      "cad cylinder side: bisected mean %.4f p99 %.4f max %.4f; levels mean %.4f p99 %.4f max %.4f\n",
      ours.mean, ours.p99, ours.max, paper.mean, paper.p99, paper.max);
  expect_stated_accuracy(ours);
  EXPECT_LT(ours.mean, 0.5 * paper.mean);
}

// Bad inputs: clear errors naming what is wrong, or documented results.
TEST(SpectrumBadInput, PointOffTheSurfaceIsNamed) {
  const TriangleMesh plane = shape("plane", 4);
  PointSet points = white_noise(plane, 50, 1);
  points.positions[17].z() = 0.25;
  auto result = analyze(plane, std::vector<PointSet>{points});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
  EXPECT_NE(result.error().message.find("point 17"), std::string::npos) << result.error().message;
  EXPECT_NE(result.error().message.find("0.25"), std::string::npos) << result.error().message;
}

TEST(SpectrumBadInput, NonFinitePointIsNamed) {
  const TriangleMesh plane = shape("plane", 4);
  PointSet points = white_noise(plane, 50, 1);
  points.positions[3].x() = std::nan("");
  auto result = analyze(plane, std::vector<PointSet>{points});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
  EXPECT_NE(result.error().message.find("point 3"), std::string::npos);
}

TEST(SpectrumBadInput, EmptyOnePointAndNoRunAreErrors) {
  const TriangleMesh plane = shape("plane", 4);
  PointSet one;
  one.positions.emplace_back(0.1, 0.1, 0.0);
  for (const PointSet& run : {PointSet{}, one}) {
    auto result = analyze(plane, std::vector<PointSet>{white_noise(plane, 20, 1), run});
    ASSERT_FALSE(result.has_value());
    EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
    EXPECT_NE(result.error().message.find("run 1"), std::string::npos) << result.error().message;
  }
  auto none = analyze(plane, std::vector<PointSet>{});
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().code, ErrorCode::kInvalidArgument);
}

TEST(SpectrumBadInput, BadOptionsAreNamed) {
  SpectrumOptions options;
  options.grid_size = 64;
  auto result = validate(options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("grid_size"), std::string::npos);
  options = {};
  options.neighborhood_radius = 0.2;
  result = validate(options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("neighborhood_radius"), std::string::npos);
  options = {};
  options.threads = 1025;
  result = validate(options);
  ASSERT_FALSE(result.has_value());
  EXPECT_NE(result.error().message.find("threads"), std::string::npos);
  options.neighborhood_radius = 0.2;
  const TriangleMesh plane = shape("plane", 4);
  auto analyzed = analyze(plane, std::vector<PointSet>{white_noise(plane, 20, 1)}, options);
  ASSERT_FALSE(analyzed.has_value());
  EXPECT_EQ(analyzed.error().code, ErrorCode::kInvalidArgument);
}

TEST(SpectrumBadInput, EmptyMeshIsAnError) {
  auto result = analyze(TriangleMesh{}, std::vector<PointSet>{PointSet{{{0, 0, 0}, {1, 0, 0}}}});
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
}

// Two unit squares 10 apart: no geodesic crosses between them (no pair across), the spectrum
// is still white for white noise on both, and a component without points makes the coverage
// ratio +inf (documented).
TEST(SpectrumBadInput, SeveralComponents) {
  TriangleMesh twin = shape("plane", 8);
  const std::size_t offset = twin.positions.size();
  const TriangleMesh second = shape("plane", 8);
  for (const Vector3d& p : second.positions) twin.positions.push_back(p + Vector3d(10, 0, 0));
  for (auto face : second.faces) {
    for (VertexIndex& v : face) v += VertexIndex(offset);
    twin.faces.push_back(face);
  }
  const PointSet both = white_noise(twin, 600, 5);
  auto pairs = measure_distances(twin, both, 0.2);
  ASSERT_TRUE(pairs.has_value()) << pairs.error().message;
  for (const PointDistance& pair : *pairs) {
    EXPECT_LT((both.positions[pair.first] - both.positions[pair.second]).norm(), 1.0);
  }
  auto spectrum = analyze(twin, std::vector<PointSet>{both});
  ASSERT_TRUE(spectrum.has_value()) << spectrum.error().message;
  EXPECT_EQ(spectrum->report.components, 2u);
  EXPECT_TRUE(std::isfinite(spectrum->average.stats.coverage_ratio));
  EXPECT_NEAR(spectrum->average.stats.low_frequency_energy, 1.0, 0.2);

  PointSet left;
  for (const Vector3d& p : both.positions) {
    if (p.x() < 5) left.positions.push_back(p);
  }
  auto one_sided = analyze(twin, std::vector<PointSet>{left});
  ASSERT_TRUE(one_sided.has_value()) << one_sided.error().message;
  EXPECT_TRUE(std::isinf(one_sided->average.stats.coverage_ratio));
}

// Same inputs, same result; another dither seed changes the grid but not the verdict; the
// average is the mean of the runs on the grid.
TEST(SpectrumDeterminism, SeedAndAverage) {
  const TriangleMesh plane = shape("plane", 8);
  const std::vector<PointSet> runs{white_noise(plane, 400, 1), white_noise(plane, 300, 2)};
  auto first = analyze(plane, runs);
  auto second = analyze(plane, runs);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->average.power, second->average.power);
  SpectrumOptions other;
  other.subdivision.seed = 99;
  auto reseeded = analyze(plane, runs, other);
  ASSERT_TRUE(reseeded.has_value());
  EXPECT_NE(first->average.power, reseeded->average.power);
  EXPECT_NEAR(first->average.stats.low_frequency_energy,
              reseeded->average.stats.low_frequency_energy, 0.1);
  ASSERT_EQ(first->runs.size(), 2u);
  for (std::size_t k = 0; k < first->average.power.size(); k += 97) {
    EXPECT_NEAR(first->average.power[k], (first->runs[0].power[k] + first->runs[1].power[k]) / 2,
                1e-12);
  }
  EXPECT_EQ(first->runs[0].stats.point_count, 400u);
  EXPECT_EQ(first->runs[1].stats.point_count, 300u);
  EXPECT_EQ(first->frequencies.size(), first->average.raps.size());
  EXPECT_EQ(first->average.power.size(),
            std::size_t(first->grid_size) * std::size_t(first->grid_size));
}

// The per-point searches and the setup run on `threads` workers: every figure of every run
// and of the average is the same bytes for 1, 2 and 3 threads.
TEST(SpectrumDeterminism, SameBytesForAnyThreadCount) {
  const TriangleMesh torus = shape("torus", 24);
  const std::vector<PointSet> runs{white_noise(torus, 1500, 3), white_noise(torus, 700, 4)};
  std::vector<Spectrum> results;
  for (unsigned threads : {1u, 2u, 3u}) {
    SpectrumOptions options;
    options.threads = threads;
    auto spectrum = analyze(torus, runs, options);
    ASSERT_TRUE(spectrum.has_value()) << spectrum.error().message;
    results.push_back(std::move(*spectrum));
  }
  auto expect_same = [](const RunSpectrum& a, const RunSpectrum& b, unsigned threads) {
    EXPECT_EQ(a.power, b.power) << threads;
    EXPECT_EQ(a.raps, b.raps) << threads;
    EXPECT_EQ(a.anisotropy_db, b.anisotropy_db) << threads;
    EXPECT_EQ(a.stats.min_distance, b.stats.min_distance) << threads;
    EXPECT_EQ(a.stats.rho, b.stats.rho) << threads;
    EXPECT_EQ(a.stats.mean_nn_distance, b.stats.mean_nn_distance) << threads;
    EXPECT_EQ(a.stats.low_frequency_energy, b.stats.low_frequency_energy) << threads;
    EXPECT_EQ(a.stats.peak_height, b.stats.peak_height) << threads;
    EXPECT_EQ(a.stats.anisotropy_mean_db, b.stats.anisotropy_mean_db) << threads;
    EXPECT_EQ(a.stats.coverage_ratio, b.stats.coverage_ratio) << threads;
    EXPECT_EQ(a.stats.isolated_points, b.stats.isolated_points) << threads;
  };
  for (std::size_t t = 1; t < results.size(); ++t) {
    ASSERT_EQ(results[t].runs.size(), 2u);
    for (std::size_t r = 0; r < 2; ++r) {
      expect_same(results[0].runs[r], results[t].runs[r], unsigned(t + 1));
    }
    expect_same(results[0].average, results[t].average, unsigned(t + 1));
    EXPECT_EQ(results[0].report.max_surface_distance, results[t].report.max_surface_distance);
    EXPECT_EQ(results[0].report.sub_vertices, results[t].report.sub_vertices);
  }
}

// The progress callback sees a non-decreasing fraction from 0 to 1, and returning false
// cancels with kCancelled.
TEST(SpectrumProgress, ReportsAndCancels) {
  const TriangleMesh plane = shape("plane", 8);
  const std::vector<PointSet> runs{white_noise(plane, 300, 1)};
  std::vector<double> seen;
  SpectrumOptions options;
  options.progress = [&](double fraction) {
    seen.push_back(fraction);
    return true;
  };
  ASSERT_TRUE(analyze(plane, runs, options).has_value());
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  int calls = 0;
  options.progress = [&](double) { return ++calls < 3; };
  auto cancelled = analyze(plane, runs, options);
  ASSERT_FALSE(cancelled.has_value());
  EXPECT_EQ(cancelled.error().code, ErrorCode::kCancelled);
}

}  // namespace
}  // namespace bluedart::core
