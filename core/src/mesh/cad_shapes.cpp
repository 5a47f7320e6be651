// Built-in shapes tessellated the way CAD exporters and scanners do it, for the sampler's
// tests and benchmarks: few, long, badly shaped triangles (fan caps, strips, minimal
// triangulations of planar faces) and irregular random triangulations. See shapes.h.

#include "mesh/cad_shapes.h"
#include "common/random.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace bluedart::core::detail {
namespace {

std::uint32_t add_vertex(TriangleMesh& mesh, double x, double y, double z) {
  mesh.positions.emplace_back(x, y, z);
  return static_cast<std::uint32_t>(mesh.positions.size() - 1);
}

// A planar polygon given by its vertex ids, triangulated as a fan from its first vertex (what
// many exporters write for a convex face).
void fan(TriangleMesh& mesh, const std::vector<std::uint32_t>& polygon) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    mesh.faces.push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

void quad(TriangleMesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  mesh.faces.push_back({a, b, c});
  mesh.faces.push_back({a, c, d});
}

}  // namespace

TriangleMesh make_cad_cylinder(int segments) {
  // Radius 0.49, height 2.75: each side segment is one quad of two slivers spanning the full
  // height, each cap a fan from one rim vertex.
  TriangleMesh mesh;
  constexpr double kRadius = 0.49;
  constexpr double kHeight = 2.75;
  std::vector<std::uint32_t> bottom;
  std::vector<std::uint32_t> top;
  for (int i = 0; i < segments; ++i) {
    const double angle = 2 * std::numbers::pi * i / segments;
    bottom.push_back(add_vertex(mesh, kRadius * std::cos(angle), kRadius * std::sin(angle), 0));
    top.push_back(add_vertex(mesh, kRadius * std::cos(angle), kRadius * std::sin(angle), kHeight));
  }
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    quad(mesh, bottom[i], bottom[j], top[j], top[i]);
  }
  std::vector<std::uint32_t> reversed(bottom.rbegin(), bottom.rend());
  fan(mesh, reversed);
  fan(mesh, top);
  return mesh;
}

TriangleMesh make_box12() {
  // A 2 x 1 x 0.5 box, two triangles per face.
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    add_vertex(mesh, (i & 1) ? 1.0 : -1.0, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.25 : -0.25);
  }
  quad(mesh, 0, 2, 3, 1);  // z-
  quad(mesh, 4, 5, 7, 6);  // z+
  quad(mesh, 0, 1, 5, 4);  // y-
  quad(mesh, 2, 6, 7, 3);  // y+
  quad(mesh, 0, 4, 6, 2);  // x-
  quad(mesh, 1, 3, 7, 5);  // x+
  return mesh;
}

TriangleMesh make_bracket() {
  // An L-shaped bracket extruded by 0.6: the L (legs 2 and 1.5, thickness 0.25) as a minimal
  // fan of each planar face, every side face a single quad.
  const std::array<std::array<double, 2>, 6> outline = {
      {{0, 0}, {2, 0}, {2, 0.25}, {0.25, 0.25}, {0.25, 1.5}, {0, 1.5}}};
  constexpr double kDepth = 0.6;
  TriangleMesh mesh;
  std::vector<std::uint32_t> front;
  std::vector<std::uint32_t> back;
  for (const auto& p : outline) front.push_back(add_vertex(mesh, p[0], p[1], 0));
  for (const auto& p : outline) back.push_back(add_vertex(mesh, p[0], p[1], kDepth));
  // The L is not convex: triangulate it as two fans that meet along (0,0)-(0.25,0.25).
  fan(mesh, {front[0], front[3], front[2], front[1]});
  fan(mesh, {front[0], front[5], front[4], front[3]});
  fan(mesh, {back[0], back[1], back[2], back[3]});
  fan(mesh, {back[0], back[3], back[4], back[5]});
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const std::size_t j = (i + 1) % outline.size();
    quad(mesh, front[i], front[j], back[j], back[i]);
  }
  return mesh;
}

