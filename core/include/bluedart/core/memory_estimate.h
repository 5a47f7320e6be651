#pragma once
/// \file The peak memory of sample() predicted before any work (issue 19): from the input's
/// vertex and face counts and its geometry (area, edge lengths), the size of M_sub the
/// options ask for (the target edge length h of refinement_for, or the levels of
/// plan_subdivision), then bytes per input face, per input vertex and per M_sub vertex
/// measured with bluedart_bench (README, "Scan-sized jobs": estimate vs measured). An upper
/// bound of the process's peak resident size while it holds the mesh and runs sample(),
/// meant to be within about 1.5x of it; sample() refuses a job whose estimate exceeds
/// SampleOptions::max_memory_bytes.

#include <cstddef>
#include <string>

#include "bluedart/core/error.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/remesh/remesh.h"
#include "bluedart/core/sampler.h"

namespace bluedart::core {

/// What the estimate is made of.
struct MemoryEstimate {
  std::size_t peak_bytes = 0;       ///< predicted peak resident bytes of sample()
  std::size_t input_vertices = 0;   ///< |V(M)|
  std::size_t input_faces = 0;      ///< |F(M)|
  std::size_t domain_vertices = 0;  ///< predicted |V(M_sub)|, at most domain.max_vertices
  double max_edge_length = 0;       ///< kRefined: h, the target edge length (mesh units)
  /// sample() computes the input's features on a second thread while M_sub is built (their
  /// tables then resident beside the domain's): threads > 1, unless use_features and a
  /// budget (max_memory_bytes > 0) that the estimate with them beside exceeds; then they are
  /// computed before the domain, on every thread, and peak_bytes counts them so. Same output
  /// either way.
  bool features_beside_domain = false;
};

/// Peak bytes from counts alone: a mesh of `input_vertices` and `input_faces` whose M_sub has
/// `domain_vertices` vertices, sampled with `options` (threads, features and the budget
/// decide whether the input's features are computed beside the domain, at the same time:
/// MemoryEstimate::features_beside_domain).
std::size_t estimate_peak_bytes(std::size_t input_vertices, std::size_t input_faces,
                                std::size_t domain_vertices, const SampleOptions& options);

/// The estimate for `mesh` (checked or not: faces with out-of-range indices are skipped) and
/// `options`. Costs one pass over the faces; no allocation beyond a few words.
MemoryEstimate estimate_sample_memory(const TriangleMesh& mesh, const SampleOptions& options);

/// The estimate for core::remesh() on `mesh`: the larger of its sample() call's and of the
/// stages after it (the input's tables again, the fine tessellation the labelling cuts and the
/// Hausdorff measure: about 30 KB per vertex asked for, measured with `bluedart remesh`).
/// remesh() checks it against sampling.max_memory_bytes before sampling.
MemoryEstimate estimate_remesh_memory(const TriangleMesh& mesh, const RemeshOptions& options);

/// Nothing when `max_memory_bytes` is 0 or `estimate` fits in it; otherwise kLimitExceeded
/// naming the estimate, what it is made of, the field max_memory_bytes and its value. sample()
/// and remesh() call it before any work.
Result<void> check_memory_budget(const MemoryEstimate& estimate, std::size_t max_memory_bytes);

/// The memory this process may use, bytes: the machine's physical memory (sysconf), or the
/// cgroup's limit (/sys/fs/cgroup/memory.max) when that is lower; 0 when neither is known.
/// The CLI's default --max-memory; the service's per-job budget is derived from it.
std::size_t machine_memory_bytes();

/// A byte count for messages in binary units, one decimal: "512 B", "3.1 MiB", "2.0 GiB".
std::string format_bytes(std::size_t bytes);

}  // namespace bluedart::core
