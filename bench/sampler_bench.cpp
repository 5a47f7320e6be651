// Sampler benchmark: the whole pipeline (read, sample, write) on the paper's models and on a
// large mesh, N in {1k, 2k, 5k, 10k}. Each run happens in a child process so its peak RSS is
// its own. Beside each run it times one full Dijkstra pass over the same M_sub, the baseline
// the dart-throwing pass is compared with (machines here are shared and noisy: read ratios).
//
// usage: bluedart_bench [--data DIR] [--quick] [--models a,b,...] [--counts 1000,2000]
//                       [--legacy | --compare] [--threads 1,2] [--uniform] [--label TEXT]
//                       [--max-memory MIB]
// (--legacy: the paper's sampler, uniform midpoint levels and M_sub's edges alone, and the
// baseline Dijkstra on that graph; --compare: both samplers on each configuration, one after
// the other, with the default's total time over the paper's; --threads: each configuration
// once per thread count, with the sample() time of the first count over this one's; --label:
// a first column naming the build, for scripts that run two builds into one table, see
// bench/scale_bench.sh; --max-memory: SampleOptions::max_memory_bytes, a budget that also
// decides whether the input's features are computed beside the domain). Peak RSS is read in the child right after sample(), before the
// baseline builds its own M_sub; "sample/Dijkstra" is the whole sample() call in full
// Dijkstra passes over the same M_sub. "estimate MB" is estimate_sample_memory() of the job
// (memory_estimate.h) and "sample peak MB" the child's peak resident size during sample()
// alone (its high-water mark reset just before the call, the mesh already resident), with
// their ratio: the estimate is meant as an upper bound within about 1.5x. "output hash" is
// FNV-1a of the output PLY's bytes, to compare two builds' outputs in one table; "sample CPU
// ms" the process's user + system time over sample(). A second table gives each phase of
// sample() (check, the refinement's bisection, flips and graph, classify, throw + fill) in
// wall ms, process CPU ms and the calling thread's CPU ms: that thread runs every sequential
// step and its share of the parallel loops, so at 2 threads its total is about what sample()
// would take on two free cores (a loaded machine's wall times say little about threads).
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bluedart/core/domain/subdivision.h"
#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/sampler.h"

namespace {

using namespace bluedart::core;
using Clock = std::chrono::steady_clock;

bool legacy = false;               // the paper's sampler for the next run (--legacy, --compare)
bool uniform = false;              // --uniform: R = R_min everywhere
std::size_t max_memory_bytes = 0;  // --max-memory (MiB); 0: no budget
unsigned threads = 0;              // SampleOptions::threads of the next run

// The kernel's peak resident size of this process (VmHWM), kB; 0 when unreadable.
long peak_resident_kb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.starts_with("VmHWM:")) return std::stol(line.substr(6));
  }
  return 0;
}

// Returns freed heap to the system and restarts the peak resident size from the current one
// (Linux: "5" to /proc/self/clear_refs).
void reset_peak_resident() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

// User + system CPU time of this process so far, ms (steadier than wall time on a shared
// machine).
double cpu_ms() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec / 1e3; };
  return ms(usage.ru_utime) + ms(usage.ru_stime);
}

// CPU time of the calling thread so far, ms.
double thread_cpu_ms() {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec / 1e3; };
  return ms(usage.ru_utime) + ms(usage.ru_stime);
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The phases of sample() the progress callback tells apart: the refinement's bisection ends
// at 80% of its progress, its flips at 95% (refinement.cpp), the graph takes the rest; the
// throw and the gap fill alternate with the passes, so they are one phase here. With one
// thread "check" also holds the input's features (computed before the refinement; with more
// they run beside it, sampler.cpp).
constexpr const char* kPhaseNames[6] = {"check", "bisect",   "flips",
                                        "graph", "classify", "throw+fill"};

