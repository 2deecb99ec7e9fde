// Shared pieces of the export tests: a small roadmap built from a small map, file reading.
#pragma once

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "roadmap/roadmap_test_util.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad::test {

/// The slice tests' roadmap: a 4 x 4 x 2 map of 1 m voxels at the origin; occupied: (3, 0, 0),
/// the run (0..1, 3, 0), and (2, 2, 1) in the upper layer only. Two box regions:
/// [0, 3]^2 x [0, 1] and [2, 4] x [1, 2] x [0, 2].
inline Roadmap handBuiltSliceRoadmap() {
  OccupancyGrid grid(4, 4, 2, 1.0);
  grid.set(Voxel{3, 0, 0}, kOccupied);
  grid.set(Voxel{0, 3, 0}, kOccupied);
  grid.set(Voxel{1, 3, 0}, kOccupied);
  grid.set(Voxel{2, 2, 1}, kOccupied);
  std::vector<Region> regions(2);
  regions[0].polytope = HPolytope::fromBox({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 3, 1)});
  regions[1].polytope = HPolytope::fromBox({Eigen::Vector3d(2, 1, 0), Eigen::Vector3d(4, 2, 2)});
  return assembleRoadmap(grid, std::move(regions));
}

/// A 12 x 10 x 6 map (0.25 m voxels, corner off the origin) with a pillar, a low block, a
/// beam and isolated voxels, so that the cover has several regions, chamfered ones among them, and
/// edges.
inline OccupancyGrid smallExportMap() {
  OccupancyGrid g(12, 10, 6, 0.25, Vec3(1.0, -2.0, 0.5));
  for (int z = 0; z < 6; ++z)
    for (int y = 4; y < 6; ++y)
      for (int x = 5; x < 7; ++x)
        g.set(Voxel{x, y, z}, kOccupied);
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 9; x < 12; ++x)
        g.set(Voxel{x, y, z}, kOccupied);
  for (int x = 0; x < 4; ++x)
    g.set(Voxel{x, 8, 4}, kOccupied);
  // Isolated obstacle voxels: the regions grown beside them get 45 degree chamfer rows.
  for (const Voxel& v : {Voxel{2, 2, 2}, Voxel{3, 7, 1}, Voxel{8, 6, 3}, Voxel{10, 8, 4},
                         Voxel{2, 5, 5}, Voxel{9, 1, 4}, Voxel{7, 2, 1}})
    g.set(v, kOccupied);
  return g;
}

/// The roadmap of smallExportMap() with default options (built once per test executable).
inline const Roadmap& smallExportRoadmap() {
  static const Roadmap roadmap = [] {
    RoadmapStats stats;
    Roadmap rm = buildRoadmap(smallExportMap(), RoadmapOptions{}, &stats);
    EXPECT_EQ(stats.status, RoadmapStatus::kOk);
    return rm;
  }();
  return roadmap;
}

/// The lines of a text.
inline std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

}  // namespace voxroad::test
