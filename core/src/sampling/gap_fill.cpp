#include "sampling/gap_fill.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Geometry>

#include "common/random.h"
#include "domain/barycentric.h"

namespace bluedart::core::detail {
namespace {

constexpr int kMaxTrials = GapFillDomain::kUniformTrials;
// A kept sample on another sheet (normals more than 120 degrees apart: a thin wall or a fold)
// blocks by chord only within this many times R(s) + R(p) in the graph (the dart thrower's
// chord test bound). Across a crease of up to 120 degrees the chord is at least half the
// geodesic, and a graph search per such trial cost the fill a third more on bunny.
constexpr float kSameSheet = -0.5f;
constexpr float kGraphBound = 1.5f;
// The face scan's cheap first test takes a face's longest side (its intrinsic length) this
// much longer than any corner's distance to the others (their straight lines): the two agree
// to rounding, so the test rejects only faces the full bound rejects too.
constexpr float kSideSlack = 1.001f;
// A candidate face whose corner disks cover it is marked by this bit of its index: none of its
// trial points can reach the radius, so its visit only advances the random draws.
constexpr std::uint32_t kCoveredBit = 0x80000000u;
// The far-side test's per-face bounds (GapFill::run): a trial point's distance to a corner is
// at most the corner's farthest side, by float rounding; this slack covers that.
constexpr double kStartSlack = 1e-5;
constexpr std::uint8_t kUndecided = 2;

}  // namespace

bool corner_disks_cover(const std::array<const Eigen::Vector3d*, 3>& corner,
                        const std::array<double, 3>& short_of) {
  std::array<bool, 3> active{};
  double largest = 0;
  for (int k = 0; k < 3; ++k) {
    active[k] = short_of[k] > 0;
    if (active[k]) largest = std::max(largest, short_of[k] * short_of[k]);
  }
  if (!(largest > 0)) return false;
  const double margin = 1e-6 * largest;
  auto lowest_power = [&](const Eigen::Vector3d& p) {
    double lowest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      if (active[k]) {
        lowest = std::min(lowest, (p - *corner[k]).squaredNorm() - short_of[k] * short_of[k]);
      }
    }
    return lowest;
  };
  // power[k][v]: disk k's power distance at corner v.
  std::array<std::array<double, 3>, 3> power{};
  for (int k = 0; k < 3; ++k) {
    for (int v = 0; v < 3; ++v) {
      power[k][v] = (*corner[v] - *corner[k]).squaredNorm() - short_of[k] * short_of[k];
    }
  }
  for (int v = 0; v < 3; ++v) {
    if (!(lowest_power(*corner[v]) < -margin)) return false;
  }
  for (int k = 0; k < 3; ++k) {
    for (int j = k + 1; j < 3; ++j) {
      if (!active[k] || !active[j]) continue;
      for (int u = 0; u < 3; ++u) {  // side u -> u + 1
        const int w = (u + 1) % 3;
        const double at_u = power[k][u] - power[j][u];  // linear along the side
        const double at_w = power[k][w] - power[j][w];
        if ((at_u > 0) == (at_w > 0) && at_u != 0 && at_w != 0) continue;
        if (at_u == at_w) continue;
        const double t = std::clamp(at_u / (at_u - at_w), 0.0, 1.0);
        const Eigen::Vector3d p = *corner[u] + t * (*corner[w] - *corner[u]);
        if (!(lowest_power(p) < -margin)) return false;
      }
    }
  }
  if (active[0] && active[1] && active[2]) {
    // Barycentric weights l with sum 1 and equal power distances: the differences to disk 0's
    // are affine, sum_v l_v (power[k][v] - power[0][v]) = 0 for k = 1, 2.
    const Eigen::Vector3d row1(power[1][0] - power[0][0], power[1][1] - power[0][1],
                               power[1][2] - power[0][2]);
    const Eigen::Vector3d row2(power[2][0] - power[0][0], power[2][1] - power[0][1],
                               power[2][2] - power[0][2]);
    // l is parallel to row1 x row2 (orthogonal to both), scaled to sum 1.
    const Eigen::Vector3d direction = row1.cross(row2);
    const double sum = direction.sum();
    if (!(std::abs(sum) > 1e-12 * row1.norm() * row2.norm())) return false;  // a sliver
    const Eigen::Vector3d weights = direction / sum;
    if (weights.minCoeff() >= 0) {
      const Eigen::Vector3d p =
          weights[0] * *corner[0] + weights[1] * *corner[1] + weights[2] * *corner[2];
      if (!(lowest_power(p) < -margin)) return false;
    }
  }
  return true;
}

GapFill::GapFill(const GapFillDomain& domain, std::uint64_t seed)
    : domain_(domain), seed_(seed), far_labels_(domain.positions.size()) {
  for (const float factor : domain.radius_factor) min_factor_ = std::min(min_factor_, factor);
}