struct Row {
  double read_ms = 0, sample_ms = 0, write_ms = 0;
  double check_ms = 0, refine_ms = 0, classify_ms = 0, throw_ms = 0, fill_ms = 0, relax_ms = 0;
  double dijkstra_ms = 0;
  double sample_cpu_ms = 0;  // user + system CPU time of the process over sample()
  // Wall and CPU ms of each phase of sample() (kPhaseNames), from the progress callback.
  // The calling thread's CPU ms in each phase: it runs every sequential step and its share of
  // each parallel loop (common/parallel.h), so on free cores a phase's wall time is about this.
  double phase_wall_ms[6] = {}, phase_cpu_ms[6] = {}, phase_main_cpu_ms[6] = {};
  long input_faces = 0, sub_faces = 0, sub_vertices = 0, output = 0, passes = 0;
  long settled = 0;               // SampleReport::settled_vertices
  long peak_rss_kb = 0;           // in the child, right after sample()
  long sample_peak_kb = 0;        // VmHWM over sample() alone (reset before it)
  long estimate_bytes = 0;        // estimate_sample_memory() before the call
  long predicted_vertices = 0;    // its M_sub vertices
  std::uint64_t output_hash = 0;  // FNV-1a of the output PLY's bytes (same bytes, same hash)
  int ok = 0;
};

// Midpoint-subdivides `mesh` until it has at least `min_faces` faces.
TriangleMesh enlarge(TriangleMesh mesh, std::size_t min_faces) {
  int levels = 0;
  for (std::size_t faces = mesh.faces.size(); faces < min_faces; faces *= 4) ++levels;
  return subdivide(mesh, levels, {}).mesh;
}

// Writes a binary little-endian PLY mesh (float positions, int32 indices).
bool write_ply_mesh(const TriangleMesh& mesh, const std::string& path) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return false;
  std::fprintf(file,
               "ply\nformat binary_little_endian 1.0\nelement vertex %zu\nproperty float x\n"
               "property float y\nproperty float z\nelement face %zu\n"
               "property list uchar int vertex_indices\nend_header\n",
               mesh.positions.size(), mesh.faces.size());
  for (const auto& p : mesh.positions) {
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z())};
    std::fwrite(xyz, sizeof xyz, 1, file);
  }
  for (const auto& f : mesh.faces) {
    const unsigned char three = 3;
    const std::int32_t index[3] = {static_cast<std::int32_t>(f[0]), static_cast<std::int32_t>(f[1]),
                                   static_cast<std::int32_t>(f[2])};
    std::fwrite(&three, 1, 1, file);
    std::fwrite(index, sizeof index, 1, file);
  }
  return std::fclose(file) == 0;
}

// A model file, or for "name@F" a binary PLY of the model subdivided to at least F faces
// (made once in the temp folder), so the timed read is that of a large file.
std::string prepare_model(const std::string& path, std::size_t min_faces) {
  if (min_faces == 0) return path;
  const std::string large = (std::filesystem::temp_directory_path() /
                             ("bluedart_bench_" + std::filesystem::path(path).stem().string() +
                              "_" + std::to_string(min_faces) + ".ply"))
                                .string();
  if (std::filesystem::exists(large)) return large;
  auto loaded = io::read_mesh_file(path);
  if (!loaded) return {};
  auto checked = check_mesh(loaded->mesh);
  if (!checked || !write_ply_mesh(enlarge(checked->mesh, min_faces), large)) return {};
  return large;
}

