#include "bluedart/core/remesh/remesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "bluedart/core/features/classification.h"
#include "bluedart/core/memory_estimate.h"
#include "bluedart/core/mesh/topology.h"
#include "common/disjoint_sets.h"
#include "common/parallel.h"
#include "features/crease_curves.h"
#include "remesh/angle_repair.h"
#include "remesh/cell_repair.h"
#include "remesh/collapse_split.h"
#include "remesh/dual.h"
#include "remesh/feature_snap.h"
#include "remesh/flips.h"
#include "remesh/labelling.h"
#include "remesh/measure.h"
#include "remesh/point_fields.h"
#include "remesh/smoothing.h"

namespace bluedart::core {

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// Shares of the overall progress: sample() takes [0, kSampleEnd), the labelling, dual and
// repairs [kSampleEnd, kConnectEnd), flips and smoothing [kConnectEnd, kImproveEnd), the
// measures the rest. The steps after sampling report as Stage::kRemesh.
constexpr double kSampleEnd = 0.5;
constexpr double kConnectEnd = 0.85;
constexpr double kImproveEnd = 0.92;

// Longest fine edge over the radius (the bisection's edges are mostly between half that and
// that), per input face the smallest of the samples within reach: 0.6 within kFineReach radii
// of a sample on a crease or boundary, where a coarser tessellation loses Hausdorff distance
// (0.8 everywhere doubled it on block at 20000), 1.5 within kSmoothFineReach of a smooth
// sample (the Delaunay flips make the connectivity of smooth parts the same as at 0.9 on the
// benchmark's meshes: docs/remeshing.md, "Speed").
constexpr double kFineEdgeOverRadius = 0.6;
constexpr double kSmoothFineEdgeOverRadius = 1.5;
constexpr double kFineReach = 3.0;
constexpr double kSmoothFineReach = 1.5;
// Vertex budget of the fine tessellation: per sample, and at least.
constexpr std::size_t kFineBudgetPerSample = 200;
constexpr std::size_t kMinFineBudget = 100'000;
// Smooth samples closer than this many radii to a crease (a boundary) are moved onto it
// (measured on the cube, bracket, fandisk and plane: fewer angles below 30 degrees than
// smaller or larger factors).
constexpr double kCreaseSnap = 1.0;
constexpr double kBoundarySnap = 1.6;
// A crease or boundary vertex farther than this many radii from its sample has a sample added
// (in a maximal set every point of a crease lies within about 2 R of a crease sample); rounds
// of added samples and labelling at most.
constexpr double kFeatureReach = 3.0;
constexpr int kCellRepairRounds = 4;
// Rounds of samples added where the dual is pinched (a thin tail can take several, each
// opening the pinch a little further along it).
constexpr int kPinchRepairRounds = 4;
// Rounds of samples added in the largest gaps when the count is short of N.
constexpr int kCountGapRounds = 3;
// Input edges whose faces meet at more than this many degrees are creases of the remesh even
// where the classification leaves them smooth (the CGAL protocol constrains the same).
constexpr double kSteepEdgeDegrees = 60.0;
// Holes of the dual longer than this stay open (a fill would be a large flat patch).
constexpr std::size_t kMaxHoleLoop = 64;
// Remesh runs at most, the first included: when the repairs' added vertices take the count
// above its tolerance, the samples are drawn again with a lowered target (2CylinderEngine at
// 2000: 2.2 vertices per sample asked in the first run, within 1% after three runs).
constexpr int kCountRounds = 6;
// Share of the progress left after a round that a further round may use.
constexpr double kRoundProgressShare = 0.9;
// Vertices per sample asked, as the count rounds model it: clamped to this range.
constexpr double kMinCountSlope = 0.5;
constexpr double kMaxCountSlope = 4.0;
// With exact_count the lowered rounds aim this share of N under it (a round's count moves by
// about as much from the samples alone), the fill adding the rest.
constexpr double kExactAimBelow = 0.005;
// The angle bound of the issue; corners whose own angle is below it keep smaller angles.
constexpr double kGoodAngleDegrees = 30.0;
// Rounds of paired edge collapses and splits after the angle repair's moves and flips.
constexpr int kCollapseSplitRounds = 3;
// Rounds of moves and flips around each pair (at most the angle repair's own).
constexpr int kCollapseSplitRepairRounds = 2;

// The samples' median radius (their disks' radius R, mesh units): the scale the fine
// tessellation must resolve (neighbours are about 2 R apart; the smaller cells at corners and
// creases are bounded by crease vertices labelled along the creases).
double median_radius(const PointSet& points, const SampleReport& report) {
  std::vector<float> radii = points.radii;
  if (radii.empty()) return report.min_radius * report.radius_scale;
  const auto middle = radii.begin() + static_cast<std::ptrdiff_t>(radii.size() / 2);
  std::nth_element(radii.begin(), middle, radii.end());
  return std::max<double>(*middle, 1e-12);
}

std::unexpected<Error> cancelled() {
  return make_error(ErrorCode::kCancelled, "remeshing cancelled by the caller");
}

// Where every sample lies on the checked input: the input faces whose closure holds it, and
// whether it lies on a crease or on a boundary (an input edge of that kind, or a vertex of one).
struct SampleSupport {
  std::vector<detail::LabelSeed> seeds;
  std::vector<char> on_crease;
  std::vector<char> on_boundary;
};

SampleSupport locate_samples(const TriangleMesh& input, const MeshTopology& topology,
                             const std::vector<std::uint8_t>& edge_is_crease,
                             const std::vector<FaceIndex>& checked_face_of_input,
                             const PointSet& points) {
  const std::size_t edge_count = topology.edges.size();
  std::vector<int> faces_per_edge(edge_count, 0);
  for (const EdgeIndex e : topology.face_edge) ++faces_per_edge[e];
  auto edge_index = [&](VertexIndex a, VertexIndex b) -> long long {
    const std::array<VertexIndex, 2> key{std::min(a, b), std::max(a, b)};
    const auto it = std::lower_bound(topology.edges.begin(), topology.edges.end(), key);
    return it != topology.edges.end() && *it == key ? it - topology.edges.begin() : -1;
  };
  auto is_crease = [&](long long e) {
    return e >= 0 && !edge_is_crease.empty() && edge_is_crease[static_cast<std::size_t>(e)];
  };
  auto is_boundary = [&](long long e) { return e >= 0 && faces_per_edge[e] == 1; };

  SampleSupport out;
  const std::size_t count = points.size();
  out.seeds.resize(count);
  out.on_crease.assign(count, 0);
  out.on_boundary.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    detail::LabelSeed& seed = out.seeds[i];
    seed.position = points.positions[i];
    const FaceIndex face = checked_face_of_input[points.source_faces[i]];
    const Eigen::Vector3f& bary = points.barycentrics[i];
    const auto& corners = input.faces[face];
    const int support = (bary[0] != 0.0f) + (bary[1] != 0.0f) + (bary[2] != 0.0f);
    if (support == 3) {
      seed.input_faces = {face};
    } else if (support == 2) {
      const int opposite = bary[0] == 0.0f ? 0 : bary[1] == 0.0f ? 1 : 2;
      const VertexIndex a = corners[(opposite + 1) % 3];
      const VertexIndex b = corners[(opposite + 2) % 3];
      seed.input_faces = topology.faces_of_edge(input, a, b);
      const long long e = edge_index(a, b);
      out.on_crease[i] = is_crease(e);
      out.on_boundary[i] = is_boundary(e);
    } else {
      const int at = bary[0] != 0.0f ? 0 : bary[1] != 0.0f ? 1 : 2;
      const VertexIndex v = corners[at];
      const auto around = topology.faces_of(v);
      seed.input_faces.assign(around.begin(), around.end());
      for (const FaceIndex f : around) {
        for (const VertexIndex w : input.faces[f]) {
          if (w == v) continue;
          const long long e = edge_index(v, w);
          out.on_crease[i] = out.on_crease[i] || is_crease(e);
          out.on_boundary[i] = out.on_boundary[i] || is_boundary(e);
        }
      }
    }
  }
  return out;
}

