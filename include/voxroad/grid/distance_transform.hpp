/// @file
/// Exact Euclidean distance transform of an occupancy grid and obstacle inflation.
#pragma once

#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Distance (metres) from each voxel centre to the centre of the nearest occupied voxel
/// (exact, separable squared-EDT of Felzenszwalb & Huttenlocher). Occupied voxels get 0.
/// The map boundary is NOT treated as an obstacle here (only real occupied voxels count);
/// a map without occupied voxels gives +infinity everywhere.
std::vector<float> distanceTransformM(const OccupancyGrid& grid);

/// Returns a copy of the grid where every voxel whose centre lies within `radius_m` of an
/// occupied voxel's centre (distance <= radius_m + 1e-9) is occupied. radius_m = 0 returns
/// the grid unchanged. @throws InputError if radius_m is negative or not finite.
OccupancyGrid inflate(const OccupancyGrid& grid, double radius_m);

/// Inflation by whole voxels in the 26-neighbourhood (Chebyshev distance <= voxels), as used by
/// the corridor path planner ("inflated by one voxel").
OccupancyGrid inflateVoxels26(const OccupancyGrid& grid, int voxels);

}  // namespace voxroad
