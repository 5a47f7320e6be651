#include "bluedart/core/sampler.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <future>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <span>
#include <vector>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/domain/refinement.h"
#include "domain/shortest_paths.h"
#include "sampling/gap_fill.h"
#include "sampling/point_grid.h"
#include "sampling/relaxation.h"
#include "common/random.h"

namespace bluedart::core {

std::string_view to_string(Stage stage) {
  switch (stage) {
    case Stage::kCheck: return "check";
    case Stage::kSubdivide: return "subdivide";
    case Stage::kClassify: return "classify";
    case Stage::kGraph: return "graph";
    case Stage::kThrow: return "throw";
    case Stage::kDone: return "done";
  }
  return "done";
}

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// Share of the overall progress given to the stages before dart throwing.
constexpr double kThrowStart = 0.35;

// Forwards progress to the user's callback, keeping the fraction monotone, and remembers a
// cancellation so every later check returns quickly.
class ProgressReporter {
 public:
  explicit ProgressReporter(const ProgressCallback& callback) : callback_(callback) {}

  bool report(Stage stage, double fraction, int pass = 0) {
    if (cancelled_) return false;
    if (!callback_) return true;
    fraction_ = std::max(fraction_, std::clamp(fraction, 0.0, 1.0));
    if (!callback_(Progress{stage, fraction_, pass})) cancelled_ = true;
    return !cancelled_;
  }

 private:
  const ProgressCallback& callback_;
  double fraction_ = 0;
  bool cancelled_ = false;
};

std::unexpected<Error> cancelled() {
  return make_error(ErrorCode::kCancelled, "sampling cancelled by the caller");
}

// Faces around each input vertex, in compressed rows.
class VertexFaces {
 public:
  explicit VertexFaces(const TriangleMesh& mesh) : start_(mesh.positions.size() + 1, 0) {
    for (const auto& face : mesh.faces) {
      for (const VertexIndex v : face) ++start_[v + 1];
    }
    for (std::size_t v = 0; v + 1 < start_.size(); ++v) start_[v + 1] += start_[v];
    faces_.resize(start_.back());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      for (const VertexIndex v : mesh.faces[f]) faces_[fill[v]++] = static_cast<FaceIndex>(f);
    }
  }

  std::vector<FaceIndex> faces_of(VertexIndex v) const {
    return {faces_.begin() + start_[v], faces_.begin() + start_[v + 1]};
  }

  // Faces incident to the edge (a, b): those around a that also use b.
  std::vector<FaceIndex> faces_of_edge(const TriangleMesh& mesh, VertexIndex a,
                                       VertexIndex b) const {
    std::vector<FaceIndex> faces;
    for (std::uint32_t i = start_[a]; i < start_[a + 1]; ++i) {
      const auto& face = mesh.faces[faces_[i]];
      if (face[0] == b || face[1] == b || face[2] == b) faces.push_back(faces_[i]);
    }
    return faces;
  }

 private:
  std::vector<std::uint32_t> start_;
  std::vector<FaceIndex> faces_;
};

// Unit normal that is the sum of the given face normals, each oriented to agree with the
// first one (so non-orientable or inconsistently wound inputs still average sensibly).
Eigen::Vector3d blended_normal(const TriangleMesh& mesh, const std::vector<FaceIndex>& faces) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  for (const FaceIndex f : faces) {
    Eigen::Vector3d normal = face_normal(mesh, f);
    if (reference.squaredNorm() == 0) reference = normal;
    if (normal.dot(reference) < 0) normal = -normal;
    sum += normal;
  }
  const double length = sum.norm();
  return length > 0 ? Eigen::Vector3d(sum / length) : reference;
}

// M_sub prepared for dart throwing: the graph, each vertex's class and eq. 4 radius factor,
// and the throw order.
struct PreparedSurface {
  SubdividedGraph sub;
  // Positions of M_sub's vertices: sub.positions, or at level 0 the checked input's own (the
  // copy is dropped, 24 bytes per vertex off the peak).
  std::span<const Eigen::Vector3d> positions;
  std::vector<VertexClass> classes;
  std::vector<float> radius_factor;  // R(v) / R_min
  std::vector<std::uint32_t> order;  // corners, then sharp, then smooth; each shuffled
  std::vector<float> vertex_area;    // refined domain: area around each vertex (else empty)
  // Refined domain: the faces inside one input face, and that face (for the gap fill).
  std::vector<std::array<std::uint32_t, 3>> planar_faces;
  std::vector<FaceIndex> planar_face_input;
  std::vector<float> planar_face_longest_side;
};

// One pass's samples in acceptance order: M_sub vertices, then gap fills, which appear as
// vertex_count + their index in `fills`.
struct ThrowResult {
  std::vector<std::uint32_t> samples;
  std::vector<detail::FillPoint> fills;
  std::size_t size() const { return samples.size(); }
};