// Drops from `fixed` (sorted feature edges) the long edge ab of each triangle (a, b, c) whose
// three edges are all feature edges and whose corner c lies almost on the segment ab
// (|ac| + |cb| < kSpanRatio |ab|: an angle above about 150 degrees at c). The chain a-c-b is
// the feature there; ab only spans it (two samples whose cells also meet along the crease
// past a small third one), and fixed it kept a needle the flips could not remove: Duck at
// 20000 had a 180-degree triangle of a corner and two crease samples.
void free_spanning_feature_edges(const std::vector<detail::Triangle>& triangles,
                                 const std::vector<Eigen::Vector3d>& positions,
                                 std::vector<std::array<VertexIndex, 2>>& fixed) {
  constexpr double kSpanRatio = 1.035;
  auto key = [](VertexIndex a, VertexIndex b) {
    return std::array<VertexIndex, 2>{std::min(a, b), std::max(a, b)};
  };
  auto is_fixed = [&](VertexIndex a, VertexIndex b) {
    return std::binary_search(fixed.begin(), fixed.end(), key(a, b));
  };
  std::vector<std::array<VertexIndex, 2>> spanning;
  for (const auto& t : triangles) {
    if (!is_fixed(t[0], t[1]) || !is_fixed(t[1], t[2]) || !is_fixed(t[2], t[0])) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& a = positions[t[k]];
      const Eigen::Vector3d& b = positions[t[(k + 1) % 3]];
      const Eigen::Vector3d& c = positions[t[(k + 2) % 3]];
      if ((c - a).norm() + (b - c).norm() < kSpanRatio * (b - a).norm()) {
        spanning.push_back(key(t[k], t[(k + 1) % 3]));
      }
    }
  }
  if (spanning.empty()) return;
  std::sort(spanning.begin(), spanning.end());
  std::erase_if(fixed, [&](const std::array<VertexIndex, 2>& edge) {
    return std::binary_search(spanning.begin(), spanning.end(), edge);
  });
}

// The smallest angle (degrees) between two crease or boundary edges at each input vertex, or
// the vertex's total face angle when that is smaller (a cone tip); 360 where neither applies.
std::vector<double> sharp_corner_angles(const TriangleMesh& input, const MeshTopology& topology,
                                        const std::vector<std::uint8_t>& edge_is_crease) {
  const std::size_t vertex_count = input.positions.size();
  std::vector<double> out(vertex_count, 360.0);
  std::vector<int> faces_per_edge(topology.edges.size(), 0);
  for (const EdgeIndex e : topology.face_edge) ++faces_per_edge[e];
  std::vector<std::vector<VertexIndex>> feature_neighbours(vertex_count);
  for (std::size_t e = 0; e < topology.edges.size(); ++e) {
    const bool crease = !edge_is_crease.empty() && edge_is_crease[e];
    if (!crease && faces_per_edge[e] != 1) continue;
    feature_neighbours[topology.edges[e][0]].push_back(topology.edges[e][1]);
    feature_neighbours[topology.edges[e][1]].push_back(topology.edges[e][0]);
  }
  for (VertexIndex v = 0; v < vertex_count; ++v) {
    const auto& around = feature_neighbours[v];
    for (std::size_t i = 0; i < around.size(); ++i) {
      for (std::size_t j = i + 1; j < around.size(); ++j) {
        const Eigen::Vector3d u = input.positions[around[i]] - input.positions[v];
        const Eigen::Vector3d w = input.positions[around[j]] - input.positions[v];
        out[v] = std::min(out[v], std::atan2(u.cross(w).norm(), u.dot(w)) * 180 / std::numbers::pi);
      }
    }
    double total = 0;
    for (const FaceIndex f : topology.faces_of(v)) {
      const auto& face = input.faces[f];
      const int k = face[0] == v ? 0 : face[1] == v ? 1 : 2;
      total += detail::corner_angle_degrees(input, f, k);
    }
    if (total > 0) out[v] = std::min(out[v], total);
  }
  return out;
}

