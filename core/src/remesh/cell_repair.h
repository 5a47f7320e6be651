#pragma once
// Cells of the labelling that are no topological disk, or feature cells stretched along a
// crease or boundary far beyond their sample's radius, and the samples added there. Private to
// core/src.
//
// The dual of a labelling is the restricted Delaunay triangulation only where every cell is a
// disk. A cell that is an annulus (its sample alone on a closed crease loop, or a ring around a
// part of the surface no other sample reaches) makes its sample a vertex of two fans and closes
// the part inside into a separate piece; one sample owning a long run of a crease makes long
// thin triangles across it. Both are repaired by adding samples there and labelling again.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/mesh/topology.h"
#include "bluedart/core/point_set.h"
#include "remesh/dual.h"
#include "remesh/labelling.h"

namespace bluedart::core::detail {

/// Where the labelling needs more samples: cut vertices and the sample whose cell holds each.
struct CellDefects {
  std::size_t non_disk_cells = 0;       // connected pieces of a cell with Euler characteristic != 1
  std::size_t non_disk_residue = 0;     // of those, in cells whose last sample did not help
  std::size_t stretched_features = 0;   // feature vertices farther than the reach from their sample
  std::size_t few_neighbour_cells = 0;  // cells off features with fewer than 3 neighbour cells
  std::size_t pinches = 0;              // dual triangles at a vertex of more than one fan
  std::size_t count_gaps = 0;           // samples wanted to bring the count up to N
  std::size_t unsampled_pieces = 0;     // input components no sample reaches
  std::vector<VertexIndex> at;          // cut vertices where a sample is wanted
  std::vector<std::uint32_t> owner;     // the sample owning each
};

/// Finds (1) the crease and boundary vertices whose distance to their sample exceeds
/// `feature_reach_over_radius` times the larger of its radius R and `typical_radius` (adaptive
/// radii are small on creases, their spacing there is not), taken from the farthest, skipping
/// those closer than 0.5 (R + R(s)) to a sample s on a feature (`samples`, `radii`,
/// `on_feature`) or than 1.0 (R + R(t)) to one t taken; (2) every connected piece of a cell
/// on the uncut tessellation (fine vertices of one label joined by fine edges; the copies of a
/// vertex along a cut are one when they carry the label) whose Euler characteristic V - E + F
/// is not 1 (an annulus, or a whole closed piece), at its vertex farthest from the sample,
/// unless one of (1) lies within R of it; (3) every cell with no crease or boundary vertex and
/// fewer than three neighbouring cells, at its farthest vertex unless an added one lies within
/// R/2. Deterministic (ties to the lower index).
CellDefects find_cell_defects(const CutTessellation& tessellation, const Labelling& labelling,
                              const std::vector<Eigen::Vector3d>& samples,
                              const std::vector<float>& radii, const std::vector<char>& on_feature,
                              double feature_reach_over_radius, double typical_radius);

/// find_cell_defects over the repair rounds of one tessellation: the findings of (2) and (3)
/// are kept per cell, and each call judges again only the cells that a vertex changing label or
/// distance since the call before belongs to, belonged to or borders (the others' pieces and
/// neighbours are unchanged). Every call returns what find_cell_defects returns, but for the
/// cells whose pieces in (2) are no nearer to disks than when a call before gave them a sample
/// (the sum of |1 - V + E - F| over them has not fallen): such a cell gets its next sample on
/// the piece's inner border (the farthest vertex of the border loop nearest its sample, behind
/// what the piece encloses), and after that none (counted in `non_disk_residue`), so the rounds
/// converge.
class CellDefectFinder {
 public:
  explicit CellDefectFinder(const CutTessellation& tessellation);

  /// find_cell_defects(tessellation, labelling, ...). \pre `labelling` is of the tessellation,
  /// and the samples of the call before are the first ones here, where they were, with the
  /// same radii (add_samples appends).
  CellDefects find(const Labelling& labelling, const std::vector<Eigen::Vector3d>& samples,
                   const std::vector<float>& radii, const std::vector<char>& on_feature,
                   double feature_reach_over_radius, double typical_radius);

