/// @file
/// A* on the voxel grid: 26-connected, Euclidean move costs and heuristic, no corner cutting.
#pragma once

#include <optional>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Result of a voxel search.
struct VoxelPath {
  std::vector<Voxel> voxels;  ///< from start to goal inclusive
  double length_m = 0.0;      ///< sum of move lengths (metres)
};

/// Shortest 26-connected path between two free voxels. A move is allowed only if every voxel of
/// the 2x2(x2) block it spans is free (no corner cutting). Move costs are 1, sqrt 2, sqrt 3
/// voxels and the heuristic is the Euclidean distance (consistent, so the path is optimal).
/// Ties are broken deterministically, independent of the standard library: smallest f, then
/// largest g, then smallest linear index. Memory: one byte per voxel plus 8 bytes per voxel the
/// search reaches (the cost array is allocated for the whole map but touched lazily).
/// Returns nullopt if start or goal is occupied/outside or the goal is unreachable.
std::optional<VoxelPath> voxelAStar(const OccupancyGrid& grid, const Voxel& start,
                                    const Voxel& goal);

}  // namespace voxroad
