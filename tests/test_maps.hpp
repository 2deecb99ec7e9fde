// Deterministic random maps shared by the test executables (fixed seeds give fixed maps).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::test {

/// A small deterministic generator (independent of the standard library's distributions).
struct TestRng {
  std::uint64_t state;
  std::uint64_t next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double unit() { return static_cast<double>(next() % 1000000) / 1e6; }
};

/// Voxel size, corner and solid blocks of a randomMap.
struct RandomMapLayout {
  double resolution_m = 0.2;
  Vec3 corner_m = Vec3::Zero();
  int blocks = 0;          ///< solid boxes added after the scattered voxels
  int max_block_size = 1;  ///< each box is 1..max_block_size voxels along each axis
};

/// A map with each voxel occupied with probability `fill`, then `layout.blocks` solid boxes (which
/// make large flat and stepped faces). The same seed and layout always give the same map.
inline OccupancyGrid randomMap(std::uint64_t seed, int nx, int ny, int nz, double fill,
                               const RandomMapLayout& layout) {
  TestRng rng{seed};
  OccupancyGrid g(nx, ny, nz, layout.resolution_m, layout.corner_m);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (rng.unit() < fill) g.set(i, kOccupied);
  }
  const int m = layout.max_block_size;
  for (int b = 0; b < layout.blocks; ++b) {
    const int x0 = rng.below(nx), y0 = rng.below(ny), z0 = rng.below(nz);
    const int sx = 1 + rng.below(m), sy = 1 + rng.below(m), sz = 1 + rng.below(m);
    for (int z = z0; z < std::min(nz, z0 + sz); ++z)
      for (int y = y0; y < std::min(ny, y0 + sy); ++y)
        for (int x = x0; x < std::min(nx, x0 + sx); ++x)
          g.set(Voxel{x, y, z}, kOccupied);
  }
  return g;
}

}  // namespace voxroad::test
