#include "bluedart/core/mesh/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "common/disjoint_sets.h"
#include "common/large_array.h"
#include "common/parallel.h"

namespace bluedart::core {

namespace {

constexpr VertexIndex kNoVertex = 0xffffffffu;
// Vertices or faces per task of the chunked loops (a fixed size: the same chunks for any
// thread count, common/parallel.h).
constexpr std::size_t kChunk = 1 << 14;

// Per-element flags that chunks set at once (std::vector<bool> packs them into shared words).
using Flags = std::vector<char>;

// Sets flag to 1; atomically when several tasks may set the same one.
void set_flag(char& flag, bool shared) {
  if (shared) {
    std::atomic_ref<char>(flag).store(1, std::memory_order_relaxed);
  } else {
    flag = 1;
  }
}

std::string format_double(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

// splitmix64's finaliser: a cheap, well-mixed 64-bit hash step.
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
void sort_by_hash(detail::LargeVector<std::uint64_t>& items) {
  detail::LargeVector<std::uint64_t> scratch(items.size());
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
// into runs of equal hash and tells true matches from hash collisions with same(a, b). Each
// payload is compared with the first payload of every distinct value seen so far in its run
// (so identical copies cost one comparison each); for a payload equal to an earlier one,
// calls on_match(later, first).
template <class Same, class OnMatch>
void match_equal(const detail::LargeVector<std::uint64_t>& items, Same same, OnMatch on_match) {
  std::vector<std::uint32_t> firsts;  // first payload of each distinct value in the run
  for (std::size_t begin = 0; begin < items.size();) {
    std::size_t end = begin + 1;
    while (end < items.size() && (items[end] >> 32) == (items[begin] >> 32)) ++end;
    if (end - begin > 1) {
      firsts.assign(1, static_cast<std::uint32_t>(items[begin]));
      for (std::size_t i = begin + 1; i < end; ++i) {
        const auto later = static_cast<std::uint32_t>(items[i]);
        bool is_match = false;
        for (std::uint32_t first : firsts) {
          if (same(first, later)) {
            on_match(later, first);
            is_match = true;
            break;
          }
        }
        if (!is_match) firsts.push_back(later);
      }
    }
    begin = end;
  }
}

// Welds bit-identical positions among the vertices marked in `is_referenced` (hashing, then a
// radix sort by hash). Returns the representative of each vertex: the lowest index of its
// position, or itself.
std::vector<VertexIndex> weld_exact(const std::vector<Eigen::Vector3d>& positions,
                                    const Flags& is_referenced, unsigned threads) {
  // Items of the referenced vertices in index order, each chunk after the chunks before it.
  const std::size_t vertex_count = positions.size();
  const std::vector<std::size_t> before =
      detail::chunk_offsets(vertex_count, kChunk, threads, [&](std::size_t begin, std::size_t end) {
        std::size_t referenced = 0;
        for (std::size_t v = begin; v < end; ++v) referenced += is_referenced[v];
        return referenced;
      });
  detail::LargeVector<std::uint64_t> items(before.back());
  detail::for_each_chunk(
      vertex_count, kChunk, threads, [&](std::size_t chunk, std::size_t begin, std::size_t end) {
        std::size_t next = before[chunk];
        for (std::size_t v = begin; v < end; ++v) {
          if (!is_referenced[v]) continue;
          const Eigen::Vector3d& p = positions[v];
          const std::uint64_t hash =
              mix64(bits_of(p.x()) ^ mix64(bits_of(p.y()) ^ mix64(bits_of(p.z()))));
          items[next++] = (hash & 0xffffffff00000000ull) | v;
        }
      });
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

// Open-addressing map from grid cell to the newest representative in it (linear probing; it
// never holds more than half its capacity).
class CellTable {
 public:
  explicit CellTable(std::size_t max_entries) {
    std::size_t capacity = 16;
    while (capacity < 2 * max_entries) capacity *= 2;
    slots_.resize(capacity);
    mask_ = capacity - 1;
  }
  // The head of `cell`, kNoVertex when empty.
  VertexIndex find(const CellKey& cell) const {
    for (std::size_t i = hash(cell) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].head == kNoVertex) return kNoVertex;
      if (slots_[i].cell == cell) return slots_[i].head;
    }
  }
  // Sets the head of `cell` and returns the previous one (kNoVertex when new).
  VertexIndex exchange(const CellKey& cell, VertexIndex head) {
    for (std::size_t i = hash(cell) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].head == kNoVertex) {
        slots_[i] = {cell, head};
        return kNoVertex;
      }
      if (slots_[i].cell == cell) return std::exchange(slots_[i].head, head);
    }
  }

