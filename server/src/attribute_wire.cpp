#include "bluedart/server/attribute_wire.h"

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::server {

std::vector<std::string> attribute_names(const core::AttributeSelection& selection) {
  std::vector<std::string> names;
  if (selection.face) names.emplace_back("face");
  if (selection.texcoord) names.emplace_back("uv");
  if (selection.color) names.emplace_back("color");
  if (selection.material) names.emplace_back("material");
  return names;
}

core::io::Metadata attribute_metadata(const core::AttributeReport& report,
                                      const core::SurfaceAttributes& attributes) {
  core::io::Metadata metadata;
  metadata["attributes"] = nlohmann::json(attribute_names(report.written)).dump();
  if (report.written.face && !attributes.origins.empty()) {
    nlohmann::json origins = nlohmann::json::array();
    for (const core::TriangleOrigin& origin : attributes.origins) {
      origins.push_back({origin.first, origin.count, origin.node, origin.mesh, origin.primitive});
    }
    metadata["source_triangles"] = origins.dump();
  }
  return metadata;
}

}  // namespace bluedart::server
