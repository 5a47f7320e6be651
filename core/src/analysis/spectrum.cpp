#include "bluedart/core/analysis/spectrum.h"

// The facade of the analysis: validate the options and runs, prepare the domain (M_sub, its
// graph, the closest-point grid), locate each run's points, and per run accumulate the
// differential histogram from the per-point searches, transform it, read the radial curves
// and measure the coverage; then average the runs on the frequency grid.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "analysis/analysis_domain.h"
#include "analysis/differential_histogram.h"
#include "analysis/direct_fourier.h"
#include "analysis/point_location.h"
#include "analysis/point_search.h"
#include "analysis/radial_curves.h"
#include "common/parallel.h"

namespace bluedart::core {
namespace {

using Clock = std::chrono::steady_clock;
using detail::AnalysisDomain;
using detail::format_number;
using detail::LocatedPoint;
using detail::LocatedRun;

constexpr double kInf = std::numeric_limits<double>::infinity();

double elapsed_ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Result<void> check_runs(std::span<const PointSet> runs) {
  if (runs.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "runs: no point set given");
  }
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (runs[r].size() < 2) {
      return make_error(ErrorCode::kBadInput, "run " + std::to_string(r) + ": " +
                                                  std::to_string(runs[r].size()) +
                                                  " point(s); the analysis needs at least 2");
    }
    if (runs[r].size() >= (std::size_t{1} << 31)) {
      return make_error(ErrorCode::kLimitExceeded,
                        "run " + std::to_string(r) + ": too many points");
    }
  }
  return {};
}

// Progress over all runs' points, reported from the calling thread only, at most every 1%.
struct RunProgress {
  const SpectrumOptions* options;
  std::size_t total_points;
  std::size_t finished = 0;  // points of the runs already analyzed
  std::size_t next_report = 0;
  bool report(std::size_t done_in_run) {
    const std::size_t done = finished + done_in_run;
    if (!options->progress || done < next_report) return true;
    next_report = done + std::max<std::size_t>(1, total_points / 100);
    return options->progress(0.05 +
                             0.95 * double(done) / double(std::max<std::size_t>(1, total_points)));
  }
};

// Nearest-neighbour figures of one run, gathered by its per-point searches.
struct Spacing {
  double min_distance = kInf;
  double nn_sum = 0;
  std::size_t nn_count = 0;
  std::size_t isolated = 0;
};

// What one worker of the per-point searches owns: its search buffers and its own histogram.
struct SearchWorker {
  SearchWorker(const AnalysisDomain& domain, const LocatedRun& run,
               const detail::DifferentialHistogram& empty)
      : search(domain, run), histogram(empty) {}
  detail::PointSearch search;
  detail::DifferentialHistogram histogram;
};

// Points per task of the per-point searches (consecutive in the run's search order).
constexpr std::size_t kPointsPerTask = 128;

// The searches from the points at positions [begin, end) of the run's search order, into
// `worker`'s histogram (flushed at the end): for each point i, the M_sub vertices within r
// add the uniform term (- (n-1)/|M| A_v w), the other points within r add w; a point with no
// neighbour within r gets its nearest one from an unbounded search. nearest[k] and
// isolated[k] are set per position k.
void search_points(const AnalysisDomain& domain, const LocatedRun& run, double radius,
                   SearchWorker& worker, std::size_t begin, std::size_t end,
                   std::vector<double>& nearest, std::vector<std::uint8_t>& isolated) {
  const double uniform_density = double(run.points.size() - 1) / domain.area;
  detail::DifferentialHistogram& histogram = worker.histogram;
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = run.order[k];
    const LocatedPoint& point = run.points[i];
    double closest = kInf;
    worker.search.run(
        i, radius,
        [&](std::uint32_t v, double distance) {
          const double w = histogram.window(distance);
          if (w > 0) {
            const auto& record = domain.vertices[v];
            histogram.add(point, record.position, distance, -uniform_density * record.area * w);
          }
        },
        [&](std::uint32_t j, double distance) {
          closest = std::min(closest, distance);
          const double w = histogram.window(distance);
          if (w > 0) histogram.add(point, run.points[j].position, distance, w);
        });
    if (!std::isfinite(closest)) {
      isolated[k] = 1;
      closest = worker.search.nearest(i);
    }
    nearest[k] = closest;
  }
  histogram.flush();  // after this fixed group of points: the same sums whoever ran it
}

