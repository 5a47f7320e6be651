// Spacing and feature quality of the sampler on CAD-, scan-style and smooth shapes and the
// paper's models, the paper's sampler (uniform midpoint levels, M_sub's edges alone) and ours
// (refined domain, unfolded edges, chord test; optionally with relaxation sweeps) side by
// side in one run, printed as one Markdown table. Per mesh, sampler and mode (uniform R, or
// eq. 4's adaptive R):
// - N and the output count (and its error in %), the whole sample() call's wall time, count
//   control's passes and (--first-pass) how far its first pass's count was from N;
// - in the reference metric of tests/support/reference_metric.h (red-green refinement to
//   d_max / 8 with flat two-ring shortcuts, independent of core's graphs): rho, mean
//   nearest-neighbour distance / d_max, coverage / d_min, the worst pair over R_i + R_j and
//   the share of neighbour pairs overlapping by more than 10% of the smaller radius;
// - the low-frequency energy (mean RAPS below 0.5 / d_max, white noise 1) of core's spectral
//   analysis, `bluedart analyze` with its defaults;
// - corners hit and crease length covered (tests/support/feature_coverage.h).
// Progress and per-stage times go to stderr; with --uncovered, also where the judge's creases
// stay uncovered (their share by cause, the longest stretches with their nearest samples).
//
// A second use judges a point set made elsewhere (a peer's) the same way:
//   bluedart_spacing_bench --judge MESH POINTS [--label NAME] [--time-ms T]
// and --write-meshes DIR [--levels K] writes the selected meshes as OBJ, subdivided K times
// (for the peers' script, bench/peer_spacing.sh).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "feature_coverage.h"

