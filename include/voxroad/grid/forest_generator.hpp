/// @file
/// Random forest maps as in the seed paper's benchmark (Sec. IV-A): a box of free space with
/// cube-shaped obstacles whose voxels are occupied with a given probability.
#pragma once

#include <cstdint>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Parameters of a forest map; defaults are the paper's (50 x 12 x 12 m, 0.3 m, 400 obstacles).
struct ForestOptions {
  Vec3 size_m = Vec3(50.0, 12.0, 12.0);  ///< map extent (metres), rounded to whole voxels
  double resolution_m = 0.3;             ///< voxel edge (metres)
  int obstacles = 400;                   ///< number of obstacle cubes
  double min_side_m = 0.9;               ///< obstacle cube side, drawn uniformly in [min, max]
  double max_side_m = 1.5;
  double fill_probability = 0.5;  ///< probability that a voxel of an obstacle cube is occupied
  /// Points kept free with their 3x3x3 voxel neighbourhood (start and goal of the paper).
  std::vector<Vec3> keep_free_m = {Vec3(3.0, 6.0, 6.0), Vec3(47.0, 6.0, 6.0)};
  std::uint64_t seed = 0;  ///< RNG seed (voxroad's own generator: maps differ from the shared ones)

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// Generates a forest map; deterministic for the same options. Corner at the world origin.
OccupancyGrid generateForest(const ForestOptions& options);

}  // namespace voxroad