// Sets `edge_is_crease` (per topology edge; sized here when empty) on every edge of two faces
// whose normals differ by more than `degrees`. Returns how many were added.
std::size_t add_steep_edges(const TriangleMesh& input, const MeshTopology& topology, double degrees,
                            std::vector<std::uint8_t>& edge_is_crease) {
  const std::size_t edge_count = topology.edges.size();
  edge_is_crease.resize(edge_count, 0);
  const detail::EdgeSides sides = detail::edge_sides(topology);
  const double cosine = std::cos(degrees * std::numbers::pi / 180.0);
  std::size_t added = 0;
  for (std::size_t e = 0; e < edge_count; ++e) {
    if (sides.count[e] != 2 || edge_is_crease[e]) continue;
    const Eigen::Vector3d a = face_normal(input, sides.first_two[e][0]);
    const Eigen::Vector3d b = face_normal(input, sides.first_two[e][1]);
    // Consistently wound faces have opposite edge directions; the normals then compare as is.
    if (a.dot(b) < cosine) {
      edge_is_crease[e] = 1;
      ++added;
    }
  }
  return added;
}

}  // namespace

Result<void> validate(const RemeshOptions& options) {
  auto invalid = [](const std::string& field, auto value, const std::string& range) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "option '" + field + "' = " + std::to_string(value) + " is out of range " + range);
  };
  if (options.flip_sweeps < 0 || options.flip_sweeps > 100) {
    return invalid("flip_sweeps", options.flip_sweeps, "[0, 100]");
  }
  if (options.smoothing_iterations < 0 || options.smoothing_iterations > 50) {
    return invalid("smoothing_iterations", options.smoothing_iterations, "[0, 50]");
  }
  if (options.angle_repair_rounds < 0 || options.angle_repair_rounds > 100) {
    return invalid("angle_repair_rounds", options.angle_repair_rounds, "[0, 100]");
  }
  if (!(options.crease_curvature_c >= -100 && options.crease_curvature_c <= 0)) {
    return invalid("crease_curvature_c", options.crease_curvature_c, "[-100, 0]");
  }
  return validate(options.sampling);
}

namespace {

// The input as sample() sees it, which every round of remesh() reads: checked, its topology,
// its creases (the classification's and the steep edges), the caller's faces' places in it,
// its topology measures and the smallest angle at each of its vertices.
struct RemeshInput {
  CheckedMesh checked;
  MeshTopology topology;
  std::vector<std::uint8_t> edge_is_crease;
  std::vector<FaceIndex> checked_face_of_input;
  detail::TopologyMeasure measure;
  std::vector<double> own_angle;                // sharp_corner_angles
  std::vector<std::uint32_t> vertex_component;  // per checked vertex: its component's root
  std::vector<char> component_is_open;          // per root: whether it has a boundary edge
  std::size_t vertex_floor = 0;                 // RemeshReport::vertex_floor
};

Result<RemeshInput> prepare_input(const TriangleMesh& mesh, const RemeshOptions& options) {
  auto checked = check_mesh(mesh, options.sampling.check);
  if (!checked) return std::unexpected(checked.error());
  RemeshInput out;
  out.checked = std::move(*checked);
  const TriangleMesh& input = out.checked.mesh;
  out.topology = build_topology(input);
  if (options.sampling.use_features) {
    out.edge_is_crease =
        classify_vertices(input, out.topology, options.sampling.classification).edge_is_crease;
    add_steep_edges(input, out.topology, kSteepEdgeDegrees, out.edge_is_crease);
  }
  out.checked_face_of_input.assign(mesh.faces.size(), 0);
  for (FaceIndex f = 0; f < out.checked.input_face.size(); ++f) {
    out.checked_face_of_input[out.checked.input_face[f]] = f;
  }
  out.measure = detail::measure_topology(input);
  out.own_angle = sharp_corner_angles(input, out.topology, out.edge_is_crease);
  detail::DisjointSets components(input.positions.size());
  for (const auto& f : input.faces) {
    components.unite(f[0], f[1]);
    components.unite(f[1], f[2]);
  }
  out.vertex_component.resize(input.positions.size());
  for (VertexIndex v = 0; v < input.positions.size(); ++v) {
    out.vertex_component[v] = components.find(v);
  }
  // The fewest vertices that keep every component: a tetrahedron's 4 for a closed one, a
  // triangle's 3 for one with a boundary.
  std::vector<char>& is_open = out.component_is_open;
  is_open.assign(input.positions.size(), 0);
  std::vector<int> faces_per_edge(out.topology.edges.size(), 0);
  for (const EdgeIndex e : out.topology.face_edge) ++faces_per_edge[e];
  for (std::size_t e = 0; e < faces_per_edge.size(); ++e) {
    if (faces_per_edge[e] == 1) is_open[out.vertex_component[out.topology.edges[e][0]]] = 1;
  }
  std::vector<char> seen(input.positions.size(), 0);
  for (const auto& f : input.faces) {
    const std::uint32_t root = out.vertex_component[f[0]];
    if (seen[root]) continue;
    seen[root] = 1;
    out.vertex_floor += is_open[root] ? 3 : 4;
  }
  return out;
}

// One round of remesh(): the mesh with options.sampling.target_count samples, without the
// Hausdorff measure (remesh() measures the round it keeps), and the samples' median radius
// before the repairs. The options are valid.
struct Round {
  RemeshResult result;
  double typical_radius = 0;
  std::size_t vertices_before_fill = 0;  // the samples and the repairs' vertices, no count fill
};

// What a round's count fill aims at: when the samples and the repairs' vertices are fewer than
// `fill_below`, samples are added in the largest gaps up to `fill_to` (0, 0: none).
struct CountGoal {
  std::size_t fill_below = 0;
  std::size_t fill_to = 0;
  // exact_count: when repairs after a fill take the count over fill_to, that many of the last
  // fill samples are taken off again (and the cells labelled anew).
  bool is_exact = false;
};

// Removes the points whose `drop` entry is set, from every field of `points`.
void erase_points(const std::vector<char>& drop, PointSet& points) {
  detail::for_each_point_field(points, points, [&](auto& field, auto&) {
    if (field.empty()) return;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < field.size(); ++i) {
      if (!drop[i]) field[kept++] = field[i];
    }
    field.resize(kept);
  });
}

