#include "bluedart/core/mesh/shapes.h"

#include "mesh/cad_shapes.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

namespace bluedart::core {

namespace {

constexpr int kMinResolution = 1;
constexpr int kMaxResolution = 512;

// Builds meshes from vertices on an integer lattice: each lattice point becomes one vertex
// the first time a face uses it, so faces of different sides share their edge vertices
// exactly (closed, manifold, no welding by distance needed).
class LatticeMesh {
 public:
  using PositionOf = std::function<Eigen::Vector3d(int, int, int)>;
  explicit LatticeMesh(PositionOf position_of) : position_of_(std::move(position_of)) {}

  VertexIndex vertex(int i, int j, int k) {
    const std::uint64_t key = (static_cast<std::uint64_t>(i) << 42) |
                              (static_cast<std::uint64_t>(j) << 21) | static_cast<std::uint64_t>(k);
    auto [it, inserted] = index_.try_emplace(key, static_cast<VertexIndex>(mesh_.positions.size()));
    if (inserted) mesh_.positions.push_back(position_of_(i, j, k));
    return it->second;
  }

  // Emits the grid of the axis-aligned rectangle {lattice[axis] = level, u in [u0, u1],
  // v in [v0, v1]}, where u, v are the next two axes in cyclic order. `outward` (+1 or -1) is
  // the sign of the normal along `axis`. Cells for which `skip(u, v)` holds are left out.
  void rectangle(int axis, int level, int u0, int u1, int v0, int v1, int outward,
                 const std::function<bool(int, int)>& skip = {}) {
    const auto point = [&](int u, int v) {
      std::array<int, 3> lattice{};
      lattice[axis] = level;
      lattice[(axis + 1) % 3] = u;
      lattice[(axis + 2) % 3] = v;
      return vertex(lattice[0], lattice[1], lattice[2]);
    };
    for (int u = u0; u < u1; ++u) {
      for (int v = v0; v < v1; ++v) {
        if (skip && skip(u, v)) continue;
        const VertexIndex p00 = point(u, v);
        const VertexIndex p10 = point(u + 1, v);
        const VertexIndex p11 = point(u + 1, v + 1);
        const VertexIndex p01 = point(u, v + 1);
        // (e_u x e_v) = +e_axis for the cyclic order; reverse the winding for outward = -1.
        if (outward > 0) {
          mesh_.faces.push_back({p00, p10, p11});
          mesh_.faces.push_back({p00, p11, p01});
        } else {
          mesh_.faces.push_back({p00, p11, p10});
          mesh_.faces.push_back({p00, p01, p11});
        }
      }
    }
  }

  TriangleMesh take() { return std::move(mesh_); }