Row run_one(const std::string& path, std::size_t count) {
  Row row;
  const Clock::time_point read_start = Clock::now();
  auto loaded = io::read_mesh_file(path);
  if (!loaded) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), loaded.error().message.c_str());
    return row;
  }
  TriangleMesh mesh = std::move(loaded->mesh);
  row.read_ms = ms_since(read_start);
  row.input_faces = static_cast<long>(mesh.faces.size());

  SampleOptions options;
  options.target_count = count;
  options.threads = threads;
  options.use_adaptive_radius = !uniform;
  options.max_memory_bytes = max_memory_bytes;
  if (legacy) {
    options.domain.kind = DomainKind::kSubdivisionLevels;
    options.domain.unfolded_edges = false;
    options.chord_test = false;
  }
  const MemoryEstimate estimate = estimate_sample_memory(mesh, options);
  row.estimate_bytes = static_cast<long>(estimate.peak_bytes);
  row.predicted_vertices = static_cast<long>(estimate.domain_vertices);
  // Phase boundaries, as overall progress: sample() maps the refinement's [0, 1] to
  // [0.05, 0.3] (sampler.cpp), so its 80% and 95% marks are 0.25 and 0.2875.
  int phase = 0;
  double phase_cpu = 0, phase_main_cpu = 0;
  Clock::time_point phase_start;
  auto next_phase = [&](int to) {
    const double cpu = cpu_ms();
    const double main_cpu = thread_cpu_ms();
    const Clock::time_point now = Clock::now();
    for (; phase < to; ++phase) {  // a phase skipped takes nothing
      row.phase_wall_ms[phase] =
          std::chrono::duration<double, std::milli>(now - phase_start).count();
      row.phase_cpu_ms[phase] = cpu - phase_cpu;
      row.phase_main_cpu_ms[phase] = main_cpu - phase_main_cpu;
      phase_cpu = cpu;
      phase_main_cpu = main_cpu;
      phase_start = now;
    }
  };
  options.progress = [&](const Progress& progress) {
    int at = 0;
    switch (progress.stage) {
      case Stage::kCheck: at = 0; break;
      case Stage::kRefine:
        at = progress.fraction >= 0.2875 - 1e-9 ? 3 : progress.fraction >= 0.25 - 1e-9 ? 2 : 1;
        break;
      case Stage::kClassify: at = 4; break;
      default: at = 5; break;
    }
    if (at > phase) next_phase(at);
    return true;
  };
  reset_peak_resident();
  const double cpu_before = cpu_ms();
  const Clock::time_point sample_start = Clock::now();
  phase_cpu = cpu_before;
  phase_main_cpu = thread_cpu_ms();
  phase_start = sample_start;
  auto result = sample(mesh, options);
  next_phase(6);
  row.sample_ms = ms_since(sample_start);
  row.sample_cpu_ms = cpu_ms() - cpu_before;
  row.sample_peak_kb = peak_resident_kb();
  if (!result) {
    std::fprintf(stderr, "%s N=%zu: %s\n", path.c_str(), count, result.error().message.c_str());
    return row;
  }
  const SampleReport& report = result->report;
  row.check_ms = report.timings.check_ms;
  row.refine_ms = report.timings.refine_ms;
  row.classify_ms = report.timings.classify_ms;
  row.throw_ms = report.timings.throw_ms;
  row.fill_ms = report.timings.fill_ms;
  row.relax_ms = report.timings.relax_ms;
  row.sub_faces = static_cast<long>(report.domain.face_count);
  row.sub_vertices = static_cast<long>(report.domain.vertex_count);
  row.output = static_cast<long>(report.output_count);
  row.passes = report.passes;
  row.settled = static_cast<long>(report.settled_vertices);
  {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    row.peak_rss_kb = usage.ru_maxrss;
  }

  const Clock::time_point write_start = Clock::now();
  auto bytes = io::write_points(result->points, io::Format::kPly);
  row.write_ms = ms_since(write_start);
  if (!bytes) return row;
  row.output_hash = 0xcbf29ce484222325ULL;
  for (const char byte : *bytes) {
    row.output_hash = (row.output_hash ^ static_cast<unsigned char>(byte)) * 0x100000001b3ULL;
  }

  // Baseline: one full Dijkstra over the same M_sub's graph, from its first vertex.
  auto checked = check_mesh(mesh);
  SurfaceGraph graph;
  if (options.domain.kind == DomainKind::kRefined) {
    auto domain = refine_domain(checked->mesh, refinement_for(options, report.surface_area));
    if (domain) graph = std::move(domain->graph);
  } else {
    const SubdividedMesh sub = subdivide(checked->mesh, report.domain.levels, {});
    graph = options.domain.unfolded_edges ? build_unfolded_graph(sub.mesh) : build_graph(sub.mesh);
  }
  if (graph.vertex_count() == 0) return row;
  DijkstraSearch search(graph);
  const Clock::time_point dijkstra_start = Clock::now();
  std::size_t settled = 0;
  search.run(0u, std::numeric_limits<float>::infinity(), [&](std::uint32_t, float) {
    ++settled;
    return true;
  });
  row.dijkstra_ms = ms_since(dijkstra_start);
  row.ok = settled > 0;
  return row;
}

