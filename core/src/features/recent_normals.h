#pragma once
// A small cache of face normals for the feature scans that would otherwise compute a face's
// normal at each of its edges or corners: a table of every face's normal would be the
// features' largest scratch, resident beside the domain when they run on a second thread.
// Private to core/src.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::core::detail {

/// Face normals (face_normal's values, bit for bit) of the faces looked at last, kept by face
/// index modulo the table's size. One per thread. Faces that share an edge or a vertex are
/// mostly near in face order, so a scan in face or vertex order computes each face's normal
/// about once.
class RecentNormals {
 public:
  explicit RecentNormals(const TriangleMesh& mesh) : mesh_(mesh), entries_(kSize) {}

  const Eigen::Vector3d& of(FaceIndex f) {
    Entry& entry = entries_[f & (kSize - 1)];
    if (entry.face != f) entry = {f, face_normal(mesh_, f)};
    return entry.normal;
  }

 private:
  static constexpr std::size_t kSize = 1 << 14;
  struct Entry {
    FaceIndex face = ~FaceIndex{0};  // no face yet
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  };
  const TriangleMesh& mesh_;
  std::vector<Entry> entries_;
};

}  // namespace bluedart::core::detail