namespace {

using namespace bluedart;
using Clock = std::chrono::steady_clock;

double since_ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

core::SampleOptions paper_sampler(core::SampleOptions options) {
  options.domain.kind = core::DomainKind::kSubdivisionLevels;
  options.domain.unfolded_edges = false;
  options.chord_test = false;
  return options;
}

// builtin:NAME (resolution 24), a path, or a file name under DATA/meshes.
std::optional<core::TriangleMesh> load(const std::string& name, const std::string& data) {
  if (name.rfind("builtin:", 0) == 0) {
    auto mesh = core::make_shape(name.substr(8), 24);
    if (mesh) return *mesh;
    return std::nullopt;
  }
  const std::filesystem::path path = std::filesystem::exists(name)
                                         ? std::filesystem::path(name)
                                         : std::filesystem::path(data) / "meshes" / name;
  auto loaded = core::io::read_mesh_file(path.string());
  if (!loaded) return std::nullopt;
  return loaded->mesh;
}

std::string short_name(const std::string& name) {
  if (name.rfind("builtin:", 0) == 0) return name.substr(8);
  return std::filesystem::path(name).stem().string();
}

struct Row {
  std::string mesh, sampler, mode;
  std::size_t target = 0;  // 0: no target (a point set judged as given)
  std::size_t output = 0;
  double sample_ms = -1;
  bool with_radii = true;
  bool with_classes = true;
  int passes = 0;                 // count control's passes (0: not sampled here)
  double first_pass_error = NAN;  // --first-pass: the first pass's count over N, - 1
};

void print_header() {
  std::printf(
      "| mesh | sampler | mode | N | output | count error | rho | mean NN | coverage | LFE "
      "| corners hit | crease covered | judge corners | judge creases | worst pair "
      "| overlap >10%% | sample ms | passes | first pass |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

// Measures `points` on `mesh` and prints one table row; stage times on stderr.
void measure(const core::TriangleMesh& mesh, const core::PointSet& points, const Row& row,
             bool with_lfe) {
  Clock::time_point start = Clock::now();
  const auto quality = bluedart::testing::quality_figures(mesh, points, !row.with_classes);
  const auto& spacing = quality.spacing;
  const auto& features = quality.features;
  const auto judged = bluedart::testing::judge_figures(mesh, points);
  const double spacing_ms = since_ms(start);
  start = Clock::now();
  double lfe = NAN;
  if (with_lfe) {
    const std::vector<core::PointSet> runs = {points};
    if (auto spectrum = core::analyze(mesh, runs)) {
      lfe = spectrum->average.stats.low_frequency_energy;
    } else {
      std::fprintf(stderr, "  analyze failed: %s\n", spectrum.error().message.c_str());
    }
  }
  const double lfe_ms = since_ms(start);
  std::fprintf(
      stderr, "  %s %s %s: reference metric and features %.0f ms (%zu nodes), analyze %.0f ms\n",
      row.mesh.c_str(), row.sampler.c_str(), row.mode.c_str(), spacing_ms, spacing.nodes, lfe_ms);

  auto number = [](double value, const char* format) {
    if (!std::isfinite(value)) return std::string("—");
    char text[32];
    std::snprintf(text, sizeof text, format, value);
    return std::string(text);
  };
  const std::string target = row.target ? std::to_string(row.target) : "—";
  const std::string error =
      row.target ? number(100.0 * (double(row.output) - double(row.target)) / double(row.target),
                          "%+.2f%%")
                 : "—";
  const std::string corners = features.corners == 0 ? "none"
                                                    : std::to_string(features.corners_hit) + "/" +
                                                          std::to_string(features.corners);
  const std::string crease = features.crease_length == 0 ? "none"
                             : row.with_radii ? number(100.0 * features.crease_fraction(), "%.1f%%")
                                              : "—";
  // The issue-20 judge's definitions: any sample within 0.25 d_max of a corner (three or more
  // edges above 60 degrees), within 0.5 d_max of a crease point (feature_coverage.h).
  const std::string judge_corners = judged.corners == 0 ? "none"
                                                        : std::to_string(judged.corners_hit) + "/" +
                                                              std::to_string(judged.corners);
  const std::string judge_creases =
      judged.crease_length == 0 ? "none" : number(100.0 * judged.crease_fraction(), "%.1f%%");
  std::printf(
      "| %s | %s | %s | %s | %zu | %s | %.3f | %.3f | %.2f | %s | %s | %s | %s | %s | %s | %s | "
      "%s | %s | %s |\n",
      row.mesh.c_str(), row.sampler.c_str(), row.mode.c_str(), target.c_str(), row.output,
      error.c_str(), spacing.rho, spacing.mean_nn, spacing.coverage, number(lfe, "%.3f").c_str(),
      corners.c_str(), crease.c_str(), judge_corners.c_str(), judge_creases.c_str(),
      row.with_radii ? number(spacing.worst_pair, "%.3f").c_str() : "—",
      row.with_radii ? number(spacing.overlap_fraction, "%.4f").c_str() : "—",
      row.sample_ms >= 0 ? number(row.sample_ms, "%.0f").c_str() : "—",
      row.passes > 0 ? std::to_string(row.passes).c_str() : "—",
      number(100.0 * row.first_pass_error, "%+.2f%%").c_str());
  std::fflush(stdout);
}

// Where the judge's creases are uncovered (--uncovered): the crease length farther than
// 0.5 d_max from every sample (reference metric), split by the cause its surroundings suggest:
// the sampler does not see the crease (an end of the edge is a smooth vertex of
// classify_vertices), or the nearest sample (in a straight line) is a corner, a crease sample
// or a smooth one; and the longest uncovered stretches (runs of probes along one edge) with
// their nearest samples, in d_max.
void print_uncovered(const core::TriangleMesh& input, const core::PointSet& points,
                     const std::string& label) {
  auto checked = core::check_mesh(input);
  if (!checked || points.size() < 2) return;
  const core::TriangleMesh& mesh = checked->mesh;
  const double d_max = bluedart::testing::packing_distance(mesh, points.size());
  const auto creases = bluedart::testing::judge_creases(mesh);
  const double step = d_max / 16;
  const auto probes = bluedart::testing::crease_probes(mesh, creases, step);
  std::vector<Eigen::Vector3d> nodes = points.positions;
  nodes.insert(nodes.end(), probes.points.begin(), probes.points.end());
  const bluedart::testing::ReferenceMetric metric(mesh, nodes, d_max / 8);
  std::vector<int> sources;
  for (std::size_t i = 0; i < points.size(); ++i) sources.push_back(metric.point_node(i));
  const auto distance = metric.distances(sources, 2.0 * d_max);
  const core::VertexFeatures features = core::classify_vertices(mesh, {});
  auto nearest = [&](const Eigen::Vector3d& p) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < points.size(); ++i) {
      if ((points.positions[i] - p).squaredNorm() < (points.positions[best] - p).squaredNorm())
        best = i;
    }
    return best;
  };
  const char* class_names[] = {"smooth", "sharp", "corner"};
  double unseen = 0, by_class[3] = {0, 0, 0}, total = 0;
  struct Stretch {
    double length;
    std::size_t edge;
    Eigen::Vector3d middle;
    double worst;
  };
  std::vector<Stretch> stretches;
  std::size_t piece = 0;
  for (std::size_t e = 0; e < creases.size(); ++e) {
    const auto [a, b] = creases[e];
    const double length = (mesh.positions[a] - mesh.positions[b]).norm();
    const int count = std::max(1, static_cast<int>(std::ceil(length / step)));
    const bool seen = features.classes[a] != core::VertexClass::kSmooth &&
                      features.classes[b] != core::VertexClass::kSmooth;
    Stretch run{0, e, Eigen::Vector3d::Zero(), 0};
    std::size_t run_pieces = 0;
    auto flush = [&] {
      if (run.length > 0) {
        run.middle /= static_cast<double>(run_pieces);
        stretches.push_back(run);
      }
      run = Stretch{0, e, Eigen::Vector3d::Zero(), 0};
      run_pieces = 0;
    };
    for (int k = 0; k < count; ++k, ++piece) {
      const std::uint32_t p0 = probes.pieces[piece][0], p1 = probes.pieces[piece][1];
      const double d0 = distance[metric.point_node(points.size() + p0)];
      const double d1 = distance[metric.point_node(points.size() + p1)];
      auto reach = [&](double d) {
        return std::isfinite(d) ? std::max(0.0, 0.5 * d_max - d) : 0.0;
      };
      const double open =
          probes.lengths[piece] - std::min(probes.lengths[piece], reach(d0) + reach(d1));
      total += probes.lengths[piece];
      if (open <= 0) {
        flush();
        continue;
      }
      const Eigen::Vector3d middle = 0.5 * (probes.points[p0] + probes.points[p1]);
      if (!seen) {
        unseen += open;
      } else {
        const std::size_t n = nearest(middle);
        const int c =
            points.classes.size() == points.size() ? static_cast<int>(points.classes[n]) : 0;
        by_class[c] += open;
      }
      run.length += open;
      run.middle += middle;
      ++run_pieces;
      run.worst =
          std::max(run.worst, std::isfinite(std::max(d0, d1)) ? std::max(d0, d1) / d_max : 2.0);
    }
    flush();
  }
  std::fprintf(stderr,
               "  %s uncovered: %.2f%% of %.3f (d_max %.4f): not a sampler crease %.2f%%, "
               "nearest corner %.2f%%, sharp %.2f%%, smooth %.2f%%\n",
               label.c_str(), 100 * (unseen + by_class[0] + by_class[1] + by_class[2]) / total,
               total, d_max, 100 * unseen / total, 100 * by_class[2] / total,
               100 * by_class[1] / total, 100 * by_class[0] / total);
  std::sort(stretches.begin(), stretches.end(),
            [](const Stretch& x, const Stretch& y) { return x.length > y.length; });
  for (std::size_t k = 0; k < std::min<std::size_t>(stretches.size(), 8); ++k) {
    const Stretch& st = stretches[k];
    const auto [a, b] = creases[st.edge];
    std::fprintf(stderr, "    %.3f d_max on edge %u-%u (%s/%s, edge %.3f d_max), worst %.2f:",
                 st.length / d_max, a, b, class_names[static_cast<int>(features.classes[a])],
                 class_names[static_cast<int>(features.classes[b])],
                 (mesh.positions[a] - mesh.positions[b]).norm() / d_max, st.worst);
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t i = 0; i < points.size(); ++i)
      near.push_back({(points.positions[i] - st.middle).norm(), i});
    std::partial_sort(near.begin(), near.begin() + 3, near.end());
    for (int j = 0; j < 3; ++j) {
      const std::size_t i = near[j].second;
      const int c =
          points.classes.size() == points.size() ? static_cast<int>(points.classes[i]) : 0;
      const double radius = points.radii.size() == points.size() ? points.radii[i] : 0.0;
      std::fprintf(stderr, " %s %.2f (R %.2f)", class_names[c], near[j].first / d_max,
                   radius / d_max);
    }
    std::fprintf(stderr, "\n");
  }
}

