#include "sampling/dart_thrower.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include "common/worker_pool.h"

namespace bluedart::core::detail {
namespace {
// With the corner cap (the adaptive mode): a sharp vertex's radius is at most this of the
// crease cover distance (ThrowDomain::crease_cover_distance).
constexpr float kCreaseRadiusCap = 0.8f;
// While the features are thrown, each accepted disk's search reaches this many max radii (the
// crease front, see walk_crease_front).
constexpr float kFrontReach = 1.75f;
// The chord test's graph bound (too_close_by_chord), and the uniform mode's for the crease gap
// samples and moves. Beside a sharp crease the chord falls far below the geodesic (0.71 of it
// across a right angle), so with 1.5 the test kept every vertex of the widest gaps from the
// uniform disks (rocker_arm); the graph, with its unfolded edges, runs straight across a crease
// and overestimates geodesics by a few percent, so a pair over 1.05 (R(s) + R(c)) apart in it
// is taken as clear (the reference metric's worst pair stays above 0.99).
constexpr float kChordNear = 1.5f;
constexpr float kGapNear = 1.05f;
// A graph distance measured from the other end (float sums differ by rounding) decides a
// skip only when it is beyond the bound by this much, relative.
constexpr double kSkipMargin = 1e-2;
// With more than one thread, the smooth phase's pending searches run at the latest when this
// many wait (a flush comes sooner when a candidate is near one, deferred_lowering.h).
constexpr std::size_t kMaxPending = 4096;
// Progress is reported every this many candidates.
constexpr std::size_t kReportEvery = 16384;
// With more than one thread, the smooth candidates are tested ahead in windows (throw_smooth):
// the first window's size, the largest, and the chord tests a window should hold before it
// grows. Chord tests per task of the window's parallel step.
constexpr std::size_t kFirstWindow = 2048;
constexpr std::size_t kMaxWindow = std::size_t{1} << 17;
constexpr std::size_t kWindowTests = 1024;
constexpr std::size_t kAheadChunk = 128;
// Threads that run chord tests ahead: each beyond the first holds its own search labels (8 B
// per M_sub vertex).
constexpr unsigned kMaxAheadThreads = 4;
}  // namespace

// Instead of searching around every candidate, the thrower keeps clearance[v] = min over
// accepted s of d(s, v) - R(s), the graph distance from v to the nearest disk (exact wherever
// it is below the largest radius any candidate can have): c is valid iff clearance[c] > R(c),
// an O(1) test. Accepting s lowers the clearance around it with one search from s. The
// candidates that end up rejected (about half the vertices) no longer run a search each.
//
// Disks are compared by their centres' distance, not as sets of vertices: two vertex patches
// can miss each other while their centres are up to one edge closer than R(a) + R(b), which on
// a coarse M_sub is a large part of R and shows as pairs far closer than the rest.
DartThrower::DartThrower(const ThrowDomain& domain, bool chord_test, bool fill_gaps,
                         std::uint64_t fill_seed)
    : domain_(domain),
      clearance_(domain.domain.graph.vertex_count()),
      owner_(chord_test ? domain.domain.graph.vertex_count() : 0),
      lower_(FieldLabels(clearance_)),
      chord_test_(chord_test),
      search_(StampedLabels(domain.domain.graph.vertex_count())),
      fields_(domain.domain.graph.vertex_count(), domain.distance_field_bytes) {
  for (const float factor : domain.radius_factor) max_factor_ = std::max(max_factor_, factor);
  const bool uniform_radius = has_uniform_radius(domain.radius_factor, domain.order);
  if (domain.use_corner_radius_cap) {
    for (const std::uint32_t v : domain.order) {
      if (domain.classes[v] == VertexClass::kCorner) {
        corner_caps_.push_back({v, std::numeric_limits<float>::infinity()});
      }
    }
    std::sort(corner_caps_.begin(), corner_caps_.end());
  }
  while (first_sharp_ < domain.order.size() &&
         domain.classes[domain.order[first_sharp_]] == VertexClass::kCorner) {
    ++first_sharp_;
  }
  feature_candidates_ = first_sharp_;
  while (feature_candidates_ < domain.order.size() &&
         domain.classes[domain.order[feature_candidates_]] != VertexClass::kSmooth) {
    ++feature_candidates_;
  }
  if (first_sharp_ < feature_candidates_) tried_.assign(domain.domain.graph.vertex_count(), 0);
  const SamplingDomain& sub = domain.domain;
  if (domain.threads > 1) {
    pool_.emplace(domain.threads);
    deferred_.emplace(sub.graph, sub.positions, std::span<float>(clearance_),
                      std::span<std::uint32_t>(owner_), *pool_);
    if (chord_test) {
      const unsigned ahead = std::min(domain.threads, kMaxAheadThreads);
      for (unsigned t = 1; t < ahead; ++t) ahead_searches_.emplace_back(sub.graph.vertex_count());
    }
  }
  if (fill_gaps && !sub.planar_faces.empty()) {
    for (const float side : sub.planar_face_longest_side) {
      longest_side_ = std::max(longest_side_, side);
    }
    gap_fill_.emplace(
        GapFillDomain{domain.input, sub.positions, sub.location, domain.classes,
                      domain.radius_factor, sub.planar_faces, sub.planar_face_input,
                      sub.planar_face_longest_side, sub.graph,
                      uniform_radius ? GapFillDomain::kUniformTrials : GapFillDomain::kTrials},
        fill_seed);
  }
}

std::optional<ThrowResult> DartThrower::run(double radius_unit, const PassProgress& progress) {
  std::fill(clearance_.begin(), clearance_.end(), std::numeric_limits<float>::infinity());
  settled_ = 0;
  const float max_radius = static_cast<float>(radius_unit * max_factor_);
  ThrowResult result;
  kept_.reset(2.0 * max_radius);
  // The largest bound either test asks: the chord test's kChordNear (R(s) + R(c)), the far
  // side's the same plus a fill's offset from its anchor (within its face).
  fields_.reset(static_cast<float>((1.0 + 2 * DistanceFields::kMargin) *
                                   (kChordNear * 2.0 * max_radius + longest_side_)));
  if (deferred_) deferred_->reset(max_radius, max_radius);  // the smooth phase's reach
  cap_corner_radii(radius_unit);
  std::fill(tried_.begin(), tried_.end(), 0);
  front_ = {};
  in_feature_phase_ = first_sharp_ < feature_candidates_;
  // The front's entries: sharp vertices outside the disks (uniform radius: R; else the
  // smallest sharp radius is not known cheaply, so every lowered sharp vertex with a positive
  // clearance counts).
  front_radius_ = 0;
  const std::size_t candidate_count = domain_.order.size();
  for (std::size_t i = 0; i <= candidate_count; ++i) {
    if (i < candidate_count && i % kReportEvery == 0 && progress.vertices &&
        !progress.vertices(static_cast<double>(i) / static_cast<double>(candidate_count))) {
      return std::nullopt;
    }
    if (i == first_sharp_ && first_sharp_ < feature_candidates_) {
      walk_crease_front(radius_unit, max_radius, result);
      i = feature_candidates_;
    }
    if (i == feature_candidates_) {
      cover_crease_gaps(radius_unit, max_radius, result);
      in_feature_phase_ = false;
    }
    if (i == candidate_count) break;
    if (deferred_ && i == feature_candidates_) {
      if (!throw_smooth(i, radius_unit, max_radius, result, progress)) return std::nullopt;
      break;
    }
    const std::uint32_t candidate = domain_.order[i];
    const float radius = radius_of(candidate, radius_unit);
    // Rejected: an accepted disk lies within R(c). It leaves the list for good, since the
    // accepted set only grows.
    if (!(clearance_[candidate] > radius)) continue;
    if (chord_test_ && too_close_by_chord(candidate, radius, radius_unit)) continue;
    accept(candidate, radius, radius_unit, max_radius, result);
  }
  std::sort(result.capped_radii.begin(), result.capped_radii.end());
  result.settled_vertices = settled_;
  if (gap_fill_) {
    const auto fill_start = std::chrono::steady_clock::now();
    if (!gap_fill_->run(radius_unit, clearance_, kept_, result.samples, result.fills, progress.fill,
                        fields_)) {
      return std::nullopt;
    }
    result.far_side_vertices = gap_fill_->far_side_vertices();
    result.fill_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - fill_start)
            .count();
  }
  return result;
}