// Runs one configuration in a child process and reads back its row and peak RSS.
Row run_isolated(const std::string& path, std::size_t count) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    Row row = run_one(path, count);
    const ssize_t written = write(fds[1], &row, sizeof row);
    _exit(written == static_cast<ssize_t>(sizeof row) ? 0 : 1);
  }
  close(fds[1]);
  Row row;
  const ssize_t got = read(fds[0], &row, sizeof row);
  close(fds[0]);
  int status = 0;
  wait4(child, &status, 0, nullptr);
  if (got != static_cast<ssize_t>(sizeof row)) return {};
  return row;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, ',');) parts.push_back(part);
  return parts;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = BLUEDART_SHARED_DATA_DIR;
  std::vector<std::string> models = {"fandisk.off",      "casting.off", "block.off",
                                     "sharp_sphere.off", "hand.off",    "mask.off",
                                     "fertility.off",    "bunny.off",   "armadillo.obj@500000"};
  std::vector<std::size_t> counts = {1000, 2000, 5000, 10000};
  bool compare = false;
  std::vector<unsigned> thread_counts = {0};
  std::string label;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else if (arg == "--models" && i + 1 < argc) {
      models = split(argv[++i]);
    } else if (arg == "--counts" && i + 1 < argc) {
      counts.clear();
      for (const auto& c : split(argv[++i])) counts.push_back(std::stoul(c));
    } else if (arg == "--threads" && i + 1 < argc) {
      thread_counts.clear();
      for (const auto& c : split(argv[++i])) thread_counts.push_back(std::stoul(c));
    } else if (arg == "--max-memory" && i + 1 < argc) {
      max_memory_bytes = std::stoul(argv[++i]) << 20;
    } else if (arg == "--uniform") {
      uniform = true;
    } else if (arg == "--label" && i + 1 < argc) {
      label = argv[++i];
    } else if (arg == "--legacy") {
      legacy = true;
    } else if (arg == "--compare") {
      compare = true;
    } else if (arg == "--quick") {
      models = {"fandisk.off", "armadillo.obj@500000"};
      counts = {1000, 10000};
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--data DIR] [--quick] [--models a,b@minfaces] [--counts n,m] [--legacy | --compare] [--threads 1,2] [--uniform] [--label TEXT] [--max-memory MIB]\n",
          argv[0]);
      return 1;
    }
  }
  const bool only_legacy = legacy;
  std::vector<std::pair<std::string, Row>> phase_rows;
  std::printf(
      "| build | model | sampler | threads | input faces | M_sub faces | M_sub vertices | N | output | passes | read ms | check | refine | classify | throw | fill | relax | sample ms | total ms | total / paper's | sample speedup | Dijkstra ms | pass/Dijkstra | sample/Dijkstra | settled/M_sub vertices | peak RSS MB | B/M_sub vertex | predicted M_sub vertices | estimate MB | sample peak MB | estimate / peak | output hash | sample CPU ms |\n");
  std::printf(
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& spec : models) {
    const auto at = spec.find('@');
    const std::string file = spec.substr(0, at);
    const std::size_t min_faces = at == std::string::npos ? 0 : std::stoul(spec.substr(at + 1));
    const std::string source = (std::filesystem::path(data) / "meshes" / file).string();
    if (!std::filesystem::exists(source)) {
      std::printf("| %s | %s | (missing: %s) |\n", label.c_str(), spec.c_str(), source.c_str());
      continue;
    }
    const std::string path = prepare_model(source, min_faces);
    for (const std::size_t count : counts) {
      double paper_total = 0;
      for (const bool paper :
           compare ? std::vector<bool>{true, false} : std::vector<bool>{only_legacy}) {
        legacy = paper;
        double first_sample_ms = 0;
        for (std::size_t t = 0; t < thread_counts.size(); ++t) {
          threads = thread_counts[t];
          const Row row = run_isolated(path, count);
          const char* sampler = paper ? "paper" : uniform ? "uniform" : "default";
          if (!row.ok) {
            std::printf("| %s | %s | %s | %u | failed at N=%zu |\n", label.c_str(), spec.c_str(),
                        sampler, threads, count);
            continue;
          }
          const double total = row.read_ms + row.sample_ms + row.write_ms;
          if (paper && t == 0) paper_total = total;
          if (t == 0) first_sample_ms = row.sample_ms;
          const double per_pass = (row.throw_ms + row.fill_ms) / std::max<long>(1, row.passes);
          const double dijkstra_ms = std::max(row.dijkstra_ms, 1e-3);
          std::printf(
              "| %s | %s | %s | %u | %ld | %ld | %ld | %zu | %ld | %ld | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %s | %.2fx | %.1f | %.2f | %.1f | %.2f | %.0f | %.0f | %ld | %.0f | %.0f | %.2f | %016llx | %.0f |\n",
              label.c_str(), spec.c_str(), sampler, threads, row.input_faces, row.sub_faces,
              row.sub_vertices, count, row.output, row.passes, row.read_ms, row.check_ms,
              row.refine_ms, row.classify_ms, row.throw_ms, row.fill_ms, row.relax_ms,
              row.sample_ms, total,
              compare && !paper && paper_total > 0
                  ? (std::to_string(total / paper_total).substr(0, 4) + "x").c_str()
                  : "-",
              first_sample_ms / std::max(row.sample_ms, 1e-3), row.dijkstra_ms,
              per_pass / dijkstra_ms, row.sample_ms / dijkstra_ms,
              static_cast<double>(row.settled) / std::max<long>(1, row.sub_vertices),
              row.peak_rss_kb / 1024.0,
              row.peak_rss_kb * 1024.0 / std::max<long>(1, row.sub_vertices),
              row.predicted_vertices, row.estimate_bytes / 1048576.0, row.sample_peak_kb / 1024.0,
              row.estimate_bytes / (1024.0 * std::max<long>(1, row.sample_peak_kb)),
              static_cast<unsigned long long>(row.output_hash), row.sample_cpu_ms);
          std::fflush(stdout);
          phase_rows.push_back({label + " | " + spec + " | " + sampler + " | " +
                                    std::to_string(threads) + " | " + std::to_string(count),
                                row});
        }
      }
    }
  }
  // Per phase: wall and CPU ms (CPU of the whole process, so with threads > 1 the input's
  // features, computed beside the refinement, count in the refinement's phases).
  std::printf("\n| build | model | sampler | threads | N |");
  for (const char* name : kPhaseNames) std::printf(" %s wall | CPU | main CPU |", name);
  std::printf(" sample wall ms | CPU ms | main CPU ms |\n|---|---|---|---|---|");
  for (std::size_t i = 0; i < std::size(kPhaseNames); ++i) std::printf("---|---|---|");
  std::printf("---|---|---|\n");
  for (const auto& [key, row] : phase_rows) {
    std::printf("| %s |", key.c_str());
    double main_total = 0;
    for (std::size_t i = 0; i < std::size(kPhaseNames); ++i) {
      std::printf(" %.0f | %.0f | %.0f |", row.phase_wall_ms[i], row.phase_cpu_ms[i],
                  row.phase_main_cpu_ms[i]);
      main_total += row.phase_main_cpu_ms[i];
    }
    std::printf(" %.0f | %.0f | %.0f |\n", row.sample_ms, row.sample_cpu_ms, main_total);
  }
  return 0;
}