TriangleMesh make_strip_plane(int strips, std::uint64_t seed) {
  // The unit square as `strips` horizontal strips, each a zigzag between the points of its two
  // boundary lines, which are few and unevenly spaced.
  RandomEngine random(seed);
  TriangleMesh mesh;
  std::vector<std::vector<std::uint32_t>> lines(strips + 1);
  for (int row = 0; row <= strips; ++row) {
    const double y = static_cast<double>(row) / strips;
    const int inner = 2 + static_cast<int>(index_draw(random, 5));
    std::vector<double> xs = {0.0, 1.0};
    for (int i = 0; i < inner; ++i) xs.push_back(0.05 + 0.9 * unit_draw(random));
    std::sort(xs.begin(), xs.end());
    for (const double x : xs) lines[row].push_back(add_vertex(mesh, x, y, 0));
  }
  for (int row = 0; row < strips; ++row) {
    const auto& low = lines[row];
    const auto& high = lines[row + 1];
    std::size_t i = 0;
    std::size_t j = 0;
    // Zipper: advance along whichever line's next point lies further left.
    while (i + 1 < low.size() || j + 1 < high.size()) {
      const bool advance_low =
          j + 1 >= high.size() ||
          (i + 1 < low.size() && mesh.positions[low[i + 1]].x() <= mesh.positions[high[j + 1]].x());
      if (advance_low) {
        mesh.faces.push_back({low[i], low[i + 1], high[j]});
        ++i;
      } else {
        mesh.faces.push_back({low[i], high[j + 1], high[j]});
        ++j;
      }
    }
  }
  return mesh;
}

TriangleMesh make_random_delaunay(int points, std::uint64_t seed) {
  // Delaunay triangulation (Bowyer-Watson) of the unit square's corners and `points` random
  // points whose density grows as exp(8 x + 4 y): triangle areas vary by 10^3 to 10^5.
  RandomEngine random(seed);
  std::vector<std::array<double, 2>> site = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < points; ++i) {
    // Inverse CDF of density proportional to exp(k t) on [0, 1].
    auto draw = [&](double k) { return std::log1p(unit_draw(random) * std::expm1(k)) / k; };
    site.push_back({draw(8.0), draw(4.0)});
  }
  // Super-triangle far outside the square.
  const std::size_t n = site.size();
  site.push_back({-1e4, -1e4});
  site.push_back({1e4 + 1, -1e4});
  site.push_back({0.5, 1e4});
  struct Tri {
    std::array<std::uint32_t, 3> v;
    double cx, cy, r2;
  };
  auto make_tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const auto& pa = site[a];
    const auto& pb = site[b];
    const auto& pc = site[c];
    const double d =
        2 * (pa[0] * (pb[1] - pc[1]) + pb[0] * (pc[1] - pa[1]) + pc[0] * (pa[1] - pb[1]));
    const double a2 = pa[0] * pa[0] + pa[1] * pa[1];
    const double b2 = pb[0] * pb[0] + pb[1] * pb[1];
    const double c2 = pc[0] * pc[0] + pc[1] * pc[1];
    const double cx = (a2 * (pb[1] - pc[1]) + b2 * (pc[1] - pa[1]) + c2 * (pa[1] - pb[1])) / d;
    const double cy = (a2 * (pc[0] - pb[0]) + b2 * (pa[0] - pc[0]) + c2 * (pb[0] - pa[0])) / d;
    const double r2 = (pa[0] - cx) * (pa[0] - cx) + (pa[1] - cy) * (pa[1] - cy);
    return Tri{{a, b, c}, cx, cy, r2};
  };
  std::vector<Tri> tris = {make_tri(static_cast<std::uint32_t>(n),
                                    static_cast<std::uint32_t>(n + 1),
                                    static_cast<std::uint32_t>(n + 2))};
  for (std::uint32_t p = 0; p < n; ++p) {
    std::vector<std::array<std::uint32_t, 2>> boundary;
    std::vector<Tri> kept;
    for (const Tri& t : tris) {
      const double dx = site[p][0] - t.cx;
      const double dy = site[p][1] - t.cy;
      if (dx * dx + dy * dy < t.r2) {
        for (int k = 0; k < 3; ++k) boundary.push_back({t.v[k], t.v[(k + 1) % 3]});
      } else {
        kept.push_back(t);
      }
    }
    // Edges of the cavity that appear once form its boundary.
    for (std::size_t i = 0; i < boundary.size(); ++i) {
      bool shared = false;
      for (std::size_t j = 0; j < boundary.size(); ++j) {
        if (i != j && boundary[i][0] == boundary[j][1] && boundary[i][1] == boundary[j][0]) {
          shared = true;
        }
      }
      if (!shared) kept.push_back(make_tri(boundary[i][0], boundary[i][1], p));
    }
    tris = std::move(kept);
  }
  TriangleMesh mesh;
  for (std::size_t i = 0; i < n; ++i) add_vertex(mesh, site[i][0], site[i][1], 0);
  for (const Tri& t : tris) {
    if (t.v[0] >= n || t.v[1] >= n || t.v[2] >= n) continue;
    mesh.faces.push_back(t.v);
  }
  return mesh;
}

