#pragma once
// One dart-throwing pass over M_sub at a given radius scale (paper section 3.2.2, with the
// chord test and the gap fill beyond it). Private to core/src.
//
// A candidate c is valid when its disk meets no accepted sample's disk: for every accepted s,
// d(s, c) > R(s) + R(c), d the graph distance on M_sub. The thrower keeps, per vertex, the
// graph distance to the nearest accepted disk (one search per accepted sample lowers it), so
// that testing a candidate costs O(1); the accepted set is exactly the one of the direct test.
//
// Between the feature candidates (corners, then the crease walk) and the smooth ones, the
// crease gaps are closed (when ThrowDomain::crease_cover_distance D > 0): a sharp vertex v
// with no sample within 0.8 D (a crease between two fixed ends, or beside another crease,
// keeps gaps of up to 4 R on it) gets a sample at the valid vertex nearest to it within D,
// beside the crease when none on it is free, widest gap first; in the adaptive mode, when
// none is valid, v itself with its radius lowered to fit (not below half of it); in the
// uniform mode, where the radius stays R, the chord test of the gap samples trusts the graph
// beyond 1.05 (R(s) + R(c)) instead of 1.5 (the .cpp says why), and when still no vertex is
// valid a kept non-corner sample near v moves (up to R) onto a sharp vertex within 0.8 D of v, when
// it is valid there without its old place and every sharp vertex it covered stays covered. The added and moved samples satisfy the test above
// with their own radii, so the guarantee holds.
//
// With ThrowDomain::threads > 1 the smooth phase's searches (the clearance searches of the
// samples kept, deferred_lowering.h, and the chord tests, run ahead in windows) run on every
// thread; the decisions stay in order, and the samples, fills and settled-vertex count are
// those of one thread (the .cpp says why).

#include <cstdint>
#include <functional>
#include <optional>
#include <queue>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bluedart/core/domain/sampling_domain.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "domain/shortest_paths.h"
#include "sampling/deferred_lowering.h"
#include "sampling/distance_fields.h"
#include "sampling/gap_fill.h"
#include "sampling/point_grid.h"
#include "sampling/target_search.h"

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
  // The crease coverage wanted: every crease point within this distance of a sample (mesh
  // units; the sampler passes 0.5 d_max at the target count, d_max = sqrt(2 |M| / (sqrt(3)
  // N))); 0 turns the gap closing off. With the corner cap (the adaptive mode) a sharp
  // vertex's radius is also at most 0.8 of it, so the walk's steps (2 R plus an edge) leave
  // no crease point farther than it from a sample.
  float crease_cover_distance = 0;
  // Worker threads of the smooth phase's clearance searches (>= 1; the sampler passes
  // SampleOptions::threads resolved). Same bytes for any value: with more than one, the
  // searches of the smooth candidates' accepted samples wait and run together
  // (deferred_lowering.h); with one, each runs when its sample is accepted.
  unsigned threads = 1;
  // Memory for the distance fields of the chord and far-side tests (distance_fields.h):
  // bytes, 0 for none. Same bytes for any value; only the searches' cost changes.
  std::size_t distance_field_bytes = DistanceFields::kDefaultBytes;
};

