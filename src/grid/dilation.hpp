/// @file
/// Internal kernels of the grid stage shared by the distance transform and the robot-body
/// inflation (not installed).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::detail {

/// A window along one axis, in voxels: cell a looks at [a - before, a + after].
struct AxisWindow {
  std::size_t before = 0;
  std::size_t after = 0;
};

/// Dilates the occupied cells in place by a box window (one AxisWindow per axis x, y, z): a
/// cell becomes occupied when any cell of its window is. O(size) for any window.
void dilate(OccupancyGrid& grid, const std::array<AxisWindow, 3>& windows);

/// squaredDistanceTransformVoxels with the z pass optional: with along_z false, each voxel gets
/// the squared distance (voxel units) to the nearest occupied centre of its own z slice.
std::vector<float> squaredDistanceTransformVoxels(const OccupancyGrid& grid, int threads,
                                                  bool along_z);

}  // namespace voxroad::detail
