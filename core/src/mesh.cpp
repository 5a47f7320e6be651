#include "bluedart/core/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace bluedart::core {

namespace {

constexpr VertexIndex kNoVertex = 0xffffffffu;

// A 64-bit sort key with a 32-bit payload (face index, vertex index, ...).
struct KeyedItem {
  std::uint64_t key;
  std::uint32_t value;
};

// LSD radix sort on the low `key_bits` bits of the keys, 11 bits per pass. Stable, so equal
// keys keep their input order (the first face of a duplicate group stays first).
void radix_sort(std::vector<KeyedItem>& items, int key_bits) {
  constexpr int kDigitBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  std::vector<KeyedItem> scratch(items.size());
  std::vector<std::size_t> counts(kBuckets);
  for (int shift = 0; shift < key_bits; shift += kDigitBits) {
    std::fill(counts.begin(), counts.end(), 0);
    for (const KeyedItem& item : items) ++counts[(item.key >> shift) & (kBuckets - 1)];
    if (counts[items.empty() ? 0 : (items[0].key >> shift) & (kBuckets - 1)] == items.size()) {
      continue;  // every key has the same digit: this pass would not move anything
    }
    std::size_t running = 0;
    for (std::size_t& count : counts) {
      const std::size_t here = count;
      count = running;
      running += here;
    }
    for (const KeyedItem& item : items) scratch[counts[(item.key >> shift) & (kBuckets - 1)]++] = item;
    items.swap(scratch);
  }
}

int bits_for(std::uint64_t max_value) {
  int bits = 1;
  while (bits < 64 && (max_value >> bits) != 0) ++bits;
  return bits;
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
std::vector<VertexIndex> weld_exact(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<bool>& is_referenced) {
  std::vector<VertexIndex> order;
  order.reserve(positions.size());
  for (VertexIndex v = 0; v < positions.size(); ++v) {
    if (is_referenced[v]) order.push_back(v);
  }
  // Ties broken by index so the smallest index of a group becomes its representative.
  std::sort(order.begin(), order.end(), [&](VertexIndex a, VertexIndex b) {
    const Eigen::Vector3d& pa = positions[a];
    const Eigen::Vector3d& pb = positions[b];
    if (pa.x() != pb.x()) return pa.x() < pb.x();
    if (pa.y() != pb.y()) return pa.y() < pb.y();
    if (pa.z() != pb.z()) return pa.z() < pb.z();
    return a < b;
  });
  std::vector<VertexIndex> representative(positions.size());
  std::iota(representative.begin(), representative.end(), VertexIndex{0});
  for (std::size_t i = 1; i < order.size(); ++i) {
    const VertexIndex previous = order[i - 1];
    const VertexIndex current = order[i];
    if (positions[previous] == positions[current]) {
      representative[current] = representative[previous];
    }
  }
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

std::uint64_t edge_key(VertexIndex a, VertexIndex b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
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
  const double weld_distance = options.weld_tolerance * diagonal;
  const std::vector<VertexIndex> representative =
      weld_distance > 0.0 ? weld_within(mesh.positions, is_referenced, box.min, weld_distance)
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
  {
    const int index_bits = bits_for(vertex_count - 1);
    std::vector<bool> is_duplicate(faces.size(), false);
    const auto sorted_triple = [&](std::size_t f) {
      std::array<VertexIndex, 3> t = faces[f];
      std::sort(t.begin(), t.end());
      return t;
    };
    if (3 * index_bits <= 64) {
      std::vector<KeyedItem> keys(faces.size());
      for (std::size_t f = 0; f < faces.size(); ++f) {
        const auto t = sorted_triple(f);
        keys[f] = {(static_cast<std::uint64_t>(t[0]) << (2 * index_bits)) |
                       (static_cast<std::uint64_t>(t[1]) << index_bits) | t[2],
                   static_cast<std::uint32_t>(f)};
      }
      radix_sort(keys, 3 * index_bits);
      for (std::size_t i = 1; i < keys.size(); ++i) {
        if (keys[i].key == keys[i - 1].key) is_duplicate[keys[i].value] = true;
      }
    } else {
      std::vector<std::pair<std::array<VertexIndex, 3>, std::uint32_t>> keys(faces.size());
      for (std::size_t f = 0; f < faces.size(); ++f) {
        keys[f] = {sorted_triple(f), static_cast<std::uint32_t>(f)};
      }
      std::sort(keys.begin(), keys.end());
      for (std::size_t i = 1; i < keys.size(); ++i) {
        if (keys[i].first == keys[i - 1].first) is_duplicate[keys[i].second] = true;
      }
    }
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

  // Phase 6: edge topology from sorted edge keys. Each face corner is a union-find element;
  // the corners of v in two faces sharing an edge at v join one fan. A vertex whose corners end
  // in more than one set is pinched (non-manifold vertex).
  {
    const int index_bits = bits_for(out_vertex_count - 1);
    std::vector<KeyedItem> edges(out_faces.size() * 3);
    for (std::size_t f = 0; f < out_faces.size(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const VertexIndex a = out_faces[f][k];
        const VertexIndex b = out_faces[f][(k + 1) % 3];
        const std::uint64_t key = edge_key(a, b);
        // Pack (low, high) into 2 * index_bits bits for the radix sort.
        edges[3 * f + k] = {((key >> 32) << index_bits) | (key & 0xffffffffu),
                            static_cast<std::uint32_t>(f)};
      }
    }
    radix_sort(edges, 2 * index_bits);

    DisjointSets corners(out_faces.size() * 3);
    std::vector<std::uint32_t> fans(out_vertex_count, 0);
    for (const auto& face : out_faces) {
      for (VertexIndex v : face) ++fans[v];
    }
    const auto corner_of = [&](std::uint32_t face, VertexIndex v) {
      const auto& f = out_faces[face];
      const std::uint32_t slot = f[0] == v ? 0 : (f[1] == v ? 1 : 2);
      return face * 3 + slot;
    };
    const std::uint64_t low_mask = (std::uint64_t{1} << index_bits) - 1;
    for (std::size_t begin = 0; begin < edges.size();) {
      std::size_t end = begin + 1;
      while (end < edges.size() && edges[end].key == edges[begin].key) ++end;
      const std::size_t incident = end - begin;
      if (incident == 1) ++report.boundary_edges;
      if (incident >= 3) ++report.non_manifold_edges;
      const VertexIndex a = static_cast<VertexIndex>(edges[begin].key >> index_bits);
      const VertexIndex b = static_cast<VertexIndex>(edges[begin].key & low_mask);
      for (std::size_t i = begin + 1; i < end; ++i) {
        if (corners.unite(corner_of(edges[begin].value, a), corner_of(edges[i].value, a))) {
          --fans[a];
        }
        if (corners.unite(corner_of(edges[begin].value, b), corner_of(edges[i].value, b))) {
          --fans[b];
        }
      }
      begin = end;
    }
    for (std::uint32_t count : fans) {
      if (count > 1) ++report.non_manifold_vertices;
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
