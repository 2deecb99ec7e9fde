#include "voxroad/decomp/region_checks.hpp"

#include <algorithm>

namespace voxroad {

int countPenetrations(const OccupancyGrid& grid, const Region& region, double tol) {
  int count = 0;
  const VoxelBox& b = region.box;
  for (int z = b.lo.z - 1; z <= b.hi.z + 1; ++z) {
    for (int y = b.lo.y - 1; y <= b.hi.y + 1; ++y) {
      for (int x = b.lo.x - 1; x <= b.hi.x + 1; ++x) {
        const Voxel v{x, y, z};
        if (grid.isFree(v)) continue;
        if (region.polytope.intersectsBoxInterior(voxelWorldBox(grid, v), tol)) ++count;
      }
    }
  }
  return count;
}

bool regionInsideOwnGrid(const OccupancyGrid& grid, const Region& region, double tol) {
  const AlignedBox box = worldBox(grid, region.box);
  for (const Eigen::Vector3d& p : region.polytope.vertices()) {
    if ((p.array() < box.lo.array() - tol).any() || (p.array() > box.hi.array() + tol).any()) {
      return false;
    }
  }
  const VoxelBox& b = region.box;
  for (int z = b.lo.z; z <= b.hi.z; ++z) {
    for (int y = b.lo.y; y <= b.hi.y; ++y) {
      for (int x = b.lo.x; x <= b.hi.x; ++x) {
        const Voxel v{x, y, z};
        const auto lin = static_cast<std::uint32_t>(grid.linearIndex(v));
        if (region.voxels.contains(lin)) continue;
        if (region.polytope.intersectsBoxInterior(voxelWorldBox(grid, v), tol)) return false;
      }
    }
  }
  return true;
}

}  // namespace voxroad
