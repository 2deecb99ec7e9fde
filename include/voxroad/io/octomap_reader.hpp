/// @file
/// OctoMap occupancy trees (`.bt` binary and `.ot` full trees) as dense occupancy grids.
///
/// Part of the optional target `voxroad::io_octomap` (built when OctoMap is found); this header
/// does not include any OctoMap header.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/io/reader_options.hpp"

namespace voxroad {

/// What readOctomap found (optional out-parameter).
struct OctomapStats {
  double tree_resolution_m = 0.0;   ///< resolution stored in the file
  std::size_t occupied_leaves = 0;  ///< leaves of the whole tree with isNodeOccupied
  std::size_t free_leaves = 0;      ///< other leaves of the whole tree
  /// Grid voxels set per the unknown policy: no leaf covers them (when resampling: not
  /// occupied and partly uncovered).
  std::size_t unknown_voxels = 0;
};

/// Reads an OctoMap `.bt` (OcTree::readBinary) or `.ot` (AbstractOcTree::read; only the plain
/// OcTree type) file into a grid.
///
/// The format is taken from the file's first line, not its extension. Each grid voxel at the
/// tree's resolution takes the state of the leaf covering it: occupied if
/// `OcTree::isNodeOccupied` (the tree's occupancy threshold, default 0.5), free otherwise;
/// pruned leaves larger than the resolution fill all their voxels. Voxels no leaf covers are
/// unknown and set per `options.unknown`.
///
/// A tree without free leaves (e.g. a map of obstacles only) read with
/// `UnknownPolicy::kOccupied` gives a valid grid with zero free voxels; this is not an error and
/// nothing is printed: check `countFree()` (or `stats->free_leaves`) and retry with
/// `UnknownPolicy::kFree` if that is acceptable.
///
/// @param stats if not null, filled with the counts above.
/// @throws InputError naming the file when it is missing or unreadable, is not an OctoMap file,
/// holds a tree type other than OcTree, ColorOcTree or OcTreeStamped (their occupancy is read;
/// colours and stamps are ignored), cannot be parsed, or has no leaves;
/// naming the option when `options.resolution_m` is negative or not finite, `options.unknown`
/// is not a listed policy, or `options.crop_m` is not a box with lo < hi and finite corners; or
/// naming the file when the grid (or, when resampling, the tree-resolution grid of the box)
/// would exceed 2^31 voxels or `options.max_voxels`.
[[nodiscard]] OccupancyGrid readOctomap(const std::string& path, const OctomapOptions& options = {},
                                        OctomapStats* stats = nullptr);

}  // namespace voxroad