 private:
  PositionOf position_of_;
  std::unordered_map<std::uint64_t, VertexIndex> index_;
  TriangleMesh mesh_;
};

// Cube of side 1: lattice 0..n per axis, six faces of n x n cells.
TriangleMesh make_cube(int n) {
  const double step = 1.0 / n;
  LatticeMesh builder([&](int i, int j, int k) {
    return Eigen::Vector3d(-0.5 + i * step, -0.5 + j * step, -0.5 + k * step);
  });
  for (int axis = 0; axis < 3; ++axis) {
    builder.rectangle(axis, 0, 0, n, 0, n, -1);
    builder.rectangle(axis, n, 0, n, 0, n, +1);
  }
  return builder.take();
}

// Box [-1,1]^2 x [-0.5,0.5] with the hole [-0.5,0.5]^2 through z. Lattice step 0.5/n: x and
// y run over 0..4n (the hole spans n..3n), z over 0..2n.
TriangleMesh make_holed_box(int n) {
  const double step = 0.5 / n;
  LatticeMesh builder([&](int i, int j, int k) {
    return Eigen::Vector3d(-1.0 + i * step, -1.0 + j * step, -0.5 + k * step);
  });
  const int outer = 4 * n;
  const int height = 2 * n;
  const int hole_begin = n;
  const int hole_end = 3 * n;
  // Top and bottom (axis z: u = x, v = y) without the hole cells.
  const auto in_hole = [&](int u, int v) {
    return u >= hole_begin && u < hole_end && v >= hole_begin && v < hole_end;
  };
  builder.rectangle(2, 0, 0, outer, 0, outer, -1, in_hole);
  builder.rectangle(2, height, 0, outer, 0, outer, +1, in_hole);
  // Outer walls. Axis x: u = y, v = z. Axis y: u = z, v = x.
  builder.rectangle(0, 0, 0, outer, 0, height, -1);
  builder.rectangle(0, outer, 0, outer, 0, height, +1);
  builder.rectangle(1, 0, 0, height, 0, outer, -1);
  builder.rectangle(1, outer, 0, height, 0, outer, +1);
  // Hole walls: the normal points into the hole, away from the material.
  builder.rectangle(0, hole_begin, hole_begin, hole_end, 0, height, +1);
  builder.rectangle(0, hole_end, hole_begin, hole_end, 0, height, -1);
  builder.rectangle(1, hole_begin, 0, height, hole_begin, hole_end, +1);
  builder.rectangle(1, hole_end, 0, height, hole_begin, hole_end, -1);
  return builder.take();
}

// Unit square in z = 0, n x n cells, normal +z.
TriangleMesh make_plane(int n) {
  const double step = 1.0 / n;
  LatticeMesh builder(
      [&](int i, int j, int) { return Eigen::Vector3d(-0.5 + i * step, -0.5 + j * step, 0.0); });
  builder.rectangle(2, 0, 0, n, 0, n, +1);
  return builder.take();
}

// Cylinder of radius 0.5 and height 1 along z with flat caps made of concentric rings; the
// cap rims share the side's rim vertices.
TriangleMesh make_cylinder(int n) {
  const int segments = std::max(8, 4 * n);
  const int rows = std::max(1, n);
  const int rings = std::max(1, n / 2);
  const double radius = 0.5;
  std::vector<double> cosines(segments), sines(segments);
  for (int s = 0; s < segments; ++s) {
    const double angle = 2.0 * std::numbers::pi * s / segments;
    cosines[s] = std::cos(angle);
    sines[s] = std::sin(angle);
  }
  TriangleMesh mesh;
  // Side: (rows + 1) circles of `segments` vertices.
  const auto side = [&](int row, int s) {
    return static_cast<VertexIndex>(row * segments + (s % segments));
  };
  for (int row = 0; row <= rows; ++row) {
    const double z = -0.5 + static_cast<double>(row) / rows;
    for (int s = 0; s < segments; ++s) {
      mesh.positions.emplace_back(radius * cosines[s], radius * sines[s], z);
    }
  }
  for (int row = 0; row < rows; ++row) {
    for (int s = 0; s < segments; ++s) {
      mesh.faces.push_back({side(row, s), side(row, s + 1), side(row + 1, s + 1)});
      mesh.faces.push_back({side(row, s), side(row + 1, s + 1), side(row + 1, s)});
    }
  }
  // Caps: centre, rings 1..rings-1 inside, ring `rings` = the side's rim.
  for (int cap = 0; cap < 2; ++cap) {
    const bool is_top = cap == 1;
    const double z = is_top ? 0.5 : -0.5;
    const int rim_row = is_top ? rows : 0;
    const VertexIndex centre = static_cast<VertexIndex>(mesh.positions.size());
    mesh.positions.emplace_back(0.0, 0.0, z);
    const VertexIndex first_ring = static_cast<VertexIndex>(mesh.positions.size());
    for (int ring = 1; ring < rings; ++ring) {
      const double r = radius * ring / rings;
      for (int s = 0; s < segments; ++s)
        mesh.positions.emplace_back(r * cosines[s], r * sines[s], z);
    }
    const auto ring_vertex = [&](int ring, int s) -> VertexIndex {
      if (ring == rings) return side(rim_row, s);
      return first_ring + static_cast<VertexIndex>((ring - 1) * segments + (s % segments));
    };
    const auto add = [&](VertexIndex a, VertexIndex b, VertexIndex c) {
      // Counter-clockwise seen from +z is the top's outward winding.
      if (is_top) {
        mesh.faces.push_back({a, b, c});
      } else {
        mesh.faces.push_back({a, c, b});
      }
    };
    for (int s = 0; s < segments; ++s) add(centre, ring_vertex(1, s), ring_vertex(1, s + 1));
    for (int ring = 1; ring < rings; ++ring) {
      for (int s = 0; s < segments; ++s) {
        add(ring_vertex(ring, s), ring_vertex(ring + 1, s), ring_vertex(ring + 1, s + 1));
        add(ring_vertex(ring, s), ring_vertex(ring + 1, s + 1), ring_vertex(ring, s + 1));
      }
    }
  }
  return mesh;
}

// Torus with radii 1 (tube centre) and 0.35 (tube), indices wrap in both directions.
TriangleMesh make_torus(int n) {
  const int major = std::max(8, 6 * n);
  const int minor = std::max(4, 3 * n);
  const double major_radius = 1.0;
  const double minor_radius = 0.35;
  TriangleMesh mesh;
  for (int i = 0; i < major; ++i) {
    const double u = 2.0 * std::numbers::pi * i / major;
    for (int j = 0; j < minor; ++j) {
      const double v = 2.0 * std::numbers::pi * j / minor;
      const double ring = major_radius + minor_radius * std::cos(v);
      mesh.positions.emplace_back(ring * std::cos(u), ring * std::sin(u),
                                  minor_radius * std::sin(v));
    }
  }
  const auto index = [&](int i, int j) {
    return static_cast<VertexIndex>((i % major) * minor + (j % minor));
  };
  for (int i = 0; i < major; ++i) {
    for (int j = 0; j < minor; ++j) {
      mesh.faces.push_back({index(i, j), index(i + 1, j), index(i + 1, j + 1)});
      mesh.faces.push_back({index(i, j), index(i + 1, j + 1), index(i, j + 1)});
    }
  }
  return mesh;
}

// Unit sphere: an icosahedron whose faces are split into n x n triangles (frequency n), each
// vertex projected onto the sphere. Edge vertices are keyed by (icosahedron edge, step from
// its lower-index end) so neighbouring faces share them.
TriangleMesh make_sphere(int n) {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  const std::array<Eigen::Vector3d, 12> corners{
      Eigen::Vector3d(-1, phi, 0),  Eigen::Vector3d(1, phi, 0),   Eigen::Vector3d(-1, -phi, 0),
      Eigen::Vector3d(1, -phi, 0),  Eigen::Vector3d(0, -1, phi),  Eigen::Vector3d(0, 1, phi),
      Eigen::Vector3d(0, -1, -phi), Eigen::Vector3d(0, 1, -phi),  Eigen::Vector3d(phi, 0, -1),
      Eigen::Vector3d(phi, 0, 1),   Eigen::Vector3d(-phi, 0, -1), Eigen::Vector3d(-phi, 0, 1)};
  const std::array<std::array<int, 3>, 20> ico_faces{
      {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
       {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}}};
  TriangleMesh mesh;
  for (const Eigen::Vector3d& c : corners) mesh.positions.push_back(c.normalized());
  std::map<std::array<int, 3>, VertexIndex> edge_vertices;
  const auto add_vertex = [&](const Eigen::Vector3d& p) {
    mesh.positions.push_back(p.normalized());
    return static_cast<VertexIndex>(mesh.positions.size() - 1);
  };
  const auto edge_vertex = [&](int a, int b, int step_from_a) -> VertexIndex {
    if (step_from_a == 0) return static_cast<VertexIndex>(a);
    if (step_from_a == n) return static_cast<VertexIndex>(b);
    if (a > b) {
      std::swap(a, b);
      step_from_a = n - step_from_a;
    }
    const std::array<int, 3> key{a, b, step_from_a};
    const auto it = edge_vertices.find(key);
    if (it != edge_vertices.end()) return it->second;
    const double t = static_cast<double>(step_from_a) / n;
    const VertexIndex v = add_vertex(corners[a] + (corners[b] - corners[a]) * t);
    edge_vertices.emplace(key, v);
    return v;
  };
  for (const auto& face : ico_faces) {
    const int a = face[0], b = face[1], c = face[2];
    // Grid point (i, j) = a + i/n (b - a) + j/n (c - a), i + j <= n.
    std::vector<std::vector<VertexIndex>> grid(n + 1);
    for (int i = 0; i <= n; ++i) {
      grid[i].resize(n + 1 - i);
      for (int j = 0; j + i <= n; ++j) {
        if (j == 0) {
          grid[i][j] = edge_vertex(a, b, i);
        } else if (i == 0) {
          grid[i][j] = edge_vertex(a, c, j);
        } else if (i + j == n) {
          grid[i][j] = edge_vertex(b, c, j);
        } else {
          grid[i][j] = add_vertex(corners[a] + (corners[b] - corners[a]) * (double(i) / n) +
                                  (corners[c] - corners[a]) * (double(j) / n));
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j + i < n; ++j) {
        mesh.faces.push_back({grid[i][j], grid[i + 1][j], grid[i][j + 1]});
        if (i + j + 1 < n) {
          mesh.faces.push_back({grid[i + 1][j], grid[i + 1][j + 1], grid[i][j + 1]});
        }
      }
    }
  }
  return mesh;
}

}  // namespace

// thin_plate: the cube squashed to this thickness (thinner than the radius up to ~10^5
// samples on its 2 unit faces).
constexpr double kThinPlateThickness = 0.005;

std::vector<std::string> shape_names() {
  return {"cube",           "cylinder",    "torus",           "holed_box",
          "sphere",         "plane",       "cad_cylinder",    "box12",
          "bracket",        "strip_plane", "random_delaunay", "stepped_block",
          "noisy_scan_box", "thin_plate"};
}

Result<TriangleMesh> make_shape(std::string_view name, int resolution) {
  if (resolution < kMinResolution || resolution > kMaxResolution) {
    return make_error(ErrorCode::kInvalidArgument, "resolution " + std::to_string(resolution) +
                                                       " is outside [" +
                                                       std::to_string(kMinResolution) + ", " +
                                                       std::to_string(kMaxResolution) + "]");
  }
  if (name == "cube") return make_cube(resolution);
  if (name == "cylinder") return make_cylinder(resolution);
  if (name == "torus") return make_torus(resolution);
  if (name == "holed_box") return make_holed_box(resolution);
  if (name == "sphere") return make_sphere(resolution);
  if (name == "plane") return make_plane(resolution);
  // CAD- and scan-style tessellations: `resolution` sets the segments, strips or points.
  if (name == "cad_cylinder") return detail::make_cad_cylinder(std::max(8, 2 * resolution + 3));
  if (name == "box12") return detail::make_box12();
  if (name == "bracket") return detail::make_bracket();
  if (name == "strip_plane") return detail::make_strip_plane(std::max(2, resolution / 5), 1);
  if (name == "random_delaunay") return detail::make_random_delaunay(20 * resolution, 1);
  if (name == "stepped_block") return detail::make_stepped_block(std::max(3, resolution / 2), 1);
  if (name == "noisy_scan_box") return detail::make_noisy_scan_box(std::max(4, resolution), 1);
  if (name == "thin_plate") {
    TriangleMesh plate = make_cube(resolution);
    for (auto& p : plate.positions) p.z() *= kThinPlateThickness;
    return plate;
  }
  std::string known;
  for (const std::string& shape : shape_names()) known += (known.empty() ? "" : ", ") + shape;
  return make_error(ErrorCode::kInvalidArgument,
                    "unknown shape '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace bluedart::core