// Where the packing is dense or loose (--density): the samples' density by band of geodesic
// distance to the nearest judge crease (reference metric), as a local rho: 2 R_med
// sqrt(sqrt(3) n_band / (2 A_band)), with A_band from area-uniform probe points (a fixed
// generator: the same figures every run); the whole set's figure is rho with d_min = 2 R_med.
// Also the feature samples' 1-D packing: their count times 2 R_med over the judge crease length
// (a walk at exactly 2 R scores 1).
void print_density(const core::TriangleMesh& input, const core::PointSet& points,
                   const std::string& label) {
  auto checked = core::check_mesh(input);
  if (!checked || points.size() < 2 || points.radii.size() != points.size()) return;
  const core::TriangleMesh& mesh = checked->mesh;
  const double d_max = bluedart::testing::packing_distance(mesh, points.size());
  const auto creases = bluedart::testing::judge_creases(mesh);
  const auto probes = bluedart::testing::crease_probes(mesh, creases, d_max / 16);
  // Area-uniform points: a face by its area, then uniform barycentrics.
  constexpr std::size_t kAreaPoints = 40000;
  std::vector<double> cumulative(mesh.faces.size());
  double area = 0;
  for (core::FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    area += core::face_area(mesh, f);
    cumulative[f] = area;
  }
  std::uint64_t state = 0x9e3779b97f4a7c15ull;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  std::vector<Eigen::Vector3d> nodes = points.positions;
  for (std::size_t k = 0; k < kAreaPoints; ++k) {
    const auto face = static_cast<core::FaceIndex>(
        std::lower_bound(cumulative.begin(), cumulative.end(), uniform() * area) -
        cumulative.begin());
    const auto& corners = mesh.faces[std::min<std::size_t>(face, mesh.faces.size() - 1)];
    double a = uniform(), b = uniform();
    if (a + b > 1) a = 1 - a, b = 1 - b;
    nodes.push_back(mesh.positions[corners[0]] +
                    a * (mesh.positions[corners[1]] - mesh.positions[corners[0]]) +
                    b * (mesh.positions[corners[2]] - mesh.positions[corners[0]]));
  }
  nodes.insert(nodes.end(), probes.points.begin(), probes.points.end());
  const bluedart::testing::ReferenceMetric metric(mesh, nodes, d_max / 8);
  std::vector<int> sources;
  const std::size_t first_probe = points.size() + kAreaPoints;
  for (std::size_t k = 0; k < probes.points.size(); ++k)
    sources.push_back(metric.point_node(first_probe + k));
  const auto distance = metric.distances(sources, INFINITY);
  std::vector<float> radii = points.radii;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  const double two_r = 2.0 * radii[radii.size() / 2];
  const double bands[] = {0.0, 0.1, 0.5, 1.0, 1.5, 2.5, 4.0, INFINITY};
  constexpr int kBands = 7;
  std::size_t in_band[kBands] = {}, area_in_band[kBands] = {};
  auto band_of = [&](double d) {
    const double x = std::isfinite(d) ? d / d_max : INFINITY;
    int b = 0;
    while (b + 1 < kBands && x >= bands[b + 1]) ++b;
    return b;
  };
  std::size_t feature_samples = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ++in_band[band_of(distance[metric.point_node(i)])];
    if (points.classes.size() == points.size() && points.classes[i] != core::VertexClass::kSmooth)
      ++feature_samples;
  }
  for (std::size_t k = 0; k < kAreaPoints; ++k)
    ++area_in_band[band_of(distance[metric.point_node(points.size() + k)])];
  double crease_length = 0;
  for (const double length : probes.lengths) crease_length += length;
  // The samples a maximal set would still take: greedily, farthest first, the reference's
  // vertices farther than 1.01 (2 R_med) from every sample and every one taken (the 1% is
  // the reference's own excess over exact geodesics).
  std::vector<int> all;
  for (std::size_t i = 0; i < points.size(); ++i) all.push_back(metric.point_node(i));
  std::vector<double> free_distance = metric.distances(all, INFINITY);
  std::vector<std::pair<double, int>> open;
  for (std::size_t v = 0; v < metric.vertex_count(); ++v) {
    if (free_distance[v] > 1.01 * two_r) open.push_back({free_distance[v], static_cast<int>(v)});
  }
  std::sort(open.begin(), open.end(), std::greater<>());
  std::size_t missed = 0, missed_near = 0;
  for (const auto& [d, v] : open) {
    if (!(free_distance[v] > 1.01 * two_r)) continue;
    ++missed;
    if (distance[v] < 1.5 * d_max) ++missed_near;
    metric.search_within(v, 1.01 * two_r, [&](int node, double dist) {
      free_distance[node] = std::min(free_distance[node], dist);
    });
  }
  std::fprintf(stderr,
               "  %s density (2 R_med %.4f = %.3f d_max): features 1-D %.3f (%zu samples); a "
               "maximal set takes %zu more (%zu within 1.5 d_max of a crease): rho x %.4f\n",
               label.c_str(), two_r, two_r / d_max,
               crease_length > 0 ? feature_samples * two_r / crease_length : 0.0, feature_samples,
               missed, missed_near,
               std::sqrt(static_cast<double>(points.size() + missed) / points.size()));
  for (int b = 0; b < kBands; ++b) {
    const double band_area = area * static_cast<double>(area_in_band[b]) / kAreaPoints;
    const double local =
        band_area > 0 ? two_r * std::sqrt(std::sqrt(3.0) * in_band[b] / (2.0 * band_area)) : NAN;
    std::fprintf(stderr, "    [%.1f, %.1f) d_max: %5zu samples, area %.4f, local rho %.3f\n",
                 bands[b], bands[b + 1], in_band[b], band_area, local);
  }
}