// The per-point searches of one run (search_points), cut into fixed tasks run on `threads`
// workers, each with its own histogram; the histograms' sums are exact (fixed point), and
// the nearest distances are kept per point and summed in the search order afterwards, so
// every figure is the same bytes for any thread count. `side` (another search of the run,
// writing only its own result) is the first task, so that it runs beside the first points.
template <class Side>
Result<Spacing> accumulate_differentials(const AnalysisDomain& domain, const LocatedRun& run,
                                         double radius, unsigned threads,
                                         detail::DifferentialHistogram& histogram,
                                         RunProgress& progress, Side&& side) {
  const std::size_t n = run.points.size();
  std::vector<double> nearest(n, kInf);  // by position in run.order
  std::vector<std::uint8_t> isolated(n, 0);

  std::mutex mutex;  // guards workers and idle
  std::vector<std::unique_ptr<SearchWorker>> workers;
  std::vector<SearchWorker*> idle;
  std::atomic<bool> cancelled{false};
  std::atomic<std::size_t> done{0};
  const std::thread::id caller = std::this_thread::get_id();
  auto task = [&](std::size_t begin, std::size_t end) {
    if (cancelled.load(std::memory_order_relaxed)) return;
    SearchWorker* worker = nullptr;
    {
      const std::lock_guard lock(mutex);
      if (!idle.empty()) {
        worker = idle.back();
        idle.pop_back();
      }
    }
    std::unique_ptr<SearchWorker> created;  // at most one per thread
    if (worker == nullptr) {
      created = std::make_unique<SearchWorker>(domain, run, histogram);
      worker = created.get();
    }
    search_points(domain, run, radius, *worker, begin, end, nearest, isolated);
    {
      const std::lock_guard lock(mutex);
      if (created) workers.push_back(std::move(created));
      idle.push_back(worker);
    }
    const std::size_t finished = done.fetch_add(end - begin) + (end - begin);
    if (std::this_thread::get_id() == caller && !progress.report(finished)) {
      cancelled.store(true, std::memory_order_relaxed);
    }
  };
  // Task 0 is `side`; task t > 0 holds the points at positions [(t - 1) * kPointsPerTask, ...).
  detail::for_each_chunk(kPointsPerTask + n, kPointsPerTask, threads,
                         [&](std::size_t index, std::size_t first, std::size_t last) {
                           if (index == 0) {
                             side();
                           } else {
                             task(first - kPointsPerTask, last - kPointsPerTask);
                           }
                         });
  // The whole run reported from this thread too, should the other workers have taken every
  // task: a cancel is always seen.
  if (!cancelled.load() && !progress.report(n)) cancelled.store(true);
  if (cancelled.load()) return make_error(ErrorCode::kCancelled, "analysis cancelled");
  progress.finished += n;
  for (const auto& worker : workers) histogram.merge(worker->histogram);

  Spacing spacing;
  for (std::size_t k = 0; k < n; ++k) {
    spacing.isolated += isolated[k];
    if (std::isfinite(nearest[k])) {
      spacing.min_distance = std::min(spacing.min_distance, nearest[k]);
      spacing.nn_sum += nearest[k];
      ++spacing.nn_count;
    }
  }
  return spacing;
}