// What the input alone decides, found on a second thread while the domain is built: its
// vertex classes and curvatures, the faces around each vertex, and the crease test of its
// edges (per (face, local edge) slot, local edge k joining corners k and k+1; -1: not known).
struct InputFeatures {
  VertexFeatures vertices;
  VertexFaces faces;
  std::vector<std::int8_t> edge_is_crease;  // empty without features
};

// The crease test of input edge slot f * 3 + k, stored in every slot of that edge.
void test_crease(const TriangleMesh& input, const SampleOptions& options, std::size_t f, int k,
                 InputFeatures& features) {
  const VertexIndex a = input.faces[f][k];
  const VertexIndex b = input.faces[f][(k + 1) % 3];
  const std::vector<FaceIndex> around = features.faces.faces_of_edge(input, a, b);
  const Eigen::Vector3d lambda = normal_tensor_eigenvalues(input, around);
  const std::int8_t crease = lambda[1] >= options.classification.sharp_threshold ? 1 : 0;
  for (const FaceIndex g : around) {
    const auto& other = input.faces[g];
    for (int j = 0; j < 3; ++j) {
      const VertexIndex u = other[j];
      const VertexIndex v = other[(j + 1) % 3];
      if ((u == a && v == b) || (u == b && v == a)) features.edge_is_crease[g * 3 + j] = crease;
    }
  }
}

// Only edges longer than `split_length` get M_sub vertices inside them (the refinement never
// splits a shorter one; 0: any edge may), so only those are tested here.
InputFeatures input_features_of(const TriangleMesh& input, const SampleOptions& options,
                                double split_length) {
  InputFeatures result{options.use_features || options.use_adaptive_radius
                           ? classify_vertices(input, options.classification)
                           : VertexFeatures{},
                       VertexFaces(input), {}};
  if (!options.use_features) return result;
  result.edge_is_crease.assign(input.faces.size() * 3, -1);
  const double split_squared = split_length * split_length;
  for (std::size_t f = 0; f < input.faces.size(); ++f) {
    const auto& face = input.faces[f];
    for (int k = 0; k < 3; ++k) {
      if (result.edge_is_crease[f * 3 + k] >= 0) continue;
      if ((input.positions[face[k]] - input.positions[face[(k + 1) % 3]]).squaredNorm() <=
          split_squared) {
        continue;
      }
      test_crease(input, options, f, k, result);
    }
  }
  return result;
}

// Class and radius factor of every M_sub vertex from the input's features: input vertices
// keep theirs; a vertex on an input edge is sharp when that edge is a crease; a vertex inside
// a face is smooth. Curvatures l2, l3 are interpolated barycentrically (a smooth field).
void assign_features(const TriangleMesh& input, InputFeatures& input_features,
                     const SampleOptions& options, PreparedSurface& surface) {
  const VertexFeatures& features = input_features.vertices;
  std::vector<std::int8_t>& edge_is_crease = input_features.edge_is_crease;
  const std::size_t vertex_count = surface.positions.size();
  surface.classes.assign(vertex_count, VertexClass::kSmooth);
  surface.radius_factor.assign(vertex_count, 1.0f);

  for (std::size_t v = 0; v < vertex_count; ++v) {
    const SurfaceLocation& location = surface.sub.location[v];
    const auto& face = input.faces[location.face];
    VertexClass vertex_class = VertexClass::kSmooth;
    if (options.use_features) {
      const int support = location.support_size();
      if (support == 1) {
        int corner = 0;  // the input vertex it is
        while (corner < 2 && location.barycentric[corner] == 0.0f) ++corner;
        vertex_class = features.classes[face[corner]];
      } else if (support == 2) {
        int first = -1;
        int second = -1;
        for (int i = 0; i < 3; ++i) {
          if (location.barycentric[i] == 0.0f) continue;
          (first < 0 ? first : second) = i;
        }
        // Local edge index k joins corners k and k+1.
        const int k = (second == first + 1) ? first : second;
        if (edge_is_crease[location.face * 3 + k] < 0) {
          test_crease(input, options, location.face, k, input_features);  // not foreseen
        }
        if (edge_is_crease[location.face * 3 + k] == 1) vertex_class = VertexClass::kSharp;
      }
    }
    surface.classes[v] = vertex_class;

    if (options.use_adaptive_radius && vertex_class != VertexClass::kCorner) {
      double lambda2 = 0;
      double lambda3 = 0;
      for (int i = 0; i < 3; ++i) {
        lambda2 += location.barycentric[i] * features.lambda2[face[i]];
        lambda3 += location.barycentric[i] * features.lambda3[face[i]];
      }
      const double c = vertex_class == VertexClass::kSharp ? options.sharp_curvature_c
                                                           : options.smooth_curvature_c;
      surface.radius_factor[v] =
          static_cast<float>(1.0 + std::exp(c * lambda2) + std::exp(c * lambda3));
    }
  }
}

