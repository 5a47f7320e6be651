#pragma once
// One dart-throwing pass over M_sub at a given radius scale (paper section 3.2.2, with the
// chord test and the gap fill beyond it). Private to core/src.
//
// A candidate c is valid when its disk meets no accepted sample's disk: for every accepted s,
// d(s, c) > R(s) + R(c), d the graph distance on M_sub. The thrower keeps, per vertex, the
// graph distance to the nearest accepted disk (one search per accepted sample lowers it), so
// that testing a candidate costs O(1); the accepted set is exactly the one of the direct test.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "domain/shortest_paths.h"
#include "sampling/gap_fill.h"
#include "sampling/point_grid.h"

namespace bluedart::core::detail {

// M_sub with what the thrower needs per vertex: class, radius factor (R(v) / unit) and the
// throw order. Spans and references into the caller's data, which must outlive the thrower.
struct ThrowDomain {
  const TriangleMesh& input;
  const SamplingDomain& domain;
  std::span<const VertexClass> classes;
  std::span<const float> radius_factor;
  std::span<const std::uint32_t> order;
  // Corners do not block each other: each corner's radius is at most 0.499 of the graph
  // distance to the nearest other corner, but not below 0.3 R (two corners closer than 0.6 R
  // may block each other; the one kept then lies within 0.6 R of the other). The adaptive
  // mode; the uniform mode keeps one R.
  bool use_corner_radius_cap = false;
};

// One pass's samples in acceptance order: M_sub vertices, then gap fills, which appear as
// vertex_count + their index in `fills`.
struct ThrowResult {
  std::vector<std::uint32_t> samples;
  std::vector<FillPoint> fills;
  // Corners whose radius the cap lowered: (M_sub vertex, radius in mesh units), by vertex.
  std::vector<std::pair<std::uint32_t, float>> capped_radii;
  double fill_ms = 0;  // wall time of the pass's gap fill
  // Vertices settled by the pass's graph searches (clearance, chord test, corner caps): over
  // M_sub's vertex count, the pass's cost in full Dijkstra passes.
  std::size_t settled_vertices = 0;
  std::size_t size() const { return samples.size(); }
};

// Progress of a pass: `vertices(fraction)` while the candidates are tried, `fill(fraction)`
// during the gap fill; either returns false to cancel.
struct PassProgress {
  std::function<bool(double)> vertices;
  std::function<bool(double)> fill;
};

class DartThrower {
 public:
  // With `chord_test`, candidates are also rejected by the chord (SampleOptions::chord_test);
  // with `fill_gaps` (and planar faces in the domain) each pass ends with the gap fill, drawn
  // from `fill_seed`.
  DartThrower(const ThrowDomain& domain, bool chord_test, bool fill_gaps, std::uint64_t fill_seed);

  bool has_gap_fill() const { return gap_fill_.has_value(); }

  // The maximal set at R(v) = radius_unit * factor(v), or nullopt when cancelled.
  std::optional<ThrowResult> run(double radius_unit, const PassProgress& progress);

 private:
  void lower_clearance(std::uint32_t sample, float radius, float max_radius);
  // R(v) at this radius unit, with the corner cap.
  float radius_of(std::uint32_t v, double radius_unit) const;
  // Fills corner_cap_ for the corners: max(0.3 R, 0.499 of the distance to the nearest other
  // corner) when that corner is within 2 R, +inf otherwise.
  void cap_corner_radii(double radius_unit);
  bool too_close_by_chord(std::uint32_t candidate, float radius, double radius_unit);

  ThrowDomain domain_;
  std::size_t settled_ = 0;           // vertices settled by this pass's searches
  std::vector<float> clearance_;      // graph distance to the nearest accepted disk (< 0: inside)
  std::vector<std::uint32_t> owner_;  // with the chord test: the sample that set clearance_
  ShortestPaths<FieldLabels> lower_;  // lowers clearance_
  float max_factor_ = 1.0f;
  bool chord_test_ = true;
  std::optional<GapFill> gap_fill_;
  ShortestPaths<StampedLabels> search_;  // the chord test's graph search
  PointGrid kept_;                       // kept samples by position (chord test, gap fill)
  std::vector<std::pair<std::uint32_t, float>> close_;
  std::vector<std::uint32_t> corners_;  // corner candidates (with the cap)
  std::vector<float> corner_cap_;       // per M_sub vertex, +inf but at capped corners
};

}  // namespace bluedart::core::detail