// One pass's samples in acceptance order: M_sub vertices, then gap fills, which appear as
// vertex_count + their index in `fills`.
struct ThrowResult {
  std::vector<std::uint32_t> samples;
  std::vector<FillPoint> fills;
  // Corners whose radius the cap lowered: (M_sub vertex, radius in mesh units), by vertex.
  std::vector<std::pair<std::uint32_t, float>> capped_radii;
  double fill_ms = 0;  // wall time of the pass's gap fill
  // Vertices expanded by the gap fill's far-side searches and the fields they built (not in
  // settled_vertices).
  std::size_t far_side_vertices = 0;
  // Vertices settled by the pass's graph searches (clearance, chord test, corner caps): over
  // M_sub's vertex count, the pass's cost in full Dijkstra passes. The same for any thread
  // count.
  std::size_t settled_vertices = 0;
  // With more than one thread: the smooth phase's deferred searches (deferred_lowering.h),
  // and its chord tests run ahead whose answer was taken, or run again (state changed).
  DeferredStats deferred;
  std::size_t chord_tests_ahead = 0;
  std::size_t chord_tests_again = 0;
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
  // Accepts `candidate` (valid at `radius`) into `result`; its search waits in deferred_ when
  // `defer`.
  void accept(std::uint32_t candidate, float radius, double radius_unit, float max_radius,
              ThrowResult& result, bool defer = false);
  // Throws the sharp candidates as a front along the creases (see the .cpp).
  void walk_crease_front(double radius_unit, float max_radius, ThrowResult& result);
  // Closes the crease gaps left after the feature candidates (see the file comment).
  void cover_crease_gaps(double radius_unit, float max_radius, ThrowResult& result);
  void lower_to_mover(std::span<const SearchSource> from, float reach);
  void build_fields(std::span<const std::pair<std::uint32_t, float>> targets);
  // After a search from `at` that settled `expanded` vertices, when it was expensive and the
  // samples are few: the fields, to reach_of(w), of the samples w within (1 + 1%) reach_of(w)
  // of `at` in a straight line (reach_of < 0: not w).
  template <class ReachOf>
  void build_fields_near(std::uint32_t at, std::size_t expanded, ReachOf reach_of);
  bool movers_from_fields(std::uint32_t v, float reach, float cover, std::size_t most,
                          std::vector<std::uint32_t>& movers) const;
  std::optional<bool> gap_disk_blocked(std::uint32_t u, float own, double radius_unit) const;
  void lower_to_mover(std::uint32_t u, float max_radius);
  float gap_move_cover() const;  // move_to_gap's cover (0.8 D) and reach (+ R_max)
  float gap_move_reach(float max_radius) const;
  // Uniform mode, a gap at v that no free vertex closes: moves a nearby crease sample onto a
  // vertex that covers v, when it stays a valid disk and uncovers no crease vertex (see the
  // .cpp). True when moved.
  bool move_to_gap(std::uint32_t v, double radius_unit, float max_radius, ThrowResult& result);
  // Replaces sample `from` by `to` (valid without `from`): the clearance around `from` is
  // rebuilt without it.
  void move_sample(std::uint32_t from, std::uint32_t to, double radius_unit, float max_radius,
                   ThrowResult& result);
  // Whether a sample lies within `distance` of v in the graph (sorted_samples_: the accepted
  // ones, sorted).
  bool has_sample_within(std::uint32_t v, float distance);
  // R(v) at this radius unit, with the corner and crease caps.
  float radius_of(std::uint32_t v, double radius_unit) const;
  // Fills corner_caps_ for the corners: max(0.3 R, 0.499 of the distance to the nearest other
  // corner) when that corner is within 2 R, +inf otherwise.
  void cap_corner_radii(double radius_unit);
  // `graph_bound`: the chord test's graph reach over R(s) + R(c) (1.5; the uniform gap
  // samples 1.05).
  bool too_close_by_chord(std::uint32_t candidate, float radius, double radius_unit,
                          float graph_bound = 1.5f);
  // The chord test's close samples of `candidate` (kept, closer than R(s) + R(c) in a straight
  // line, but the owner of its clearance) into `close`, each with its graph bound; true or
  // false when that decides the test without a search (the owner is near, or none is left).
  std::optional<bool> chord_targets(std::uint32_t candidate, float radius, double radius_unit,
                                    float graph_bound,
                                    std::vector<std::pair<std::uint32_t, float>>& close) const;
  // The chord test with the given search and scratch, adding its settled vertices to
  // `settled`; reads the thrower's state only (the distance fields too).
  bool chord_near(std::uint32_t candidate, float radius, double radius_unit, float graph_bound,
                  StampedLabels& labels, TargetSearch& search,
                  std::vector<std::pair<std::uint32_t, float>>& close, std::size_t& settled) const;
  // With more than one thread: the smooth candidates from `begin` on (see the .cpp). False
  // when cancelled.
  bool throw_smooth(std::size_t begin, double radius_unit, float max_radius, ThrowResult& result,
                    const PassProgress& progress);
  bool kept_in_window_near(std::uint32_t candidate, float radius, double radius_unit) const;
  // After a chord test of `candidate` whose search expanded `expanded` vertices: when that was
  // expensive, the fields of its targets (distance_fields.h); each built one joins
  // window_kept_, since the tests run ahead in the window read the fields as they were.
  void build_chord_fields(std::uint32_t candidate, float radius, double radius_unit,
                          float graph_bound, std::size_t expanded);
  // The chord test's straight-line rule: R(c) + R(s) (`radius` is R(c)) when kept sample s
  // lies closer than that to p, else 0.
  float chord_sum_if_closer(std::uint32_t s, const Eigen::Vector3d& p, float radius,
                            double radius_unit) const;