// Throw order: each class shuffled with the seed, corners first, then sharp, then smooth.
void build_order(std::uint64_t seed, PreparedSurface& surface, SampleReport& report) {
  std::array<std::vector<std::uint32_t>, 3> by_class;
  for (std::uint32_t v = 0; v < surface.classes.size(); ++v) {
    // Isolated vertices (no edge) cannot hold a patch: leave them out.
    if (surface.sub.graph.offsets[v] == surface.sub.graph.offsets[v + 1]) continue;
    by_class[static_cast<int>(surface.classes[v])].push_back(v);
  }
  detail::RandomEngine random(seed);
  surface.order.clear();
  for (const int c : {2, 1, 0}) {
    auto& list = by_class[c];
    report.sub_vertices_per_class[c] = list.size();
    detail::shuffle(std::span<std::uint32_t>(list), random);
    surface.order.insert(surface.order.end(), list.begin(), list.end());
  }
}

// One dart-throwing pass over the whole candidate list at a given radius scale.
//
// A candidate c is valid when its disk does not meet any accepted sample's disk: for every
// accepted s, d(s, c) > R(s) + R(c), d the graph distance on M_sub. Instead of searching
// around every candidate, the thrower keeps clearance[v] = min over accepted s of
// d(s, v) - R(s), the graph distance from v to the nearest disk (exact wherever it is below the
// largest radius any candidate can have): c is valid iff clearance[c] > R(c), an O(1) test.
// Accepting s lowers the clearance around it with one Dijkstra from s. The accepted set is
// exactly the one of the direct test, at a fraction of the cost, because the candidates that
// end up rejected (about half the vertices) no longer run a search each.
//
// Disks are compared by their centres' distance, not as sets of vertices: two vertex patches
// can miss each other while their centres are up to one edge closer than R(a) + R(b), which on
// a coarse M_sub is a large part of R and shows as pairs far closer than the rest.
class DartThrower {
 public:
  // With `fill_gaps` (refined domain only) each pass ends with the gap fill, drawn from
  // `fill_seed`.
  DartThrower(const PreparedSurface& surface, bool chord_test, const TriangleMesh& input,
              bool fill_gaps, std::uint64_t fill_seed)
      : surface_(surface),
        clearance_(surface.sub.graph.vertex_count()),
        owner_(chord_test ? surface.sub.graph.vertex_count() : 0),
        lower_(detail::FieldLabels(clearance_)),
        chord_test_(chord_test),
        search_(detail::StampedLabels(surface.sub.graph.vertex_count())) {
    for (const float factor : surface.radius_factor) max_factor_ = std::max(max_factor_, factor);
    if (fill_gaps && !surface.planar_faces.empty()) {
      gap_fill_.emplace(detail::GapFillDomain{input, surface.positions, surface.sub.location,
                                              surface.classes, surface.radius_factor,
                                              surface.planar_faces, surface.planar_face_input,
                                              surface.planar_face_longest_side},
                        fill_seed);
    }
  }

  // Accepted samples in acceptance order, or nullopt when cancelled.
  std::optional<ThrowResult> run(double radius_unit, ProgressReporter& progress,
                                 double fraction_from, double fraction_to, int pass) {
    std::fill(clearance_.begin(), clearance_.end(), std::numeric_limits<float>::infinity());
    const float max_radius = static_cast<float>(radius_unit * max_factor_);
    ThrowResult result;
    std::vector<std::uint32_t>& accepted = result.samples;
    kept_.reset(2.0 * max_radius);
    const std::size_t candidate_count = surface_.order.size();
    constexpr std::size_t kReportEvery = 16384;
    // The gap fill takes the last tenth of the pass's progress.
    const double vertices_to =
        gap_fill_ ? fraction_from + 0.9 * (fraction_to - fraction_from) : fraction_to;
    for (std::size_t i = 0; i < candidate_count; ++i) {
      if (i % kReportEvery == 0 &&
          !progress.report(Stage::kThrow,
                           fraction_from + (vertices_to - fraction_from) *
                                               static_cast<double>(i) / candidate_count,
                           pass)) {
        return std::nullopt;
      }
      const std::uint32_t candidate = surface_.order[i];
      const float radius = static_cast<float>(radius_unit * surface_.radius_factor[candidate]);
      // Rejected: an accepted disk lies within R(c). It leaves the list for good, since the
      // accepted set only grows.
      if (!(clearance_[candidate] > radius)) continue;
      if (chord_test_ && too_close_by_chord(candidate, radius, radius_unit)) continue;
      lower_clearance(candidate, radius, max_radius);
      if (chord_test_ || gap_fill_) kept_.insert(candidate, surface_.positions[candidate]);
      accepted.push_back(candidate);
    }
    if (gap_fill_ &&
        !gap_fill_->run(radius_unit, clearance_, kept_, result.samples, result.fills,
                        [&](double fraction) {
                          return progress.report(
                              Stage::kThrow, vertices_to + (fraction_to - vertices_to) * fraction,
                              pass);
                        })) {
      return std::nullopt;
    }
    return result;
  }

