#include "bluedart/core/mesh/topology.h"

#include <algorithm>
#include <utility>

#include "common/large_array.h"
#include "common/parallel.h"

namespace bluedart::core {

namespace {

// Faces per task and vertices per task of the tables' chunked loops (fixed sizes: the same
// chunks for any thread count, common/parallel.h).
constexpr std::size_t kFaceChunk = 1 << 14;
constexpr std::size_t kVertexChunk = 1 << 14;

// The face corners grouped by vertex, each row in increasing face order: on several threads
// each thread reads every face and counts, then fills, only the rows of its own range of
// vertices, so every row is what one thread makes (no shared counters, no sort).
VertexFaceTable vertex_faces_of(const TriangleMesh& mesh, unsigned threads) {
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t face_count = mesh.faces.size();
  const std::size_t parts =
      std::max<std::size_t>(1, std::min<std::size_t>(threads, face_count / kFaceChunk));
  auto for_each_corner = [&](std::size_t part, auto&& visit) {
    const auto lo = static_cast<VertexIndex>(vertex_count * part / parts);
    const auto hi = static_cast<VertexIndex>(vertex_count * (part + 1) / parts);
    for (std::size_t f = 0; f < face_count; ++f) {
      for (const VertexIndex v : mesh.faces[f]) {
        if (v >= lo && v < hi) visit(v, static_cast<FaceIndex>(f));
      }
    }
  };
  VertexFaceTable table;
  detail::resize_advised(table.offsets, vertex_count + 1, threads);
  detail::for_each_chunk(
      parts, 1, static_cast<unsigned>(parts), [&](std::size_t part, std::size_t, std::size_t) {
        for_each_corner(part, [&](VertexIndex v, FaceIndex) { ++table.offsets[v + 1]; });
      });
  for (std::size_t v = 0; v < vertex_count; ++v) table.offsets[v + 1] += table.offsets[v];
  detail::resize_advised(table.faces, table.offsets.back(), threads);
  detail::LargeVector<std::uint32_t> fill(table.offsets.begin(), table.offsets.end() - 1);
  detail::for_each_chunk(
      parts, 1, static_cast<unsigned>(parts), [&](std::size_t part, std::size_t, std::size_t) {
        for_each_corner(part, [&](VertexIndex v, FaceIndex f) { table.faces[fill[v]++] = f; });
      });
  return table;
}

// A face side in its group (the sides whose smaller vertex is the group's): the larger
// vertex and the side's slot f * 3 + k, ordered by both. Left unset when made (no zeroing
// of a table that is written in full).
struct Side {
  VertexIndex first;     // the larger vertex
  std::uint32_t second;  // the slot
  bool operator<(const Side& other) const {
    return first != other.first ? first < other.first : second < other.second;
  }
};

}  // namespace

std::vector<FaceIndex> MeshTopology::faces_of_edge(const TriangleMesh& mesh, VertexIndex a,
                                                   VertexIndex b) const {
  std::vector<FaceIndex> faces;
  for (const FaceIndex f : faces_of(a)) {
    const auto& face = mesh.faces[f];
    if (face[0] == b || face[1] == b || face[2] == b) faces.push_back(f);
  }
  return faces;
}

VertexFaceTable build_vertex_faces(const TriangleMesh& mesh) { return vertex_faces_of(mesh, 1); }

MeshTopology build_topology(const TriangleMesh& mesh, unsigned threads) {
  return build_topology(mesh, threads, VertexFaceTable{});
}

MeshTopology build_topology(const TriangleMesh& mesh, unsigned threads,
                            VertexFaceTable vertex_faces) {
  const std::size_t vertex_count = mesh.positions.size();
  const std::size_t face_count = mesh.faces.size();
  const bool shared = threads > 1 && face_count > kFaceChunk;
  MeshTopology topology;
  topology.vertex_faces =
      vertex_faces.offsets.empty() ? vertex_faces_of(mesh, threads) : std::move(vertex_faces);

  // Edges: face sides grouped by their smaller vertex (a counting sort), sorted by the larger
  // one and the slot within each group (a handful of entries, in whatever order the chunks
  // filled them), equal neighbours merged; edges are numbered in group order, each chunk of
  // groups after the edges of the chunks before it.
  detail::LargeVector<std::uint32_t> group(vertex_count + 1, 0);
  detail::parallel_for(face_count, kFaceChunk, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      const auto& face = mesh.faces[f];
      for (int k = 0; k < 3; ++k)
        detail::bump(group[std::min(face[k], face[(k + 1) % 3]) + 1], shared);
    }
  });
  for (std::size_t v = 0; v < vertex_count; ++v) group[v + 1] += group[v];
  detail::LargeVector<Side> sides(group.back());  // written in full below
  {
    detail::LargeVector<std::uint32_t> fill(group.begin(), group.end() - 1);
    detail::parallel_for(face_count, kFaceChunk, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t f = begin; f < end; ++f) {
        for (std::uint32_t k = 0; k < 3; ++k) {
          const VertexIndex a = mesh.faces[f][k];
          const VertexIndex b = mesh.faces[f][(k + 1) % 3];
          sides[detail::bump(fill[std::min(a, b)], shared)] = {
              std::max(a, b), static_cast<std::uint32_t>(f * 3 + k)};
        }
      }
    });
  }
  const std::vector<std::size_t> edges_before = detail::chunk_offsets(
      vertex_count, kVertexChunk, threads, [&](std::size_t begin, std::size_t end) {
        std::size_t edges = 0;
        for (std::size_t a = begin; a < end; ++a) {
          const auto first = sides.begin() + group[a];
          const auto last = sides.begin() + group[a + 1];
          std::sort(first, last);
          for (auto it = first; it != last; ++it) {
            edges += it == first || it->first != (it - 1)->first;
          }
        }
        return edges;
      });
  detail::resize_advised(topology.face_edge, face_count * 3, threads);
  detail::resize_advised(topology.edges, edges_before.back(), threads);
  detail::for_each_chunk(vertex_count, kVertexChunk, threads,
                         [&](std::size_t chunk, std::size_t begin, std::size_t end) {
                           std::size_t next = edges_before[chunk];
                           for (std::size_t a = begin; a < end; ++a) {
                             const auto first = sides.begin() + group[a];
                             const auto last = sides.begin() + group[a + 1];
                             for (auto it = first; it != last; ++it) {
                               if (it == first || it->first != (it - 1)->first) {
                                 topology.edges[next++] = {static_cast<VertexIndex>(a), it->first};
                               }
                               topology.face_edge[it->second] = static_cast<EdgeIndex>(next - 1);
                             }
                           }
                         });
  return topology;
}

}  // namespace bluedart::core