namespace {

// Ear clipping of a simple counter-clockwise polygon in the xz-plane (a minimal triangulation:
// n - 2 triangles, long slivers where the polygon is long and thin).
std::vector<std::array<std::uint32_t, 3>> ear_clip(
    const std::vector<std::array<double, 2>>& polygon) {
  std::vector<std::uint32_t> left(polygon.size());
  for (std::uint32_t i = 0; i < left.size(); ++i) left[i] = i;
  auto cross = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    return (polygon[b][0] - polygon[a][0]) * (polygon[c][1] - polygon[a][1]) -
           (polygon[b][1] - polygon[a][1]) * (polygon[c][0] - polygon[a][0]);
  };
  std::vector<std::array<std::uint32_t, 3>> triangles;
  while (left.size() > 3) {
    bool clipped = false;
    for (std::size_t i = 0; i < left.size() && !clipped; ++i) {
      const std::uint32_t a = left[(i + left.size() - 1) % left.size()];
      const std::uint32_t b = left[i];
      const std::uint32_t c = left[(i + 1) % left.size()];
      if (cross(a, b, c) <= 1e-12) continue;  // reflex or flat
      bool empty = true;
      for (const std::uint32_t p : left) {
        if (p == a || p == b || p == c) continue;
        if (cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0) empty = false;
      }
      if (!empty) continue;
      triangles.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) break;  // degenerate input: give up on the rest
  }
  if (left.size() == 3) triangles.push_back({left[0], left[1], left[2]});
  return triangles;
}

}  // namespace

TriangleMesh make_stepped_block(int columns, std::uint64_t seed) {
  // The profile: the bottom from x = 0 to the total width, then the skyline from right to left:
  // each column's top a slanted (sometimes level) segment, a riser between columns, so the
  // profile's angles range from steep spikes to deep notches.
  RandomEngine random(seed);
  std::vector<double> widths;
  std::vector<std::array<double, 2>> tops;  // height at the column's left and right side
  for (int i = 0; i < columns; ++i) {
    widths.push_back(0.15 + 0.35 * unit_draw(random));
    const double left = 0.3 + 0.6 * unit_draw(random);
    double right = std::max(0.15, left + 1.2 * (unit_draw(random) - 0.5));
    if (std::abs(right - left) < 0.05) right = left;  // a level top
    if (!tops.empty() && std::abs(left - tops.back()[1]) < 0.08) tops.back()[1] = left + 0.1;
    tops.push_back({left, right});
  }
  std::vector<double> xs = {0.0};
  for (const double w : widths) xs.push_back(xs.back() + w);
  std::vector<std::array<double, 2>> profile = {{0.0, 0.0}, {xs.back(), 0.0}};
  for (int i = columns - 1; i >= 0; --i) {
    profile.push_back({xs[i + 1], tops[i][1]});
    profile.push_back({xs[i], tops[i][0]});
  }
  constexpr double kDepth = 0.8;
  TriangleMesh mesh;
  std::vector<std::uint32_t> front;
  std::vector<std::uint32_t> back;
  for (const auto& p : profile) front.push_back(add_vertex(mesh, p[0], 0.0, p[1]));
  for (const auto& p : profile) back.push_back(add_vertex(mesh, p[0], kDepth, p[1]));
  // The profile runs counter-clockwise in (x, z): as (x, 0, z) its normal is -y, outward at the
  // front.
  for (const auto& t : ear_clip(profile)) {
    mesh.faces.push_back({front[t[0]], front[t[1]], front[t[2]]});
    mesh.faces.push_back({back[t[0]], back[t[2]], back[t[1]]});
  }
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const std::size_t j = (i + 1) % profile.size();
    quad(mesh, front[i], back[i], back[j], front[j]);
  }
  return mesh;
}