 private:
  // Dijkstra from the new sample, starting at -R(s): lowers clearance_ to d(s, v) - R(s) where
  // that is smaller, up to the largest radius any candidate can have. Stopping where the
  // clearance does not drop is exact: clearance_ is a minimum of such functions, so it grows by
  // at most the length of each edge, and no path through such a vertex can lower it further on.
  void lower_clearance(std::uint32_t sample, float radius, float max_radius) {
    const SearchSource seed{sample, -radius};
    lower_.run(surface_.sub.graph, std::span<const SearchSource>(&seed, 1), max_radius,
               [&](std::uint32_t vertex, float) {
                 // Every vertex this run lowers is settled by it: it owns the new value.
                 if (chord_test_) owner_[vertex] = sample;
                 return true;
               });
  }

  // The chord test: a kept sample s closer to the candidate c in a straight line than
  // R(s) + R(c), which the graph reaches from c within kNear (R(s) + R(c)), rejects c. The
  // chord never exceeds the geodesic, so this catches the pairs whose graph distance
  // overestimates a geodesic below R(s) + R(c); the graph bound keeps samples on the far
  // side of a thin wall or fold apart from this test.
  bool too_close_by_chord(std::uint32_t candidate, float radius, double radius_unit) {
    constexpr float kNear = 1.5f;
    const Eigen::Vector3d& p = surface_.positions[candidate];
    close_.clear();
    float reach = 0;
    kept_.around(p, [&](std::uint32_t s) {  // during the vertex pass: vertices only
      const float sum = radius + static_cast<float>(radius_unit * surface_.radius_factor[s]);
      if ((surface_.positions[s] - p).squaredNorm() < static_cast<double>(sum) * sum) {
        close_.push_back({s, sum});
        reach = std::max(reach, kNear * sum);
      }
    });
    if (close_.empty()) return false;
    // The sample that sets the candidate's clearance is at graph distance clearance + R(s)
    // exactly (below max_radius the clearance is exact): no search needed for it.
    const float clearance = clearance_[candidate];
    if (std::isfinite(clearance)) {
      const std::uint32_t owner = owner_[candidate];
      for (std::size_t k = 0; k < close_.size(); ++k) {
        if (close_[k].first != owner) continue;
        const float distance = clearance + static_cast<float>(radius_unit * surface_.radius_factor[owner]);
        if (distance <= kNear * close_[k].second) return true;
        close_.erase(close_.begin() + static_cast<std::ptrdiff_t>(k));
        break;
      }
      if (close_.empty()) return false;
      reach = 0;
      for (const auto& entry : close_) reach = std::max(reach, kNear * entry.second);
    }
    std::size_t unsettled = close_.size();
    bool near = false;
    search_.run(surface_.sub.graph, candidate, reach, [&](std::uint32_t vertex, float distance) {
      for (const auto& [s, sum] : close_) {
        if (s != vertex) continue;
        if (distance <= kNear * sum) near = true;
        --unsettled;
      }
      return !near && unsettled > 0;
    });
    return near;
  }

  const PreparedSurface& surface_;
  std::vector<float> clearance_;  // graph distance to the nearest accepted disk (< 0: inside)
  std::vector<std::uint32_t> owner_;  // with the chord test: the sample that set clearance_
  detail::ShortestPaths<detail::FieldLabels> lower_;  // lowers clearance_
  float max_factor_ = 1.0f;
  bool chord_test_ = true;
  std::optional<detail::GapFill> gap_fill_;
  detail::ShortestPaths<detail::StampedLabels> search_;  // the chord test's graph search
  detail::PointGrid kept_;  // kept samples by position (chord test, gap fill)
  std::vector<std::pair<std::uint32_t, float>> close_;
};

