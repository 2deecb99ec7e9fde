/// @file
/// Exact safety checks of regions against the map (used by tests and benchmarks).
#pragma once

#include "voxroad/decomp/region.hpp"

namespace voxroad {

/// Number of occupied voxels (outside the map counts as occupied) whose box intersects the
/// region's polytope with interior (exact LP test, tolerance kGeometryTolerance). Voxels of the
/// region's box grown by one voxel are tested; the polytope's own face rows keep it inside its
/// box, which regionInsideOwnGrid checks.
int countPenetrations(const OccupancyGrid& grid, const Region& region,
                      double tol = kGeometryTolerance);

/// True if the polytope lies in the union of its own convex grid's voxel boxes: it is inside the
/// grid's bounding box and has no interior intersection with any box voxel not in the grid.
bool regionInsideOwnGrid(const OccupancyGrid& grid, const Region& region,
                         double tol = kGeometryTolerance);

}  // namespace voxroad