// The clearance grows by at most the distance moved, so a point of face f can be free only
// when, for every corner v, clearance(v) plus the longer of v's sides reaches the radius. The
// faces that pass this test (and have a smooth corner) are visited in random order. Each draws
// its trial points (GapFillDomain::trials) and bounds each one's clearance by min over the
// corners v of clearance(v) + |p - v|; the trials whose bound reaches the radius and that no
// kept disk of the face's sheet near its centroid blocks by chord are checked in full, the
// highest bound first, and the first that clears every kept disk becomes a sample. Its radius
// factor is the mean of the face's smooth corners'. Where the disks of radius
// radius - clearance(v) around the corners cover the face, no trial can pass the bound: the
// scan marks such faces (corner_disks_cover) and their visit only draws their trial points'
// numbers, so the samples are the same as when each trial was tested.
bool GapFill::run(double radius_unit, std::span<const float> clearance, PointGrid& kept,
                  std::vector<std::uint32_t>& samples, std::vector<FillPoint>& fills,
                  const std::function<bool(double)>& keep_going, DistanceFields& fields) {
  far_side_vertices_ = 0;
  memo_face_ = std::numeric_limits<std::uint32_t>::max();
  const auto vertex_count = static_cast<std::uint32_t>(domain_.positions.size());
  const auto& faces = domain_.planar_faces;
  auto position_of = [&](std::uint32_t id) -> const Eigen::Vector3d& {
    return id < vertex_count ? domain_.positions[id] : fills[id - vertex_count].position;
  };
  auto factor_of = [&](std::uint32_t id) {
    return id < vertex_count ? domain_.radius_factor[id] : fills[id - vertex_count].radius_factor;
  };
  auto normal_of = [&](std::uint32_t id) -> Eigen::Vector3d {
    const FaceIndex face =
        id < vertex_count ? domain_.location[id].face : fills[id - vertex_count].location.face;
    return face_normal(domain_.input, face);
  };
  auto anchor_of = [&](std::uint32_t id) {
    return id < vertex_count ? id : fills[id - vertex_count].anchor;
  };
  // Whether p (in face f, normal `normal`) clears every kept disk: |s - p| >= R(s) + radius
  // for the kept samples s near p (every disk that can reach a disk of this radius at p lies
  // in the cells around it), but for those on another sheet that the graph, from f's corners,
  // does not reach within kGraphBound (R(s) + radius).
  auto clears = [&](const Eigen::Vector3d& p, float radius, std::uint32_t f,
                    const Eigen::Vector3d& normal) {
    bool blocked = false;
    across_.clear();
    kept.around(p, [&](std::uint32_t s) {
      if (blocked) return;
      const float sum = static_cast<float>(radius_unit * factor_of(s)) + radius;
      if (!((position_of(s) - p).squaredNorm() < static_cast<double>(sum) * sum)) return;
      if (normal.dot(normal_of(s)) >= kSameSheet) {
        blocked = true;
      } else {
        across_.push_back({s, sum});
      }
    });
    if (blocked || across_.empty()) return !blocked;
    std::array<SearchSource, 3> sources;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = domain_.planar_faces[f][k];
      sources[k] = {v, static_cast<float>((domain_.positions[v] - p).norm())};
    }
    for (auto& [s, sum] : across_) {
      // Found through its anchor vertex, up to its offset from it.
      sum = kGraphBound * sum +
            static_cast<float>((position_of(s) - domain_.positions[anchor_of(s)]).norm());
      s = anchor_of(s);
    }
    // The searches below ask whether some target lies within its bound of the sources; a
    // target's bound depends on the face only (its fill radius), not on the trial point.
    auto search = [&](std::span<const SearchSource> from,
                      std::span<const std::pair<std::uint32_t, float>> targets) {
      std::size_t expanded = 0;
      const bool near = far_search_.any_within(far_labels_, domain_.graph, domain_.positions, from,
                                               targets, expanded, &fields);
      if (fields.expensive_search(expanded)) {
        expanded += fields.build_missing(domain_.graph, targets, [](std::uint32_t) {});
      }
      far_side_vertices_ += expanded;
      return near;
    };
    // From a face's second searched trial on, per target, once: a path within the bound from
    // the corners started at their farthest corner's distance (at least any trial point's,
    // rounding included) is one for every trial point; none from the corners started at 0 is
    // none for any (float sums grow with their start). Only the targets neither decides are
    // searched per trial, so every answer is the per-trial search's. (A face searched once, as
    // most are, costs what it did.)
    if (memo_face_ != f) {
      memo_face_ = f;
      memo_.clear();
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = domain_.planar_faces[f][k];
        double farthest = 0;
        for (const std::uint32_t w : domain_.planar_faces[f]) {
          farthest = std::max(farthest, (domain_.positions[w] - domain_.positions[v]).norm());
        }
        memo_start_[k] = static_cast<float>(farthest * (1 + kStartSlack));
      }
      return !search(std::span<const SearchSource>(sources), across_);
    }
    undecided_.clear();
    for (const auto& target : across_) {
      auto known = std::find_if(memo_.begin(), memo_.end(),
                                [&](const FaceVerdict& entry) { return entry.target == target; });
      if (known == memo_.end()) {
        const std::span<const std::pair<std::uint32_t, float>> one(&target, 1);
        std::array<SearchSource, 3> from;
        for (int k = 0; k < 3; ++k) from[k] = {domain_.planar_faces[f][k], memo_start_[k]};
        std::uint8_t verdict = kUndecided;
        if (search(from, one)) {
          verdict = 1;
        } else {
          for (SearchSource& source : from) source.distance = 0;
          if (!search(from, one)) verdict = 0;
        }
        known = memo_.insert(memo_.end(), FaceVerdict{target, verdict});
      }
      if (known->verdict == 1) return false;
      if (known->verdict == kUndecided) undecided_.push_back(target);
    }
    if (undecided_.empty()) return true;
    return !search(std::span<const SearchSource>(sources), undecided_);
  };

  // A face's fill radius: R at the mean factor of its smooth corners.
  auto fill_factor = [&](const std::array<std::uint32_t, 3>& corners) {
    float factor_sum = 0;
    int smooth_corners = 0;
    for (const std::uint32_t v : corners) {
      if (domain_.classes[v] != VertexClass::kSmooth) continue;
      factor_sum += domain_.radius_factor[v];
      ++smooth_corners;
    }
    return factor_sum / static_cast<float>(smooth_corners);
  };
  auto corners_of = [&](const std::array<std::uint32_t, 3>& corners) {
    return std::array<const Eigen::Vector3d*, 3>{&domain_.positions[corners[0]],
                                                 &domain_.positions[corners[1]],
                                                 &domain_.positions[corners[2]]};
  };
  // How far each corner's clearance falls short of `radius`.
  auto shortfalls = [&](const std::array<std::uint32_t, 3>& corners, float radius) {
    std::array<double, 3> short_of{};
    for (int k = 0; k < 3; ++k) short_of[k] = static_cast<double>(radius) - clearance[corners[k]];
    return short_of;
  };
  const int trial_total = std::clamp(domain_.trials, 1, kMaxTrials);
  const bool can_mark = faces.size() < kCoveredBit;
  const auto lowest_radius = static_cast<float>(radius_unit * min_factor_);

  candidates_.clear();
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    // First, cheaply: no corner may lie deeper than the face's longest side inside a disk (most
    // faces have one).
    const auto& corners = faces[f];
    const float nearest =
        std::min({clearance[corners[0]], clearance[corners[1]], clearance[corners[2]]});
    if (nearest + kSideSlack * domain_.planar_face_longest_side[f] < lowest_radius) continue;
    // A point's clearance is at most min over the corners v of clearance(v) + |p - v|, and
    // |p - v| at most the longer of v's two sides (with kTrials: the longest side, as the
    // adaptive mode's samples always had).
    float bound = std::numeric_limits<float>::infinity();
    float radius = std::numeric_limits<float>::infinity();
    bool smooth = false;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = corners[k];
      radius = std::min(radius, static_cast<float>(radius_unit * domain_.radius_factor[v]));
      smooth = smooth || domain_.classes[v] == VertexClass::kSmooth;
      if (!(clearance[v] + domain_.planar_face_longest_side[f] < bound)) continue;
      if (domain_.trials <= GapFillDomain::kTrials) {
        bound = clearance[v] + domain_.planar_face_longest_side[f];
        continue;
      }
      const Eigen::Vector3d& at = domain_.positions[v];
      const double farthest = std::max((domain_.positions[corners[(k + 1) % 3]] - at).norm(),
                                       (domain_.positions[corners[(k + 2) % 3]] - at).norm());
      bound = std::min(bound, clearance[v] + static_cast<float>(farthest));
    }
    if (!(smooth && bound >= radius)) continue;
    // Its trial points' first test, for the whole face: marked when the corners' disks of
    // their shortfalls cover it (most candidates).
    const auto fill_radius = static_cast<float>(radius_unit * fill_factor(corners));
    const bool covered =
        can_mark && corner_disks_cover(corners_of(corners), shortfalls(corners, fill_radius));
    candidates_.push_back(covered ? f | kCoveredBit : f);
  }
  RandomEngine random(seed_);
  shuffle(std::span<std::uint32_t>(candidates_), random);
  constexpr std::size_t kReportEvery = 4096;
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    if (i % kReportEvery == 0 && keep_going &&
        !keep_going(static_cast<double>(i) / static_cast<double>(candidates_.size()))) {
      return false;
    }
    if (candidates_[i] & kCoveredBit) {  // no trial can pass: only its draws
      random.discard(2 * static_cast<unsigned long long>(trial_total - 1));
      continue;
    }
    const std::uint32_t f = candidates_[i];
    const auto& corners = faces[f];
    const float factor = fill_factor(corners);
    const float radius = static_cast<float>(radius_unit * factor);
    const std::array<const Eigen::Vector3d*, 3> corner = corners_of(corners);
    const std::array<double, 3> short_of = shortfalls(corners, radius);
    auto point_at = [&](const Eigen::Vector3d& w) -> Eigen::Vector3d {
      return w[0] * *corner[0] + w[1] * *corner[1] + w[2] * *corner[2];
    };
    // The kept samples on the face's sheet near it, once per face: a trial that one of them
    // blocks by chord is dropped before the full test (clears).
    Eigen::Vector3d normal;
    near_.clear();
    bool gathered = false;
    std::array<std::pair<float, Eigen::Vector3d>, kMaxTrials> trials;  // (bound, weights)
    std::size_t trial_count = 0;
    for (int trial = 0; trial < trial_total; ++trial) {
      Eigen::Vector3d weights(1.0 / 3, 1.0 / 3, 1.0 / 3);
      if (trial > 0) {  // uniform on the triangle
        const double r1 = std::sqrt(unit_draw(random));
        const double r2 = unit_draw(random);
        weights = {1 - r1, r1 * (1 - r2), r1 * r2};
      }
      const Eigen::Vector3d p = point_at(weights);
      // clearance(v) + |p - v| >= radius for every corner v, by squares first (most trials
      // fail it).
      bool reaches = true;
      for (int k = 0; k < 3 && reaches; ++k) {
        reaches = short_of[k] <= 0 || (p - *corner[k]).squaredNorm() >= short_of[k] * short_of[k];
      }
      if (!reaches) continue;
      float bound = std::numeric_limits<float>::infinity();
      for (int k = 0; k < 3; ++k) {
        bound =
            std::min(bound, clearance[corners[k]] + static_cast<float>((p - *corner[k]).norm()));
      }
      if (!(bound >= radius)) continue;
      if (!gathered) {
        gathered = true;
        normal = face_normal(domain_.input, domain_.planar_face_input[f]);
        // Only a sample within its sum of radii plus the longest side of the centroid can
        // block a point of the face.
        const Eigen::Vector3d centroid = point_at(Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3));
        const double side = domain_.planar_face_longest_side[f];
        kept.around(centroid, [&](std::uint32_t s) {
          const double sum = radius_unit * factor_of(s) + radius;
          if (!((position_of(s) - centroid).squaredNorm() < (sum + side) * (sum + side))) return;
          if (normal.dot(normal_of(s)) < kSameSheet) return;
          near_.push_back({position_of(s), sum * sum});
        });
      }
      bool blocked = false;
      for (const auto& [at, sum_squared] : near_) {
        if ((at - p).squaredNorm() < sum_squared) {
          blocked = true;
          break;
        }
      }
      if (!blocked) trials[trial_count++] = {bound, weights};
    }
    for (std::size_t t = 1; t < trial_count; ++t) {  // insertion sort, highest bound first
      for (std::size_t u = t; u > 0 && trials[u].first > trials[u - 1].first; --u) {
        std::swap(trials[u], trials[u - 1]);
      }
    }
    if (trial_count == 0) continue;
    const Eigen::Vector3d* chosen = nullptr;
    for (std::size_t t = 0; t < trial_count && !chosen; ++t) {
      if (clears(point_at(trials[t].second), radius, f, normal)) chosen = &trials[t].second;
    }
    if (!chosen) continue;
    FillPoint point;
    point.position = point_at(*chosen);
    point.radius_factor = factor;
    point.anchor = corners[0];
    for (int k = 1; k < 3; ++k) {
      if ((point.position - *corner[k]).squaredNorm() <
          (point.position - domain_.positions[point.anchor]).squaredNorm()) {
        point.anchor = corners[k];
      }
    }
    point.location.face = domain_.planar_face_input[f];
    point.location.barycentric = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) {
      point.location.barycentric +=
          static_cast<float>((*chosen)[k]) *
          coordinates_in(domain_.input, domain_.location[corners[k]], point.location.face);
    }
    const auto id = static_cast<std::uint32_t>(vertex_count + fills.size());
    kept.insert(id, point.position);
    fills.push_back(point);
    samples.push_back(id);
  }
  return true;
}

}  // namespace bluedart::core::detail