// Appends samples to each input component that has samples but no dual triangle (but for
// pillows: a triple seen with both windings, which the repairs drop) and fewer samples than its
// floor (3 open, 4 closed: `is_open` per component root, `piece` per sample, `vertex_piece` per
// cut vertex): at its cut vertices farthest from its samples and the ones taken, owned by its
// first sample. Returns how many.
std::size_t add_floor_samples(const detail::CutTessellation& tessellation,
                              const std::vector<std::uint32_t>& vertex_piece,
                              const std::vector<detail::SupportedTriangle>& dual,
                              const std::vector<std::uint32_t>& piece,
                              const std::vector<char>& is_open, const TriangleMesh& input,
                              const MeshTopology& topology,
                              const std::vector<FaceIndex>& input_face, PointSet& points) {
  std::vector<char> covered(is_open.size(), 0);
  // The dual is sorted by corners (smallest first): a pillow's two windings are neighbours
  // once each triple is sorted.
  std::vector<detail::Triangle> triples;
  triples.reserve(dual.size());
  for (const auto& t : dual) {
    detail::Triangle sorted = t.corners;
    std::sort(sorted.begin(), sorted.end());
    triples.push_back(sorted);
  }
  std::sort(triples.begin(), triples.end());
  for (std::size_t i = 0; i < triples.size(); ++i) {
    const bool repeated = (i > 0 && triples[i - 1] == triples[i]) ||
                          (i + 1 < triples.size() && triples[i + 1] == triples[i]);
    if (!repeated) covered[piece[triples[i][0]]] = 1;
  }
  // Per short component: its samples' positions (then the taken ones) and its first sample.
  struct Short {
    std::vector<Eigen::Vector3d> taken;
    std::uint32_t owner = 0;
    std::vector<VertexIndex> cut_vertices;
  };
  std::map<std::uint32_t, Short> shorts;
  for (std::uint32_t i = 0; i < piece.size(); ++i) {
    if (covered[piece[i]]) continue;
    auto [it, is_new] = shorts.try_emplace(piece[i]);
    if (is_new) it->second.owner = i;
    it->second.taken.push_back(points.positions[i]);
  }
  std::erase_if(shorts, [&](const auto& entry) {
    return entry.second.taken.size() >= (is_open[entry.first] ? 3u : 4u);
  });
  if (shorts.empty()) return 0;
  for (VertexIndex v = 0; v < vertex_piece.size(); ++v) {
    const auto it = shorts.find(vertex_piece[v]);
    if (it != shorts.end()) it->second.cut_vertices.push_back(v);
  }
  detail::CellDefects defects;
  for (auto& [root, entry] : shorts) {
    const std::size_t wanted = is_open[root] ? 3 : 4;
    while (entry.taken.size() < wanted) {
      VertexIndex best = 0;
      double best_distance = 0;
      for (const VertexIndex v : entry.cut_vertices) {
        const Eigen::Vector3d& p = tessellation.mesh.positions[v];
        double nearest = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& q : entry.taken) nearest = std::min(nearest, (p - q).norm());
        if (nearest > best_distance) {
          best_distance = nearest;
          best = v;
        }
      }
      if (best_distance == 0) break;  // every cut vertex is already taken
      entry.taken.push_back(tessellation.mesh.positions[best]);
      defects.at.push_back(best);
      defects.owner.push_back(entry.owner);
    }
  }
  return detail::add_samples(tessellation, defects, input, topology, input_face, points);
}

