/// @file
/// Exact Euclidean distance transform of an occupancy grid and obstacle inflation.
#pragma once

#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Squared distance, in voxel units, from each voxel centre to the centre of the nearest
/// occupied voxel (the integer dx^2 + dy^2 + dz^2, exact while it is below 2^24; +infinity when
/// the map has no occupied voxel). Same indexing as OccupancyGrid::cells(). Lets callers compare
/// against a radius without the rounding of a float square root. `threads` (>= 1) share each
/// pass's independent lines; the result is the same for any number.
/// @throws InputError if an axis has more than 2^20 voxels or threads < 1.
std::vector<float> squaredDistanceTransformVoxels(const OccupancyGrid& grid, int threads = 1);

/// Distance (metres) from each voxel centre to the centre of the nearest occupied voxel
/// (exact, separable squared-EDT of Felzenszwalb & Huttenlocher). Occupied voxels get 0.
/// The map boundary is NOT treated as an obstacle here (only real occupied voxels count);
/// a map without occupied voxels gives +infinity everywhere. O(size) time; the result is the
/// only full-size allocation (4 bytes per voxel).
/// @throws InputError if an axis has more than 2^20 voxels.
std::vector<float> distanceTransformM(const OccupancyGrid& grid);

/// Inflation by whole voxels in the 26-neighbourhood (Chebyshev distance <= voxels), as used by
/// the corridor path planner ("inflated by one voxel"). voxels = 0 returns the grid unchanged.
/// @throws InputError if voxels is negative.
OccupancyGrid inflateVoxels26(const OccupancyGrid& grid, int voxels);

}  // namespace voxroad
