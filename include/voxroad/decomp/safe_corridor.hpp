/// @file
/// Safe Corridor along a path: seeds convex-grid regions along a polyline until every sample of
/// it is covered (the seeding rule of the seed paper's benchmark, docs/benchmarks.md).
#pragma once

#include <optional>
#include <vector>

#include "voxroad/decomp/convex_grid.hpp"

namespace voxroad {

/// Options of the corridor builder.
struct CorridorOptions {
  DecompositionOptions decomposition;  ///< options of each region's expansion
  /// Spacing of the samples along the path, as a fraction of the voxel size (the reference
  /// walks in steps of res / 10).
  double sample_step_fraction = 0.1;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// The regions of one corridor, in seeding order.
struct SafeCorridor {
  std::vector<Region> regions;
  ExpansionStats stats;  ///< attempt outcomes summed over all regions
  /// Wall time (seconds) spent in growRegion calls, i.e. without the sample walk.
  double decomposition_time_s = 0.0;
};

/// Walks `path_m` from its first point in steps of sample_step_fraction * res. Samples inside an
/// existing region are skipped; at the first sample outside all regions a region is seeded at
/// the voxel of the previous sample (floor((p - corner) / res)), unless that voxel was already
/// used; the walk ends at the last path point (which is not tested).
/// @throws InputError if the path has fewer than two points or a seed voxel is outside the map.
SafeCorridor buildSafeCorridor(const OccupancyGrid& grid, const std::vector<Vec3>& path_m,
                               const CorridorOptions& options, ConvexGridScratch& scratch);

/// The benchmark's corridor path: A* (26-connected, no corner cutting) on the map inflated by
/// one voxel, from the voxel of `start_m` to that of `goal_m`; the voxel-centre path with the
/// real start and goal added at its ends. nullopt if no path exists on the inflated map.
/// @throws InputError if start or goal is outside the map.
std::optional<std::vector<Vec3>> planCorridorPath(const OccupancyGrid& grid, const Vec3& start_m,
                                                  const Vec3& goal_m);

}  // namespace voxroad
