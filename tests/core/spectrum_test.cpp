// Properties of the spectral analysis (paper section 4, appendix A): white noise is flat at 1,
// blue noise has an empty low band and a peak near 1/d_max, a lattice is spiky, dithering
// removes the directional bias of a regular grid, geodesics match analytic values, and bad
// inputs give clear errors.
#include "bluedart/core/spectrum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bluedart/core/mesh.h"
#include "bluedart/core/sampler.h"
#include "bluedart/core/shapes.h"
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

// Minimal OFF reader for the shared test meshes (triangles and fan-split polygons).
std::optional<TriangleMesh> read_off(const std::string& path) {
  std::ifstream file(path);
  std::string header;
  std::size_t vertices = 0, faces = 0, edges = 0;
  if (!(file >> header) || header != "OFF" || !(file >> vertices >> faces >> edges)) return {};
  TriangleMesh mesh;
  for (std::size_t v = 0; v < vertices; ++v) {
    Vector3d p;
    if (!(file >> p.x() >> p.y() >> p.z())) return {};
    mesh.positions.push_back(p);
  }
  for (std::size_t f = 0; f < faces; ++f) {
    std::size_t corners = 0;
    if (!(file >> corners) || corners < 3) return {};
    std::vector<VertexIndex> index(corners);
    for (auto& v : index) file >> v;
    for (std::size_t k = 1; k + 1 < corners; ++k) mesh.faces.push_back({index[0], index[k], index[k + 1]});
    std::string rest;
    std::getline(file, rest);
  }
  return mesh;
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
  ::testing::Test::RecordProperty("raps_max_deviation", std::to_string(deviation));
  ::testing::Test::RecordProperty("low_frequency_energy", std::to_string(low));
}

TEST(SpectrumWhiteNoise, PlaneIsFlatAtOne) { expect_white(shape("plane", 16), 1500); }

TEST(SpectrumWhiteNoise, SphereIsFlatAtOne) { expect_white(shape("sphere", 16), 1500); }

TEST(SpectrumWhiteNoise, RealMeshIsFlatAtOne) {
  BLUEDART_REQUIRE_SHARED(path, "meshes/eight.off");
  auto mesh = read_off(path);
  ASSERT_TRUE(mesh.has_value()) << path;
  expect_white(*mesh, 1500);
}

}  // namespace
}  // namespace bluedart::core