 private:
  struct Slot {
    CellKey cell{0, 0, 0};
    VertexIndex head = kNoVertex;
  };
  static std::size_t hash(const CellKey& cell) {
    return static_cast<std::size_t>(mix64(
        static_cast<std::uint64_t>(cell.x) ^
        mix64(static_cast<std::uint64_t>(cell.y) ^ mix64(static_cast<std::uint64_t>(cell.z)))));
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

// Welds referenced vertices closer than `distance` to an earlier representative (greedy, in
// index order). Grid cells are 2 * distance wide, so a neighbour in range lies in the vertex's
// cell or, per axis, the adjacent cell on the side of the vertex's half: 8 cells per query.
std::vector<VertexIndex> weld_within(const std::vector<Eigen::Vector3d>& positions,
                                     const Flags& is_referenced, const Eigen::Vector3d& origin,
                                     double distance) {
  std::vector<VertexIndex> representative(positions.size());
  std::iota(representative.begin(), representative.end(), VertexIndex{0});
  std::size_t referenced = 0;
  for (std::size_t v = 0; v < positions.size(); ++v) referenced += is_referenced[v];
  CellTable table(referenced);
  std::vector<VertexIndex> next_in_cell(positions.size(), kNoVertex);
  const double squared = distance * distance;
  const double cell_size = 2.0 * distance;
  for (VertexIndex v = 0; v < positions.size(); ++v) {
    if (!is_referenced[v]) continue;
    std::int64_t cell[3];
    std::int64_t step[3];
    for (int axis = 0; axis < 3; ++axis) {
      const double scaled = (positions[v][axis] - origin[axis]) / cell_size;
      const double floor = std::floor(scaled);
      cell[axis] = static_cast<std::int64_t>(floor);
      step[axis] = scaled - floor < 0.5 ? -1 : 1;
    }
    VertexIndex found = kNoVertex;
    for (int corner = 0; corner < 8 && found == kNoVertex; ++corner) {
      const CellKey key{cell[0] + ((corner & 1) ? step[0] : 0),
                        cell[1] + ((corner & 2) ? step[1] : 0),
                        cell[2] + ((corner & 4) ? step[2] : 0)};
      for (VertexIndex r = table.find(key); r != kNoVertex; r = next_in_cell[r]) {
        if ((positions[r] - positions[v]).squaredNorm() <= squared) {
          found = r;
          break;
        }
      }
    }
    if (found != kNoVertex) {
      representative[v] = found;
      continue;
    }
    next_in_cell[v] = table.exchange(CellKey{cell[0], cell[1], cell[2]}, v);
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

namespace {

// The steps of check_mesh, in order. Each fills its part of the report.
using Faces = std::vector<std::array<VertexIndex, 3>>;

// Step 1: reject what cannot be repaired (non-finite coordinates, dangling indices); the
// error names the first bad vertex, then the first bad face, in index order. On success,
// which vertices the faces reference.
Result<Flags> reject_unrepairable(const TriangleMesh& mesh, unsigned threads) {
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t input_face_count = mesh.faces.size();
  // The first bad element of each chunk (or none); the first chunk that has one names it.
  constexpr std::size_t kNone = ~std::size_t{0};
  std::vector<std::size_t> first_bad(detail::chunk_count(vertex_count, kChunk), kNone);
  detail::for_each_chunk(vertex_count, kChunk, threads,
                         [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                           for (std::size_t v = begin; v < end && first_bad[chunk] == kNone; ++v) {
                             if (!mesh.positions[v].allFinite()) first_bad[chunk] = v;
                           }
                         });
  for (const std::size_t v : first_bad) {
    if (v == kNone) continue;
    const Eigen::Vector3d& p = mesh.positions[v];
    const int axis = !std::isfinite(p.x()) ? 0 : !std::isfinite(p.y()) ? 1 : 2;
    return make_error(ErrorCode::kBadInput, "vertex " + std::to_string(v) + " coordinate " +
                                                "xyz"[axis] + " is " + format_double(p[axis]));
  }
  const bool shared = threads > 1 && input_face_count > kChunk;
  Flags is_referenced(vertex_count, 0);
  first_bad.assign(detail::chunk_count(input_face_count, kChunk), kNone);
  detail::for_each_chunk(input_face_count, kChunk, threads,
                         [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                           for (std::size_t f = begin; f < end; ++f) {
                             for (const VertexIndex v : mesh.faces[f]) {
                               if (v >= vertex_count) {
                                 first_bad[chunk] = f;
                                 return;
                               }
                               set_flag(is_referenced[v], shared);
                             }
                           }
                         });
  for (const std::size_t f : first_bad) {
    if (f == kNone) continue;
    const auto& face = mesh.faces[f];
    const VertexIndex v = face[0] >= vertex_count   ? face[0]
                          : face[1] >= vertex_count ? face[1]
                                                    : face[2];
    return make_error(ErrorCode::kBadInput, "face " + std::to_string(f) + " index " +
                                                std::to_string(v) + " is out of range (mesh has " +
                                                std::to_string(vertex_count) + " vertices)");
  }
  return is_referenced;
}

// Step 2: weld. Only referenced vertices take part, so an unreferenced copy of a used position
// is reported as unused, not as welded. The representative of each vertex, and the diagonal
// of the referenced vertices' box.
struct Weld {
  std::vector<VertexIndex> representative;
  double diagonal = 0;
};
Weld weld(const TriangleMesh& mesh, const Flags& is_referenced, const MeshCheckOptions& options,
          unsigned threads, MeshCheckReport& report) {
  const std::size_t vertex_count = mesh.positions.size();
  std::vector<BoundingBox> boxes(detail::chunk_count(vertex_count, kChunk));
  detail::for_each_chunk(vertex_count, kChunk, threads,
                         [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                           BoundingBox& box = boxes[chunk];
                           for (std::size_t v = begin; v < end; ++v) {
                             if (!is_referenced[v]) continue;
                             box.min = box.min.cwiseMin(mesh.positions[v]);
                             box.max = box.max.cwiseMax(mesh.positions[v]);
                           }
                         });
  BoundingBox box;  // minima and maxima: the same in any grouping
  for (const BoundingBox& part : boxes) {
    box.min = box.min.cwiseMin(part.min);
    box.max = box.max.cwiseMax(part.max);
  }
  const double diagonal = box.diagonal();
  // Below 1e-15 of the diagonal a tolerance is under the coordinates' rounding (and grid cell
  // coordinates would overflow): weld bit-identical positions only.
  const double weld_distance = options.weld_tolerance * diagonal;
  const bool use_grid = options.weld_tolerance >= 1e-15 && weld_distance > 0.0;
  std::vector<VertexIndex> representative =
      use_grid ? weld_within(mesh.positions, is_referenced, box.min, weld_distance)
               : weld_exact(mesh.positions, is_referenced, threads);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (representative[v] != v) ++report.welded_vertices;
  }
  return {std::move(representative), diagonal};
}

// Step 3: drop degenerate faces (repeated index after the weld, or tiny area); the input index
// of each face kept goes to `input_face_of`. Chunks of faces are judged at once; each chunk's
// kept faces go after those of the chunks before it.
Faces drop_degenerate(const TriangleMesh& mesh, const Weld& welded, const MeshCheckOptions& options,
                      unsigned threads, std::vector<FaceIndex>& input_face_of,
                      MeshCheckReport& report) {
  const std::size_t input_face_count = mesh.faces.size();
  const std::vector<VertexIndex>& representative = welded.representative;
  const double diagonal = welded.diagonal;
  const double min_area = options.min_face_area * diagonal * diagonal;
  Flags is_kept(input_face_count, 0);
  const std::vector<std::size_t> before = detail::chunk_offsets(
      input_face_count, kChunk, threads, [&](std::size_t begin, std::size_t end) {
        std::size_t kept = 0;
        for (std::size_t f = begin; f < end; ++f) {
          const auto& input_face = mesh.faces[f];
          const std::array<VertexIndex, 3> face{representative[input_face[0]],
                                                representative[input_face[1]],
                                                representative[input_face[2]]};
          if (face[0] == face[1] || face[1] == face[2] || face[0] == face[2]) continue;
          const double area = triangle_area(mesh.positions[face[0]], mesh.positions[face[1]],
                                            mesh.positions[face[2]]);
          if (!(area > 0.0) || area < min_area) continue;
          is_kept[f] = 1;
          ++kept;
        }
        return kept;
      });
  report.degenerate_faces += input_face_count - before.back();
  Faces faces;
  detail::resize_advised(faces, before.back(), threads);
  detail::resize_advised(input_face_of, before.back(), threads);
  detail::for_each_chunk(input_face_count, kChunk, threads,
                         [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                           std::size_t next = before[chunk];
                           for (std::size_t f = begin; f < end; ++f) {
                             if (!is_kept[f]) continue;
                             const auto& input_face = mesh.faces[f];
                             faces[next] = {representative[input_face[0]],
                                            representative[input_face[1]],
                                            representative[input_face[2]]};
                             input_face_of[next++] = static_cast<FaceIndex>(f);
                           }
                         });
  return faces;
}

// Step 4: compact the vertices the remaining faces use, keeping their input order; the faces
// are renumbered in place.
std::vector<Eigen::Vector3d> compact_vertices(const TriangleMesh& mesh, Faces& faces,
                                              unsigned threads, MeshCheckReport& report) {
  const std::size_t vertex_count = mesh.positions.size();
  const bool shared = threads > 1 && faces.size() > kChunk;
  Flags is_used(vertex_count, 0);
  detail::parallel_for(faces.size(), kChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      for (const VertexIndex v : faces[f]) set_flag(is_used[v], shared);
    }
  });
  const std::vector<std::size_t> before =
      detail::chunk_offsets(vertex_count, kChunk, threads, [&](std::size_t begin, std::size_t end) {
        std::size_t used = 0;
        for (std::size_t v = begin; v < end; ++v) used += is_used[v];
        return used;
      });
  std::vector<Eigen::Vector3d> positions;
  detail::resize_advised(positions, before.back(), threads);
  detail::LargeVector<VertexIndex> new_index(vertex_count, kNoVertex);
  detail::for_each_chunk(vertex_count, kChunk, threads,
                         [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                           auto next = static_cast<VertexIndex>(before[chunk]);
                           for (std::size_t v = begin; v < end; ++v) {
                             if (!is_used[v]) continue;
                             positions[next] = mesh.positions[v];
                             new_index[v] = next++;
                           }
                         });
  detail::parallel_for(faces.size(), kChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      for (VertexIndex& v : faces[f]) v = new_index[v];
    }
  });
  const std::size_t out_vertex_count = positions.size();
  report.output_vertices = out_vertex_count;
  report.unused_vertices = vertex_count - report.welded_vertices - out_vertex_count;
  return positions;
}

// A face at a vertex: the face and its two other vertices, sorted.
struct Corner {
  FaceIndex face;
  VertexIndex low, high;
};

// Whether two of a vertex's corners have the same other pair, from its corners' ends
// (other vertex << 32 | corner), sorted: such corners share each group of equal ends.
bool has_duplicate_corners(const std::vector<Corner>& corners,
                           const std::vector<std::uint64_t>& ends) {
  for (std::size_t first = 0; first < ends.size();) {
    std::size_t last = first + 1;
    while (last < ends.size() && (ends[last] >> 32) == (ends[first] >> 32)) ++last;
    for (std::size_t i = first; i < last; ++i) {
      const Corner& x = corners[static_cast<std::uint32_t>(ends[i])];
      for (std::size_t j = i + 1; j < last; ++j) {
        const Corner& y = corners[static_cast<std::uint32_t>(ends[j])];
        if (x.low == y.low && x.high == y.high) return true;
      }
    }
    first = last;
  }
  return false;
}

// Removes from vertex v's corners (in face order) those whose other pair an earlier face
// has, keeping the order of the rest; marks and counts the removed faces that v owns (their
// lowest vertex).
void drop_duplicate_corners(std::size_t v, std::vector<Corner>& corners, Flags& is_duplicate,
                            std::size_t& duplicate_count) {
  std::vector<Corner> sorted = corners;
  std::sort(sorted.begin(), sorted.end(), [](const Corner& x, const Corner& y) {
    if (x.low != y.low) return x.low < y.low;
    if (x.high != y.high) return x.high < y.high;
    return x.face < y.face;
  });
  std::vector<FaceIndex> dropped;
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i].low != sorted[i - 1].low || sorted[i].high != sorted[i - 1].high) continue;
    dropped.push_back(sorted[i].face);
    if (sorted[i].low > v) {
      is_duplicate[sorted[i].face] = 1;
      ++duplicate_count;
    }
  }
  std::sort(dropped.begin(), dropped.end());
  std::erase_if(corners, [&](const Corner& corner) {
    return std::binary_search(dropped.begin(), dropped.end(), corner.face);
  });
}

