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

/// The number of 6-connected components of free voxels, labelFreeComponents(grid).count,
/// from the runs of free voxels along x: memory per run (16 bytes) instead of per voxel.
int countFreeComponents(const OccupancyGrid& grid);

/// The components of some free voxels, from the runs of countFreeComponents.
struct FreeComponentsOfVoxels {
  int count = 0;  ///< countFreeComponents(grid)
  /// For each voxel asked about, its component as an id among those of the voxels asked about:
  /// 0, 1, ... in the order of the components' first runs (two voxels have the same id exactly
  /// when they are in one component).
  std::vector<int> component;
};

/// countFreeComponents and the components of the free voxels `voxels` (linear indices).
/// @throws InputError as countFreeComponents, or if a voxel is outside the map or occupied.
FreeComponentsOfVoxels freeComponentsOf(const OccupancyGrid& grid,
                                        const std::vector<std::size_t>& voxels);

/// The occupancy of a grid as one bit per voxel: bit `linear % 64` of word `linear / 64`,
/// 1 = occupied; bits past the last voxel are 0.
std::vector<std::uint64_t> packOccupancy(const OccupancyGrid& grid);

/// The grid of `frame` whose occupancy is `bits` (packOccupancy's layout), a 2D map's too.
/// Asserts that the bits fit the frame.
OccupancyGrid unpackOccupancy(const VoxelFrame& frame, const std::vector<std::uint64_t>& bits);

/// Number of free voxels 6-connected to voxel `start` (itself included) of a map of `dims`
/// voxels whose occupancy bits (the layout of packOccupancy) are `occupied`. A scanline fill
/// along x: besides the bits it needs one bit per voxel and the runs still to be scanned,
/// where labelFreeComponents needs an int32 label per voxel.
/// @throws InputError if the dims are not positive, the bits do not fit them, or `start` is
/// outside the map or occupied.
std::int64_t connectedFreeVoxels(const Vec3i& dims, const std::vector<std::uint64_t>& occupied,
                                 std::size_t start);

}  // namespace voxroad