// The tightest pairs (--tight K), which set rho: the pairs closer than 0.8 d_max in the
// reference metric counted by kind (a corner in it, a capped radius in it, both on creases,
// one on a crease, both smooth on one sheet, across a fold or thin part: normals more than 60
// degrees apart), then the K closest with their distance and chord / d_max, distance /
// (R_i + R_j), the angle between the normals, and per sample its class, radius / d_max, how
// many input corners its place has weight on (1: an input vertex, 2: an input edge) and
// whether it sits where `before` (the unrelaxed set, when given) had a sample (kept).
void print_tight(const core::TriangleMesh& mesh, const core::PointSet& points,
                 const core::PointSet* before, std::size_t shown, const std::string& label) {
  if (points.size() < 2 || points.radii.size() != points.size() ||
      points.classes.size() != points.size())
    return;
  const double d_max = bluedart::testing::packing_distance(mesh, points.size());
  const bluedart::testing::ReferenceMetric metric(mesh, points.positions, d_max / 8);
  std::vector<float> radii = points.radii;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  const float median_radius = radii[radii.size() / 2];
  struct Pair {
    double distance;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    metric.search_within(metric.point_node(i), 0.8 * d_max, [&](int node, double d) {
      const int first_point = metric.point_node(0);
      if (node < first_point) return;
      const auto j = static_cast<std::size_t>(node - first_point);
      if (j > i && j < points.size()) pairs.push_back({d, i, j});
    });
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& x, const Pair& y) { return x.distance < y.distance; });
  std::vector<Eigen::Vector3d> kept;
  if (before) kept = before->positions;
  std::sort(kept.begin(), kept.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  auto is_kept = [&](std::size_t i) {
    return std::binary_search(kept.begin(), kept.end(), points.positions[i],
                              [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                                return std::lexicographical_compare(a.data(), a.data() + 3,
                                                                    b.data(), b.data() + 3);
                              });
  };
  auto is_capped = [&](std::size_t i) { return points.radii[i] < 0.999f * median_radius; };
  auto angle_of = [&](std::size_t i, std::size_t j) {
    if (points.normals.size() != points.size()) return 0.0;
    return std::acos(std::clamp(points.normals[i].dot(points.normals[j]), -1.0, 1.0)) * 180 /
           std::numbers::pi;
  };
  const char* kinds[] = {"corner", "capped", "crease-crease", "crease-smooth", "smooth", "across"};
  auto kind_of = [&](const Pair& pair) {
    const auto ci = points.classes[pair.i], cj = points.classes[pair.j];
    if (ci == core::VertexClass::kCorner || cj == core::VertexClass::kCorner) return 0;
    if (is_capped(pair.i) || is_capped(pair.j)) return 1;
    if (ci == core::VertexClass::kSharp && cj == core::VertexClass::kSharp) return 2;
    if (ci == core::VertexClass::kSharp || cj == core::VertexClass::kSharp) return 3;
    return angle_of(pair.i, pair.j) > 60 ? 5 : 4;
  };
  std::size_t by_kind[6] = {};
  for (const Pair& pair : pairs) ++by_kind[kind_of(pair)];
  std::fprintf(stderr, "  %s tight: %zu pairs under 0.8 d_max (d_max %.4f, 2 R_med %.3f d_max):",
               label.c_str(), pairs.size(), d_max, 2 * median_radius / d_max);
  for (int k = 0; k < 6; ++k) std::fprintf(stderr, " %s %zu", kinds[k], by_kind[k]);
  std::fprintf(stderr, "\n");
  const char* class_names[] = {"smooth", "sharp", "corner"};
  auto support = [&](std::size_t i) {
    if (points.barycentrics.size() != points.size()) return 0;
    int count = 0;
    for (int k = 0; k < 3; ++k) count += points.barycentrics[i][k] != 0.0f;
    return count;
  };
  for (std::size_t k = 0; k < std::min(shown, pairs.size()); ++k) {
    const Pair& pair = pairs[k];
    std::fprintf(stderr, "    %.4f d_max (%.3f of R_i + R_j), chord %.4f, %5.1f deg, %-13s:",
                 pair.distance / d_max,
                 pair.distance / (points.radii[pair.i] + points.radii[pair.j]),
                 (points.positions[pair.i] - points.positions[pair.j]).norm() / d_max,
                 angle_of(pair.i, pair.j), kinds[kind_of(pair)]);
    for (const std::size_t i : {pair.i, pair.j}) {
      std::fprintf(stderr, " [#%zu %s R %.3f on %d%s]", i,
                   class_names[static_cast<int>(points.classes[i])], points.radii[i] / d_max,
                   support(i), before ? (is_kept(i) ? " kept" : " moved") : "");
    }
    std::fprintf(stderr, "\n");
  }
}