// The smooth candidates from `begin` on, with more than one thread. Window by window, every
// thread first tests candidates ahead against the current state (the field, its owners and
// the kept samples: read only): rejected by the field, which is final as the field only
// lowers, or the chord test's answer and the settled count of its search. Then, in order,
// each candidate is decided as the serial throw decides it (deferred_lowering.h for the
// searches), taking the answer found ahead when its inputs are unchanged: the clearance and
// owner at the candidate the same bits, and no sample kept in this window within the chord
// test's reach of it (one would join its list of close samples); else the test runs again.
// The settled count adds each answer used once, as the serial throw counts it.
bool DartThrower::throw_smooth(std::size_t begin, double radius_unit, float max_radius,
                               ThrowResult& result, const PassProgress& progress) {
  const std::size_t count = domain_.order.size();
  const Eigen::Vector3d* positions = domain_.domain.positions.data();
  window_kept_.reset(2.0 * max_radius);
  std::size_t window = kFirstWindow;
  for (std::size_t start = begin; start < count;) {
    const std::size_t stop = std::min(count, start + window);
    for (std::size_t i = (start + kReportEvery - 1) / kReportEvery * kReportEvery; i < stop;
         i += kReportEvery) {
      if (progress.vertices &&
          !progress.vertices(static_cast<double>(i) / static_cast<double>(count))) {
        return false;
      }
    }
    ahead_.resize(stop - start);
    const unsigned threads = chord_test_ ? 1 + static_cast<unsigned>(ahead_searches_.size()) : 1;
    pool_->run(
        stop - start, kAheadChunk,
        [&](std::size_t worker, std::size_t, std::size_t first, std::size_t last) {
          auto& labels =
              worker == 0 ? search_.labels() : ahead_searches_[worker - 1].search.labels();
          auto& search = worker == 0 ? chord_search_ : ahead_searches_[worker - 1].chord_search;
          auto& close = worker == 0 ? close_ : ahead_searches_[worker - 1].close;
          for (std::size_t k = first; k < last; ++k) {
            const std::uint32_t candidate = domain_.order[start + k];
            const float radius = radius_of(candidate, radius_unit);
            Ahead& ahead = ahead_[k];
            ahead.clearance = clearance_[candidate];
            ahead.settled = 0;
            if (!(ahead.clearance > radius)) {
              ahead.state = Ahead::kRejected;
              continue;
            }
            if (!chord_test_) {
              ahead.state = Ahead::kClear;
              continue;
            }
            ahead.owner = owner_[candidate];
            ahead.state = chord_near(candidate, radius, radius_unit, kChordNear, labels, search,
                                     close, ahead.settled)
                              ? Ahead::kNear
                              : Ahead::kClear;
          }
        },
        threads);
    window_kept_.reset(2.0 * max_radius);
    std::size_t tests = 0;
    for (std::size_t k = 0; k < stop - start; ++k) {
      const Ahead& ahead = ahead_[k];
      if (ahead.state == Ahead::kRejected) continue;
      ++tests;
      const std::uint32_t candidate = domain_.order[start + k];
      const float radius = radius_of(candidate, radius_unit);
      if (!(clearance_[candidate] > radius)) continue;
      const Eigen::Vector3d& p = positions[candidate];
      // The serial answer needs the clearance and owner that no pending search changes.
      if (deferred_->blocks_test(p)) {
        settled_ += deferred_->flush();
        if (!(clearance_[candidate] > radius)) continue;
      }
      if (chord_test_) {
        bool near = false;
        if (std::bit_cast<std::uint32_t>(clearance_[candidate]) ==
                std::bit_cast<std::uint32_t>(ahead.clearance) &&
            owner_[candidate] == ahead.owner &&
            !kept_in_window_near(candidate, radius, radius_unit)) {
          near = ahead.state == Ahead::kNear;
          settled_ += ahead.settled;
          ++result.chord_tests_ahead;
          build_chord_fields(candidate, radius, radius_unit, kChordNear, ahead.settled);
        } else {
          near = too_close_by_chord(candidate, radius, radius_unit);
          ++result.chord_tests_again;
        }
        if (near) continue;
      }
      if (deferred_->blocks_join(p, radius) || deferred_->size() >= kMaxPending) {
        settled_ += deferred_->flush();
      }
      accept(candidate, radius, radius_unit, max_radius, result, /*defer=*/true);
      window_kept_.insert(candidate, p);
    }
    start = stop;
    if (tests < kWindowTests) window = std::min(kMaxWindow, 2 * window);
  }
  settled_ += deferred_->flush();  // the gap fill reads the clearance
  result.deferred = deferred_->stats();
  return true;
}

