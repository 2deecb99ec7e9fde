#include "voxroad/grid/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {

OccupancyGrid::OccupancyGrid(int nx, int ny, int nz, double resolution_m, const Vec3& corner_m)
    : frame_(Vec3i(nx, ny, nz), resolution_m, corner_m, "OccupancyGrid"),
      nx_(nx),
      ny_(ny),
      nz_(nz) {
  cells_.assign(frame_.voxelCount(), kFree);
}

OccupancyGrid::OccupancyGrid(const VoxelFrame& frame)
    : frame_(frame), nx_(frame.dims().x()), ny_(frame.dims().y()), nz_(frame.dims().z()) {
  cells_.assign(frame_.voxelCount(), kFree);
}

void OccupancyGrid::setCornerM(const Vec3& corner_m) {
  const bool planar = frame_.isPlanar();
  frame_ = VoxelFrame(frame_.dims(), frame_.resolutionM(), corner_m, "OccupancyGrid::setCornerM");
  if (planar) frame_ = frame_.asPlanar();
}

Voxel OccupancyGrid::voxelOf(const Vec3& p_world) const {
  const Vec3 q = frame_.toVoxelUnits(p_world);
  auto toInt = [](double v) {
    const double f = std::floor(v);
    // Clamp far-away points so the cast is defined; they are outside the map anyway.
    return static_cast<int>(std::clamp(f, -1e9, 1e9));
  };
  return {toInt(q.x()), toInt(q.y()), toInt(q.z())};
}

std::size_t OccupancyGrid::countFree() const {
  return static_cast<std::size_t>(std::count(cells_.begin(), cells_.end(), kFree));
}

}  // namespace voxroad
