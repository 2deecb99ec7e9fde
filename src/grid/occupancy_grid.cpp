#include "voxroad/grid/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {

OccupancyGrid::OccupancyGrid(int nx, int ny, int nz, double resolution_m, const Vec3& corner_m)
    : nx_(nx), ny_(ny), nz_(nz), resolution_m_(resolution_m), corner_m_(corner_m) {
  if (nx <= 0 || ny <= 0 || nz <= 0) {
    throwInputError("OccupancyGrid: dimensions must be positive, got ", nx, " x ", ny, " x ", nz);
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throwInputError("OccupancyGrid: resolution_m must be positive and finite, got ", resolution_m);
  }
  if (resolution_m < kMinResolutionM || resolution_m > kMaxResolutionM) {
    throwInputError("OccupancyGrid: resolution_m must be between ", kMinResolutionM, " and ",
                    kMaxResolutionM, " m, got ", resolution_m);
  }
  if (!corner_m.allFinite()) throwInputError("OccupancyGrid: corner_m must be finite");
  const Vec3 far_m = corner_m + resolution_m * Vec3(nx, ny, nz);
  const double reach_m = std::max(corner_m.cwiseAbs().maxCoeff(), far_m.cwiseAbs().maxCoeff());
  if (reach_m > kMaxWorldCoordinateM) {
    throwInputError("OccupancyGrid: the map box from (", corner_m.x(), ", ", corner_m.y(), ", ",
                    corner_m.z(), ") to (", far_m.x(), ", ", far_m.y(), ", ", far_m.z(),
                    ") m reaches ", reach_m,
                    " m from the origin; world coordinates must stay within ", kMaxWorldCoordinateM,
                    " m so that region planes keep their precision (move the map's origin)");
  }
  const double total = static_cast<double>(nx) * ny * nz;
  if (total > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throwInputError("OccupancyGrid: ", nx, " x ", ny, " x ", nz,
                    " voxels exceed the supported maximum of 2^31 - 1");
  }
  cells_.assign(static_cast<std::size_t>(total), kFree);
}

Voxel OccupancyGrid::voxelOf(const Vec3& p_world) const {
  const Vec3 q = (p_world - corner_m_) / resolution_m_;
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
