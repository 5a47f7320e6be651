#pragma once
// Every per-point field of a PointSet, visited in one place, for the remesh's steps that treat
// them all alike (erasing points, saving and restoring a region's records). Private to
// core/src.
#include "bluedart/core/point_set.h"

namespace bluedart::core::detail {

/// Calls visit(field of `to`, the same field of `from`) for every per-point field of a
/// PointSet (`to` and `from` may be the same set).
template <typename To, typename From, typename Visit>
void for_each_point_field(To& to, From& from, Visit&& visit) {
  visit(to.positions, from.positions);
  visit(to.normals, from.normals);
  visit(to.classes, from.classes);
  visit(to.radii, from.radii);
  visit(to.source_faces, from.source_faces);
  visit(to.barycentrics, from.barycentrics);
  visit(to.texcoords, from.texcoords);
  visit(to.colors, from.colors);
  visit(to.materials, from.materials);
}

}  // namespace bluedart::core::detail
