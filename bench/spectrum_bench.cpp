// Spectral-analysis benchmark: analyze() on one sampled set of 1k, 10k and 50k points on a
// ~100k-face mesh, printed beside the time sample() took to make the same set and beside one
// full Dijkstra pass over the input's edge graph, and analyze() on 1 thread against
// --threads N (default: every core), alternating --repeat times in this process (medians),
// with a check that both give the same figures. Machines here are shared and noisy: read the
// ratios. The whole `bluedart analyze` command, one build against another:
// bench/analyze_compare.sh.
//
// usage: bluedart_spectrum_bench [--mesh PATH | --builtin NAME --resolution R]
//                                [--counts 1000,10000,50000] [--runs K] [--threads N]
//                                [--repeat K]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"

namespace {

using namespace bluedart::core;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

// The figures analyze() reports, compared bit for bit across thread counts.
bool same_figures(const Spectrum& a, const Spectrum& b) {
  if (a.runs.size() != b.runs.size()) return false;
  auto same = [](const RunSpectrum& x, const RunSpectrum& y) {
    return x.power == y.power && x.raps == y.raps && x.anisotropy_db == y.anisotropy_db &&
           x.stats.rho == y.stats.rho && x.stats.mean_nn_distance == y.stats.mean_nn_distance &&
           x.stats.coverage_ratio == y.stats.coverage_ratio &&
           x.stats.low_frequency_energy == y.stats.low_frequency_energy;
  };
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    if (!same(a.runs[r], b.runs[r])) return false;
  }
  return same(a.average, b.average);
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path;
  std::string builtin = "torus";
  int resolution = 53;  // torus: 36 r^2 faces, about 101k
  std::vector<std::size_t> counts{1000, 10000, 50000};
  int runs = 1;
  unsigned threads = 0;
  int repeat = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(1);
      }
      return argv[++i];
    };
    if (arg == "--mesh") {
      mesh_path = next();
    } else if (arg == "--builtin") {
      builtin = next();
    } else if (arg == "--resolution") {
      resolution = std::atoi(next().c_str());
    } else if (arg == "--runs") {
      runs = std::max(1, std::atoi(next().c_str()));
    } else if (arg == "--threads") {
      threads = unsigned(std::max(0, std::atoi(next().c_str())));
    } else if (arg == "--repeat") {
      repeat = std::max(1, std::atoi(next().c_str()));
    } else if (arg == "--counts") {
      counts.clear();
      std::stringstream list(next());
      for (std::string item; std::getline(list, item, ',');) counts.push_back(std::stoul(item));
    } else {
      std::fprintf(stderr,
                   "usage: bluedart_spectrum_bench [--mesh PATH | --builtin NAME "
                   "--resolution R] [--counts 1000,10000,50000] [--runs K] [--threads N] "
                   "[--repeat K]\n");
      return 1;
    }
  }

  TriangleMesh mesh;
  std::string name;
  if (!mesh_path.empty()) {
    auto loaded = io::read_mesh_file(mesh_path);
    if (!loaded) {
      std::fprintf(stderr, "%s: %s\n", mesh_path.c_str(), loaded.error().message.c_str());
      return 2;
    }
    mesh = std::move(loaded->mesh);
    name = mesh_path;
  } else {
    auto shape = make_shape(builtin, resolution);
    if (!shape) {
      std::fprintf(stderr, "%s\n", shape.error().message.c_str());
      return 2;
    }
    mesh = std::move(*shape);
    name = "builtin:" + builtin + " r" + std::to_string(resolution);
  }
  SpectrumOptions parallel;
  parallel.threads = threads;
  SpectrumOptions serial;
  serial.threads = 1;
  std::printf(
      "mesh %s: %zu faces; %d run(s) per row; threads 1 against %u (0: every core), medians of "
      "%d alternating calls; times in ms (wall)\n\n",
      name.c_str(), mesh.faces.size(), runs, threads, repeat);
  std::printf("%8s %9s %9s %9s %9s %9s %9s %9s %9s %8s %5s %7s %7s\n", "points", "sample",
              "sub_vert", "setup", "analysis", "cpu", "1 thread", "N threads", "1/N", "an/dijk",
              "same", "rho", "lfe");

  for (std::size_t count : counts) {
    std::vector<PointSet> sets;
    double sample_ms = 0;
    bool ok = true;
    for (int k = 0; k < runs && ok; ++k) {
      SampleOptions options;
      options.target_count = count;
      options.seed = 1 + std::uint64_t(k);
      const auto start = Clock::now();
      auto sampled = sample(mesh, options);
      sample_ms += ms_since(start);
      if (!sampled) {
        std::fprintf(stderr, "sample %zu: %s\n", count, sampled.error().message.c_str());
        ok = false;
        break;
      }
      sets.push_back(std::move(sampled->points));
    }
    if (!ok) continue;
    // 1 thread and N threads alternating; the row's setup, analysis and cpu are from the
    // median N-thread call (cpu: process CPU time, every thread).
    std::vector<double> serial_ms, parallel_ms, cpu_ms;
    Result<Spectrum> spectrum = make_error(ErrorCode::kInvalidArgument, "not run");
    Result<Spectrum> one = make_error(ErrorCode::kInvalidArgument, "not run");
    for (int k = 0; k < repeat; ++k) {
      auto start = Clock::now();
      one = analyze(mesh, sets, serial);
      serial_ms.push_back(ms_since(start));
      start = Clock::now();
      const std::clock_t cpu_start = std::clock();
      spectrum = analyze(mesh, sets, parallel);
      cpu_ms.push_back(1000.0 * double(std::clock() - cpu_start) / CLOCKS_PER_SEC);
      parallel_ms.push_back(ms_since(start));
      if (!spectrum || !one) break;
    }
    if (!spectrum || !one) {
      std::fprintf(stderr, "analyze %zu: %s\n", count,
                   (!spectrum ? spectrum : one).error().message.c_str());
      continue;
    }
    // Baseline: one full Dijkstra over the same M_sub (plain edges).
    SubdivisionOptions grid_options = analysis_subdivision_defaults();
    auto checked = check_mesh(mesh);
    const SubdividedMesh sub =
        subdivide(checked->mesh, spectrum->report.subdivision_levels, grid_options);
    const SurfaceGraph graph = build_graph(sub.mesh);
    DijkstraSearch search(graph);
    std::size_t settled = 0;
    const auto dijkstra_start = Clock::now();
    search.run(0u, std::numeric_limits<float>::infinity(), [&](std::uint32_t, float) {
      ++settled;
      return true;
    });
    const double dijkstra_ms = ms_since(dijkstra_start);
    const double analysis_ms = spectrum->report.analysis_ms;
    std::printf("%8zu %9.0f %9zu %9.0f %9.0f %9.0f %9.0f %9.0f %9.2f %8.1f %5s %7.3f %7.3f\n",
                spectrum->average.stats.point_count, sample_ms / runs,
                spectrum->report.sub_vertices, spectrum->report.setup_ms, analysis_ms,
                median(cpu_ms), median(serial_ms), median(parallel_ms),
                median(serial_ms) / median(parallel_ms), analysis_ms / dijkstra_ms,
                same_figures(*one, *spectrum) ? "yes" : "NO", spectrum->average.stats.rho,
                spectrum->average.stats.low_frequency_energy);
    std::fflush(stdout);
    (void)settled;
  }
  std::printf(
      "\nsample: sample() of one run; setup: check, refinement, graph, point location;"
      "\nanalysis: the searches, histograms and transforms (both of the N-thread call);"
      "\ncpu: process CPU time of the N-thread call; 1 thread, N threads: the whole analyze()"
      "\ncall, wall; 1/N: their ratio; an/dijk = analysis / one full Dijkstra over the input's"
      "\nedge graph; same: 1 and N threads gave the same figures, bit for bit.\n");
  return 0;
}
