// Roadmaps assembled by hand for tests: a map, some regions, some edges.
#pragma once

#include <utility>
#include <vector>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::test {

/// The roadmap of these regions and edges (sorted by (u, v), u < v) on `grid`.
inline Roadmap assembleRoadmap(const OccupancyGrid& grid, std::vector<Region> regions = {},
                               std::vector<RegionEdgeRecord> edges = {}) {
  RoadmapContent content;
  content.setMapFrom(grid);
  content.regions = std::move(regions);
  content.edges = std::move(edges);
  return Roadmap(std::move(content));
}

}  // namespace voxroad::test