// One run: differentials, power spectrum, radial curves, coverage.
Result<RunSpectrum> analyze_run(const AnalysisDomain& domain, const LocatedRun& run,
                                const SpectrumOptions& options,
                                const std::vector<double>& frequencies, RunProgress& progress) {
  const std::size_t n = run.points.size();
  const double d_max = max_packing_distance(domain.area, n);
  const double radius = options.neighborhood_radius * d_max;  // mesh units

  // Coverage: within 2 r with buckets, unbounded only when some vertex lies farther; one
  // search from every point, run beside the per-point searches.
  detail::Coverage covered;
  detail::DifferentialHistogram histogram(d_max, options);
  auto spacing = accumulate_differentials(
      domain, run, radius, detail::resolve_threads(options.threads), histogram, progress,
      [&] { covered = detail::coverage(domain, run, 2.0 * radius); });
  if (!spacing) return std::unexpected(spacing.error());

  RunSpectrum out;
  out.power =
      detail::direct_fourier_power(histogram.counts(), histogram.bins(), histogram.bin_width(),
                                   double(n), options.grid_size, options.max_frequency);
  detail::radial_curves(out.power, options.grid_size, frequencies, options, out);

  const bool all_reached = covered.reached == domain.graph.vertex_count();

  SpectrumStats& stats = out.stats;
  stats.point_count = n;
  stats.d_max = d_max;
  stats.min_distance = spacing->min_distance;
  stats.rho = spacing->min_distance / d_max;
  stats.mean_nn_distance =
      spacing->nn_count > 0 ? spacing->nn_sum / double(spacing->nn_count) / d_max : kInf;
  stats.coverage_ratio = all_reached ? covered.farthest / spacing->min_distance : kInf;
  stats.isolated_points = spacing->isolated;
  return out;
}

// Runs `side` and `main` (which write disjoint data), side by side on a second thread when
// `threads` > 1, else one after the other.
template <class Side, class Main>
void beside(unsigned threads, Side&& side, Main&& main) {
  if (threads <= 1) {
    side();
    main();
    return;
  }
  std::jthread helper(side);
  main();
}

// The radial bin centres k * step, k = 1..(grid_size-1)/2.
std::vector<double> radial_frequencies(const SpectrumOptions& options) {
  std::vector<double> frequencies;
  const int centre = (options.grid_size - 1) / 2;
  for (int k = 1; k <= centre; ++k) {
    frequencies.push_back(
        detail::grid_frequency(centre + k, options.grid_size, options.max_frequency));
  }
  return frequencies;
}

// Average of the runs on the frequency grid; the scalars of the point sets are run means.
RunSpectrum average_runs(const std::vector<RunSpectrum>& runs,
                         const std::vector<double>& frequencies, const SpectrumOptions& options) {
  RunSpectrum average;
  average.power.assign(runs.front().power.size(), 0.0);
  SpectrumStats means;
  for (const RunSpectrum& run : runs) {
    for (std::size_t k = 0; k < average.power.size(); ++k) average.power[k] += run.power[k];
    means.point_count += run.stats.point_count;
    means.d_max += run.stats.d_max;
    means.min_distance += run.stats.min_distance;
    means.rho += run.stats.rho;
    means.mean_nn_distance += run.stats.mean_nn_distance;
    means.coverage_ratio += run.stats.coverage_ratio;
    means.isolated_points += run.stats.isolated_points;
  }
  const double count = double(runs.size());
  for (double& value : average.power) value /= count;
  detail::radial_curves(average.power, options.grid_size, frequencies, options, average);
  average.stats.point_count = std::size_t(std::llround(double(means.point_count) / count));
  average.stats.d_max = means.d_max / count;
  average.stats.min_distance = means.min_distance / count;
  average.stats.rho = means.rho / count;
  average.stats.mean_nn_distance = means.mean_nn_distance / count;
  average.stats.coverage_ratio = means.coverage_ratio / count;
  average.stats.isolated_points = means.isolated_points;
  return average;
}

}  // namespace

double max_packing_distance(double area, std::size_t count) {
  return std::sqrt(2.0 * area / (std::sqrt(3.0) * double(count)));
}