 private:
  // A piece of a cell that is no disk: its smallest fine vertex and its label (the order in
  // which find_cell_defects takes them), its vertex farthest from the sample, the farthest of
  // its inner border (kNoLabel: none; judge()) and |1 - V + E - F| (1: an annulus or a whole
  // closed piece).
  struct Piece {
    VertexIndex first_fine = 0;
    std::uint32_t label = 0;
    VertexIndex farthest = 0;
    VertexIndex inner = 0;
    long long defect = 0;
  };
  // A boundary loop of the uncut tessellation: the cut vertices of its sides, its length.
  struct BoundaryLoop {
    std::vector<VertexIndex> vertices;
    double length = 0;
  };
  // Judges again the cells whose `judged` entry is set (one per sample).
  void judge(const Labelling& labelling, const std::vector<char>& judged,
             const std::vector<float>& radii);

  const CutTessellation* tessellation_;
  std::vector<char> is_feature_;  // per fine vertex: on a crease or boundary edge
  std::vector<BoundaryLoop> loops_;
  std::vector<std::array<VertexIndex, 2>> boundary_edges_;  // fine (a < b), sorted
  // The labelling of the call before, and the findings per cell.
  std::vector<std::uint32_t> label_;
  std::vector<float> distance_;
  std::vector<Piece> pieces_;  // sorted by (first_fine, label)
  // Per sample: the sum of the defects of its pieces when a sample was last added for them
  // (0: none added yet), and whether that one went on the inner border.
  std::vector<long long> repaired_defect_;
  std::vector<char> tried_inner_;
  std::vector<VertexIndex> few_neighbour_;  // per sample: the vertex (3) wants, or kNoLabel
};

/// Where the dual itself is no manifold although the cells may be disks: a part thinner than
/// the spacing whose ring of cells makes pillows or a vertex of two fans (a tail or a finger
/// closed off from the body). `dual` is dual_triangles() of `labelling`, taken as the remesh
/// keeps them (select_manifold, then drop_pillows). Each pillow's triangle, and each triangle at a vertex
/// of more than one fan whose sample is off the features (`on_feature`: on a crease, boundary
/// or non-manifold cut two fans are the input's own), wants a sample where its three cells
/// meet: at the corner, farthest from its sample, of a fine face carrying the three labels
/// (the centre of the surface Delaunay ball that restricted Delaunay refinement inserts). The
/// farthest are taken first, skipping any within 0.5 (R + R') of one taken.
CellDefects find_dual_pinches(const CutTessellation& tessellation, const Labelling& labelling,
                              const std::vector<SupportedTriangle>& dual,
                              const std::vector<float>& radii, const std::vector<char>& on_feature);

/// One sample for each input component that holds no sample (every cut vertex of it
/// unlabelled: a part smaller than the spacing that the sampler's disks missed), so that the
/// repairs above can give it the vertices of a mesh of its own: at its first cut vertex off the
/// features (else its first), owned by the sample nearest to it. `vertex_piece` gives each cut
/// vertex's input component; `samples` the samples' positions.
CellDefects find_unsampled_pieces(const CutTessellation& tessellation, const Labelling& labelling,
                                  const std::vector<std::uint32_t>& vertex_piece,
                                  const std::vector<Eigen::Vector3d>& samples);

/// Where `count` more samples go when the count is short of N (remesh()'s count rounds): the
/// cells' farthest vertices off the features (the places restricted Delaunay refinement would
/// insert at, the largest gaps of the set), taken in decreasing distance over the cell's radius,
/// one per cell and none closer than R + R' to one taken. Fewer when there are fewer such
/// cells. Deterministic (ties to the lower index).
CellDefects find_count_gaps(const CutTessellation& tessellation, const Labelling& labelling,
                            const std::vector<float>& radii, std::size_t count);

/// Appends one sample per `defects.at` vertex to `points`: on the input (`input` checked, its
/// `topology` and creases per edge, may be empty; `input_face` maps its faces to the caller's)
/// at the cut vertex, exactly on the input edge when the vertex lies on a crease or boundary
/// (then kSharp), with the owner's radius and the input's normal there. Returns how many.
std::size_t add_samples(const CutTessellation& tessellation, const CellDefects& defects,
                        const TriangleMesh& input, const MeshTopology& topology,
                        const std::vector<FaceIndex>& input_face, PointSet& points);

}  // namespace bluedart::core::detail