// Whether a sample kept in this window would be among the chord test's close samples of
// `candidate` (chord_near's straight-line test).
bool DartThrower::kept_in_window_near(std::uint32_t candidate, float radius,
                                      double radius_unit) const {
  const Eigen::Vector3d& p = domain_.domain.positions[candidate];
  bool found = false;
  window_kept_.around(p, [&](std::uint32_t s) {
    if (!found) found = chord_sum_if_closer(s, p, radius, radius_unit) > 0;
  });
  return found;
}

float DartThrower::chord_sum_if_closer(std::uint32_t s, const Eigen::Vector3d& p, float radius,
                                       double radius_unit) const {
  const float sum = radius + radius_of(s, radius_unit);
  return (domain_.domain.positions[s] - p).squaredNorm() < static_cast<double>(sum) * sum ? sum
                                                                                          : 0.0f;
}

void DartThrower::accept(std::uint32_t candidate, float radius, double radius_unit,
                         float max_radius, ThrowResult& result, bool defer) {
  if (defer) {
    deferred_->add(candidate, radius);
  } else {
    lower_clearance(candidate, radius, max_radius);
  }
  if (chord_test_ || gap_fill_) kept_.insert(candidate, domain_.domain.positions[candidate]);
  result.samples.push_back(candidate);
  if (radius < static_cast<float>(radius_unit * domain_.radius_factor[candidate])) {
    result.capped_radii.push_back({candidate, radius});
  }
}

