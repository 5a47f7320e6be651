#include "analysis/closest_point_grid.h"

namespace bluedart::core::detail {

using Eigen::Vector3d;

Vector3d closest_point_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                   const Vector3d& c) {
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double denominator = d1 - d3;
    return denominator > 0 ? Vector3d(a + (d1 / denominator) * ab) : a;
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double denominator = d2 - d6;
    return denominator > 0 ? Vector3d(a + (d2 / denominator) * ac) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double denominator = (d4 - d3) + (d5 - d6);
    return denominator > 0 ? Vector3d(b + ((d4 - d3) / denominator) * (c - b)) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) return a;
  return a + ab * (vb / sum) + ac * (vc / sum);
}

Vector3d closest_point_on_face(const TriangleMesh& mesh, FaceIndex f, const Vector3d& p) {
  const auto& face = mesh.faces[f];
  return closest_point_on_triangle(p, mesh.positions[face[0]], mesh.positions[face[1]],
                                   mesh.positions[face[2]]);
}

FaceGrid::FaceGrid(const TriangleMesh& mesh, double mean_edge) : mesh_(&mesh) {
  const BoundingBox box = bounding_box(mesh);
  origin_ = box.min;
  const std::size_t budget = 8 * mesh.faces.size() + 100'000;
  cell_size_ = std::max(mean_edge, box.diagonal() * 1e-6);
  if (!(cell_size_ > 0)) cell_size_ = 1;
  std::size_t entries = count_entries();
  while (entries > budget) {
    cell_size_ *= 2;
    entries = count_entries();
  }
  entries_.reserve(entries);
  for (FaceIndex f = 0; f < mesh.faces.size(); ++f) {
    const auto [low, high] = face_cells(f);
    for (std::int64_t x = low[0]; x <= high[0]; ++x)
      for (std::int64_t y = low[1]; y <= high[1]; ++y)
        for (std::int64_t z = low[2]; z <= high[2]; ++z) entries_.push_back({key(x, y, z), f});
  }
  std::sort(entries_.begin(), entries_.end());
}

std::pair<FaceGrid::Cell, FaceGrid::Cell> FaceGrid::face_cells(FaceIndex f) const {
  const auto& face = mesh_->faces[f];
  Vector3d low = mesh_->positions[face[0]];
  Vector3d high = low;
  for (int k = 1; k < 3; ++k) {
    low = low.cwiseMin(mesh_->positions[face[k]]);
    high = high.cwiseMax(mesh_->positions[face[k]]);
  }
  return {cell_of(low), cell_of(high)};
}

std::size_t FaceGrid::count_entries() const {
  std::size_t total = 0;
  for (FaceIndex f = 0; f < mesh_->faces.size(); ++f) {
    const auto [low, high] = face_cells(f);
    total += std::size_t(high[0] - low[0] + 1) * std::size_t(high[1] - low[1] + 1) *
             std::size_t(high[2] - low[2] + 1);
  }
  return total;
}

}  // namespace bluedart::core::detail
