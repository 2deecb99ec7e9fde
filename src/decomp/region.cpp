#include "voxroad/decomp/region.hpp"

namespace voxroad {

AlignedBox worldBox(const OccupancyGrid& grid, const VoxelBox& box) {
  AlignedBox out;
  out.lo = grid.minCornerOf(box.lo);
  out.hi = grid.minCornerOf(Voxel{box.hi.x + 1, box.hi.y + 1, box.hi.z + 1});
  return out;
}

AlignedBox voxelWorldBox(const OccupancyGrid& grid, const Voxel& v) {
  return worldBox(grid, VoxelBox{v, v});
}

}  // namespace voxroad
