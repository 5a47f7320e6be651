#include "sampling/count_control.h"

#include "sampling/radius_field.h"

namespace bluedart::core::detail {

std::size_t allowed_excess(const CountControlOptions& options) {
  return std::max<std::size_t>(
      options.exact_count ? 1 : 0,
      static_cast<std::size_t>(
          std::floor(options.count_tolerance * static_cast<double>(options.target_count))));
}

// Next radius scale from the passes so far, aiming at `target` samples. The count falls
// roughly as scale^-2; between a bracketing pair we interpolate in log-log space, and outside
// one we extrapolate with that power law.
double next_scale(std::span<const PassCount> history, double target) {
  const PassCount* above = nullptr;  // n >= target, largest scale
  const PassCount* below = nullptr;  // n < target, smallest scale
  for (const auto& entry : history) {
    if (static_cast<double>(entry.count) >= target) {
      if (above == nullptr || entry.scale > above->scale) above = &entry;
    } else if (below == nullptr || entry.scale < below->scale) {
      below = &entry;
    }
  }
  const auto& last = history.back();
  if (above != nullptr && below != nullptr && below->scale > above->scale) {
    const double x0 = std::log(above->scale);
    const double x1 = std::log(below->scale);
    const double y0 = std::log(std::max<double>(1, above->count));
    const double y1 = std::log(std::max<double>(1, below->count));
    const double y = std::log(target);
    double t = (y1 != y0) ? (y - y0) / (y1 - y0) : 0.5;
    t = std::clamp(t, 0.25, 0.75);  // stay well inside the bracket: n(scale) is a step function
    return std::exp(x0 + t * (x1 - x0));
  }
  // No bracket yet: extrapolate along the local log-log slope of n(scale) (about -2 for
  // discs in the plane, steeper on a coarse grid), from the last two passes when there are two.
  double slope = -2.0;
  if (history.size() >= 2) {
    const auto& previous = history[history.size() - 2];
    const double dx = std::log(last.scale / previous.scale);
    const double dy =
        std::log(std::max<double>(1, last.count) / std::max<double>(1, previous.count));
    if (std::abs(dx) > 1e-9 && dy != 0) slope = std::clamp(dy / dx, -5.0, -1.0);
  }
  const double count = std::max<double>(1, static_cast<double>(last.count));
  const double ratio = std::clamp(std::pow(target / count, 1.0 / slope), 0.25, 4.0);
  return last.scale * ratio;
}

// First guess of the radius scale, so that count control often ends after one pass.
//
// A random packing of equal discs on a plane stops at about 55% coverage; with alpha^2 = 0.42
// of the area in discs at scale 1, n ~ N when scale^2 ~ 1.5 on the paper's domain, and with
// eq. 4 the count goes as the integral of R^-2 over the surface.
//
// On the refined domain, whose vertices know their areas, the count is modelled as
//   n(scale) = a sum_v area(v) / R(v)^2 + b sum_crease length(v) (1 / R(v) - 1 / R_side(v)),
// R(v) = min_radius scale factor(v). The second term counts the crease samples that a
// crease's own radius adds beyond what the surface beside it (radius R_side) would hold:
// crease samples are thrown first, along a line, and with eq. 4 their radius is often a third
// of the flat surface's next to them (uniform mode: the term is zero). Fitted over the paper's
// models, the CAD shapes and their dense (4x subdivided) versions at 1k-10k samples in both
// modes (a and b with and without the gap fill), it predicts a pass's count with an rms
// error of 1.5-1.8% (the area term alone: 1.9-2.2%, and dense inputs in adaptive mode came
// out 1.5-4% high).
double first_scale(const SamplingDomain& domain, std::span<const VertexClass> classes,
                   std::span<const float> radius_factor, std::span<const std::uint32_t> order,
                   std::size_t target_count, double alpha, double min_radius, bool gap_fill) {
  const double target = static_cast<double>(target_count);
  if (domain.stats.kind != DomainKind::kRefined || domain.vertex_area.empty()) {
    double mean_factor_squared = 0;
    for (const std::uint32_t v : order) {
      mean_factor_squared += radius_factor[v] * radius_factor[v];
    }
    mean_factor_squared /= std::max<double>(1, static_cast<double>(order.size()));
    return std::sqrt(1.5 / std::max(mean_factor_squared, 1e-12)) * 0.65 / alpha;
  }
  // The gap fill adds 2-6% (mean 5%) to a pass's count; its fit is about the same for
  // R_min / h from 1 to 1.5. With a uniform radius (every factor equal) it tries more points
  // per face (gap_fill.h) and adds about 1.5% more (rocker_arm, fandisk, bunny at 10k: 539 ->
  // 690 fills of 10000), so its area weight is 0.169 times that there (with 0.169 a first pass
  // 1.5% high had left the window: two passes).
  const bool uniform_radius = has_uniform_radius(radius_factor, order);
  const double area_weight = gap_fill ? (uniform_radius ? 0.1715 : 0.169) : 0.1615;
  const double crease_weight = gap_fill ? 0.26 : 0.249;
  const SurfaceGraph& graph = domain.graph;
  double area_term = 0;    // sum of area / R^2 at scale 1
  double crease_term = 0;  // sum of length (1/R - 1/R_side) at scale 1
  for (const std::uint32_t v : order) {
    const double radius = min_radius * radius_factor[v];
    area_term += domain.vertex_area[v] / (radius * radius);
    if (classes[v] != VertexClass::kSharp) continue;
    double length = 0;  // half the crease edges at v
    double side_factors = 0;
    int side_count = 0;
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const std::uint32_t w = graph.neighbors[e];
      if (classes[w] == VertexClass::kSmooth) {
        side_factors += radius_factor[w];
        ++side_count;
      } else {
        length += 0.5 * graph.lengths[e];
      }
    }
    if (side_count == 0) continue;
    crease_term += length * (1.0 / radius - side_count / (min_radius * side_factors));
  }
  // a A x^2 + b C x = N for x = 1 / scale.
  const double qa = area_weight * area_term;
  const double qb = crease_weight * crease_term;
  const double discriminant = qb * qb + 4 * qa * target;
  if (!(qa > 0) || !(discriminant > 0)) return 1.0;
  return 2 * qa / (-qb + std::sqrt(discriminant));
}

}  // namespace bluedart::core::detail
