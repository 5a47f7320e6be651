// Spectral-analysis benchmark: analyze() on one sampled set of 1k, 10k and 50k points on a
// ~100k-face mesh, printed beside the time sample() took to make the same set and beside one
// full Dijkstra pass over the analysis grid (the same M_sub, plain edge graph), the baseline
// the analysis is compared with. Machines here are shared and noisy: read the ratios.
//
// usage: bluedart_spectrum_bench [--mesh PATH | --builtin NAME --resolution R]
//                                [--counts 1000,10000,50000] [--runs K]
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

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path;
  std::string builtin = "torus";
  int resolution = 53;  // torus: 36 r^2 faces, about 101k
  std::vector<std::size_t> counts{1000, 10000, 50000};
  int runs = 1;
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
    } else if (arg == "--counts") {
      counts.clear();
      std::stringstream list(next());
      for (std::string item; std::getline(list, item, ',');) counts.push_back(std::stoul(item));
    } else {
      std::fprintf(stderr,
                   "usage: bluedart_spectrum_bench [--mesh PATH | --builtin NAME "
                   "--resolution R] [--counts 1000,10000,50000] [--runs K]\n");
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
  std::printf("mesh %s: %zu faces; %d run(s) per row; times in ms (wall)\n\n", name.c_str(),
              mesh.faces.size(), runs);
  std::printf("%8s %9s %6s %9s %9s %9s %9s %10s %8s %8s %8s %7s %7s\n", "points", "sample", "level",
              "sub_vert", "setup", "analysis", "cpu", "dijkstra1", "an/dijk", "us/point", "an/samp",
              "rho", "lfe");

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
    const auto start = Clock::now();
    const std::clock_t cpu_start = std::clock();
    auto spectrum = analyze(mesh, sets);
    const double cpu_ms = 1000.0 * double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double total_ms = ms_since(start);
    if (!spectrum) {
      std::fprintf(stderr, "analyze %zu: %s\n", count, spectrum.error().message.c_str());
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
    std::printf("%8zu %9.0f %6d %9zu %9.0f %9.0f %9.0f %10.1f %8.1f %8.1f %8.2f %7.3f %7.3f\n",
                spectrum->average.stats.point_count, sample_ms / runs,
                spectrum->report.subdivision_levels, spectrum->report.sub_vertices,
                spectrum->report.setup_ms, analysis_ms, cpu_ms, dijkstra_ms,
                analysis_ms / dijkstra_ms, 1000.0 * analysis_ms / double(count * runs),
                total_ms / (sample_ms / runs), spectrum->average.stats.rho,
                spectrum->average.stats.low_frequency_energy);
    std::fflush(stdout);
    (void)settled;
  }
  std::printf(
      "\nsample: sample() of one run; setup: check, dithered subdivision, graph, point location;"
      "\nanalysis: the searches, histograms and transforms; cpu: process CPU time of the whole"
      "\nanalyze() call (one thread); dijkstra1: one full Dijkstra over"
      "\nM_sub; an/dijk = analysis / dijkstra1; an/samp = (setup + analysis) / sample.\n");
  return 0;
}