// What the creases allow (--chains): the judge's creases (feature_coverage.h) linked into
// chains between ends (vertices where other than two of them meet, or that hold a corner
// sample), and per chain whose two ends hold corner samples (which the relaxation keeps) its
// length L, the crease samples on it (k - 1 of them: k gaps) and the best spacing they could
// have, L / k, evenly spread, beside the closest gap along it now (arc lengths, / d_max).
// Where L / k < 0.8 d_max that chain forbids rho >= 0.80 at its sample count; where even
// L < 0.8 d_max (no inner sample), at any count. Closed loops with no end are not listed.
void print_chains(const core::TriangleMesh& input, const core::PointSet& points, std::size_t shown,
                  const std::string& label) {
  auto checked = core::check_mesh(input);
  if (!checked || points.size() < 2 || points.classes.size() != points.size()) return;
  const core::TriangleMesh& mesh = checked->mesh;
  const double d_max = bluedart::testing::packing_distance(mesh, points.size());
  const double tolerance = 1e-5 * core::bounding_box(mesh).diagonal();
  const auto creases = bluedart::testing::judge_creases(mesh);
  std::vector<std::vector<std::uint32_t>> edges_at(mesh.positions.size());
  for (std::uint32_t e = 0; e < creases.size(); ++e) {
    edges_at[creases[e].first].push_back(e);
    edges_at[creases[e].second].push_back(e);
  }
  // Per crease edge the feature samples on it, by parameter from its first vertex; per vertex
  // whether a corner sample sits on it.
  std::vector<std::vector<std::pair<double, std::size_t>>> on_edge(creases.size());
  std::vector<bool> has_corner(mesh.positions.size(), false);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points.classes[i] == core::VertexClass::kSmooth) continue;
    const Eigen::Vector3d& p = points.positions[i];
    for (std::uint32_t e = 0; e < creases.size(); ++e) {
      const Eigen::Vector3d& a = mesh.positions[creases[e].first];
      const Eigen::Vector3d& b = mesh.positions[creases[e].second];
      const double length = (b - a).norm();
      if (!(length > 0)) continue;
      const double t = std::clamp((p - a).dot(b - a) / (length * length), 0.0, 1.0);
      if ((a + t * (b - a) - p).norm() > tolerance) continue;
      if (points.classes[i] == core::VertexClass::kCorner) {
        if ((p - a).norm() <= tolerance) has_corner[creases[e].first] = true;
        if ((p - b).norm() <= tolerance) has_corner[creases[e].second] = true;
      }
      on_edge[e].push_back({t, i});
    }
  }
  auto is_end = [&](std::uint32_t v) { return edges_at[v].size() != 2 || has_corner[v]; };
  struct Chain {
    double length;
    std::size_t gaps;
    double closest;
  };
  std::vector<Chain> chains;
  std::vector<bool> walked(creases.size(), false);
  // Chains with an end that holds no corner sample, and loops through one corner sample alone.
  std::size_t other = 0;
  for (std::uint32_t start = 0; start < mesh.positions.size(); ++start) {
    if (!is_end(start)) continue;
    for (const std::uint32_t first : edges_at[start]) {
      if (walked[first]) continue;
      // Walk to the next end, collecting the arc-length places of the samples on the way.
      std::vector<std::pair<double, std::size_t>> along;
      double length = 0;
      std::uint32_t v = start, e = first;
      while (true) {
        walked[e] = true;
        const bool forward = creases[e].first == v;
        const std::uint32_t next = forward ? creases[e].second : creases[e].first;
        const double edge_length = (mesh.positions[next] - mesh.positions[v]).norm();
        for (const auto& [t, i] : on_edge[e]) {
          along.push_back({length + (forward ? t : 1 - t) * edge_length, i});
        }
        length += edge_length;
        v = next;
        if (is_end(v)) break;
        const std::uint32_t e_next = edges_at[v][0] == e ? edges_at[v][1] : edges_at[v][0];
        if (walked[e_next]) break;
        e = e_next;
      }
      if (!has_corner[start] || !has_corner[v] || !is_end(v)) {
        ++other;
        continue;
      }
      std::sort(along.begin(), along.end());
      // A sample at an inner vertex of the chain lies on both its edges: once.
      along.erase(std::unique(along.begin(), along.end(),
                              [](const auto& x, const auto& y) { return x.second == y.second; }),
                  along.end());
      std::size_t inner = 0;
      double closest = INFINITY, previous = 0;
      for (const auto& [s, i] : along) {
        if (s <= tolerance || s >= length - tolerance) continue;  // the corner samples
        ++inner;
        closest = std::min(closest, s - previous);
        previous = s;
      }
      closest = std::min(closest, length - previous);
      if (start == v && inner == 0) {  // a loop through one corner and nothing else
        ++other;
        continue;
      }
      chains.push_back({length / d_max, inner + 1, closest / d_max});
    }
  }
  if (chains.empty()) {
    std::fprintf(stderr, "  %s chains: none between corner samples (%zu others)\n", label.c_str(),
                 other);
    return;
  }
  std::sort(chains.begin(), chains.end(),
            [](const Chain& x, const Chain& y) { return x.length / x.gaps < y.length / y.gaps; });
  std::size_t under = 0, under_fewer = 0, short_chains = 0, closest_under = 0;
  double closest_now = INFINITY;
  for (const Chain& chain : chains) {
    under += chain.length / chain.gaps < 0.8;
    under_fewer += chain.gaps > 1 && chain.length / (chain.gaps - 1) < 0.8;
    short_chains += chain.gaps == 1 && chain.length < 0.8;
    closest_under += chain.closest < 0.8;
    closest_now = std::min(closest_now, chain.closest);
  }
  std::fprintf(stderr,
               "  %s chains: %zu between corner samples (%zu others); best even spacing L / k "
               "%.3f-%.3f d_max, closest gap now %.3f; under 0.80 d_max: %zu at their counts "
               "(%zu with one sample fewer), %zu with no inner sample (forbid 0.80), %zu now\n",
               label.c_str(), chains.size(), other, chains.front().length / chains.front().gaps,
               chains.back().length / chains.back().gaps, closest_now, under, under_fewer,
               short_chains, closest_under);
  for (std::size_t k = 0; k < std::min(shown, chains.size()); ++k) {
    const Chain& chain = chains[k];
    std::fprintf(stderr, "    L %.3f d_max, %zu gaps: best %.3f, closest now %.3f\n", chain.length,
                 chain.gaps, chain.length / chain.gaps, chain.closest);
  }
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

