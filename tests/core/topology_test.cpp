// The connectivity built once per checked mesh (bluedart/core/mesh/topology.h): the vertex-face
// table and the unique-edge table on small meshes with a boundary, a manifold interior edge, a
// non-manifold edge and an isolated vertex.

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/mesh/topology.h"

namespace bluedart::core {
namespace {

TriangleMesh mesh_of(std::vector<std::array<VertexIndex, 3>> faces, std::size_t vertex_count) {
  TriangleMesh mesh;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    mesh.positions.push_back({static_cast<double>(v), static_cast<double>(v * v % 7), 0.0});
  }
  mesh.faces = std::move(faces);
  return mesh;
}

// Every property of the tables against their definition.
void expect_consistent(const TriangleMesh& mesh, const MeshTopology& topology) {
  ASSERT_EQ(topology.vertex_faces.offsets.size(), mesh.positions.size() + 1);
  for (VertexIndex v = 0; v < mesh.positions.size(); ++v) {
    std::vector<FaceIndex> expected;
    for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
      const auto& face = mesh.faces[f];
      if (std::find(face.begin(), face.end(), v) != face.end()) expected.push_back(f);
    }
    const auto faces = topology.faces_of(v);
    EXPECT_EQ(std::vector<FaceIndex>(faces.begin(), faces.end()), expected) << "vertex " << v;
  }
  std::set<std::pair<VertexIndex, VertexIndex>> expected_edges;
  for (const auto& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      expected_edges.insert(std::minmax(face[k], face[(k + 1) % 3]));
    }
  }
  ASSERT_EQ(topology.edges.size(), expected_edges.size());
  std::size_t i = 0;
  for (const auto& [a, b] : expected_edges) {  // sorted by a then b, each once
    EXPECT_EQ(topology.edges[i][0], a);
    EXPECT_EQ(topology.edges[i][1], b);
    ++i;
  }
  ASSERT_EQ(topology.face_edge.size(), mesh.faces.size() * 3);
  for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto& edge = topology.edges[topology.face_edge[f * 3 + k]];
      const auto side = std::minmax(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3]);
      EXPECT_EQ(edge[0], side.first);
      EXPECT_EQ(edge[1], side.second);
    }
  }
}

TEST(Topology, SingleTriangleIsAllBoundary) {
  const TriangleMesh mesh = mesh_of({{0, 1, 2}}, 3);
  const MeshTopology topology = build_topology(mesh);
  expect_consistent(mesh, topology);
  EXPECT_EQ(topology.edges.size(), 3u);
  EXPECT_EQ(topology.faces_of_edge(mesh, 0, 1), (std::vector<FaceIndex>{0}));
  EXPECT_EQ(topology.faces_of_edge(mesh, 2, 0), (std::vector<FaceIndex>{0}));
}

TEST(Topology, InteriorEdgeHasTwoFacesWhateverTheWinding) {
  // Two triangles on edge (1, 2), one wound against the other.
  const TriangleMesh mesh = mesh_of({{0, 1, 2}, {1, 2, 3}}, 4);
  const MeshTopology topology = build_topology(mesh);
  expect_consistent(mesh, topology);
  EXPECT_EQ(topology.edges.size(), 5u);
  EXPECT_EQ(topology.faces_of_edge(mesh, 2, 1), (std::vector<FaceIndex>{0, 1}));
  EXPECT_EQ(topology.face_edge[0 * 3 + 1], topology.face_edge[1 * 3 + 0]);  // the shared side
  EXPECT_TRUE(topology.faces_of_edge(mesh, 0, 3).empty());
}

TEST(Topology, NonManifoldEdgeAndIsolatedVertex) {
  // Three triangles on edge (0, 1); vertex 5 in no face.
  const TriangleMesh mesh = mesh_of({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}, 6);
  const MeshTopology topology = build_topology(mesh);
  expect_consistent(mesh, topology);
  EXPECT_EQ(topology.faces_of_edge(mesh, 0, 1), (std::vector<FaceIndex>{0, 1, 2}));
  EXPECT_TRUE(topology.faces_of(5).empty());
  EXPECT_EQ(topology.faces_of(0).size(), 3u);
}

TEST(Topology, BuiltInShapesAreConsistent) {
  for (const char* name : {"cube", "torus", "holed_box", "strip_plane"}) {
    const auto mesh = make_shape(name, 4);
    ASSERT_TRUE(mesh.has_value()) << name;
    SCOPED_TRACE(name);
    expect_consistent(*mesh, build_topology(*mesh));
  }
}

}  // namespace
}  // namespace bluedart::core
