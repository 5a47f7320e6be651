#include "bluedart/core/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace bluedart::core {

namespace {

constexpr VertexIndex kNoVertex = 0xffffffffu;

// Sorts a short range by insertion (the per-vertex lists here hold about a dozen items), a
// long one with std::sort.
template <class Iterator, class Less>
void sort_small(Iterator first, Iterator last, Less less) {
  if (last - first > 32) {
    std::sort(first, last, less);
    return;
  }
  for (Iterator i = first + 1; i < last; ++i) {
    auto value = std::move(*i);
    Iterator j = i;
    for (; j != first && less(value, *(j - 1)); --j) *j = std::move(*(j - 1));
    *j = std::move(value);
  }
}

// Disjoint sets with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t count) : parent_(count), size_(count, 1) {
    std::iota(parent_.begin(), parent_.end(), std::uint32_t{0});
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  // Returns true when x and y were in different sets.
  bool unite(std::uint32_t x, std::uint32_t y) {
    x = find(x);
    y = find(y);
    if (x == y) return false;
    if (size_[x] < size_[y]) std::swap(x, y);
    parent_[y] = x;
    size_[x] += size_[y];
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> size_;
};

std::string format_double(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

// Welds bit-identical positions among the vertices marked in `is_referenced`. Returns the
// representative of each vertex (itself when not welded).
std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

std::uint64_t bits_of(double value) {
  if (value == 0.0) value = 0.0;  // -0.0 and +0.0 are the same position
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// Stable LSD radix sort of (hash << 32 | payload) items by their upper 32 bits.
void sort_by_hash(std::vector<std::uint64_t>& items) {
  std::vector<std::uint64_t> scratch(items.size());
  constexpr int kShifts[3] = {32, 43, 54};
  constexpr int kWidths[3] = {11, 11, 10};
  std::vector<std::uint32_t> counts(std::size_t{1} << 11);
  for (int pass = 0; pass < 3; ++pass) {
    const std::uint64_t mask = (std::uint64_t{1} << kWidths[pass]) - 1;
    std::fill(counts.begin(), counts.end(), 0u);
    for (std::uint64_t item : items) ++counts[(item >> kShifts[pass]) & mask];
    std::uint32_t running = 0;
    for (std::uint32_t& count : counts) {
      const std::uint32_t here = count;
      count = running;
      running += here;
    }
    for (std::uint64_t item : items) scratch[counts[(item >> kShifts[pass]) & mask]++] = item;
    items.swap(scratch);
  }
}

// Groups the items (hash << 32 | payload, sorted by hash with payloads ascending inside a hash)
// into runs of equal hash and calls same(a, b) only within a run, to tell true matches from
// hash collisions. For each payload that equals an earlier one, calls on_match(later, first).
template <class Same, class OnMatch>
void match_equal(const std::vector<std::uint64_t>& items, Same same, OnMatch on_match) {
  for (std::size_t begin = 0; begin < items.size();) {
    std::size_t end = begin + 1;
    while (end < items.size() && (items[end] >> 32) == (items[begin] >> 32)) ++end;
    for (std::size_t i = begin + 1; i < end; ++i) {
      const auto later = static_cast<std::uint32_t>(items[i]);
      for (std::size_t j = begin; j < i; ++j) {
        const auto earlier = static_cast<std::uint32_t>(items[j]);
        if (same(earlier, later)) {
          on_match(later, earlier);
          break;
        }
      }
    }
    begin = end;
  }
}

// Welds bit-identical positions among the vertices marked in `is_referenced` (hashing, then a
// radix sort by hash). Returns the representative of each vertex: the lowest index of its
// position, or itself.
std::vector<VertexIndex> weld_exact(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<bool>& is_referenced) {
  std::vector<std::uint64_t> items;
  items.reserve(positions.size());
  for (VertexIndex v = 0; v < positions.size(); ++v) {
    if (!is_referenced[v]) continue;
    const Eigen::Vector3d& p = positions[v];
    const std::uint64_t hash =
        mix64(bits_of(p.x()) ^ mix64(bits_of(p.y()) ^ mix64(bits_of(p.z()))));
    items.push_back((hash & 0xffffffff00000000ull) | v);
  }
  sort_by_hash(items);
  std::vector<VertexIndex> representative(positions.size());
  std::iota(representative.begin(), representative.end(), VertexIndex{0});
  match_equal(
      items, [&](VertexIndex a, VertexIndex b) { return positions[a] == positions[b]; },
      [&](VertexIndex later, VertexIndex first) { representative[later] = representative[first]; });
  return representative;
}

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellKeyHash {
  std::size_t operator()(const CellKey& key) const {
    std::uint64_t h = static_cast<std::uint64_t>(key.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(key.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(key.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

// Welds referenced vertices closer than `distance` to an earlier representative, found through
// a uniform grid of cell size `distance` (27 neighbouring cells per query).
std::vector<VertexIndex> weld_within(const std::vector<Eigen::Vector3d>& positions,
                                     const std::vector<bool>& is_referenced,
                                     const Eigen::Vector3d& origin, double distance) {
  std::vector<VertexIndex> representative(positions.size());
  std::iota(representative.begin(), representative.end(), VertexIndex{0});
  std::unordered_map<CellKey, VertexIndex, CellKeyHash> cell_head;
  std::vector<VertexIndex> next_in_cell(positions.size(), kNoVertex);
  const double squared = distance * distance;
  const auto cell_of = [&](const Eigen::Vector3d& p) {
    return CellKey{static_cast<std::int64_t>(std::floor((p.x() - origin.x()) / distance)),
                   static_cast<std::int64_t>(std::floor((p.y() - origin.y()) / distance)),
                   static_cast<std::int64_t>(std::floor((p.z() - origin.z()) / distance))};
  };
  for (VertexIndex v = 0; v < positions.size(); ++v) {
    if (!is_referenced[v]) continue;
    const CellKey cell = cell_of(positions[v]);
    VertexIndex found = kNoVertex;
    for (std::int64_t dx = -1; dx <= 1 && found == kNoVertex; ++dx) {
      for (std::int64_t dy = -1; dy <= 1 && found == kNoVertex; ++dy) {
        for (std::int64_t dz = -1; dz <= 1 && found == kNoVertex; ++dz) {
          const auto it = cell_head.find(CellKey{cell.x + dx, cell.y + dy, cell.z + dz});
          if (it == cell_head.end()) continue;
          for (VertexIndex r = it->second; r != kNoVertex; r = next_in_cell[r]) {
            if ((positions[r] - positions[v]).squaredNorm() <= squared) {
              found = r;
              break;
            }
          }
        }
      }
    }
    if (found != kNoVertex) {
      representative[v] = found;
      continue;
    }
    auto [it, inserted] = cell_head.try_emplace(cell, v);
    if (!inserted) {
      next_in_cell[v] = it->second;
      it->second = v;
    }
  }
  return representative;
}

}  // namespace

double BoundingBox::diagonal() const {
  if ((min.array() > max.array()).any()) return 0.0;
  return (max - min).norm();
}

double face_area(const TriangleMesh& mesh, FaceIndex face) {
  const auto& f = mesh.faces[face];
  return triangle_area(mesh.positions[f[0]], mesh.positions[f[1]], mesh.positions[f[2]]);
}

double surface_area(const TriangleMesh& mesh) {
  double total = 0.0;
  for (FaceIndex f = 0; f < mesh.faces.size(); ++f) total += face_area(mesh, f);
  return total;
}

Eigen::Vector3d face_normal(const TriangleMesh& mesh, FaceIndex face) {
  const auto& f = mesh.faces[face];
  const Eigen::Vector3d& a = mesh.positions[f[0]];
  const Eigen::Vector3d cross = (mesh.positions[f[1]] - a).cross(mesh.positions[f[2]] - a);
  const double length = cross.norm();
  if (!(length > 0.0)) return Eigen::Vector3d::Zero();
  return cross / length;
}

BoundingBox bounding_box(const TriangleMesh& mesh) {
  BoundingBox box;
  for (const Eigen::Vector3d& p : mesh.positions) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

Result<CheckedMesh> check_mesh(const TriangleMesh& mesh, const MeshCheckOptions& options) {
  if (!(options.weld_tolerance >= 0.0 && options.weld_tolerance <= 1e-3)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "weld_tolerance " + format_double(options.weld_tolerance) +
                          " is outside [0, 1e-3]");
  }
  if (!(options.min_face_area >= 0.0 && options.min_face_area <= 1e-6)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "min_face_area " + format_double(options.min_face_area) +
                          " is outside [0, 1e-6]");
  }
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t input_face_count = mesh.faces.size();
  if (vertex_count == 0 || input_face_count == 0) {
    return make_error(ErrorCode::kBadInput,
                      "mesh is empty: " + std::to_string(vertex_count) + " vertices, " +
                          std::to_string(input_face_count) + " faces");
  }
  if (vertex_count >= kNoVertex || input_face_count >= 0x55555555u) {
    // Face corners (3 per face) are 32-bit union-find elements.
    return make_error(ErrorCode::kLimitExceeded,
                      "mesh has " + std::to_string(vertex_count) + " vertices and " +
                          std::to_string(input_face_count) +
                          " faces; at most 2^32-2 vertices and 1431655764 faces are supported");
  }

  MeshCheckReport report;
  report.input_vertices = vertex_count;
  report.input_faces = input_face_count;

  // Phase 1: reject what cannot be repaired (non-finite coordinates, dangling indices).
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const Eigen::Vector3d& p = mesh.positions[v];
    for (int axis = 0; axis < 3; ++axis) {
      if (!std::isfinite(p[axis])) {
        return make_error(ErrorCode::kBadInput, "vertex " + std::to_string(v) + " coordinate " +
                                                    "xyz"[axis] + " is " +
                                                    format_double(p[axis]));
      }
    }
  }
  std::vector<bool> is_referenced(vertex_count, false);
  for (std::size_t f = 0; f < input_face_count; ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const VertexIndex v = mesh.faces[f][corner];
      if (v >= vertex_count) {
        return make_error(ErrorCode::kBadInput,
                          "face " + std::to_string(f) + " index " + std::to_string(v) +
                              " is out of range (mesh has " + std::to_string(vertex_count) +
                              " vertices)");
      }
      is_referenced[v] = true;
    }
  }

  // Phase 2: weld. Only referenced vertices take part, so an unreferenced copy of a used
  // position is reported as unused, not as welded.
  BoundingBox box;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (!is_referenced[v]) continue;
    box.min = box.min.cwiseMin(mesh.positions[v]);
    box.max = box.max.cwiseMax(mesh.positions[v]);
  }
  const double diagonal = box.diagonal();
  // Below 1e-15 of the diagonal a tolerance is under the coordinates' rounding (and grid cell
  // coordinates would overflow): weld bit-identical positions only.
  const double weld_distance = options.weld_tolerance * diagonal;
  const bool use_grid = options.weld_tolerance >= 1e-15 && weld_distance > 0.0;
  const std::vector<VertexIndex> representative =
      use_grid ? weld_within(mesh.positions, is_referenced, box.min, weld_distance)
               : weld_exact(mesh.positions, is_referenced);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (representative[v] != v) ++report.welded_vertices;
  }

  // Phase 3: drop degenerate faces (repeated index after the weld, or tiny area).
  const double min_area = options.min_face_area * diagonal * diagonal;
  std::vector<std::array<VertexIndex, 3>> faces;
  faces.reserve(input_face_count);
  for (const auto& input_face : mesh.faces) {
    const std::array<VertexIndex, 3> face{representative[input_face[0]],
                                          representative[input_face[1]],
                                          representative[input_face[2]]};
    if (face[0] == face[1] || face[1] == face[2] || face[0] == face[2]) {
      ++report.degenerate_faces;
      continue;
    }
    const double area = triangle_area(mesh.positions[face[0]], mesh.positions[face[1]],
                                      mesh.positions[face[2]]);
    if (!(area > 0.0) || area < min_area) {
      ++report.degenerate_faces;
      continue;
    }
    faces.push_back(face);
  }

  // Phase 4: drop duplicate faces (same vertex set, any order or winding); the first stays.
  // Faces are hashed by their sorted vertex triple and radix-sorted by hash.
  {
    const auto sorted_triple = [&](std::size_t f) {
      std::array<VertexIndex, 3> t = faces[f];
      if (t[0] > t[1]) std::swap(t[0], t[1]);
      if (t[1] > t[2]) std::swap(t[1], t[2]);
      if (t[0] > t[1]) std::swap(t[0], t[1]);
      return t;
    };
    std::vector<std::uint64_t> items(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const std::array<VertexIndex, 3> t = sorted_triple(f);
      const std::uint64_t hash = mix64((static_cast<std::uint64_t>(t[0]) << 32 | t[1]) ^
                                       mix64(t[2] + 0x9e3779b97f4a7c15ull));
      items[f] = (hash & 0xffffffff00000000ull) | f;
    }
    sort_by_hash(items);
    std::vector<bool> is_duplicate(faces.size(), false);
    match_equal(
        items, [&](std::uint32_t a, std::uint32_t b) { return sorted_triple(a) == sorted_triple(b); },
        [&](std::uint32_t later, std::uint32_t) { is_duplicate[later] = true; });
    std::size_t kept = 0;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (is_duplicate[f]) {
        ++report.duplicate_faces;
      } else {
        faces[kept++] = faces[f];
      }
    }
    faces.resize(kept);
  }

  if (faces.empty()) {
    return make_error(ErrorCode::kBadInput,
                      "mesh has no non-degenerate faces (" + std::to_string(input_face_count) +
                          " input faces, " + std::to_string(report.degenerate_faces) +
                          " degenerate, " + std::to_string(report.duplicate_faces) +
                          " duplicate)");
  }

  // Phase 5: compact the vertices the remaining faces use, keeping their input order.
  std::vector<VertexIndex> new_index(vertex_count, kNoVertex);
  for (const auto& face : faces) {
    for (VertexIndex v : face) new_index[v] = 0;
  }
  CheckedMesh checked;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (new_index[v] == kNoVertex) continue;
    new_index[v] = static_cast<VertexIndex>(checked.mesh.positions.size());
    checked.mesh.positions.push_back(mesh.positions[v]);
  }
  for (auto& face : faces) {
    for (VertexIndex& v : face) v = new_index[v];
  }
  checked.mesh.faces = std::move(faces);
  const std::vector<std::array<VertexIndex, 3>>& out_faces = checked.mesh.faces;
  const std::size_t out_vertex_count = checked.mesh.positions.size();
  report.output_vertices = out_vertex_count;
  report.output_faces = out_faces.size();
  report.unused_vertices = vertex_count - report.welded_vertices - out_vertex_count;

