#include "domain/shortest_paths.h"

namespace bluedart::core {

struct DijkstraSearch::Kernel {
  detail::ShortestPaths<detail::StampedLabels> paths;
};

DijkstraSearch::DijkstraSearch(const SurfaceGraph& graph)
    : graph_(&graph),
      kernel_(std::make_unique<Kernel>(
          Kernel{detail::ShortestPaths(detail::StampedLabels(graph.vertex_count()))})) {}
DijkstraSearch::~DijkstraSearch() = default;
DijkstraSearch::DijkstraSearch(DijkstraSearch&&) noexcept = default;
DijkstraSearch& DijkstraSearch::operator=(DijkstraSearch&&) noexcept = default;

bool DijkstraSearch::run(std::span<const SearchSource> sources, float max_distance,
                         SettledVisitor visit) {
  return kernel_->paths.run(*graph_, sources, max_distance, visit);
}

float DijkstraSearch::distance(std::uint32_t vertex) const {
  return kernel_->paths.labels().get(vertex);
}

}  // namespace bluedart::core
