// Small random maps and region sets shared by the graph and roadmap tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "test_maps.hpp"
#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::test {

/// A random map with scattered occupied voxels and a few solid blocks, off-origin corner.
inline OccupancyGrid graphTestMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  return randomMap(seed, nx, ny, nz, fill, {0.25, Vec3(-1.5, 0.75, 2.0), 4, 4});
}

/// Regions grown (default options, n = 36) from `count` random free seeds.
inline std::vector<Region> graphTestRegions(const OccupancyGrid& g, std::uint64_t seed, int count) {
  TestRng rng{seed ^ 0x9E3779B97F4A7C15ULL};
  std::vector<std::size_t> free_voxels;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.at(i) == kFree) free_voxels.push_back(i);
  }
  DecompositionOptions options;
  options.max_expansions = 36;
  ConvexGridScratch scratch;
  std::vector<Region> regions;
  for (int i = 0; i < count && !free_voxels.empty(); ++i) {
    const std::size_t pick =
        free_voxels[static_cast<std::size_t>(rng.below(static_cast<int>(free_voxels.size())))];
    regions.push_back(growRegion(g, g.voxelOfIndex(pick), options, scratch));
  }
  return regions;
}

/// The edge rule of the region graph with its default options, by brute force: the polytopes
/// overlap with interior or touch in a patch of a facet plane (a contact edge).
inline bool regionsJoined(const Region& a, const Region& b) {
  return a.polytope.intersects(b.polytope) || a.polytope.touches(b.polytope).has_value();
}

}  // namespace voxroad::test
