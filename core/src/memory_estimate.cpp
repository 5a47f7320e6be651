#include "bluedart/core/memory_estimate.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <Eigen/Geometry>

#include "bluedart/core/domain/subdivision.h"
#include "common/parallel.h"
#include "sampling/distance_fields.h"
#include "sampling/radius_field.h"

namespace bluedart::core {
namespace {

// Bytes of the parts of sample()'s peak, fitted as upper bounds to bluedart_bench's
// "estimate MB" over "sample peak MB" (docs/performance.md, "Memory"). The caller's mesh is
// resident throughout. Then the larger of two stages that are never resident together: the
// check (check_mesh's copy and face map, the input's topology) and the domain (M_sub's
// positions, locations, areas, planar faces and graph with the thrower's per-vertex state,
// the largest, or the graph's steps, beside the input's features kept for the transfer).
// With more than one thread the input's features are computed on a second thread beside the
// refinement, their scratch and the topology they read resident beside the domain's peak:
// 65 more bytes an input face. Where the budget does not hold that, they are computed before
// the domain, on every thread (MemoryEstimate::features_beside_domain).
constexpr double kBaseBytes = 8.0 * (1 << 20);  // the process: code, libraries, arenas
constexpr double kMeshVertexBytes = 24;         // the caller's positions
constexpr double kMeshFaceBytes = 12;           // the caller's faces
constexpr double kCheckVertexBytes = 32;
constexpr double kCheckFaceBytes = 56;
constexpr double kKeptFeatureVertexBytes = 10;    // classes and curvatures of the input's vertices
constexpr double kKeptFeatureFaceBytes = 1;       // crease sides of the input's faces
constexpr double kParallelFeatureFaceBytes = 65;  // beside the refinement
constexpr double kDomainVertexBytes = 200;
constexpr double kSampleBytes = 96;  // the point set and the passes' sample lists

// The throw's distance fields (sampling/distance_fields.h), at most their budget: few samples
// on a large M_sub fill it.
double distance_field_bytes(std::size_t domain_vertices) {
  return std::min(static_cast<double>(detail::DistanceFields::kDefaultBytes),
                  static_cast<double>(detail::DistanceFields::kMaxFields * sizeof(float)) *
                      static_cast<double>(domain_vertices));
}

// remesh() after its samples: per vertex asked for, the fine tessellation (about 35 vertices
// a sample, at most domain.max_vertices in all), the labelling and the Hausdorff measure
// (fitted as an upper bound to `bluedart remesh` on bunny at 2k-50k, fandisk, mask, and
// fertility@576k and armadillo@1.4M at 10k; README, "Scan-sized jobs").
// The input-sized part as fitted with its second check, topology and crease tables: 64 B a
// vertex, 180 B a face, 55 more a face with threads > 1 (the features' term sample()'s
// estimate had then, kept so that this part does not depend on the budget).
constexpr double kRemeshSampleBytes = 30.0 * 1024;
constexpr double kRemeshVertexBytes = 64;
constexpr double kRemeshFaceBytes = 180;
constexpr double kRemeshParallelFaceBytes = 55;
constexpr double kFineVerticesPerSample = 35;

// Longest-edge bisection to edges of at most h leaves faces of this mean area over h^2
// (measured: M_sub's faces over |M| / h^2 on the benchmark's models; the smaller, the more
// vertices predicted), and a sliver whose longest edge L exceeds h becomes at least this
// many faces per L / h.
constexpr double kRefinedFaceArea = 0.145;
constexpr double kSliverFacesPerEdge = 2.0;

bool valid_face(const TriangleMesh& mesh, const std::array<VertexIndex, 3>& face) {
  const std::size_t n = mesh.positions.size();
  return face[0] < n && face[1] < n && face[2] < n;
}

double safe_area(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& face : mesh.faces) {
    if (!valid_face(mesh, face)) continue;
    const Eigen::Vector3d& a = mesh.positions[face[0]];
    const double twice = (mesh.positions[face[1]] - a).cross(mesh.positions[face[2]] - a).norm();
    if (std::isfinite(twice)) area += 0.5 * twice;
  }
  return area;
}

// kRefined: every input vertex, plus half a vertex per face each input face becomes beyond
// its first (V ~ F / 2).
double refined_vertices(const TriangleMesh& mesh, double max_edge_length) {
  const double h = max_edge_length;
  if (!(h > 0) || !std::isfinite(h)) return static_cast<double>(mesh.positions.size());
  double added_faces = 0;
  for (const auto& face : mesh.faces) {
    if (!valid_face(mesh, face)) continue;
    const Eigen::Vector3d& a = mesh.positions[face[0]];
    const Eigen::Vector3d& b = mesh.positions[face[1]];
    const Eigen::Vector3d& c = mesh.positions[face[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (!(longest > h) || !std::isfinite(longest)) continue;
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double pieces =
        std::max(area / (kRefinedFaceArea * h * h), kSliverFacesPerEdge * longest / h);
    added_faces += std::max(0.0, pieces - 1);
  }
  return static_cast<double>(mesh.positions.size()) + 0.5 * added_faces;
}

// Levels: the vertex count after plan_subdivision's levels (each level adds a vertex per
// edge; E ~ 3F / 2).
double level_vertices(const TriangleMesh& mesh, double min_radius, const DomainOptions& domain) {
  const SubdivisionPlan plan = plan_subdivision(mesh, min_radius, subdivision_options(domain));
  double vertices = static_cast<double>(mesh.positions.size());
  double faces = static_cast<double>(mesh.faces.size());
  double edges = 1.5 * faces;
  for (int level = 0; level < plan.levels; ++level) {
    vertices += edges;
    edges = 2 * edges + 3 * faces;
    faces *= 4;
  }
  return vertices;
}

// Where sample() computes the input's features with threads > 1.
enum class FeatureSchedule { kBefore, kBesideDomain };

double peak_bytes(std::size_t input_vertices, std::size_t input_faces, std::size_t domain_vertices,
                  const SampleOptions& options, FeatureSchedule schedule) {
  const double vertices = static_cast<double>(input_vertices);
  const double faces = static_cast<double>(input_faces);
  const double check = kCheckVertexBytes * vertices + kCheckFaceBytes * faces;
  const double domain = kKeptFeatureVertexBytes * vertices + kKeptFeatureFaceBytes * faces +
                        kDomainVertexBytes * static_cast<double>(domain_vertices);
  return kBaseBytes + kMeshVertexBytes * vertices + kMeshFaceBytes * faces +
         std::max(check, domain) +
         (schedule == FeatureSchedule::kBesideDomain ? kParallelFeatureFaceBytes * faces : 0) +
         kSampleBytes * static_cast<double>(options.target_count) +
         distance_field_bytes(domain_vertices);
}

// Where sample() computes the input's features (threads > 1: beside the refinement, the
// fastest, unless the budget holds the job only with them before the domain), and the
// estimate counts them so (with use_features: without, their tables are small and counted in
// the input-sized part).
FeatureSchedule feature_schedule(std::size_t input_vertices, std::size_t input_faces,
                                 std::size_t domain_vertices, const SampleOptions& options) {
  if (detail::resolve_threads(options.threads) < 2) return FeatureSchedule::kBefore;
  if (!options.use_features || options.max_memory_bytes == 0) {
    return FeatureSchedule::kBesideDomain;
  }
  const bool beside_fits =
      peak_bytes(input_vertices, input_faces, domain_vertices, options,
                 FeatureSchedule::kBesideDomain) <= static_cast<double>(options.max_memory_bytes);
  return beside_fits ? FeatureSchedule::kBesideDomain : FeatureSchedule::kBefore;
}

}  // namespace

std::size_t estimate_peak_bytes(std::size_t input_vertices, std::size_t input_faces,
                                std::size_t domain_vertices, const SampleOptions& options) {
  const FeatureSchedule schedule =
      options.use_features ? feature_schedule(input_vertices, input_faces, domain_vertices, options)
                           : FeatureSchedule::kBefore;
  return static_cast<std::size_t>(
      std::ceil(peak_bytes(input_vertices, input_faces, domain_vertices, options, schedule)));
}

MemoryEstimate estimate_sample_memory(const TriangleMesh& mesh, const SampleOptions& options) {
  MemoryEstimate estimate;
  estimate.input_vertices = mesh.positions.size();
  estimate.input_faces = mesh.faces.size();
  const double area = safe_area(mesh);
  double domain_vertices = static_cast<double>(mesh.positions.size());
  if (area > 0 && std::isfinite(area) && options.target_count > 0) {
    if (options.domain.kind == DomainKind::kSubdivisionLevels) {
      const bool indices_valid = std::all_of(mesh.faces.begin(), mesh.faces.end(),
                                             [&](const auto& f) { return valid_face(mesh, f); });
      if (indices_valid) {
        domain_vertices = level_vertices(
            mesh, detail::min_radius(area, options.target_count, options.alpha), options.domain);
      }
    } else {
      estimate.max_edge_length = refinement_for(options, area).max_edge_length;
      domain_vertices = refined_vertices(mesh, estimate.max_edge_length);
    }
  }
  domain_vertices = std::min(domain_vertices, static_cast<double>(options.domain.max_vertices));
  estimate.domain_vertices =
      std::max(mesh.positions.size(), static_cast<std::size_t>(std::ceil(domain_vertices)));
  const FeatureSchedule schedule = feature_schedule(estimate.input_vertices, estimate.input_faces,
                                                    estimate.domain_vertices, options);
  estimate.features_beside_domain = schedule == FeatureSchedule::kBesideDomain;
  estimate.peak_bytes = estimate_peak_bytes(estimate.input_vertices, estimate.input_faces,
                                            estimate.domain_vertices, options);
  return estimate;
}

MemoryEstimate estimate_remesh_memory(const TriangleMesh& mesh, const RemeshOptions& options) {
  MemoryEstimate estimate = estimate_sample_memory(mesh, options.sampling);
  const double samples =
      std::min(static_cast<double>(options.sampling.target_count),
               static_cast<double>(options.sampling.domain.max_vertices) / kFineVerticesPerSample);
  const bool parallel =
      options.sampling.use_features && detail::resolve_threads(options.sampling.threads) > 1;
  const double after_sampling =
      std::ceil(kBaseBytes + kRemeshVertexBytes * static_cast<double>(estimate.input_vertices) +
                (kRemeshFaceBytes + (parallel ? kRemeshParallelFaceBytes : 0.0)) *
                    static_cast<double>(estimate.input_faces) +
                kSampleBytes * static_cast<double>(options.sampling.target_count)) +
      kRemeshSampleBytes * samples;
  estimate.peak_bytes =
      std::max(estimate.peak_bytes, static_cast<std::size_t>(std::ceil(after_sampling)));
  return estimate;
}

Result<void> check_memory_budget(const MemoryEstimate& estimate, std::size_t max_memory_bytes) {
  if (max_memory_bytes == 0 || estimate.peak_bytes <= max_memory_bytes) return {};
  return make_error(ErrorCode::kLimitExceeded,
                    "the job needs about " + format_bytes(estimate.peak_bytes) + " (" +
                        std::to_string(estimate.input_faces) + " input faces, about " +
                        std::to_string(estimate.domain_vertices) +
                        " M_sub vertices), above the memory budget max_memory_bytes = " +
                        format_bytes(max_memory_bytes) + " (" + std::to_string(max_memory_bytes) +
                        " bytes)");
}

std::string format_bytes(std::size_t bytes) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024 && unit < 4) {
    value /= 1024;
    ++unit;
  }
  char text[32];
  if (unit == 0) {
    std::snprintf(text, sizeof text, "%zu B", bytes);
  } else {
    std::snprintf(text, sizeof text, "%.1f %s", value, kUnits[unit]);
  }
  return text;
}

std::size_t machine_memory_bytes() {
  std::size_t bytes = 0;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page_size > 0) {
    bytes = static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size);
  }
  // A container's limit (cgroup v2; "max" means none).
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");
  std::string limit;
  if (cgroup >> limit && limit != "max") {
    std::size_t value = 0;
    const auto [end, status] = std::from_chars(limit.data(), limit.data() + limit.size(), value);
    if (status == std::errc() && end == limit.data() + limit.size() && value > 0) {
      bytes = bytes == 0 ? value : std::min(bytes, value);
    }
  }
  return bytes;
}

}  // namespace bluedart::core