TriangleMesh make_noisy_scan_box(int n, std::uint64_t seed) {
  // Each face of the box a grid of cells (shared vertices along the edges), then noise on every
  // vertex and holes where a few cells' faces are left out.
  RandomEngine random(seed);
  const std::array<double, 3> size = {1.0, 1.0, 0.6};
  TriangleMesh mesh;
  std::vector<std::int64_t> index_of;
  std::array<int, 3> cells{};
  for (int axis = 0; axis < 3; ++axis)
    cells[axis] = std::max(1, static_cast<int>(std::lround(n * size[axis])));
  auto key = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(i) * (cells[1] + 1) + j) * (cells[2] + 1) + k;
  };
  index_of.assign(static_cast<std::size_t>(cells[0] + 1) * (cells[1] + 1) * (cells[2] + 1), -1);
  auto vertex = [&](int i, int j, int k) {
    std::int64_t& id = index_of[key(i, j, k)];
    if (id < 0) {
      id = add_vertex(mesh, size[0] * i / cells[0] - 0.5 * size[0],
                      size[1] * j / cells[1] - 0.5 * size[1],
                      size[2] * k / cells[2] - 0.5 * size[2]);
    }
    return static_cast<std::uint32_t>(id);
  };
  // The six faces: axis fixed at 0 or its cell count, the other two spanning the grid.
  std::vector<std::array<std::uint32_t, 4>> quads;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    for (const int side : {0, 1}) {
      for (int a = 0; a < cells[u]; ++a) {
        for (int b = 0; b < cells[v]; ++b) {
          std::array<std::array<int, 3>, 4> corner{};
          const int da[4] = {0, 1, 1, 0};
          const int db[4] = {0, 0, 1, 1};
          for (int c = 0; c < 4; ++c) {
            corner[c][axis] = side * cells[axis];
            corner[c][u] = a + da[c];
            corner[c][v] = b + db[c];
          }
          std::array<std::uint32_t, 4> q{};
          for (int c = 0; c < 4; ++c) q[c] = vertex(corner[c][0], corner[c][1], corner[c][2]);
          if (side == 0) std::swap(q[1], q[3]);
          quads.push_back(q);
        }
      }
    }
  }
  const double cell = 1.0 / n;
  for (auto& p : mesh.positions) {
    for (int axis = 0; axis < 3; ++axis) p[axis] += symmetric_draw(random, 0.15 * cell);
  }
  // Holes: four pairs of cells next to each other in the quad list.
  std::vector<bool> removed(quads.size(), false);
  for (int hole = 0; hole < 4; ++hole) {
    const std::size_t at = index_draw(random, quads.size());
    for (std::size_t k = at; k < std::min(quads.size(), at + 2); ++k) removed[k] = true;
  }
  for (std::size_t k = 0; k < quads.size(); ++k) {
    if (removed[k]) continue;
    const auto& q = quads[k];
    if (index_draw(random, 2) == 0) {
      quad(mesh, q[0], q[1], q[2], q[3]);
    } else {
      quad(mesh, q[1], q[2], q[3], q[0]);
    }
  }
  return mesh;
}

}  // namespace bluedart::core::detail