// `prepared` is built here, after the samples (as sample()'s tables are then freed), when
// empty, and kept for the rounds after.
Result<Round> remesh_round(const TriangleMesh& mesh, std::optional<RemeshInput>& prepared,
                           const RemeshOptions& options, const CountGoal& goal) {
  const Clock::time_point start = Clock::now();
  Round round_out;
  RemeshResult& result = round_out.result;
  RemeshReport& report = result.report;

  // Progress: sample()'s own, scaled into the first share; its kDone is held back.
  const ProgressCallback& user_progress = options.sampling.progress;
  double reported = 0;
  bool is_cancelled = false;
  auto progress = [&](Stage stage, double fraction) {
    if (is_cancelled) return false;
    if (!user_progress) return true;
    reported = std::max(reported, std::clamp(fraction, 0.0, 1.0));
    if (!user_progress(Progress{stage, reported, 0})) is_cancelled = true;
    return !is_cancelled;
  };

  // The samples.
  Clock::time_point stage_start = Clock::now();
  SampleOptions sampling = options.sampling;
  sampling.sharp_curvature_c = options.crease_curvature_c;
  if (user_progress) {
    sampling.progress = [&](const Progress& p) {
      if (p.stage == Stage::kDone) return !is_cancelled;
      if (is_cancelled) return false;
      reported = std::max(reported, p.fraction * kSampleEnd);
      if (!user_progress(Progress{p.stage, reported, p.pass})) is_cancelled = true;
      return !is_cancelled;
    };
  }
  auto sampled = sample(mesh, sampling);
  if (!sampled) {
    if (sampled.error().code == ErrorCode::kCancelled) return cancelled();
    return std::unexpected(sampled.error());
  }
  report.sampling = sampled->report;
  report.sample_ms = elapsed_ms(stage_start);
  PointSet points = std::move(sampled->points);

  // The input as sample() saw it.
  stage_start = Clock::now();
  if (!progress(Stage::kRemesh, kSampleEnd)) return cancelled();
  if (!prepared) {
    auto built = prepare_input(mesh, options);
    if (!built) return std::unexpected(built.error());
    prepared = std::move(*built);
  }
  const CheckedMesh& checked = prepared->checked;
  const TriangleMesh& input = checked.mesh;
  const MeshTopology& topology = prepared->topology;
  const std::vector<std::uint8_t>& edge_is_crease = prepared->edge_is_crease;
  const std::vector<FaceIndex>& checked_face_of_input = prepared->checked_face_of_input;
  report.input_components = prepared->measure.components;
  report.input_euler = prepared->measure.euler;
  report.input_boundary_loops = prepared->measure.boundary_loops;

  // Labelling on the cut fine tessellation.
  const double typical_radius = median_radius(points, report.sampling);
  round_out.typical_radius = typical_radius;
  detail::TessellationOptions tessellation_options;
  tessellation_options.max_edge_length = kFineEdgeOverRadius * typical_radius;
  // Snapped first: the samples on creases and boundaries set the finer edge around them.
  report.snapped_vertices = detail::snap_to_features(
      input, topology, edge_is_crease, checked.input_face, kCreaseSnap, kBoundarySnap, points);
  SampleSupport support =
      locate_samples(input, topology, edge_is_crease, checked_face_of_input, points);
  {
    std::vector<FaceIndex> sample_face(points.size());
    std::vector<double> reach(points.size());
    std::vector<double> fine_edge(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      sample_face[i] = checked_face_of_input[points.source_faces[i]];
      const bool is_feature = support.on_crease[i] || support.on_boundary[i];
      // Never finer than the median radius asks (crease radii are smaller: at their own
      // radius the faces beside creases would take more fine vertices than before).
      const double radius = std::max<double>(points.radii[i], typical_radius);
      reach[i] = (is_feature ? kFineReach : kSmoothFineReach) * points.radii[i];
      fine_edge[i] = (is_feature ? kFineEdgeOverRadius : kSmoothFineEdgeOverRadius) * radius;
    }
    tessellation_options.face_max_edge_length =
        detail::smallest_value_per_face(input, topology, points.positions, reach, fine_edge,
                                        sample_face, kSmoothFineEdgeOverRadius * typical_radius);
  }
  // About 10-30 fine vertices per sample at these edge lengths; the cap keeps memory bounded
  // where radii vary much (a budget-limited bisection stops evenly, with longer edges).
  tessellation_options.max_vertices =
      std::min(options.sampling.domain.max_vertices,
               std::max<std::size_t>(kMinFineBudget, kFineBudgetPerSample * points.size()));
  const unsigned threads = detail::resolve_threads(options.sampling.threads);
  tessellation_options.threads = threads;
  const detail::CutTessellation tessellation =
      detail::build_cut_tessellation(input, topology, edge_is_crease, tessellation_options);
  if (!progress(Stage::kRemesh, kSampleEnd + 0.5 * (kConnectEnd - kSampleEnd))) return cancelled();
  const detail::FineFaceLocator locator(tessellation);
  std::vector<char> on_feature;
  detail::Labelling labelling;
  // Labelled, then samples added where a cell is no disk or a feature cell reaches too far
  // (kCellRepairRounds at most) and, once none is, where the dual is pinched
  // (kPinchRepairRounds at most), each time labelled again. The first round's samples were
  // located before the tessellation.
  int cell_rounds = 0;
  int pinch_rounds = 0;
  int gap_rounds = 0;
  std::vector<std::size_t> fill_samples;  // indices of the samples the count fill added
  // The dual of the current labelling, once the pinch test has read it off.
  std::optional<std::vector<detail::SupportedTriangle>> dual;
  detail::CellDefectFinder cell_defects(tessellation);
  bool floor_done = false;
  // Per sample: its input component's root.
  auto piece_of_samples = [&] {
    std::vector<std::uint32_t> piece(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const FaceIndex face = checked_face_of_input[points.source_faces[i]];
      piece[i] = prepared->vertex_component[input.faces[face][0]];
    }
    return piece;
  };
  // Per cut vertex: its input component's root.
  std::vector<std::uint32_t> vertex_piece(tessellation.mesh.positions.size());
  for (FaceIndex f = 0; f < tessellation.mesh.faces.size(); ++f) {
    const std::uint32_t piece =
        prepared->vertex_component[input.faces[tessellation.parent_face[f]][0]];
    for (const VertexIndex v : tessellation.mesh.faces[f]) vertex_piece[v] = piece;
  }
  for (bool first = true;; first = false) {
    if (!first) {
      support = locate_samples(input, topology, edge_is_crease, checked_face_of_input, points);
    }
    on_feature.assign(points.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      on_feature[i] = support.on_crease[i] || support.on_boundary[i];
    }
    // The samples before this round's added ones are where they were: the labelling is
    // updated around the added ones.
    labelling = detail::label_vertices(tessellation, locator, support.seeds, on_feature, threads,
                                       first ? nullptr : &labelling);
    dual.reset();
    std::size_t added = 0;
    if (first) {
      // Input components the samples missed get one, and the repairs below the rest.
      const detail::CellDefects unsampled =
          detail::find_unsampled_pieces(tessellation, labelling, vertex_piece, points.positions);
      added =
          detail::add_samples(tessellation, unsampled, input, topology, checked.input_face, points);
    }
    if (added == 0 && cell_rounds < kCellRepairRounds) {
      const detail::CellDefects defects = cell_defects.find(
          labelling, points.positions, points.radii, on_feature, kFeatureReach, typical_radius);
      added =
          detail::add_samples(tessellation, defects, input, topology, checked.input_face, points);
      cell_rounds += added > 0;
    }
    if (added == 0 && pinch_rounds < kPinchRepairRounds) {
      dual = detail::dual_triangles(tessellation, labelling);
      const detail::CellDefects pinches =
          detail::find_dual_pinches(tessellation, labelling, *dual, points.radii, on_feature);
      added =
          detail::add_samples(tessellation, pinches, input, topology, checked.input_face, points);
      pinch_rounds += added > 0;
    }
    if (added == 0 && !floor_done) {
      // Components whose few samples give no triangle get samples up to their floor, before
      // the count fill (which then counts them).
      floor_done = true;
      if (!dual) dual = detail::dual_triangles(tessellation, labelling);
      added = add_floor_samples(tessellation, vertex_piece, *dual, piece_of_samples(),
                                prepared->component_is_open, input, topology, checked.input_face,
                                points);
    }
    if (added == 0 && gap_rounds < kCountGapRounds && points.size() < goal.fill_below) {
      // Short of N after the repairs: samples in the largest gaps, the repairs then run again
      // around them (those rounds left).
      const detail::CellDefects gaps = detail::find_count_gaps(
          tessellation, labelling, points.radii, goal.fill_to - points.size());
      const std::size_t filled =
          detail::add_samples(tessellation, gaps, input, topology, checked.input_face, points);
      for (std::size_t i = points.size() - filled; i < points.size(); ++i)
        fill_samples.push_back(i);
      ++gap_rounds;
      if (filled == 0) break;
      report.count_fill_vertices += filled;
      dual.reset();
      continue;
    }
    if (added == 0) break;
    report.added_vertices += added;
  }
  if (!progress(Stage::kRemesh, kSampleEnd + 0.8 * (kConnectEnd - kSampleEnd))) return cancelled();

  if (goal.is_exact && !fill_samples.empty() && points.size() > goal.fill_to) {
    const std::size_t excess = std::min(points.size() - goal.fill_to, fill_samples.size());
    std::vector<char> drop(points.size(), 0);
    for (std::size_t k = 0; k < excess; ++k) drop[fill_samples[fill_samples.size() - 1 - k]] = 1;
    erase_points(drop, points);
    report.count_fill_vertices -= excess;
    support = locate_samples(input, topology, edge_is_crease, checked_face_of_input, points);
    on_feature.assign(points.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      on_feature[i] = support.on_crease[i] || support.on_boundary[i];
    }
    labelling = detail::label_vertices(tessellation, locator, support.seeds, on_feature, threads);
    dual.reset();
  }
  round_out.vertices_before_fill = points.size() - report.count_fill_vertices;

  // The dual and its repairs.
  const detail::CutPairs pairs = detail::cut_pairs(tessellation, labelling);
  if (!dual) dual = detail::dual_triangles(tessellation, labelling);
  std::vector<detail::Triangle> triangles =
      detail::select_manifold(*dual, report.dropped_triangles);
  dual.reset();
  report.dropped_triangles += detail::drop_pillows(triangles);
  report.dropped_triangles += detail::drop_extra_fans(triangles, points.size());
  report.filled_holes = detail::fill_holes(triangles, points.positions, pairs, kMaxHoleLoop);
  report.dropped_triangles += detail::drop_boundary_caps(triangles, pairs);
  // Input components whose samples made no triangle of their own (pieces smaller than a
  // disk; their samples brought up to the floor above) get a tetrahedron (a triangle where
  // open) of their own instead of joining the parts they touch. Unused samples then go into
  // the nearest triangle of their own component, however far (at two radii, Duck at 20000
  // kept one 2.2 R away as a vertex of no triangle; 2CylinderEngine at 2000 kept 3-8 beyond
  // three), and the pieces the repairs above split out of one input component (mostly the
  // fans dropped at pinched vertices) are joined again.
  const std::vector<std::uint32_t> piece = piece_of_samples();
  report.closed_bare_parts = detail::close_bare_pieces(triangles, points.positions, points.normals,
                                                       piece, prepared->component_is_open);
  const std::vector<float> insert_within(points.size(), std::numeric_limits<float>::infinity());
  report.inserted_vertices =
      detail::insert_unused_vertices(triangles, points.positions, insert_within, piece);
  report.joined_pieces = detail::join_split_pieces(triangles, points.positions, piece);
  report.connect_ms = elapsed_ms(stage_start);

  // Feature edges: edges between two samples on a crease (or two on a boundary) whose cells
  // meet along it.
  auto feature_edges_of = [&](const std::vector<detail::Triangle>& faces) {
    std::vector<std::array<VertexIndex, 2>> edges;
    for (const auto& t : faces) {
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = std::min(t[k], t[(k + 1) % 3]);
        const VertexIndex b = std::max(t[k], t[(k + 1) % 3]);
        const bool crease = support.on_crease[a] && support.on_crease[b] && pairs.has_crease(a, b);
        const bool boundary =
            support.on_boundary[a] && support.on_boundary[b] && pairs.has_boundary(a, b);
        if (crease || boundary) edges.push_back({a, b});
      }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
  };

  // Improvement: Delaunay flips (feature edges stay).
  stage_start = Clock::now();
  if (!progress(Stage::kRemesh, kConnectEnd)) return cancelled();
  std::vector<std::array<VertexIndex, 2>> fixed = feature_edges_of(triangles);
  free_spanning_feature_edges(triangles, points.positions, fixed);
  if (options.flip_sweeps > 0) {
    report.flips = detail::delaunay_flips(triangles, points.positions, points.normals, fixed,
                                          options.flip_sweeps);
  }
  if (options.smoothing_iterations > 0) {
    const detail::ProjectionTarget target{input, topology, edge_is_crease, checked.input_face,
                                          checked_face_of_input};
    report.smoothing_moves = detail::smooth_tangentially(target, triangles, fixed, on_feature,
                                                         options.smoothing_iterations, points);
    if (options.flip_sweeps > 0) {
      report.flips += detail::delaunay_flips(triangles, points.positions, points.normals, fixed,
                                             options.flip_sweeps);
    }
  }
  // Vertices at an input corner whose own angle is below the bound: their triangles are
  // left to the flips (an angle there cannot reach it).
  const std::vector<double>& own_angle = prepared->own_angle;
  std::vector<char> at_sharp_corner(points.size(), 0);
  for (std::size_t v = 0; v < points.size(); ++v) {
    const Eigen::Vector3f& bary = points.barycentrics[v];
    const int nonzero = (bary[0] != 0.0f) + (bary[1] != 0.0f) + (bary[2] != 0.0f);
    if (nonzero != 1) continue;
    const FaceIndex face = checked_face_of_input[points.source_faces[v]];
    const int at = bary[0] != 0.0f ? 0 : bary[1] != 0.0f ? 1 : 2;
    at_sharp_corner[v] = own_angle[input.faces[face][at]] < kGoodAngleDegrees;
  }
  // The mesh's feature edges, kept through the collapses and splits of the angle repair.
  std::vector<std::array<VertexIndex, 2>> feature_edges;
  if (options.angle_repair_rounds > 0) {
    const detail::ProjectionTarget target{input, topology, edge_is_crease, checked.input_face,
                                          checked_face_of_input};
    detail::SurfaceMover mover(target, fixed, points.size());
    const detail::AngleRepairCounts repaired =
        detail::improve_small_angles(mover, triangles, fixed, on_feature, at_sharp_corner,
                                     kGoodAngleDegrees, options.angle_repair_rounds, points);
    report.angle_repair_moves = repaired.moves;
    report.angle_repair_flips = repaired.flips;
    feature_edges = feature_edges_of(triangles);
    const detail::CollapseSplitCounts paired = detail::collapse_split_small_angles(
        mover, triangles, fixed, feature_edges, on_feature, at_sharp_corner, kGoodAngleDegrees,
        kCollapseSplitRounds, std::min(options.angle_repair_rounds, kCollapseSplitRepairRounds),
        points);
    report.angle_repair_collapses = paired.collapses;
    report.angle_repair_splits = paired.splits;
  } else {
    feature_edges = feature_edges_of(triangles);
  }
  report.improve_ms = elapsed_ms(stage_start);

  // The mesh.
  AttributedMesh& out = result.mesh;
  out.faces = std::move(triangles);
  out.vertices = std::move(points);
  out.feature_edges = std::move(feature_edges);

  // The report's measures.
  stage_start = Clock::now();
  if (!progress(Stage::kRemesh, kImproveEnd)) return cancelled();
  const TriangleMesh output = out.triangles();
  report.vertex_count = output.positions.size();
  report.face_count = output.faces.size();
  report.feature_edges = out.feature_edges.size();
  const detail::AngleMeasure angles = detail::measure_angles(output);
  report.angle_histogram = angles.histogram;
  report.min_angle_degrees = angles.min_degrees;
  report.max_angle_degrees = angles.max_degrees;
  report.angles_below_30 = angles.below_30;
  for (FaceIndex f = 0; f < output.faces.size(); ++f) {
    const auto& face = output.faces[f];
    const bool at_corner =
        at_sharp_corner[face[0]] || at_sharp_corner[face[1]] || at_sharp_corner[face[2]];
    for (int k = 0; k < 3; ++k) {
      if (detail::corner_angle_degrees(output, f, k) >= kGoodAngleDegrees) continue;
      if (at_sharp_corner[face[k]]) ++report.angles_below_30_at_sharp_corners;
      if (!at_corner) ++report.angles_below_30_away_from_sharp_corners;
    }
  }
  const detail::TopologyMeasure output_topology = detail::measure_topology(output);
  report.output_manifold = output_topology.manifold;
  report.output_components = output_topology.components;
  report.output_euler = output_topology.euler;
  report.output_boundary_loops = output_topology.boundary_loops;
  report.measure_ms = elapsed_ms(stage_start);
  report.total_ms = elapsed_ms(start);
  progress(Stage::kDone, 1.0);
  return round_out;
}

