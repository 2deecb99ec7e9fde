/// @file
/// Connected components of the free voxels of an occupancy grid (6-connectivity).
#pragma once

#include <cstdint>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Labels of the 6-connected components of free voxels.
struct FreeComponents {
  /// One label per voxel (same indexing as OccupancyGrid::cells()): the component number in
  /// [0, count), or -1 for an occupied voxel. Components are numbered in the linear-index order
  /// of their first voxel, so the labelling depends only on the map.
  std::vector<std::int32_t> label;
  int count = 0;                          ///< number of components
  std::vector<std::int64_t> voxel_count;  ///< free voxels per component (size count)
};

/// Labels the 6-connected components of the free voxels (two passes of union-find over the
/// grid, linear time, one int32 per voxel of memory besides the grid).
/// @throws InputError if the grid has more than 2^31 - 1 voxels.
FreeComponents labelFreeComponents(const OccupancyGrid& grid);

}  // namespace voxroad