int usage(const char* program) {
  std::fprintf(
      stderr,
      "usage: %s [--data DIR] [--samples N] [--shapes a,b,...] [--seed S]\n"
      "          [--mode uniform|adaptive|both] [--samplers paper,ours,relax] [--relax K]\n"
      "          [--no-lfe] [--uncovered] [--density] [--tight K] [--chains K] [--first-pass]\n"
      "       %s --write-meshes DIR [--levels K] [--shapes a,b,...] [--data DIR]\n"
      "       %s --judge MESH POINTS [--label NAME] [--time-ms T] [--samples N] [--no-lfe]\n"
      "  shapes: builtin:NAME, a path, or a file under DIR/meshes (default: the CAD\n"
      "  shapes, torus, holed_box and the paper's models). Defaults: N 2000, seed 1,\n"
      "  mode uniform, samplers paper and ours (relax: ours with K farthest-point\n"
      "  relaxation sweeps, default 4). --judge prints one row for a point set made\n"
      "  elsewhere (no classes or radii: corners count any sample on them).\n"
      "  --uncovered prints, on stderr, where the judge's creases are uncovered and why.\n"
      "  --density prints, on stderr, the samples' density (a local rho) by distance\n"
      "  to the judge's creases, and the feature samples' 1-D packing.\n"
      "  --tight K prints, on stderr, the pairs closer than 0.8 d_max by kind and the K\n"
      "  closest (classes, radii, angle; with ours before relax: which samples moved).\n"
      "  --chains K prints, on stderr, per crease chain between two corner samples its\n"
      "  length, gaps and best even spacing against 0.80 d_max, and the K tightest.\n"
      "  --first-pass samples once more with one pass accepted within 50%% of N (the count\n"
      "  control's first pass, at the count model's first scale) for the last column.\n"
      "  --write-meshes writes each mesh as DIR/NAME.obj, with --levels K midpoint-\n"
      "  subdivided K times first (DIR/NAME_FACES.obj).\n",
      program, program, program);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = BLUEDART_SHARED_DATA_DIR;
  std::size_t samples = 2000;
  std::uint64_t seed = 1;
  std::string mode = "uniform";
  std::vector<std::string> samplers = {"paper", "ours"};
  bool with_lfe = true;
  bool with_uncovered = false;
  bool with_density = false;
  bool with_first_pass = false;
  std::size_t tight_shown = 0;
  std::size_t chains_shown = 0;
  bool with_chains = false;
  std::string write_dir;
  int relax_sweeps = 4;
  int levels = 0;
  std::string judge_mesh, judge_points, label = "external";
  double time_ms = -1;
  bool target_given = false;
  std::vector<std::string> shapes = {"builtin:cad_cylinder",
                                     "builtin:box12",
                                     "builtin:bracket",
                                     "builtin:strip_plane",
                                     "builtin:random_delaunay",
                                     "builtin:torus",
                                     "builtin:holed_box",
                                     "builtin:stepped_block",
                                     "builtin:noisy_scan_box",
                                     "builtin:thin_plate",
                                     "fandisk.off",
                                     "bunny.off",
                                     "block.off",
                                     "casting.off",
                                     "sharp_sphere.off",
                                     "hand.off",
                                     "mask.off",
                                     "fertility.off",
                                     "rocker_arm.off",
                                     "spot_quadrangulated.obj"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--data" && has_value) {
      data = argv[++i];
    } else if (arg == "--samples" && has_value) {
      samples = std::stoul(argv[++i]);
      target_given = true;
    } else if (arg == "--seed" && has_value) {
      seed = std::stoull(argv[++i]);
    } else if (arg == "--shapes" && has_value) {
      shapes = split(argv[++i]);
    } else if (arg == "--mode" && has_value) {
      mode = argv[++i];
      if (mode != "uniform" && mode != "adaptive" && mode != "both") return usage(argv[0]);
    } else if (arg == "--samplers" && has_value) {
      samplers = split(argv[++i]);
      for (const auto& s : samplers) {
        if (s != "paper" && s != "ours" && s != "relax") return usage(argv[0]);
      }
    } else if (arg == "--relax" && has_value) {
      relax_sweeps = std::stoi(argv[++i]);
    } else if (arg == "--no-lfe") {
      with_lfe = false;
    } else if (arg == "--uncovered") {
      with_uncovered = true;
    } else if (arg == "--density") {
      with_density = true;
    } else if (arg == "--tight" && has_value) {
      tight_shown = std::stoul(argv[++i]);
    } else if (arg == "--chains" && has_value) {
      chains_shown = std::stoul(argv[++i]);
      with_chains = true;
    } else if (arg == "--first-pass") {
      with_first_pass = true;
    } else if (arg == "--write-meshes" && has_value) {
      write_dir = argv[++i];
    } else if (arg == "--levels" && has_value) {
      levels = std::stoi(argv[++i]);
    } else if (arg == "--judge" && i + 2 < argc) {
      judge_mesh = argv[++i];
      judge_points = argv[++i];
    } else if (arg == "--label" && has_value) {
      label = argv[++i];
    } else if (arg == "--time-ms" && has_value) {
      time_ms = std::stod(argv[++i]);
    } else {
      return usage(argv[0]);
    }
  }

  if (!write_dir.empty()) {
    std::filesystem::create_directories(write_dir);
    for (const std::string& name : shapes) {
      auto mesh = load(name, data);
      if (!mesh) {
        std::fprintf(stderr, "%s: not found or unreadable, skipped\n", name.c_str());
        continue;
      }
      auto checked = core::check_mesh(*mesh);
      if (!checked) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(), checked.error().message.c_str());
        continue;
      }
      std::string stem = short_name(name);
      if (levels > 0) {
        *mesh = core::subdivide(checked->mesh, levels, {}).mesh;
        stem += "_" + std::to_string(mesh->faces.size());
      }
      const std::string path = (std::filesystem::path(write_dir) / (stem + ".obj")).string();
      std::ofstream(path) << core::io::write_mesh_obj(*mesh);
      std::printf("%s\n", path.c_str());
    }
    return 0;
  }

  if (!judge_mesh.empty()) {
    auto mesh = load(judge_mesh, data);
    auto points = core::io::read_points_file(judge_points);
    if (!mesh || !points) {
      std::fprintf(stderr, "%s: %s\n", mesh ? judge_points.c_str() : judge_mesh.c_str(),
                   mesh ? points.error().message.c_str() : "mesh not found or unreadable");
      return 2;
    }
    Row row{short_name(judge_mesh),     label,          "as given",
            target_given ? samples : 0, points->size(), time_ms};
    // Radii and classes only when the file has them (a bluedart PLY does).
    row.with_radii = points->radii.size() == points->size();
    row.with_classes = points->classes.size() == points->size();
    if (!row.with_radii) points->radii.assign(points->size(), 0.0f);
    print_header();
    measure(*mesh, *points, row, with_lfe);
    return 0;
  }

  std::vector<bool> adaptive_modes;
  if (mode != "adaptive") adaptive_modes.push_back(false);
  if (mode != "uniform") adaptive_modes.push_back(true);
  std::printf(
      "N = %zu, seed %llu. rho, mean NN (/ d_max), coverage (/ d_min), worst pair "
      "(/ (R_i + R_j)), overlap: reference metric; LFE: bluedart analyze; corners hit and "
      "crease covered (within 2 R of a feature sample), judge corners (a sample within 0.25 "
      "d_max of each vertex where 3+ edges above 60 degrees meet) and judge creases (crease "
      "length within 0.5 d_max of a sample): tests/support/feature_coverage.h; "
      "sample ms: the whole sample() call.\n\n",
      samples, static_cast<unsigned long long>(seed));
  print_header();
  core::SampleOptions options;
  options.target_count = samples;
  options.seed = seed;
  for (const std::string& name : shapes) {
    auto mesh = load(name, data);
    if (!mesh) {
      std::fprintf(stderr, "%s: not found or unreadable, skipped\n", name.c_str());
      continue;
    }
    std::fprintf(stderr, "%s: %zu vertices, %zu faces\n", name.c_str(), mesh->positions.size(),
                 mesh->faces.size());
    for (const bool adaptive : adaptive_modes) {
      std::optional<core::PointSet> unrelaxed;  // ours, for --tight's kept samples
      for (const std::string& sampler : samplers) {
        core::SampleOptions run = sampler == "paper" ? paper_sampler(options) : options;
        if (sampler == "relax") run.relax_sweeps = relax_sweeps;
        run.use_adaptive_radius = adaptive;
        const Clock::time_point start = Clock::now();
        auto set = core::sample(*mesh, run);
        const double ms = since_ms(start);
        Row row{short_name(name), sampler, adaptive ? "adaptive" : "uniform", samples, 0, ms};
        std::fprintf(stderr, "  %s %s %s: sample %.0f ms\n", row.mesh.c_str(), sampler.c_str(),
                     row.mode.c_str(), ms);
        if (!set) {
          std::printf("| %s | %s | %s | %zu | failed: %s |\n", row.mesh.c_str(), sampler.c_str(),
                      row.mode.c_str(), samples, set.error().message.c_str());
          continue;
        }
        row.output = set->points.size();
        row.passes = set->report.passes;
        if (with_first_pass) {
          core::SampleOptions first = run;
          first.max_passes = 1;
          first.count_tolerance = 0.5;
          first.exact_count = false;
          first.relax_sweeps = 0;
          if (auto first_set = core::sample(*mesh, first)) {
            row.first_pass_error =
                static_cast<double>(first_set->report.maximal_count) / samples - 1.0;
          }
        }
        measure(*mesh, set->points, row, with_lfe);
        if (with_uncovered) print_uncovered(*mesh, set->points, row.mesh + " " + row.mode);
        if (with_density) print_density(*mesh, set->points, row.mesh + " " + row.mode);
        if (tight_shown > 0) {
          print_tight(*mesh, set->points, sampler == "relax" && unrelaxed ? &*unrelaxed : nullptr,
                      tight_shown, row.mesh + " " + sampler + " " + row.mode);
        }
        if (with_chains) {
          print_chains(*mesh, set->points, chains_shown, row.mesh + " " + sampler + " " + row.mode);
        }
        if (sampler == "ours") unrelaxed = set->points;
      }
    }
  }
  return 0;
}