// Step 5: duplicate faces and edge/vertex topology, per vertex, in one pass over the
// vertices (in chunks on `threads` threads). The faces at v are listed with their two other
// vertices, and their ends (the other vertices) sorted.
// - Faces at v with the same other pair are duplicates (same vertex set, any winding): the
//   first in input order stays, the others are skipped at every vertex (each vertex of a face
//   sees the same faces with its vertex set, so each decides alike); the face's lowest vertex
//   (its owner) marks and counts them. Two such faces share both their ends, so they are looked
//   for within the groups of equal ends alone.
// - An edge (v, x) has as many faces as x occurs among the other vertices (counted at the
//   lower endpoint): one is a boundary edge, three or more a non-manifold edge.
// - Faces at v sharing an edge (v, x) belong to one fan; more than one fan is a pinched
//   (non-manifold) vertex.
// Counts are summed over the chunks. Returns which faces are duplicates; the faces at each
// vertex (rows in face order) are left in `vertex_faces`.
Flags find_duplicates_and_count_topology(const Faces& faces, std::size_t out_vertex_count,
                                         unsigned threads, MeshCheckReport& report,
                                         VertexFaceTable& vertex_faces) {
  // The faces at each vertex, each row in input order: on several threads each thread reads
  // every face and counts, then fills, only the rows of its own range of vertices, so every
  // row is in face order as one thread makes it (no shared counters, no sort).
  const std::size_t parts =
      std::max<std::size_t>(1, std::min<std::size_t>(threads, faces.size() / kChunk));
  auto for_each_corner = [&](std::size_t part, auto&& visit) {
    const auto lo = static_cast<VertexIndex>(out_vertex_count * part / parts);
    const auto hi = static_cast<VertexIndex>(out_vertex_count * (part + 1) / parts);
    for (std::size_t f = 0; f < faces.size(); ++f) {
      for (const VertexIndex v : faces[f]) {
        if (v >= lo && v < hi) visit(v, static_cast<FaceIndex>(f));
      }
    }
  };
  std::vector<std::uint32_t>& link_start = vertex_faces.offsets;
  detail::resize_advised(link_start, out_vertex_count + 1, threads);
  detail::for_each_chunk(
      parts, 1, static_cast<unsigned>(parts), [&](std::size_t part, std::size_t, std::size_t) {
        for_each_corner(part, [&](VertexIndex v, FaceIndex) { ++link_start[v + 1]; });
      });
  for (std::size_t v = 0; v < out_vertex_count; ++v) link_start[v + 1] += link_start[v];
  std::vector<FaceIndex>& link = vertex_faces.faces;
  detail::resize_advised(link, link_start[out_vertex_count], threads);
  {
    detail::LargeVector<std::uint32_t> fill(link_start.begin(), link_start.end() - 1);
    detail::for_each_chunk(
        parts, 1, static_cast<unsigned>(parts), [&](std::size_t part, std::size_t, std::size_t) {
          for_each_corner(part, [&](VertexIndex v, FaceIndex f) { link[fill[v]++] = f; });
        });
  }
  const auto corner_at = [&](std::size_t v, FaceIndex f) {
    const auto& face = faces[f];
    const std::uint32_t slot = face[0] == v ? 0 : (face[1] == v ? 1 : 2);
    VertexIndex a = face[(slot + 1) % 3];
    VertexIndex b = face[(slot + 2) % 3];
    if (a > b) std::swap(a, b);
    return Corner{f, a, b};
  };
  const std::size_t chunks = detail::chunk_count(out_vertex_count, kChunk);
  Flags is_duplicate(faces.size(), 0);
  std::vector<std::size_t> duplicates(chunks, 0);
  struct Counts {
    std::size_t boundary_edges = 0, non_manifold_edges = 0, non_manifold_vertices = 0;
  };
  std::vector<Counts> counts(chunks);
  detail::for_each_chunk(
      out_vertex_count, kChunk, threads,
      [&](std::size_t chunk, std::size_t begin, std::size_t end) {
        std::vector<Corner> corners;
        std::vector<std::uint64_t> ends;        // (other vertex << 32) | local corner slot
        std::vector<std::uint32_t> fan_parent;  // local disjoint sets over v's corners
        const auto find = [&](std::uint32_t x) {
          while (fan_parent[x] != x) x = fan_parent[x] = fan_parent[fan_parent[x]];
          return x;
        };
        Counts& count = counts[chunk];
        auto sort_ends = [&] {
          ends.clear();
          for (std::uint32_t i = 0; i < corners.size(); ++i) {
            ends.push_back((static_cast<std::uint64_t>(corners[i].low) << 32) | i);
            ends.push_back((static_cast<std::uint64_t>(corners[i].high) << 32) | i);
          }
          detail::sort_row(ends.begin(), ends.end());
        };
        for (std::size_t v = begin; v < end; ++v) {
          corners.clear();
          for (std::uint32_t i = link_start[v]; i < link_start[v + 1]; ++i) {
            corners.push_back(corner_at(v, link[i]));
          }
          sort_ends();
          if (has_duplicate_corners(corners, ends)) {
            drop_duplicate_corners(v, corners, is_duplicate, duplicates[chunk]);
            sort_ends();
          }
          const std::uint32_t degree = static_cast<std::uint32_t>(corners.size());
          fan_parent.resize(degree);
          std::iota(fan_parent.begin(), fan_parent.end(), std::uint32_t{0});
          std::uint32_t fans = degree;
          for (std::size_t first = 0; first < ends.size();) {
            const std::uint64_t other = ends[first] >> 32;
            std::size_t last = first + 1;
            while (last < ends.size() && (ends[last] >> 32) == other) ++last;
            if (other > v) {
              if (last - first == 1) ++count.boundary_edges;
              if (last - first >= 3) ++count.non_manifold_edges;
            }
            const std::uint32_t root = find(static_cast<std::uint32_t>(ends[first]));
            for (std::size_t i = first + 1; i < last; ++i) {
              const std::uint32_t r = find(static_cast<std::uint32_t>(ends[i]));
              if (r != root) {
                fan_parent[r] = root;
                --fans;
              }
            }
            first = last;
          }
          if (fans > 1) ++count.non_manifold_vertices;
        }
      });
  for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
    report.duplicate_faces += duplicates[chunk];
    report.boundary_edges += counts[chunk].boundary_edges;
    report.non_manifold_edges += counts[chunk].non_manifold_edges;
    report.non_manifold_vertices += counts[chunk].non_manifold_vertices;
  }
  return is_duplicate;
}