  // Phase 6: edge and vertex topology, one vertex at a time. Every face at v contributes its
  // two other vertices to v's link. An edge (v, x) has as many faces as x occurs in the link
  // (counted at the lower endpoint). Faces at v sharing an edge (v, x) belong to one fan; a
  // vertex with more than one fan is pinched (non-manifold vertex).
  {
    // Counts, inclusive prefix sums (row ends), then each row filled from its end, which
    // leaves link_start[v] at the start of row v.
    std::vector<std::uint32_t> link_start(out_vertex_count + 1, 0);
    for (const auto& face : out_faces) {
      for (VertexIndex v : face) ++link_start[v];
    }
    for (std::size_t v = 1; v < out_vertex_count; ++v) link_start[v] += link_start[v - 1];
    link_start[out_vertex_count] = link_start[out_vertex_count - 1];
    std::vector<FaceIndex> link(link_start[out_vertex_count]);  // faces at each vertex
    for (FaceIndex f = static_cast<FaceIndex>(out_faces.size()); f-- > 0;) {
      for (VertexIndex v : out_faces[f]) link[--link_start[v]] = f;
    }
    std::vector<std::uint64_t> ends;       // (link vertex << 32) | local face slot
    std::vector<std::uint32_t> fan_parent;  // local disjoint sets over v's faces
    const auto find = [&](std::uint32_t x) {
      while (fan_parent[x] != x) x = fan_parent[x] = fan_parent[fan_parent[x]];
      return x;
    };
    for (std::size_t v = 0; v < out_vertex_count; ++v) {
      const std::uint32_t first = link_start[v];
      const std::uint32_t degree = link_start[v + 1] - first;
      ends.clear();
      for (std::uint32_t i = 0; i < degree; ++i) {
        for (VertexIndex other : out_faces[link[first + i]]) {
          if (other != v) ends.push_back((static_cast<std::uint64_t>(other) << 32) | i);
        }
      }
      sort_small(ends.begin(), ends.end(), std::less<std::uint64_t>());
      fan_parent.resize(degree);
      std::iota(fan_parent.begin(), fan_parent.end(), std::uint32_t{0});
      std::uint32_t fans = degree;
      for (std::size_t begin = 0; begin < ends.size();) {
        const std::uint64_t other = ends[begin] >> 32;
        std::size_t end = begin + 1;
        while (end < ends.size() && (ends[end] >> 32) == other) ++end;
        if (other > v) {
          if (end - begin == 1) ++report.boundary_edges;
          if (end - begin >= 3) ++report.non_manifold_edges;
        }
        const std::uint32_t root = find(static_cast<std::uint32_t>(ends[begin]));
        for (std::size_t i = begin + 1; i < end; ++i) {
          const std::uint32_t r = find(static_cast<std::uint32_t>(ends[i]));
          if (r != root) {
            fan_parent[r] = root;
            --fans;
          }
        }
        begin = end;
      }
      if (fans > 1) ++report.non_manifold_vertices;
    }
  }

  // Phase 7: connected components by shared vertices.
  {
    DisjointSets vertices(out_vertex_count);
    std::size_t components = out_vertex_count;
    for (const auto& face : out_faces) {
      if (vertices.unite(face[0], face[1])) --components;
      if (vertices.unite(face[0], face[2])) --components;
    }
    report.components = components;
  }

  checked.report = report;
  return checked;
}

}  // namespace bluedart::core