// Next radius scale from the passes so far, aiming at `target` samples. The count falls
// roughly as scale^-2; between a bracketing pair we interpolate in log-log space, and outside
// one we extrapolate with that power law.
double next_scale(const std::vector<std::pair<double, std::size_t>>& history, double target) {
  const std::pair<double, std::size_t>* above = nullptr;  // n >= target, largest scale
  const std::pair<double, std::size_t>* below = nullptr;  // n < target, smallest scale
  for (const auto& entry : history) {
    if (static_cast<double>(entry.second) >= target) {
      if (above == nullptr || entry.first > above->first) above = &entry;
    } else if (below == nullptr || entry.first < below->first) {
      below = &entry;
    }
  }
  const auto& last = history.back();
  if (above != nullptr && below != nullptr && below->first > above->first) {
    const double x0 = std::log(above->first);
    const double x1 = std::log(below->first);
    const double y0 = std::log(std::max<double>(1, above->second));
    const double y1 = std::log(std::max<double>(1, below->second));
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
    const double dx = std::log(last.first / previous.first);
    const double dy = std::log(std::max<double>(1, last.second) /
                               std::max<double>(1, previous.second));
    if (std::abs(dx) > 1e-9 && dy != 0) slope = std::clamp(dy / dx, -5.0, -1.0);
  }
  const double count = std::max<double>(1, static_cast<double>(last.second));
  const double ratio = std::clamp(std::pow(target / count, 1.0 / slope), 0.25, 4.0);
  return last.first * ratio;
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
double first_scale(const PreparedSurface& surface, const SampleOptions& options,
                   double min_radius, bool gap_fill) {
  const double target = static_cast<double>(options.target_count);
  if (options.domain != DomainKind::kRefined || surface.vertex_area.empty()) {
    double mean_factor_squared = 0;
    for (const std::uint32_t v : surface.order) {
      mean_factor_squared += surface.radius_factor[v] * surface.radius_factor[v];
    }
    mean_factor_squared /= std::max<double>(1, static_cast<double>(surface.order.size()));
    return std::sqrt(1.5 / std::max(mean_factor_squared, 1e-12)) * 0.65 / options.alpha;
  }
  // The gap fill adds 2-6% (mean 5%) to a pass's count; its fit is about the same for
  // R_min / h from 1 to 1.5.
  const double area_weight = gap_fill ? 0.169 : 0.1615;
  const double crease_weight = gap_fill ? 0.26 : 0.249;
  const SurfaceGraph& graph = surface.sub.graph;
  double area_term = 0;    // sum of area / R^2 at scale 1
  double crease_term = 0;  // sum of length (1/R - 1/R_side) at scale 1
  for (const std::uint32_t v : surface.order) {
    const double radius = min_radius * surface.radius_factor[v];
    area_term += surface.vertex_area[v] / (radius * radius);
    if (surface.classes[v] != VertexClass::kSharp) continue;
    double length = 0;  // half the crease edges at v
    double side_factors = 0;
    int side_count = 0;
    for (std::uint32_t e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const std::uint32_t w = graph.neighbors[e];
      if (surface.classes[w] == VertexClass::kSmooth) {
        side_factors += surface.radius_factor[w];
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

}  // namespace

RefinementOptions refinement_for(const SampleOptions& options, double surface_area) {
  const SubdivisionOptions& sub = options.subdivision;
  const double min_radius =
      options.alpha *
      std::sqrt(surface_area / (std::numbers::pi * static_cast<double>(options.target_count)));
  RefinementOptions refinement;
  // The edge of an equilateral triangle of the paper's mean face area.
  const double area_edge =
      std::sqrt(4.0 / std::sqrt(3.0) * sub.max_mean_face_area_fraction * surface_area);
  refinement.max_edge_length = area_edge;
  if (sub.refined_radius_in_edges > 0) {
    refinement.max_edge_length = std::min(area_edge, min_radius / sub.refined_radius_in_edges);
  }
  refinement.max_vertices = std::max<std::size_t>(sub.max_vertices, 3);
  refinement.dither_amount = sub.dithered ? sub.dither_amount : 0.0;
  refinement.seed = sub.seed ^ options.seed;
  refinement.unfolded_edges = options.unfolded_edges;
  return refinement;
}

Result<void> validate(const SampleOptions& options) {
  auto invalid = [](std::string field, const std::string& value, std::string range) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option '" + field + "' = " + value + " is out of range " + range);
  };
  if (options.target_count < 1 || options.target_count > 10'000'000) {
    return invalid("target_count", std::to_string(options.target_count), "[1, 10000000]");
  }
  if (!(options.count_tolerance >= 0 && options.count_tolerance <= 0.5)) {
    return invalid("count_tolerance", std::to_string(options.count_tolerance), "[0, 0.5]");
  }
  if (options.max_passes < 1 || options.max_passes > 64) {
    return invalid("max_passes", std::to_string(options.max_passes), "[1, 64]");
  }
  if (options.relax_sweeps < 0 || options.relax_sweeps > 20) {
    return invalid("relax_sweeps", std::to_string(options.relax_sweeps), "[0, 20]");
  }
  if (!(options.alpha > 0 && options.alpha <= 1)) {
    return invalid("alpha", std::to_string(options.alpha), "(0, 1]");
  }
  if (!(options.sharp_curvature_c >= -100 && options.sharp_curvature_c <= 0)) {
    return invalid("sharp_curvature_c", std::to_string(options.sharp_curvature_c), "[-100, 0]");
  }
  if (!(options.smooth_curvature_c >= -100 && options.smooth_curvature_c <= 0)) {
    return invalid("smooth_curvature_c", std::to_string(options.smooth_curvature_c), "[-100, 0]");
  }
  const SubdivisionOptions& sub = options.subdivision;
  if (!(sub.max_mean_face_area_fraction > 0 && sub.max_mean_face_area_fraction <= 1)) {
    return invalid("subdivision.max_mean_face_area_fraction",
                   std::to_string(sub.max_mean_face_area_fraction), "(0, 1]");
  }
  if (!(sub.refined_radius_in_edges >= 0 && sub.refined_radius_in_edges <= 64)) {
    return invalid("subdivision.refined_radius_in_edges",
                   std::to_string(sub.refined_radius_in_edges), "[0, 64]");
  }
  if (!(sub.min_radius_in_edges >= 0 && sub.min_radius_in_edges <= 64)) {
    return invalid("subdivision.min_radius_in_edges", std::to_string(sub.min_radius_in_edges),
                   "[0, 64]");
  }
  if (sub.max_vertices < 1 || sub.max_vertices >= (std::size_t{1} << 31)) {
    return invalid("subdivision.max_vertices", std::to_string(sub.max_vertices), "[1, 2^31)");
  }
  if (sub.max_levels < 0 || sub.max_levels > 12) {
    return invalid("subdivision.max_levels", std::to_string(sub.max_levels), "[0, 12]");
  }
  if (!(sub.dither_amount >= 0 && sub.dither_amount < 0.5)) {
    return invalid("subdivision.dither_amount", std::to_string(sub.dither_amount), "[0, 0.5)");
  }
  const ClassificationOptions& cls = options.classification;
  if (!(cls.sharp_threshold > 0 && cls.sharp_threshold <= 0.5)) {
    return invalid("classification.sharp_threshold", std::to_string(cls.sharp_threshold),
                   "(0, 0.5]");
  }
  if (!(cls.corner_threshold > 0 && cls.corner_threshold <= 1.0 / 3.0)) {
    return invalid("classification.corner_threshold", std::to_string(cls.corner_threshold),
                   "(0, 1/3]");
  }
  return {};
}

Result<SampleSet> sample(const TriangleMesh& mesh, const SampleOptions& options) {
  const Clock::time_point start = Clock::now();
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  ProgressReporter progress(options.progress);
  SampleSet result;
  SampleReport& report = result.report;
  report.requested_count = options.target_count;

  // Check and clean the input.
  if (!progress.report(Stage::kCheck, 0.0)) return cancelled();
  Clock::time_point stage_start = Clock::now();
  auto checked = check_mesh(mesh, options.check);
  if (!checked) return std::unexpected(checked.error());
  const TriangleMesh& input = checked->mesh;
  report.check = checked->report;
  report.surface_area = surface_area(input);
  if (!(report.surface_area > 0) || !std::isfinite(report.surface_area)) {
    return make_error(ErrorCode::kBadInput, "mesh has no surface area to sample");
  }
  report.min_radius =
      options.alpha * std::sqrt(report.surface_area /
                                (std::numbers::pi * static_cast<double>(options.target_count)));
  report.timings.check_ms = elapsed_ms(stage_start);

  // The input's features on a second thread while the domain is built (std::async's future
  // waits for it on every return path).
  const double split_length = options.domain == DomainKind::kRefined
                                  ? refinement_for(options, report.surface_area).max_edge_length
                                  : 0.0;
  std::future<InputFeatures> input_features_future = std::async(
      std::launch::async, [&] { return input_features_of(input, options, split_length); });

  // Subdivide into M_sub.
  if (!progress.report(Stage::kSubdivide, 0.05)) return cancelled();
  stage_start = Clock::now();
  PreparedSurface surface;
  SubdivisionOptions subdivision_options = options.subdivision;
  subdivision_options.seed ^= options.seed;
  report.domain = options.domain;
  SubdivisionPlan plan;
  if (options.domain == DomainKind::kRefined) {
    RefinementOptions refinement = refinement_for(options, report.surface_area);
    refinement.progress = [&progress](double fraction) {
      return progress.report(Stage::kSubdivide, 0.05 + 0.25 * fraction);
    };
    auto refined = refine_domain(input, refinement);
    if (!refined) return std::unexpected(refined.error());
    surface.sub.positions = std::move(refined->positions);
    surface.sub.location = std::move(refined->location);
    surface.sub.graph = std::move(refined->graph);
    surface.sub.face_count = refined->face_count;
    surface.vertex_area = std::move(refined->vertex_area);
    surface.planar_faces = std::move(refined->planar_faces);
    surface.planar_face_input = std::move(refined->planar_face_input);
    surface.planar_face_longest_side = std::move(refined->planar_face_longest_side);
    plan.budget_limited = refined->budget_limited;
    report.domain_max_edge = refined->max_edge_length;
    report.domain_flips = refined->flips;
    surface.positions = surface.sub.positions;
  } else {
    plan = plan_subdivision(input, report.min_radius, options.subdivision);
    if (options.unfolded_edges && plan.levels > 0) {
      // The unfolded edges need M_sub's faces: subdivide in full, build the graph, drop them.
      SubdividedMesh full = subdivide(input, plan.levels, subdivision_options);
      surface.sub.graph = build_unfolded_graph(full.mesh);
      surface.sub.face_count = full.mesh.faces.size();
      surface.sub.levels = full.levels;
      surface.sub.location = std::move(full.location);
      surface.sub.positions = std::move(full.mesh.positions);
    } else {
      surface.sub = subdivide_to_graph(input, plan.levels, subdivision_options);
    }
    if (surface.sub.levels == 0 && surface.sub.positions == input.positions) {
      std::vector<Eigen::Vector3d>().swap(surface.sub.positions);  // release, not just clear
      surface.positions = input.positions;
    } else {
      surface.positions = surface.sub.positions;
    }
    if (options.unfolded_edges && plan.levels == 0) {
      // M_sub is the checked input, whose faces are at hand: no copy of the mesh.
      surface.sub.graph = SurfaceGraph{};  // release the plain graph before building this one
      surface.sub.graph = build_unfolded_graph(input);
    }
  }
  report.subdivision_levels = plan.levels;
  report.subdivision_budget_limited = plan.budget_limited;
  report.sub_vertices = surface.positions.size();
  report.sub_faces = surface.sub.face_count;
  report.timings.subdivide_ms = elapsed_ms(stage_start);

  // Classes, radius factors and the throw order.
  if (!progress.report(Stage::kClassify, 0.3)) return cancelled();
  stage_start = Clock::now();
  InputFeatures input_features = input_features_future.get();
  const VertexFaces& vertex_faces = input_features.faces;
  assign_features(input, input_features, options, surface);
  build_order(options.seed, surface, report);
  report.timings.classify_ms = elapsed_ms(stage_start);
  if (options.target_count > surface.order.size()) {
    return make_error(ErrorCode::kLimitExceeded,
                      "target_count " + std::to_string(options.target_count) +
                          " exceeds the " + std::to_string(surface.order.size()) +
                          " candidate vertices of the subdivided mesh (vertex budget " +
                          std::to_string(options.subdivision.max_vertices) + ")");
  }

  // Dart throwing with count control: scale the radius field until the count fits.
  stage_start = Clock::now();
  const bool gap_fill = options.fill_gaps && !surface.planar_faces.empty();
  DartThrower thrower(surface, options.chord_test, input, gap_fill, options.seed);
  const double target = static_cast<double>(options.target_count);
  // Accepted count window. Exact mode accepts a maximal set of N..N+allowed samples and then
  // keeps its first N in throw order.
  const std::size_t allowed = std::max<std::size_t>(
      options.exact_count ? 1 : 0,
      static_cast<std::size_t>(std::floor(options.count_tolerance * target)));
  std::vector<std::pair<double, std::size_t>> history;
  ThrowResult chosen;
  double chosen_scale = 1;
  std::optional<ThrowResult> best_over;  // fewest samples with n >= N
  double best_over_scale = 1;
  double scale = first_scale(surface, options, report.min_radius, gap_fill);
  bool done = false;
  // Progress: the passes take [kThrowStart, throw_end), the relaxation the rest.
  const double throw_end = options.relax_sweeps > 0 ? 0.85 : 1.0;
  for (int pass = 1; pass <= options.max_passes && !done; ++pass) {
    const double from = kThrowStart + (throw_end - kThrowStart) * (1 - std::pow(0.5, pass - 1));
    const double to = kThrowStart + (throw_end - kThrowStart) * (1 - std::pow(0.5, pass));
    auto accepted = thrower.run(report.min_radius * scale, progress, from, to, pass);
    if (!accepted) return cancelled();
    report.passes = pass;
    const std::size_t count = accepted->size();
    history.emplace_back(scale, count);
    if (count >= options.target_count && (!best_over || count < best_over->size())) {
      best_over = std::move(*accepted);
      best_over_scale = scale;
      if (best_over->size() - options.target_count <= allowed) {
        chosen = *best_over;
        chosen_scale = scale;
        done = true;
      }
    } else if (!options.exact_count && count < options.target_count &&
               options.target_count - count <= allowed) {
      chosen = std::move(*accepted);
      chosen_scale = scale;
      done = true;
    }
    if (!done && best_over) {
      // A bracket narrower than 0.3% in scale will not find a better count: n(scale) jumps
      // there. Keep the smallest set above N and cut it back.
      double above_scale = 0;
      double below_scale = 1e300;
      for (const auto& [s, n] : history) {
        if (n >= options.target_count) above_scale = std::max(above_scale, s);
        else below_scale = std::min(below_scale, s);
      }
      if (below_scale < 1e300 && below_scale / above_scale < 1.003) break;
      // On regular grids n(scale) has plateaus and jumps (patch vertex sets change all at
      // once). Once passes stop making progress, cut back a set at most 3% above N.
      const bool stalled = history.size() >= 2 &&
                           history[history.size() - 1].second == history[history.size() - 2].second;
      const std::size_t cut_allowed =
          std::max(allowed, static_cast<std::size_t>(std::ceil(0.03 * target)));
      if ((stalled || pass >= 4) && best_over->size() - options.target_count <= cut_allowed) break;
    }
    if (!done) {
      // Exact mode aims a little above N so the pass can be cut back to exactly N.
      const double aim = options.exact_count ? target * (1.0 + 0.5 * options.count_tolerance) + 1
                                             : target;
      scale = next_scale(history, aim);
      if (pass + 1 == options.max_passes && !best_over) {
        // Last chance: make sure some pass reaches N.
        double smallest = history.front().first;
        for (const auto& entry : history) smallest = std::min(smallest, entry.first);
        scale = std::min(scale, smallest * 0.7);
      }
    }
  }
  if (!done) {
    if (!best_over) {
      return make_error(ErrorCode::kLimitExceeded,
                        "could not place " + std::to_string(options.target_count) +
                            " samples in " + std::to_string(report.passes) +
                            " passes (largest maximal set: " +
                            std::to_string(history.empty() ? 0 : history.back().second) +
                            "); raise max_passes or the subdivision budget");
    }
    chosen = std::move(*best_over);
    chosen_scale = best_over_scale;
  }
  report.maximal_count = chosen.size();
  if (chosen.size() > options.target_count &&
      (options.exact_count || chosen.size() - options.target_count > allowed)) {
    chosen.samples.resize(options.target_count);  // drop the last-thrown: spacing is kept
    report.truncated = true;
  }
  report.radius_scale = chosen_scale;
  if (options.relax_sweeps > 0) {
    // The vertex samples move; the gap fills stay where they are, as fixed disks.
    const auto vertex_count = static_cast<std::uint32_t>(surface.positions.size());
    std::vector<std::uint32_t> movable;
    std::vector<std::uint32_t> fills;
    for (const std::uint32_t v : chosen.samples) (v < vertex_count ? movable : fills).push_back(v);
    std::vector<Eigen::Vector3d> fixed_positions;
    std::vector<float> fixed_factors;
    for (const std::uint32_t v : fills) {
      fixed_positions.push_back(chosen.fills[v - vertex_count].position);
      fixed_factors.push_back(chosen.fills[v - vertex_count].radius_factor);
    }
    const detail::RelaxationDomain domain{surface.sub.graph,    surface.positions,
                                          surface.classes,      surface.radius_factor,
                                          report.min_radius * chosen_scale,
                                          fixed_positions,      fixed_factors};
    const bool finished = detail::relax_samples(
        domain, movable, options.relax_sweeps,
        [&](double fraction) {
          return progress.report(Stage::kThrow, throw_end + (1 - throw_end) * fraction);
        },
        report.relax_moves);
    if (!finished) return cancelled();
    chosen.samples = std::move(movable);
    chosen.samples.insert(chosen.samples.end(), fills.begin(), fills.end());
  }
  report.timings.throw_ms = elapsed_ms(stage_start);

  // The samples: positions on M_sub, normals from the input faces around them.
  PointSet& points = result.points;
  points.positions.reserve(chosen.size());
  const auto vertex_count = static_cast<std::uint32_t>(surface.positions.size());
  for (const std::uint32_t v : chosen.samples) {
    if (v >= vertex_count) {  // a gap fill: smooth, inside one input face
      const detail::FillPoint& fill = chosen.fills[v - vertex_count];
      points.positions.push_back(fill.position);
      points.normals.push_back(blended_normal(input, {fill.location.face}));
      points.classes.push_back(VertexClass::kSmooth);
      points.radii.push_back(
          static_cast<float>(report.min_radius * chosen_scale * fill.radius_factor));
      points.source_faces.push_back(checked->input_face[fill.location.face]);
      ++report.count_per_class[static_cast<int>(VertexClass::kSmooth)];
      ++report.gap_fills;
      continue;
    }
    const SurfaceLocation& location = surface.sub.location[v];
    const auto& face = input.faces[location.face];
    std::vector<FaceIndex> around;
    const int support = location.support_size();
    if (support == 3) {
      around.push_back(location.face);
    } else if (support == 2) {
      int first = -1;
      int second = -1;
      for (int i = 0; i < 3; ++i) {
        if (location.barycentric[i] == 0.0f) continue;
        (first < 0 ? first : second) = i;
      }
      around = vertex_faces.faces_of_edge(input, face[first], face[second]);
    } else {
      for (int i = 0; i < 3; ++i) {
        if (location.barycentric[i] == 0.0f) continue;
        around = vertex_faces.faces_of(face[i]);
      }
    }
    points.positions.push_back(surface.positions[v]);
    points.normals.push_back(blended_normal(input, around));
    points.classes.push_back(surface.classes[v]);
    points.radii.push_back(
        static_cast<float>(report.min_radius * chosen_scale * surface.radius_factor[v]));
    points.source_faces.push_back(checked->input_face[location.face]);  // caller's numbering
    ++report.count_per_class[static_cast<int>(surface.classes[v])];
  }
  report.output_count = points.size();
  report.timings.total_ms = elapsed_ms(start);
  progress.report(Stage::kDone, 1.0);
  return result;
}

}  // namespace bluedart::core