  ThrowDomain domain_;
  std::size_t settled_ = 0;           // vertices settled by this pass's searches
  std::vector<float> clearance_;      // graph distance to the nearest accepted disk (< 0: inside)
  std::vector<std::uint32_t> owner_;  // with the chord test: the sample that set clearance_
  ShortestPaths<FieldLabels> lower_;  // lowers clearance_
  std::optional<WorkerPool> pool_;    // with more than one thread (smooth phase)
  std::optional<DeferredLowering> deferred_;  // with more than one thread (smooth phase)
  // With more than one thread, throw_smooth's tests ahead: per candidate of the window, the
  // state they read and what they found; the search scratch of the threads beyond the first.
  struct Ahead {
    enum State : std::uint8_t { kRejected, kNear, kClear };
    float clearance = 0;
    std::uint32_t owner = 0;
    std::size_t settled = 0;
    State state = kRejected;
  };
  // A cache line each: their vectors' ends change on every heap push and pop.
  struct alignas(64) AheadSearch {
    explicit AheadSearch(std::size_t vertex_count) : search(StampedLabels(vertex_count)) {}
    ShortestPaths<StampedLabels> search;
    TargetSearch chord_search;  // on search's labels
    std::vector<std::pair<std::uint32_t, float>> close;
  };
  std::vector<Ahead> ahead_;
  std::vector<AheadSearch> ahead_searches_;
  // The samples kept in throw_smooth's current window, and those whose field it built.
  PointGrid window_kept_;
  float max_factor_ = 1.0f;
  bool chord_test_ = true;
  std::optional<GapFill> gap_fill_;
  ShortestPaths<StampedLabels> search_;  // the gap closing's and the corner caps' searches
  TargetSearch chord_search_;            // the chord test's, on search_'s labels
  PointGrid kept_;                       // kept samples by position (chord test, gap fill)
  DistanceFields fields_;                // of the chord and far-side tests, built in order
  float longest_side_ = 0;               // of the planar faces (the far-side test's reach)
  std::vector<std::pair<std::uint32_t, float>> close_;
  // (corner, its radius cap) for the corner candidates (with the cap), by vertex: +inf but at
  // capped ones.
  std::vector<std::pair<std::uint32_t, float>> corner_caps_;
  // The index of `corner` in corner_caps_, or its size when it has none.
  std::size_t corner_cap_of(std::uint32_t corner) const;
  std::size_t first_sharp_ = 0;         // leading corner entries of the order
  std::size_t feature_candidates_ = 0;  // leading corner and sharp entries of the order
  bool in_feature_phase_ = false;       // corners and creases being thrown
  float front_radius_ = 0;              // front entries: clearance above this
  std::vector<std::uint8_t> tried_;     // per M_sub vertex: a sharp candidate already tried
  using FrontEntry = std::pair<float, std::uint32_t>;
  std::priority_queue<FrontEntry, std::vector<FrontEntry>, std::greater<>> front_;
  std::vector<std::pair<float, std::uint32_t>> gaps_;  // uncovered crease vertices
  std::vector<std::uint32_t> near_free_;               // valid vertices near one, nearest first
  std::size_t moves_ = 0;                              // samples moved by move_sample
  std::uint32_t moved_to_ = 0;                         // the last move's new place
  std::vector<std::uint32_t> sorted_samples_;          // accepted so far, sorted (gap closing)
  std::vector<std::uint8_t> mark_;                     // per vertex, scratch of move_to_gap
  std::vector<std::uint32_t> marked_;                  // the vertices marked in mark_
  // move_to_gap's verdicts per (mover << 32 | target) that did not move it (kBlocked: its disk
  // meets another; kUncovers: the move uncovers a crease vertex), valid while no sample is kept
  // or moved: cover_crease_gaps clears them at each.
  std::unordered_map<std::uint64_t, std::uint8_t> move_verdicts_;
  std::vector<float> to_mover_;     // lower_to_mover's distances (empty: not measured)
  std::size_t mover_searched_ = 0;  // settled by move_to_gap's first searches, this call
};

}  // namespace bluedart::core::detail
