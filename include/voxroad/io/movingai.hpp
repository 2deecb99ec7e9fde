/// @file
/// The MovingAI 3D voxel pathfinding benchmark (Brewer & Sturtevant 2018, Warframe maps):
/// `.3dmap` voxel maps and `.3dscen` problem lists.
///
/// Map voxel (x, y, z) is grid voxel (x, y, z) of an uncropped map; with the default 1 m
/// resolution and corner 0 its centre is at (x + 0.5, y + 0.5, z + 0.5) m. A cropped map keeps
/// every world position, so a scenario voxel v maps to `grid.voxelOf((v + 0.5) * resolution)`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Options of readMovingAiMap.
struct MovingAiOptions {
  /// Edge of one voxel in metres (the benchmark itself is unitless: 1 voxel = 1 unit).
  double resolution_m = 1.0;
  /// -1: keep the whole map. >= 0: crop to the bounding box of the blocked voxels grown by this
  /// many voxels on every side (clamped to the map). The levels have about 50 voxels of empty
  /// padding around them, which cropping removes.
  int margin_voxels = -1;
  /// Largest grid (voxels, after cropping) to allocate. A few bytes of header can declare a
  /// grid of billions of voxels; past this the read fails with the blocked voxels' box and a
  /// crop hint. The default suits a 24 GiB machine (a roadmap build needs about 20 bytes per
  /// voxel).
  std::uint64_t max_voxels = 500'000'000;

  /// @throws InputError if resolution_m is not positive and finite, margin_voxels < -1 or
  /// max_voxels is 0.
  void validate() const;
};

/// Reads a `.3dmap` file: the first line `voxel X Y Z` (sizes), then one `x y z` line per
/// BLOCKED voxel with 0 <= x < X etc.; every other voxel is free. Blank lines are skipped,
/// repeated voxels are allowed. The grid's corner is 0, or, when cropping, the world position
/// of the first kept voxel (`lo * resolution_m`), so world positions do not change. A map
/// without blocked voxels is not cropped.
/// @throws InputError naming the file and the line number for a missing or malformed header,
/// a line that is not three integers, or a voxel outside the declared sizes; also if the file
/// cannot be read or the grid would exceed 2^31 - 1 voxels.
[[nodiscard]] OccupancyGrid readMovingAiMap(const std::string& path,
                                            const MovingAiOptions& options = {});

/// One benchmark problem of a `.3dscen` file (voxel coordinates of the uncropped map).
struct MovingAiProblem {
  Vec3i start = Vec3i::Zero();
  Vec3i goal = Vec3i::Zero();
  /// Length of the optimal 26-connected voxel path (moves 1, sqrt 2, sqrt 3; no corner
  /// cutting), in voxel edges; multiply by the resolution for metres.
  double optimal_length = 0.0;
  /// Ratio of optimal_length to the heuristic (octile) distance, as listed in the file.
  double heuristic_ratio = 0.0;
};

/// Reads a `.3dscen` file: line 1 `version 1`, line 2 the map's file name (stored in
/// *map_name when given), then one problem per line: `sx sy sz gx gy gz optimal_length
/// heuristic_ratio`. Blank lines are skipped.
/// @throws InputError naming the file and the line number for a wrong version line, a missing
/// map name, a problem line without exactly 8 values, a negative or non-integer coordinate, or
/// a length or ratio that is not a finite non-negative number; also if the file cannot be read.
std::vector<MovingAiProblem> readMovingAiScenarios(const std::string& path,
                                                   std::string* map_name = nullptr);

}  // namespace voxroad