// The symmetric Hausdorff distance between the checked input and the round's mesh, measured
// at half the samples' median radius.
void measure_hausdorff(const TriangleMesh& input, const Round& round, unsigned threads,
                       RemeshReport& report) {
  const TriangleMesh output = round.result.mesh.triangles();
  const double spacing = 0.5 * round.typical_radius;
  report.hausdorff = std::max(detail::one_sided_hausdorff(input, output, spacing, threads),
                              detail::one_sided_hausdorff(output, input, spacing, threads));
  const double diagonal = bounding_box(input).diagonal();
  report.hausdorff_over_diagonal = diagonal > 0 ? report.hausdorff / diagonal : 0.0;
}

}  // namespace

Result<RemeshResult> remesh(const TriangleMesh& mesh, const RemeshOptions& options) {
  const Clock::time_point start = Clock::now();
  if (auto valid = validate(options); !valid) return std::unexpected(valid.error());
  // The whole stage's estimate, before sampling (whose own check is then the smaller one).
  if (options.sampling.max_memory_bytes > 0) {
    auto fits = check_memory_budget(estimate_remesh_memory(mesh, options),
                                    options.sampling.max_memory_bytes);
    if (!fits) return std::unexpected(fits.error());
  }

  // Each round's progress is mapped into what the rounds before left ([0, 1) for the first);
  // its kDone is held back until the kept result is measured.
  const ProgressCallback& user_progress = options.sampling.progress;
  double floor = 0;
  double span = 1;
  double reported = 0;
  RemeshOptions round_options = options;
  if (user_progress) {
    round_options.sampling.progress = [&](const Progress& p) {
      if (p.stage == Stage::kDone) return true;
      reported = std::max(reported, floor + span * std::clamp(p.fraction, 0.0, 1.0));
      return user_progress(Progress{p.stage, reported, p.pass});
    };
  }

  // Repairs add vertices on top of the samples (small closed pieces, crease loops with one
  // sample, thin parts; on assemblies about in proportion to the samples). Where the count is
  // above its tolerance the samples are drawn again with a lowered target, the vertices per
  // sample of the first round taken as the slope and then the secant of the last two rounds;
  // where it is short, each round fills the largest gaps up to N. The round closest to N is
  // kept (the first on ties).
  const auto wanted = static_cast<long long>(options.sampling.target_count);
  const long long allowed =
      options.sampling.exact_count
          ? 0
          : std::max<long long>(1, static_cast<long long>(options.sampling.count_tolerance *
                                                          static_cast<double>(wanted)));
  const CountGoal goal{static_cast<std::size_t>(wanted - allowed), static_cast<std::size_t>(wanted),
                       options.sampling.exact_count};
  // The lowered rounds aim the samples and repairs a little under N: the fill closes the rest,
  // nothing takes a surplus off. Within the tolerance, at its middle.
  const long long aim =
      options.sampling.exact_count
          ? wanted -
                std::max<long long>(1, std::llround(kExactAimBelow * static_cast<double>(wanted)))
          : wanted;
  auto off_by = [&](const Round& r) {
    return static_cast<long long>(r.result.report.vertex_count) - wanted;
  };
  std::optional<RemeshInput> prepared;
  auto best = remesh_round(mesh, prepared, round_options, goal);
  if (!best) return std::unexpected(best.error());
  if (static_cast<std::size_t>(wanted) < prepared->vertex_floor) {
    return make_error(ErrorCode::kInvalidArgument,
                      "option 'target_count' = " + std::to_string(wanted) + " is below " +
                          std::to_string(prepared->vertex_floor) +
                          ", the fewest vertices that keep the input's " +
                          std::to_string(prepared->measure.components) +
                          " components (4 per closed one, 3 per open one)");
  }
  int rounds = 1;
  long long target = wanted;
  auto before_fill = [](const Round& r) { return static_cast<long long>(r.vertices_before_fill); };
  long long last_count = before_fill(*best);
  long long last_off = off_by(*best);
  long long previous_target = 0;  // the round before's, and its count before the fill
  long long previous_count = 0;
  while (rounds < kCountRounds && std::llabs(last_off) > allowed) {
    // Vertices per sample asked: the first round's ratio, then the secant of the last two.
    double slope = static_cast<double>(last_count) / static_cast<double>(target);
    if (rounds > 1 && target != previous_target) {
      slope = static_cast<double>(last_count - previous_count) /
              static_cast<double>(target - previous_target);
    }
    slope = std::clamp(slope, kMinCountSlope, kMaxCountSlope);
    const long long next = std::max<long long>(
        1, target - std::llround(static_cast<double>(last_count - aim) / slope));
    if (next == target) break;
    previous_target = target;
    previous_count = last_count;
    target = next;
    floor = reported;
    span = kRoundProgressShare * (1.0 - reported);
    round_options.sampling.target_count = static_cast<std::size_t>(target);
    auto attempt = remesh_round(mesh, prepared, round_options, goal);
    if (!attempt) {
      if (attempt.error().code == ErrorCode::kCancelled) return std::unexpected(attempt.error());
      break;  // the rounds before stand (for example a target too small for sample())
    }
    ++rounds;
    last_count = before_fill(*attempt);
    last_off = off_by(*attempt);
    if (std::llabs(last_off) < std::llabs(off_by(*best))) best = std::move(attempt);
  }
  RemeshResult& result = best->result;
  result.report.count_rounds = rounds;
  result.report.vertex_floor = prepared->vertex_floor;
  if (options.measure_hausdorff) {
    const Clock::time_point measure_start = Clock::now();
    measure_hausdorff(prepared->checked.mesh, *best,
                      detail::resolve_threads(options.sampling.threads), result.report);
    result.report.measure_ms += elapsed_ms(measure_start);
  }
  result.report.total_ms = elapsed_ms(start);
  if (user_progress) user_progress(Progress{Stage::kDone, 1.0, 0});
  return std::move(result);
}

}  // namespace bluedart::core