// Step 6: drop the duplicates found in step 5.
void drop_duplicates(const Flags& is_duplicate, Faces& faces,
                     std::vector<FaceIndex>& input_face_of) {
  std::size_t kept = 0;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (is_duplicate[f]) continue;
    input_face_of[kept] = input_face_of[f];
    faces[kept++] = faces[f];
  }
  faces.resize(kept);
  input_face_of.resize(kept);
}

// Step 7: connected components by shared vertices.
std::size_t count_components(const Faces& faces, std::size_t vertex_count) {
  detail::DisjointSets vertices(vertex_count);
  std::size_t components = vertex_count;
  for (const auto& face : faces) {
    if (vertices.unite(face[0], face[1])) --components;
    if (vertices.unite(face[0], face[2])) --components;
  }
  return components;
}

}  // namespace

Result<CheckedMesh> check_mesh(const TriangleMesh& mesh, const MeshCheckOptions& options) {
  if (!(options.weld_tolerance >= 0.0 && options.weld_tolerance <= 1e-3)) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "weld_tolerance " + format_double(options.weld_tolerance) + " is outside [0, 1e-3]");
  }
  if (!(options.min_face_area >= 0.0 && options.min_face_area <= 1e-6)) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "min_face_area " + format_double(options.min_face_area) + " is outside [0, 1e-6]");
  }
  if (options.threads > 1024) {
    return make_error(ErrorCode::kInvalidArgument,
                      "threads " + std::to_string(options.threads) + " is outside [0, 1024]");
  }
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t input_face_count = mesh.faces.size();
  if (vertex_count == 0 || input_face_count == 0) {
    return make_error(ErrorCode::kBadInput, "mesh is empty: " + std::to_string(vertex_count) +
                                                " vertices, " + std::to_string(input_face_count) +
                                                " faces");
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

  const unsigned threads = detail::resolve_threads(options.threads);
  auto is_referenced = reject_unrepairable(mesh, threads);
  if (!is_referenced) return std::unexpected(is_referenced.error());
  const Weld welded = weld(mesh, *is_referenced, options, threads, report);
  std::vector<FaceIndex> input_face_of;  // input index of each kept face
  Faces faces = drop_degenerate(mesh, welded, options, threads, input_face_of, report);
  if (faces.empty()) {
    return make_error(ErrorCode::kBadInput, "mesh has no non-degenerate faces (" +
                                                std::to_string(input_face_count) +
                                                " input faces, all degenerate)");
  }
  CheckedMesh checked;
  checked.mesh.positions = compact_vertices(mesh, faces, threads, report);
  VertexFaceTable vertex_faces;
  const Flags is_duplicate = find_duplicates_and_count_topology(
      faces, checked.mesh.positions.size(), threads, report, vertex_faces);
  // The rows are the cleaned mesh's when no face is dropped (its faces keep their numbers).
  if (options.keep_vertex_faces && report.duplicate_faces == 0) {
    checked.vertex_faces = std::move(vertex_faces);
  } else {
    vertex_faces = VertexFaceTable{};
  }
  drop_duplicates(is_duplicate, faces, input_face_of);
  checked.mesh.faces = std::move(faces);
  checked.input_face = std::move(input_face_of);
  report.output_faces = checked.mesh.faces.size();
  report.components = count_components(checked.mesh.faces, checked.mesh.positions.size());
  checked.report = report;
  return checked;
}

}  // namespace bluedart::core
