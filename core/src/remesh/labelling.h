#pragma once
// The labelling stage of the remesh: a fine tessellation of the input cut open along its
// creases, boundaries and non-manifold edges, and the samples' geodesic Voronoi labelling of its
// vertices. Private to core/src.
//
// The tessellation is the longest-edge bisection (domain/longest_edge_bisection.h): every fine
// face lies inside one input face, so input edges are unions of fine edges. Vertices are then
// duplicated per side of every cut edge, so the graph (with unfolded edges) does not cross a
// crease and no cell spreads over two sides of one: a sample on a crease or corner seeds every
// side it touches, and each side is labelled on its own.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/domain/surface_graph.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core::detail {

inline constexpr std::uint32_t kNoLabel = std::numeric_limits<std::uint32_t>::max();

/// What lies under a fine face side (slot f * 3 + k joins corners k and k + 1).
enum class SideKind : std::uint8_t {
  kInterior = 0,  // between two fine faces of one side: cells meet freely across it
  kCrease = 1,    // on a kept input crease or a non-manifold input edge: cut
  kBoundary = 2,  // on an input boundary edge
};

/// The cut fine tessellation with its graph.
struct CutTessellation {
  TriangleMesh mesh;                     // fine faces over duplicated (per side) vertices
  std::vector<FaceIndex> parent_face;    // face of the checked input holding each fine face
  std::vector<SideKind> side_kind;       // per face slot f * 3 + k
  std::vector<VertexIndex> fine_vertex;  // vertex of the uncut bisection of each cut vertex
  std::size_t fine_vertex_count = 0;     // vertices of the uncut bisection
  /// The crease and boundary edges of the uncut bisection (a < b), sorted: the 1-D domain of
  /// the features.
  std::vector<std::array<VertexIndex, 2>> feature_edges;
  SurfaceGraph graph;           // edges and unfolded edges of `mesh`
  double mean_edge_length = 0;  // of `mesh`, mesh units
  bool budget_limited = false;  // the vertex budget stopped the bisection early
};

struct TessellationOptions {
  double max_edge_length = 0;  // mesh units, > 0
  // Per input face (mesh units, each > 0), in place of max_edge_length; empty: that everywhere.
  std::vector<double> face_max_edge_length;
  std::size_t max_vertices = 4'000'000;  // of the bisection, before the cut
  unsigned threads = 1;                  // for the per-slot and per-vertex loops (>= 1)
};

/// Tessellates and cuts `input` (checked) along the edges whose `edge_is_crease` entry
/// (per `topology` edge; empty: no crease) is set, its boundaries and its non-manifold edges.
/// The same bytes for any `options.threads`.
CutTessellation build_cut_tessellation(const TriangleMesh& input, const MeshTopology& topology,
                                       const std::vector<std::uint8_t>& edge_is_crease,
                                       const TessellationOptions& options);

/// Per face of `input`, the smallest `value[i]` of the samples i that lie within `reach[i]`
/// (mesh units) of it, `fallback` for the faces no sample reaches: the remesh's fine edge
/// length per input face from the samples' radii. Each sample's faces are found from
/// `start_face[i]` (a face holding it, always taken) across the faces sharing a corner, as far
/// as they lie within reach.
/// \pre positions, reach, value and start_face have one entry per sample.
std::vector<double> smallest_value_per_face(const TriangleMesh& input, const MeshTopology& topology,
                                            const std::vector<Eigen::Vector3d>& positions,
                                            const std::vector<double>& reach,
                                            const std::vector<double>& value,
                                            const std::vector<FaceIndex>& start_face,
                                            double fallback);

/// One sample as the labelling sees it: its position and the input faces whose closure holds
/// it (one inside a face; every face around the input edge or vertex it lies on).
struct LabelSeed {
  Eigen::Vector3d position;
  std::vector<FaceIndex> input_faces;
};

/// The nearest sample of every vertex of the cut tessellation, ties to the lower sample index;
/// kNoLabel where no sample reaches. Two phases, so that the cells of the samples on creases and
/// boundaries own them: first the vertices on crease and boundary edges take the nearest of the
/// samples on those (`on_feature`) along those edges alone (a 1-D Voronoi diagram, shared by
/// every side); then the other vertices take the nearest sample by graph distance on the cut
/// mesh, from the fine faces holding each sample (their corners start at their Euclidean
/// distance) and from the labelled feature vertices (at their 1-D distance), which no other
/// cell may take.
/// `seed_faces[i]` lists the fine faces seeded by sample i (one per input face of its
/// closure).
struct Labelling {
  std::vector<std::uint32_t> label;  // per cut vertex
  std::vector<float> distance;       // per cut vertex (graph distance to its sample)
  std::vector<std::vector<FaceIndex>> seed_faces;
  bool is_update = false;  // label_vertices updated `previous` (its check passed): no full search
};

class FineFaceLocator;

/// Labels the cut tessellation's vertices by `seeds`. Deterministic: the same bytes for any
/// `threads` (>= 1; the seeds are located in parallel, the search is one). `previous`, when
/// given, is a labelling of the same tessellation by the first previous->seed_faces.size() of
/// `seeds`, unchanged (samples were added after them): their fine faces are reused, and its
/// labels are updated around the new samples and checked, vertex by vertex, against the
/// search's own rule; where the check fails the search runs in full. The result is the same
/// either way.
Labelling label_vertices(const CutTessellation& tessellation, const FineFaceLocator& locator,
                         const std::vector<LabelSeed>& seeds, const std::vector<char>& on_feature,
                         unsigned threads, const Labelling* previous = nullptr);

/// Finds the fine faces of given input faces that hold a point (a scan of the input face's fine
/// faces, or a grid over the fine faces of the input faces that hold more than 1024).
class FineFaceLocator {
 public:
  explicit FineFaceLocator(const CutTessellation& tessellation);
  ~FineFaceLocator();
  FineFaceLocator(const FineFaceLocator&) = delete;
  FineFaceLocator& operator=(const FineFaceLocator&) = delete;

  /// The fine face nearest to `p` among those whose parent is `input_face` (ties to the lower
  /// index), or kNoLabel when none lies within `max_distance`.
  std::uint32_t nearest_face(const Eigen::Vector3d& p, FaceIndex input_face,
                             double max_distance) const;

 private:
  struct Impl;
  const CutTessellation* tessellation_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bluedart::core::detail
