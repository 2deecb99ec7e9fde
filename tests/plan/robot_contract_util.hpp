// Shared by the planning-side robot-body contract tests: a map with a doorway and a pillar, and
// the brute-force clearance of a point to every occupied voxel box and the map's faces.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::test {

inline constexpr double kRadiusM = 0.17;  // not a multiple of the 0.1 m voxel
inline constexpr double kTolM = 1e-7;

// Two rooms joined by a doorway, with a pillar, at 0.1 m.
inline OccupancyGrid rooms() {
  OccupancyGrid g(40, 20, 10, 0.1, Vec3(0.5, -1.0, 0.0));
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 20; ++y) {
      if (y < 8 || y > 12 || z > 7) g.set({20, y, z}, kOccupied);
      if (y >= 4 && y < 7 && z < 10) g.set({8, y, z}, kOccupied);
    }
  return g;
}

// Distance from p to the nearest occupied voxel box of `map` or to the outside of the map.
inline double clearanceOf(const OccupancyGrid& map, const Vec3& p) {
  const Vec3 lo = map.cornerM(), hi = map.maxCornerM();
  double d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k)
    d = std::min({d, p[k] - lo[k], hi[k] - p[k]});
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map.at(i) == kFree) continue;
    const Voxel v = map.voxelOfIndex(i);
    const Vec3 a = map.minCornerOf(v), b = a + Vec3::Constant(map.resolutionM());
    d = std::min(d, (a - p).cwiseMax(p - b).cwiseMax(0.0).norm());
  }
  return d;
}

inline void expectSegmentClear(const OccupancyGrid& map, const Vec3& a, const Vec3& b) {
  for (int s = 0; s <= 40; ++s) {
    const Vec3 p = a + (b - a) * (s / 40.0);
    ASSERT_GE(clearanceOf(map, p), kRadiusM - kTolM) << p.transpose();
  }
}

}  // namespace voxroad::test
