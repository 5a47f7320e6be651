// Spacing quality of the sampler on CAD-, scan-style and smooth shapes and the paper's
// models, the paper's sampler (uniform midpoint levels, M_sub's edges alone) and ours (refined
// domain, unfolded edges, chord test) side by side in one run: wall time (and its ratio),
// M_sub size, and in the reference metric of tests/support/reference_metric.h (red-green
// refinement to d_max / 8 with flat two-ring shortcuts, independent of core's graphs) rho,
// mean nearest-neighbour distance, coverage and, with the curvature-aware radius, the worst
// pair over R_i + R_j and the share of pairs overlapping by more than 10% of the smaller
// radius; the low-frequency energy from core's spectral analysis (bluedart analyze).
//
// usage: bluedart_spacing_bench [--data DIR] [--samples N] [--shapes a,b,...] [--seed S]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/sampler.h"
#include "bluedart/core/shapes.h"
#include "bluedart/core/spectrum.h"
#include "reference_metric.h"

namespace {

using namespace bluedart;
using Clock = std::chrono::steady_clock;

core::SampleOptions paper_sampler(core::SampleOptions options) {
  options.domain = core::DomainKind::kSubdivisionLevels;
  options.unfolded_edges = false;
  options.chord_test = false;
  return options;
}

std::optional<core::TriangleMesh> load(const std::string& name, const std::string& data) {
  if (name.rfind("builtin:", 0) == 0) {
    auto mesh = core::make_shape(name.substr(8), 24);
    if (mesh) return *mesh;
    return std::nullopt;
  }
  auto loaded = core::io::read_mesh_file(std::filesystem::path(data) / "meshes" / name);
  if (!loaded) return std::nullopt;
  return loaded->mesh;
}

void row(const std::string& mesh_name, const core::TriangleMesh& mesh, const char* sampler,
         const core::SampleOptions& base, bool legacy, double baseline_ms) {
  core::SampleOptions options = legacy ? paper_sampler(base) : base;
  options.use_adaptive_radius = false;
  Clock::time_point start = Clock::now();
  auto uniform = core::sample(mesh, options);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  options.use_adaptive_radius = true;
  auto adaptive = core::sample(mesh, options);
  if (!uniform || !adaptive) {
    std::printf("| %s | %s | failed: %s |\n", mesh_name.c_str(), sampler,
                (uniform ? adaptive.error() : uniform.error()).message.c_str());
    return;
  }
  const auto figures = bluedart::testing::spacing_figures(mesh, uniform->points);
  const auto adaptive_figures = bluedart::testing::spacing_figures(mesh, adaptive->points);
  double lfe = -1;
  const std::vector<core::PointSet> runs = {uniform->points};
  if (auto spectrum = core::analyze(mesh, runs)) lfe = spectrum->average.stats.low_frequency_energy;
  std::printf("| %s | %s | %zu | %.0f | %.2f | %zu | %.3f | %.3f | %.2f | %.3f | %.3f | %.3f | %.4f |\n",
              mesh_name.c_str(), sampler, uniform->points.size(), ms,
              baseline_ms > 0 ? ms / baseline_ms : 1.0, uniform->report.sub_vertices, figures.rho,
              figures.mean_nn, figures.coverage, lfe, figures.worst_pair,
              adaptive_figures.worst_pair, adaptive_figures.overlap_fraction);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = BLUEDART_SHARED_DATA_DIR;
  std::size_t samples = 2000;
  std::uint64_t seed = 1;
  std::vector<std::string> shapes = {
      "builtin:cad_cylinder", "builtin:box12", "builtin:bracket", "builtin:strip_plane",
      "builtin:random_delaunay", "builtin:torus", "fandisk.off", "block.off", "casting.off",
      "bunny.off", "fertility.off"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else if (arg == "--samples" && i + 1 < argc) {
      samples = std::stoul(argv[++i]);
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::stoull(argv[++i]);
    } else if (arg == "--shapes" && i + 1 < argc) {
      shapes.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) shapes.push_back(item);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--data DIR] [--samples N] [--shapes a,b,...] [--seed S]\n"
                   "  shapes: builtin:NAME or a file under DIR/meshes\n",
                   argv[0]);
      return 1;
    }
  }
  std::printf("N = %zu, seed %llu. time: uniform run, whole sample() call; ratio: over the paper's "
              "sampler on the same mesh in this run. rho, mean NN, coverage, worst pair: reference "
              "metric; LFE: bluedart analyze.\n\n",
              samples, static_cast<unsigned long long>(seed));
  std::printf("| mesh | sampler | output | time ms | time ratio | M_sub vertices | rho | mean NN | coverage | LFE | worst pair | adaptive worst pair | adaptive overlap >10%% |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  core::SampleOptions options;
  options.target_count = samples;
  options.seed = seed;
  for (const std::string& name : shapes) {
    auto mesh = load(name, data);
    if (!mesh) {
      std::fprintf(stderr, "%s: not found or unreadable, skipped\n", name.c_str());
      continue;
    }
    // Baseline time: the paper's sampler on the same mesh, uniform.
    core::SampleOptions legacy = paper_sampler(options);
    legacy.use_adaptive_radius = false;
    Clock::time_point start = Clock::now();
    (void)core::sample(*mesh, legacy);
    const double baseline = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    row(name, *mesh, "paper", options, true, baseline);
    row(name, *mesh, "refined", options, false, baseline);
  }
  return 0;
}