Result<void> validate(const SpectrumOptions& options) {
  auto bad = [](const std::string& field, double value, const std::string& range) {
    return make_error(ErrorCode::kInvalidArgument,
                      "field '" + field + "': " + format_number(value) + " is outside " + range);
  };
  if (options.grid_size < 17 || options.grid_size > 513 || options.grid_size % 2 == 0) {
    return bad("grid_size", options.grid_size, "the odd numbers in [17, 513]");
  }
  if (!(options.max_frequency > 0 && options.max_frequency <= 16)) {
    return bad("max_frequency", options.max_frequency, "(0, 16]");
  }
  if (!(options.neighborhood_radius >= 1 && options.neighborhood_radius <= 12)) {
    return bad("neighborhood_radius", options.neighborhood_radius, "[1, 12]");
  }
  if (!(options.window_taper >= 0 && options.window_taper <= 1)) {
    return bad("window_taper", options.window_taper, "[0, 1]");
  }
  if (options.bins_per_dmax < 8 || options.bins_per_dmax > 256) {
    return bad("bins_per_dmax", options.bins_per_dmax, "[8, 256]");
  }
  if (!(options.edges_per_dmax >= 1 && options.edges_per_dmax <= 32)) {
    return bad("edges_per_dmax", options.edges_per_dmax, "[1, 32]");
  }
  if (options.threads > 1024) {
    return bad("threads", options.threads, "[0, 1024]");
  }
  if (!(options.surface_tolerance >= 0 && options.surface_tolerance <= 0.1)) {
    return bad("surface_tolerance", options.surface_tolerance, "[0, 0.1]");
  }
  if (!(options.low_frequency_limit > 0 && options.low_frequency_limit < options.max_frequency)) {
    return bad("low_frequency_limit", options.low_frequency_limit, "(0, max_frequency)");
  }
  if (!(options.peak_min_frequency >= 0 && options.peak_min_frequency < options.max_frequency)) {
    return bad("peak_min_frequency", options.peak_min_frequency, "[0, max_frequency)");
  }
  if (!(options.anisotropy_min_frequency >= 0 &&
        options.anisotropy_min_frequency < options.max_frequency)) {
    return bad("anisotropy_min_frequency", options.anisotropy_min_frequency, "[0, max_frequency)");
  }
  const SubdivisionOptions& sub = options.subdivision;
  if (!(sub.dither_amount >= 0 && sub.dither_amount < 0.5)) {
    return bad("subdivision.dither_amount", sub.dither_amount, "[0, 0.5)");
  }
  if (sub.max_levels < 0 || sub.max_levels > 12) {
    return bad("subdivision.max_levels", sub.max_levels, "[0, 12]");
  }
  if (sub.max_vertices < 1 || sub.max_vertices >= (std::size_t{1} << 31)) {
    return bad("subdivision.max_vertices", double(sub.max_vertices), "[1, 2^31)");
  }
  if (!(sub.max_mean_face_area_fraction > 0 && sub.max_mean_face_area_fraction <= 1)) {
    return bad("subdivision.max_mean_face_area_fraction", sub.max_mean_face_area_fraction,
               "(0, 1]");
  }
  return {};
}