// The crease gaps: every sharp vertex with no sample within kGapDistance D in the graph,
// widest first (by clearance; ties by index: same bytes); each one still uncovered when its
// turn comes searches the graph to D for the valid vertices, nearest first, and the first
// that passes the chord test is kept. A crease vertex's search settles a few dozen vertices.
void DartThrower::cover_crease_gaps(double radius_unit, float max_radius, ThrowResult& result) {
  const float cover = domain_.crease_cover_distance;
  if (!(cover > 0)) return;
  constexpr float kGapDistance = 0.8f;   // of D: leaves room for the points between vertices
  constexpr float kMinCapped = 0.75f;    // the adaptive fallback's radius, at least this of R(v)
  constexpr std::size_t kMaxTried = 16;  // valid vertices tried by the chord test per gap
  sorted_samples_.assign(result.samples.begin(), result.samples.end());
  std::sort(sorted_samples_.begin(), sorted_samples_.end());
  gaps_.clear();
  // One search from all samples to D finds the sharp vertices with none within D (a search
  // from each sharp vertex settled its whole disk of radius D where there was none: on CAD
  // with long creases and few samples, most of the throw's time).
  {
    std::vector<SearchSource> sources;
    sources.reserve(sorted_samples_.size());
    for (const std::uint32_t u : sorted_samples_) sources.push_back({u, 0.0f});
    search_.run(domain_.domain.graph, std::span<const SearchSource>(sources), kGapDistance * cover,
                [&](std::uint32_t, float) {
                  ++settled_;
                  return true;
                });
  }
  for (std::size_t i = 0; i < feature_candidates_; ++i) {
    const std::uint32_t v = domain_.order[i];
    if (domain_.classes[v] != VertexClass::kSharp) continue;
    if (!(search_.labels().get(v) <= kGapDistance * cover)) gaps_.push_back({clearance_[v], v});
  }
  std::sort(gaps_.begin(), gaps_.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  // A sample kept here also goes into sorted_samples_, at its place, and lowers the distance
  // to the samples kept here (`kept_near`, to D): the only ones that can be within D of a gap
  // vertex, as no sample was when the gaps were found.
  std::vector<float> kept_near(gaps_.empty() ? 0 : domain_.domain.vertex_count(),
                               std::numeric_limits<float>::infinity());
  ShortestPaths<FieldLabels> kept_search{FieldLabels(std::span<float>(kept_near))};
  // Once a sample has moved, a gap asks the graph whether a sample lies within D (its search
  // settles the whole disk when none does, as on most gaps with few samples). `landed` is the
  // distance from the samples' side to every sample there was when it was measured (the first
  // time it is asked) and every one kept or moved to since, to D by a margin: a lower bound,
  // as a move only takes samples away from elsewhere, so a gap beyond its reach has none within D
  // and skips the search (the two directions' float sums differ by rounding, far below the
  // margin).
  const float landed_reach = static_cast<float>((1.0 + kSkipMargin) * kGapDistance * cover);
  std::vector<float> landed;
  ShortestPaths<FieldLabels> landed_search{FieldLabels(std::span<float>())};
  const auto lower_landed = [&](std::span<const SearchSource> from) {
    landed_search.run(domain_.domain.graph, from, landed_reach, [&](std::uint32_t, float) {
      ++settled_;
      return true;
    });
  };
  const auto lower_landed_from = [&](std::uint32_t u) {
    if (landed.empty()) return;
    const SearchSource source{u, 0.0f};
    lower_landed(std::span<const SearchSource>(&source, 1));
  };
  move_verdicts_.clear();
  to_mover_.clear();
  mover_searched_ = 0;
  const auto keep = [&](std::uint32_t u, float radius) {
    accept(u, radius, radius_unit, max_radius, result);
    move_verdicts_.clear();
    lower_to_mover(u, max_radius);
    lower_landed_from(u);
    sorted_samples_.insert(std::upper_bound(sorted_samples_.begin(), sorted_samples_.end(), u), u);
    const SearchSource source{u, 0.0f};
    kept_search.run(domain_.domain.graph, std::span<const SearchSource>(&source, 1),
                    kGapDistance * cover, [&](std::uint32_t, float) {
                      ++settled_;
                      return true;
                    });
  };
  const std::size_t before = result.samples.size();
  const std::size_t moves_before = moves_;
  const float near = domain_.use_corner_radius_cap ? kChordNear : kGapNear;
  // The graph distance to the nearest valid vertex that can still be kept, to D by a margin
  // (the float sums of the two directions differ by rounding): a gap farther than D (1 +
  // margin) from every such vertex skips its search, which would settle its whole disk of
  // radius D and find none to keep (few samples on CAD and on long thin parts: most of the
  // throw). A valid vertex that failed the chord test here fails it for the rest of the call
  // (samples are only added, the radii fixed), until a move: it no longer counts. Measured
  // (one search, up to a pass over M_sub) each time the gaps' searches have settled as many
  // vertices as M_sub has since the last measure, or since it went stale. Keeping a sample
  // only shrinks the valid set, so the distances stay lower bounds; a move can free vertices,
  // so they go stale after one.
  std::vector<float> to_free;
  std::size_t to_free_moves = 0;
  bool to_free_was_valid = false;
  std::size_t searched = 0;  // by the gaps' searches since the last measure, or staleness
  std::vector<std::uint8_t> chord_failed;
  std::size_t chord_failed_moves = 0;
  const auto fail = [&](std::uint32_t u) {
    if (chord_failed.empty() || chord_failed_moves != moves_) {
      chord_failed.assign(domain_.domain.vertex_count(), 0);
      chord_failed_moves = moves_;
    }
    chord_failed[u] = 1;
  };
  const auto measure_to_free = [&] {
    to_free.assign(domain_.domain.vertex_count(), std::numeric_limits<float>::infinity());
    const bool failures = !chord_failed.empty() && chord_failed_moves == moves_;
    std::vector<SearchSource> sources;
    for (std::uint32_t u = 0; u < to_free.size(); ++u) {
      if (failures && chord_failed[u]) continue;
      if (clearance_[u] > radius_of(u, radius_unit)) sources.push_back({u, 0.0f});
    }
    ShortestPaths<FieldLabels> free_search{FieldLabels(std::span<float>(to_free))};
    free_search.run(domain_.domain.graph, std::span<const SearchSource>(sources),
                    static_cast<float>((1.0 + kSkipMargin) * cover), [&](std::uint32_t, float) {
                      ++settled_;
                      return true;
                    });
    to_free_moves = moves_;
  };
  for (const auto& [gap_clearance, v] : gaps_) {
    // Closed by an earlier one (a sample moved here, uniform mode, is looked for in the graph).
    if (result.samples.size() > before) {
      if (kept_near[v] <= kGapDistance * cover) continue;
      if (moves_ > moves_before) {
        if (landed.empty()) {
          landed.assign(domain_.domain.vertex_count(), std::numeric_limits<float>::infinity());
          landed_search = ShortestPaths<FieldLabels>{FieldLabels(std::span<float>(landed))};
          std::vector<SearchSource> sources;
          for (const std::uint32_t u : sorted_samples_) sources.push_back({u, 0.0f});
          lower_landed(std::span<const SearchSource>(sources));
        }
        if (landed[v] <= landed_reach && has_sample_within(v, kGapDistance * cover)) continue;
      }
    }
    bool has_to_free = !to_free.empty() && to_free_moves == moves_;
    if (!has_to_free && to_free_was_valid) searched = 0;
    if (searched >= domain_.domain.vertex_count()) {
      measure_to_free();
      searched = 0;
      has_to_free = true;
    }
    to_free_was_valid = has_to_free;
    near_free_.clear();
    if (!has_to_free || to_free[v] <= (1.0 + kSkipMargin) * cover) {
      search_.run(domain_.domain.graph, v, cover, [&](std::uint32_t u, float) {
        ++settled_;
        ++searched;
        if (clearance_[u] > radius_of(u, radius_unit)) near_free_.push_back(u);
        return near_free_.size() < kMaxTried;
      });
    }
    bool closed = false;
    for (const std::uint32_t u : near_free_) {
      const float radius = radius_of(u, radius_unit);
      if (chord_test_ && too_close_by_chord(u, radius, radius_unit, near)) {
        fail(u);
        continue;
      }
      keep(u, radius);
      closed = true;
      break;
    }
    if (closed) continue;
    if (!domain_.use_corner_radius_cap) {
      if (move_to_gap(v, radius_unit, max_radius, result)) lower_landed_from(moved_to_);
      continue;
    }
    // Adaptive mode: v itself, its radius lowered below its clearance (the disks stay apart).
    const float full = radius_of(v, radius_unit);
    const float radius = std::min(full, 0.98f * clearance_[v]);
    if (!(radius >= kMinCapped * full)) continue;
    if (chord_test_ && too_close_by_chord(v, radius, radius_unit)) continue;
    keep(v, radius);
  }
}

// Uniform mode: the gaps of up to 4 R that the front leaves where two fronts meet (or a front
// meets a corner's disk) hold no vertex free at R, and the disks must stay R; a nearby sample
// can often shift towards the gap instead. The kept samples within 0.8 D + R of v (corners
// stay; nearest first) are tried, each one's targets the sharp vertices within 0.8 D of v
// within R of it in a straight line, nearest first (crease samples stay on a crease: with
// smooth targets too, fandisk's worst pair in the reference metric fell to 0.992 of 2 R). A
// target is taken when, without the sample's old place, its disk meets no kept disk (the
// graph test and the gap samples' chord test) and every sharp vertex within 0.8 D of the old
// place still has a sample within 0.8 D: so each move covers one more vertex, uncovers none.
bool DartThrower::move_to_gap(std::uint32_t v, double radius_unit, float max_radius,
                              ThrowResult& result) {
  constexpr std::uint8_t kBlocked = 0;
  constexpr std::uint8_t kUncovers = 1;
  constexpr std::size_t kMaxMovers = 3;    // samples tried per gap
  constexpr std::size_t kMaxTargets = 12;  // targets tried per sample
  const float cover = gap_move_cover();
  const SamplingDomain& sub = domain_.domain;
  const std::uint32_t vertex_count = static_cast<std::uint32_t>(sub.vertex_count());
  if (mark_.empty()) mark_.assign(vertex_count, 0);
  // The vertices that would cover v, and the samples near it.
  // No sample that could move within reach: nothing to try (the search would settle its
  // whole disk). to_mover_ is measured once these searches have cost a pass over M_sub.
  const float reach = gap_move_reach(max_radius);
  if (to_mover_.empty() && mover_searched_ >= vertex_count) {
    to_mover_.assign(vertex_count, std::numeric_limits<float>::infinity());
    std::vector<SearchSource> sources;
    for (const std::uint32_t u : sorted_samples_) {
      if (domain_.classes[u] != VertexClass::kCorner) sources.push_back({u, 0.0f});
    }
    lower_to_mover(std::span<const SearchSource>(sources), reach);
  }
  if (!to_mover_.empty() && !(to_mover_[v] <= (1.0 + kSkipMargin) * reach)) return false;
  marked_.clear();
  std::vector<std::uint32_t> movers;
  if (movers_from_fields(v, reach, cover, kMaxMovers, movers)) {
    if (movers.empty()) return false;
    // The search would have settled all of `cover` before its last mover (or run to reach).
    search_.run(sub.graph, v, cover, [&](std::uint32_t u, float) {
      ++settled_;
      ++mover_searched_;
      mark_[u] = 1;
      marked_.push_back(u);
      return true;
    });
  } else {
    const std::size_t settled_before = settled_;
    search_.run(sub.graph, v, reach, [&](std::uint32_t u, float distance) {
      ++settled_;
      ++mover_searched_;
      if (distance <= cover) {
        mark_[u] = 1;
        marked_.push_back(u);
      }
      if (u != v && domain_.classes[u] != VertexClass::kCorner &&
          std::binary_search(sorted_samples_.begin(), sorted_samples_.end(), u)) {
        movers.push_back(u);
      }
      return movers.size() < kMaxMovers;
    });
    // Expensive (few samples, wide disks): the fields of the samples that could move here.
    build_fields_near(v, settled_ - settled_before, [&](std::uint32_t w) {
      return domain_.classes[w] == VertexClass::kCorner ? -1.0f : reach;
    });
  }
  const auto unmark = [&] {
    for (const std::uint32_t u : marked_) mark_[u] = 0;
  };
  std::vector<std::pair<float, std::uint32_t>> targets;
  std::vector<std::uint32_t> watched;   // sharp vertices the mover covers
  std::vector<std::uint32_t> covering;  // vertices within `cover` of a target, sorted
  for (const std::uint32_t s : movers) {
    const float radius = radius_of(s, radius_unit);  // the move's reach, in a straight line
    targets.clear();
    const Eigen::Vector3d& from = sub.positions[s];
    for (const std::uint32_t u : marked_) {
      if (domain_.classes[u] != VertexClass::kSharp) continue;
      const double chord = (sub.positions[u] - from).norm();
      if (chord <= radius) targets.push_back({static_cast<float>(chord), u});
    }
    if (targets.empty()) continue;
    std::sort(targets.begin(), targets.end());  // ties by index: same bytes
    if (targets.size() > kMaxTargets) targets.resize(kMaxTargets);
    bool has_watched = false;  // found when a target first needs them
    // Without s while its replacement is looked for.
    const auto at = std::lower_bound(sorted_samples_.begin(), sorted_samples_.end(), s);
    sorted_samples_.erase(at);
    bool moved = false;
    for (const auto& [key, u] : targets) {
      const float own = radius_of(u, radius_unit);
      // Blocked by a disk other than s's: its clearance's owner (O(1); an owner left stale by
      // a move only skips a target).
      if (chord_test_ && !(clearance_[u] > own) && owner_[u] != s) continue;
      // Known from an earlier gap: the samples and the clearances have not changed since.
      const std::uint64_t pair = static_cast<std::uint64_t>(s) << 32 | u;
      if (const auto known = move_verdicts_.find(pair); known != move_verdicts_.end()) {
        if (known->second == kBlocked) continue;
        break;
      }
      const Eigen::Vector3d& p = sub.positions[u];
      bool valid = true;
      if (const std::optional<bool> blocked = gap_disk_blocked(u, own, radius_unit)) {
        valid = !*blocked;
      } else {
        const std::size_t settled_before = settled_;
        search_.run(sub.graph, u, kGapNear * (own + max_radius),
                    [&](std::uint32_t w, float distance) {
                      ++settled_;
                      if (!std::binary_search(sorted_samples_.begin(), sorted_samples_.end(), w))
                        return true;
                      const float sum = own + radius_of(w, radius_unit);
                      if (distance <= sum) valid = false;
                      if (chord_test_ && distance <= kGapNear * sum &&
                          (sub.positions[w] - p).squaredNorm() < static_cast<double>(sum) * sum) {
                        valid = false;
                      }
                      return valid;
                    });
        // Expensive (few samples, wide disks): the fields of the samples near u, for the
        // next targets.
        build_fields_near(u, settled_ - settled_before, [&](std::uint32_t w) {
          return static_cast<float>(kGapNear * (own + radius_of(w, radius_unit)));
        });
      }
      if (!valid) {
        move_verdicts_.emplace(pair, kBlocked);
        continue;
      }
      if (!has_watched) {
        watched.clear();
        search_.run(sub.graph, s, cover, [&](std::uint32_t w, float) {
          ++settled_;
          if (domain_.classes[w] == VertexClass::kSharp) watched.push_back(w);
          return true;
        });
        has_watched = true;
      }
      covering.clear();
      search_.run(sub.graph, u, cover, [&](std::uint32_t w, float) {
        ++settled_;
        covering.push_back(w);
        return true;
      });
      std::sort(covering.begin(), covering.end());
      bool kept = true;
      for (const std::uint32_t w : watched) {
        if (std::binary_search(covering.begin(), covering.end(), w)) continue;
        if (!has_sample_within(w, cover)) {
          kept = false;
          break;
        }
      }
      if (!kept) {  // a farther target moves s farther from what it covers
        move_verdicts_.emplace(pair, kUncovers);
        break;
      }
      unmark();
      sorted_samples_.insert(std::upper_bound(sorted_samples_.begin(), sorted_samples_.end(), s),
                             s);
      move_sample(s, u, radius_unit, max_radius, result);
      move_verdicts_.clear();
      lower_to_mover(u, max_radius);
      moved = true;
      break;
    }
    if (moved) return true;
    sorted_samples_.insert(std::upper_bound(sorted_samples_.begin(), sorted_samples_.end(), s), s);
  }
  unmark();
  return false;
}

// The graph distance from every vertex to the nearest sample a gap move could take (any but a
// corner), to move_to_gap's reach by a margin: lowered from `from` (all such samples when
// measured, then each one kept or moved). A sample moved away leaves it a lower bound.
void DartThrower::lower_to_mover(std::span<const SearchSource> from, float reach) {
  ShortestPaths<FieldLabels> search{FieldLabels(std::span<float>(to_mover_))};
  search.run(domain_.domain.graph, from, static_cast<float>((1.0 + kSkipMargin) * reach),
             [&](std::uint32_t, float) {
               ++settled_;
               return true;
             });
}

// A sample kept or moved to u: to_mover_ (when measured) lowered from it.
void DartThrower::lower_to_mover(std::uint32_t u, float max_radius) {
  if (to_mover_.empty() || domain_.classes[u] == VertexClass::kCorner) return;
  const SearchSource source{u, 0.0f};
  lower_to_mover(std::span<const SearchSource>(&source, 1), gap_move_reach(max_radius));
}

float DartThrower::gap_move_cover() const { return 0.8f * domain_.crease_cover_distance; }

float DartThrower::gap_move_reach(float max_radius) const { return gap_move_cover() + max_radius; }

// Few samples: move_to_gap's movers for gap v (the samples but corners within `reach` in the
// graph, nearest first, at most `most`) read from the samples' distance fields, when they
// settle them clearly: every distance clear of `reach` and of its neighbours by the fields'
// margin, and a last mover, when there are `most`, clearly beyond `cover` (so the search to
// it would have settled all of `cover` first). False where they do not (or a field is
// missing).
bool DartThrower::movers_from_fields(std::uint32_t v, float reach, float cover, std::size_t most,
                                     std::vector<std::uint32_t>& movers) const {
  if (sorted_samples_.size() > DistanceFields::kMaxFields) return false;
  constexpr double kMargin = DistanceFields::kMargin;
  if (!(fields_.reach() >= (1.0 + kMargin) * reach)) return false;
  const Eigen::Vector3d& p = domain_.domain.positions[v];
  std::vector<std::pair<float, std::uint32_t>> within;
  for (const std::uint32_t w : sorted_samples_) {
    if (w == v || domain_.classes[w] == VertexClass::kCorner) continue;
    if ((domain_.domain.positions[w] - p).norm() > (1.0 + kMargin) * reach) continue;
    if (!fields_.has(w)) return false;
    const float distance = fields_.distance(w, v);
    if (distance > (1.0 + kMargin) * reach) continue;
    if (!(distance < (1.0 - kMargin) * reach)) return false;
    within.push_back({distance, w});
  }
  std::sort(within.begin(), within.end());
  for (std::size_t k = 1; k < within.size(); ++k) {
    if (!(within[k].first > (1.0 + kMargin) * within[k - 1].first)) return false;
  }
  if (within.size() >= most) {
    if (!(within[most - 1].first > (1.0 + kMargin) * cover)) return false;
    within.resize(most);
  }
  movers.clear();
  for (const auto& [distance, w] : within) movers.push_back(w);
  return true;
}

// The clearance that `from` may have set lies within R(from) + the search reach of it: that
// region is reset and lowered again from its border (the values beside it, which `from`
// never set) and from the samples in it; then `to` is accepted. The chord test's owner of
// the values lowered from the border is unknown: it is set to `from`, no longer kept, so the
// test searches the graph there (exact, only slower).
void DartThrower::move_sample(std::uint32_t from, std::uint32_t to, double radius_unit,
                              float max_radius, ThrowResult& result) {
  ++moves_;
  moved_to_ = to;
  const SamplingDomain& sub = domain_.domain;
  const float reach = in_feature_phase_ ? kFrontReach * max_radius : max_radius;
  if (chord_test_ || gap_fill_) kept_.erase(from, sub.positions[from]);
  sorted_samples_.erase(std::lower_bound(sorted_samples_.begin(), sorted_samples_.end(), from));
  *std::find(result.samples.begin(), result.samples.end(), from) = to;
  marked_.clear();
  std::vector<std::uint32_t> inside;  // samples in the region
  search_.run(sub.graph, from, radius_of(from, radius_unit) + reach, [&](std::uint32_t u, float) {
    ++settled_;
    mark_[u] = 1;
    marked_.push_back(u);
    if (u != from && std::binary_search(sorted_samples_.begin(), sorted_samples_.end(), u)) {
      inside.push_back(u);
    }
    return true;
  });
  std::vector<SearchSource> border;
  const SurfaceGraph& graph = sub.graph;
  for (const std::uint32_t u : marked_) {
    for (std::uint32_t e = graph.offsets[u]; e < graph.offsets[u + 1]; ++e) {
      const std::uint32_t w = graph.neighbors[e];
      if (!mark_[w] && std::isfinite(clearance_[w])) {
        border.push_back({u, clearance_[w] + graph.lengths[e]});
      }
    }
  }
  for (const std::uint32_t u : marked_) {
    clearance_[u] = std::numeric_limits<float>::infinity();
    mark_[u] = 0;
  }
  lower_.run(graph, std::span<const SearchSource>(border), reach, [&](std::uint32_t u, float) {
    ++settled_;
    if (chord_test_) owner_[u] = from;
    return true;
  });
  for (const std::uint32_t t : inside) lower_clearance(t, radius_of(t, radius_unit), max_radius);
  lower_clearance(to, radius_of(to, radius_unit), max_radius);
  if (chord_test_ || gap_fill_) kept_.insert(to, sub.positions[to]);
  sorted_samples_.insert(std::upper_bound(sorted_samples_.begin(), sorted_samples_.end(), to), to);
}

bool DartThrower::has_sample_within(std::uint32_t v, float distance) {
  bool found = false;
  search_.run(domain_.domain.graph, v, distance, [&](std::uint32_t u, float) {
    ++settled_;
    found = std::binary_search(sorted_samples_.begin(), sorted_samples_.end(), u);
    return !found;
  });
  return found;
}

std::size_t DartThrower::corner_cap_of(std::uint32_t corner) const {
  const auto found = std::lower_bound(
      corner_caps_.begin(), corner_caps_.end(), corner,
      [](const std::pair<std::uint32_t, float>& cap, std::uint32_t v) { return cap.first < v; });
  return found != corner_caps_.end() && found->first == corner
             ? static_cast<std::size_t>(found - corner_caps_.begin())
             : corner_caps_.size();
}

float DartThrower::radius_of(std::uint32_t v, double radius_unit) const {
  const auto radius = static_cast<float>(radius_unit * domain_.radius_factor[v]);
  if (!domain_.use_corner_radius_cap) return radius;
  if (domain_.classes[v] == VertexClass::kSharp && domain_.crease_cover_distance > 0) {
    return std::min(radius, kCreaseRadiusCap * domain_.crease_cover_distance);
  }
  if (domain_.classes[v] != VertexClass::kCorner) return radius;
  const std::size_t capped = corner_cap_of(v);
  return capped == corner_caps_.size() ? radius : std::min(radius, corner_caps_[capped].second);
}

// One search per corner, to 2 R: the corners are few, and M_sub's corner-class vertices are
// the input's corner vertices, each alone.
void DartThrower::cap_corner_radii(double radius_unit) {
  for (auto& [c, cap] : corner_caps_) {
    const auto reach = static_cast<float>(2.0 * radius_unit * domain_.radius_factor[c]);
    float nearest = std::numeric_limits<float>::infinity();
    search_.run(domain_.domain.graph, c, reach, [&](std::uint32_t vertex, float distance) {
      ++settled_;
      if (vertex != c && domain_.classes[vertex] == VertexClass::kCorner) {
        nearest = distance;
        return false;
      }
      return true;
    });
    // Not below 0.3 R: two corners closer than about 0.6 R (0.2 d_max) may still block each
    // other, and the one kept lies that close to the other.
    const float floor = 0.3f * static_cast<float>(radius_unit * domain_.radius_factor[c]);
    cap = std::isfinite(nearest) ? std::max(floor, 0.499f * nearest)
                                 : std::numeric_limits<float>::infinity();
  }
}

void DartThrower::lower_clearance(std::uint32_t sample, float radius, float max_radius) {
  const SearchSource seed{sample, -radius};
  // While features are thrown, the search reaches past max_radius, so that the crease
  // vertices just outside the disks (the front) get their clearance.
  const float reach = in_feature_phase_ ? kFrontReach * max_radius : max_radius;
  lower_.run(domain_.domain.graph, std::span<const SearchSource>(&seed, 1), reach,
             [&](std::uint32_t vertex, float value) {
               // Every vertex this run lowers is settled by it: it owns the new value.
               ++settled_;
               if (chord_test_) owner_[vertex] = sample;
               if (in_feature_phase_ && domain_.classes[vertex] == VertexClass::kSharp &&
                   !tried_[vertex] && value > front_radius_) {
                 front_.push({value, vertex});
               }
               return true;
             });
}

// The crease front: the untried sharp vertex with the smallest clearance above its radius,
// the one just outside the disks kept so far; when there is none, the next untried one in
// the walk order (throw_order.h) starts a new front. Stale entries (the clearance has dropped
// since) are skipped; ties by index (same bytes).
void DartThrower::walk_crease_front(double radius_unit, float max_radius, ThrowResult& result) {
  std::size_t next = first_sharp_;
  while (true) {
    std::uint32_t candidate = 0;
    bool found = false;
    while (!front_.empty()) {
      const auto [value, v] = front_.top();
      front_.pop();
      if (tried_[v] || value != clearance_[v]) continue;
      candidate = v;
      found = true;
      break;
    }
    while (!found && next < feature_candidates_) {
      const std::uint32_t v = domain_.order[next++];
      if (domain_.classes[v] == VertexClass::kSharp && !tried_[v]) {
        candidate = v;
        found = true;
      }
    }
    if (!found) break;
    tried_[candidate] = 1;
    const float radius = radius_of(candidate, radius_unit);
    if (!(clearance_[candidate] > radius)) continue;
    if (chord_test_ && too_close_by_chord(candidate, radius, radius_unit)) continue;
    accept(candidate, radius, radius_unit, max_radius, result);
  }
}

// The chord test: a kept sample s closer to the candidate c in a straight line than
// R(s) + R(c), which the graph reaches from c within graph_bound (R(s) + R(c)), rejects c. The
// chord never exceeds the geodesic, so this catches the pairs whose graph distance
// overestimates a geodesic below R(s) + R(c); the graph bound keeps samples on the far
// side of a thin wall or fold apart from this test.
bool DartThrower::too_close_by_chord(std::uint32_t candidate, float radius, double radius_unit,
                                     float graph_bound) {
  const std::size_t before = settled_;
  const bool near = chord_near(candidate, radius, radius_unit, graph_bound, search_.labels(),
                               chord_search_, close_, settled_);
  build_chord_fields(candidate, radius, radius_unit, graph_bound, settled_ - before);
  return near;
}

void DartThrower::build_chord_fields(std::uint32_t candidate, float radius, double radius_unit,
                                     float graph_bound, std::size_t expanded) {
  if (!fields_.expensive_search(expanded)) return;
  chord_targets(candidate, radius, radius_unit, graph_bound, close_);
  build_fields(close_);
}

template <class ReachOf>
void DartThrower::build_fields_near(std::uint32_t at, std::size_t expanded, ReachOf reach_of) {
  if (sorted_samples_.size() > DistanceFields::kMaxFields || !fields_.expensive_search(expanded)) {
    return;
  }
  const Eigen::Vector3d& p = domain_.domain.positions[at];
  close_.clear();
  for (const std::uint32_t w : sorted_samples_) {
    const float reach = reach_of(w);
    if (!(reach >= 0.0f)) continue;
    if ((domain_.domain.positions[w] - p).norm() <= (1.0 + kSkipMargin) * reach) {
      close_.push_back({w, reach});
    }
  }
  build_fields(close_);
}

void DartThrower::build_fields(std::span<const std::pair<std::uint32_t, float>> targets) {
  settled_ += fields_.build_missing(domain_.domain.graph, targets, [&](std::uint32_t s) {
    if (deferred_) window_kept_.insert(s, domain_.domain.positions[s]);
  });
}

// Few samples (at most as many as there can be fields): whether a disk of radius `own` at u
// meets a kept one by move_to_gap's rule (within R + R(w) in the graph, or 1.05 of it where
// also that close in a straight line), decided from the samples' straight-line distances
// (the graph's are no shorter) and their distance fields where clear; empty where neither is.
std::optional<bool> DartThrower::gap_disk_blocked(std::uint32_t u, float own,
                                                  double radius_unit) const {
  if (sorted_samples_.size() > DistanceFields::kMaxFields) return std::nullopt;
  const Eigen::Vector3d& p = domain_.domain.positions[u];
  const SearchSource from{u, 0.0f};
  for (const std::uint32_t w : sorted_samples_) {
    const float sum = own + radius_of(w, radius_unit);
    const double chord_squared = (domain_.domain.positions[w] - p).squaredNorm();
    const float bound =
        chord_test_ && chord_squared < static_cast<double>(sum) * sum ? kGapNear * sum : sum;
    const double clear = (1.0 + DistanceFields::kMargin) * bound;
    if (chord_squared > clear * clear) continue;
    switch (fields_.decide(w, bound, std::span<const SearchSource>(&from, 1))) {
      case DistanceFields::Verdict::kWithin: return true;
      case DistanceFields::Verdict::kBeyond: continue;
      case DistanceFields::Verdict::kUnknown: return std::nullopt;
    }
  }
  return false;
}

std::optional<bool> DartThrower::chord_targets(
    std::uint32_t candidate, float radius, double radius_unit, float graph_bound,
    std::vector<std::pair<std::uint32_t, float>>& close) const {
  const Eigen::Vector3d& p = domain_.domain.positions[candidate];
  close.clear();
  // Capped corners keep apart by their graph distance alone: the cap already halves it.
  const bool capped_corner =
      domain_.use_corner_radius_cap && domain_.classes[candidate] == VertexClass::kCorner;
  kept_.around(p, [&](std::uint32_t s) {  // during the vertex pass: vertices only
    if (capped_corner && domain_.classes[s] == VertexClass::kCorner) return;
    if (const float sum = chord_sum_if_closer(s, p, radius, radius_unit); sum > 0) {
      close.push_back({s, sum});
    }
  });
  if (close.empty()) return false;
  // The sample that sets the candidate's clearance is at graph distance clearance + R(s)
  // exactly (below max_radius the clearance is exact): no search needed for it.
  const float clearance = clearance_[candidate];
  if (std::isfinite(clearance)) {
    const std::uint32_t owner = owner_[candidate];
    for (std::size_t k = 0; k < close.size(); ++k) {
      if (close[k].first != owner) continue;
      const float distance = clearance + radius_of(owner, radius_unit);
      if (distance <= graph_bound * close[k].second) return true;
      close.erase(close.begin() + static_cast<std::ptrdiff_t>(k));
      break;
    }
    if (close.empty()) return false;
  }
  for (auto& entry : close) entry.second = graph_bound * entry.second;
  return std::nullopt;
}

bool DartThrower::chord_near(std::uint32_t candidate, float radius, double radius_unit,
                             float graph_bound, StampedLabels& labels, TargetSearch& search,
                             std::vector<std::pair<std::uint32_t, float>>& close,
                             std::size_t& settled) const {
  if (const std::optional<bool> decided =
          chord_targets(candidate, radius, radius_unit, graph_bound, close)) {
    return *decided;
  }
  // The search toward the close samples (target_search.h: the answer of a Dijkstra run to the
  // largest bound, without settling its whole disk), or their fields where they are clear.
  const SearchSource source{candidate, 0.0f};
  return search.any_within(labels, domain_.domain.graph,
                           std::span<const Eigen::Vector3d>(domain_.domain.positions),
                           std::span<const SearchSource>(&source, 1), close, settled, &fields_);
}

}  // namespace bluedart::core::detail
