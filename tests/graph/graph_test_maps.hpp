// Small random maps and region sets shared by the graph and roadmap tests.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::test {

/// A small deterministic generator (independent of the standard library's distributions).
struct GraphTestRng {
  std::uint64_t state;
  std::uint64_t next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double unit() { return static_cast<double>(next() % 1000000) / 1e6; }
};

/// A random map with scattered occupied voxels and a few solid blocks, off-origin corner.
inline OccupancyGrid graphTestMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  GraphTestRng rng{seed};
  OccupancyGrid g(nx, ny, nz, 0.25, Vec3(-1.5, 0.75, 2.0));
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (rng.unit() < fill) g.set(i, kOccupied);
  }
  for (int b = 0; b < 4; ++b) {
    const int x0 = rng.below(nx), y0 = rng.below(ny), z0 = rng.below(nz);
    const int sx = 1 + rng.below(4), sy = 1 + rng.below(4), sz = 1 + rng.below(4);
    for (int z = z0; z < std::min(nz, z0 + sz); ++z)
      for (int y = y0; y < std::min(ny, y0 + sy); ++y)
        for (int x = x0; x < std::min(nx, x0 + sx); ++x)
          g.set(Voxel{x, y, z}, kOccupied);
  }
  return g;
}

/// Regions grown (default options, n = 36) from `count` random free seeds.
inline std::vector<Region> graphTestRegions(const OccupancyGrid& g, std::uint64_t seed, int count) {
  GraphTestRng rng{seed ^ 0x9E3779B97F4A7C15ULL};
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

}  // namespace voxroad::test