Result<Spectrum> analyze(const TriangleMesh& mesh, std::span<const PointSet> runs,
                         const SpectrumOptions& options) {
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  if (auto valid = check_runs(runs); !valid) return std::unexpected(valid.error());
  const auto setup_start = Clock::now();
  if (options.progress && !options.progress(0.0)) {
    return make_error(ErrorCode::kCancelled, "analysis cancelled");
  }

  std::size_t largest = 0;
  std::size_t total_points = 0;
  for (const PointSet& run : runs) {
    largest = std::max(largest, run.size());
    total_points += run.size();
  }
  // Setup in two steps of two sides each, side by side with threads: the closest-point grid
  // and the projection of the points onto M beside the refinement; then the search graph
  // beside the vertex areas and the location of the points in M_sub. Each side writes its
  // own members only; errors are reported in the order of the sequential steps.
  const unsigned threads = detail::resolve_threads(options.threads);
  auto domain = detail::check_input(mesh, options);
  if (!domain) return std::unexpected(domain.error());
  std::vector<Result<detail::ProjectedRun>> projected;
  Result<void> refined;
  beside(
      threads,
      [&] {
        detail::build_face_grid(*domain);
        projected.reserve(runs.size());
        for (std::size_t r = 0; r < runs.size(); ++r) {
          projected.push_back(detail::project_points(*domain, runs[r], r, options));
          if (!projected.back()) break;
        }
      },
      [&] { refined = detail::refine_domain(*domain, largest, options); });
  if (!refined) return std::unexpected(refined.error());
  for (const auto& run : projected) {
    if (!run) return std::unexpected(run.error());
  }
  std::vector<LocatedRun> located;
  located.reserve(runs.size());
  beside(
      threads, [&] { detail::build_search_graph(*domain, largest, options); },
      [&] {
        detail::index_sub_faces(*domain);
        for (auto& run : projected) {
          located.push_back(detail::locate_projected(*domain, std::move(*run)));
        }
      });

  Spectrum spectrum;
  spectrum.grid_size = options.grid_size;
  spectrum.max_frequency = options.max_frequency;
  spectrum.frequencies = radial_frequencies(options);
  SpectrumReport& report = spectrum.report;
  report.surface_area = domain->area;
  report.subdivision_levels = domain->sub.levels;
  report.subdivision_budget_limited = domain->sub.budget_limited;
  report.sub_vertices = domain->sub.mesh.positions.size();
  report.sub_faces = domain->sub.mesh.faces.size();
  report.components = domain->components;
  for (const LocatedRun& run : located) {
    report.max_surface_distance = std::max(report.max_surface_distance, run.max_surface_distance);
  }
  report.setup_ms = elapsed_ms(setup_start);
  if (options.progress && !options.progress(0.05)) {
    return make_error(ErrorCode::kCancelled, "analysis cancelled");
  }

  const auto analysis_start = Clock::now();
  RunProgress progress{&options, total_points};
  for (const LocatedRun& run : located) {
    auto result = analyze_run(*domain, run, options, spectrum.frequencies, progress);
    if (!result) return std::unexpected(result.error());
    spectrum.runs.push_back(std::move(*result));
  }
  spectrum.average = average_runs(spectrum.runs, spectrum.frequencies, options);
  report.analysis_ms = elapsed_ms(analysis_start);
  if (options.progress) options.progress(1.0);
  return spectrum;
}

Result<std::vector<PointDistance>> measure_distances(const TriangleMesh& mesh,
                                                     const PointSet& points, double max_distance,
                                                     const SpectrumOptions& options) {
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  if (auto valid = check_runs(std::span<const PointSet>(&points, 1)); !valid) {
    return std::unexpected(valid.error());
  }
  if (!(max_distance >= 0) || !std::isfinite(max_distance)) {
    return make_error(ErrorCode::kInvalidArgument, "max_distance: " + format_number(max_distance) +
                                                       " is not a finite, non-negative length");
  }
  auto domain = detail::prepare_domain(mesh, points.size(), options);
  if (!domain) return std::unexpected(domain.error());
  auto run = detail::locate_points(*domain, points, 0, options);
  if (!run) return std::unexpected(run.error());
  std::vector<PointDistance> pairs;
  detail::PointSearch search(*domain, *run);
  for (std::uint32_t i : run->order) {
    search.run(
        i, max_distance, [](std::uint32_t, double) {},
        [&](std::uint32_t j, double distance) {
          if (j > i) pairs.push_back({i, j, distance});
        });
  }
  return pairs;
}

}  // namespace bluedart::core
