/// @file
/// What any cover can reach with a given expansion: a lower bound on the number of regions and
/// an upper bound on the centre coverage, from regions grown at every free voxel.
///
/// A region grown from seed s has the convex grid G(s). A cover needs, for every free voxel, a
/// region whose grid contains it. If no grid of any seed contains two voxels of a set P, every
/// cover needs |P| regions: one per voxel of P. coverBound grows a region from every free voxel
/// and builds such a set greedily (voxels in the fewest grids first), so `region_lower_bound`
/// holds for every cover whose regions are grown with the same options from any seeds, however
/// they are chosen. Grids only grow with max_expansions (the attempts of a smaller n are a prefix
/// of those of a larger one), so the bound also holds for every smaller max_expansions.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Result of coverBound.
struct CoverBound {
  std::int64_t free_voxels = 0;
  std::int64_t seeds_grown = 0;         ///< one region per free voxel
  std::int64_t grid_voxel_entries = 0;  ///< sum of the grid sizes of all grown regions
  std::int64_t single_grid_voxels = 0;  ///< free voxels that only their own seed's grid holds
  /// Every cover of all free voxels by regions grown with these options needs at least this many
  /// regions (the size of `packing`).
  std::int64_t region_lower_bound = 0;
  /// Free voxels (linear indices, in the order chosen) no two of which share any grown grid.
  std::vector<std::uint32_t> packing;
  /// Fraction of free voxel centres inside the raw polytope of at least one grown region: no
  /// cover whose regions all have these options has a larger centre coverage (the cover's
  /// centre repair adds regions with fewer attempts, which this does not bound).
  double max_centre_coverage = 0.0;
  double bound_ms = 0.0;  ///< wall time
};

/// Grows a region from every free voxel of `grid` with `options` (remove_redundant and
/// compute_interior_point are not needed and ignored) on `threads` threads (0 = all cores; the
/// result does not depend on it) and returns the bounds described in the file comment. Memory:
/// every grown grid is kept until the bound is built, about 8 bytes per grid voxel entry (a
/// 167 x 40 x 40 forest map with n = 60: 336 M entries, 2.7 GB). `progress`, when set, is called
/// from the calling thread with a fraction in [0, 1].
/// @throws InputError if the options are invalid, the grid has 2^32 voxels or more, or the grids
/// hold more than 2^30 voxel entries (the message names the map size to reduce).
CoverBound coverBound(const OccupancyGrid& grid, const DecompositionOptions& options,
                      int threads = 1, const std::function<void(double)>& progress = {});

}  // namespace voxroad
