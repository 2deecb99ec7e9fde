/// @file
/// Covered tiles as bytes: their regions, exactly (every field, every double bit for bit), and
/// the figures a cover sums over tiles, for sending them between the processes of one
/// distributed build (apps/voxroad_mpi, docs/distributed.md). Not a file format: both ends run
/// the same build of voxroad; the bytes start with a tag that says which.
#pragma once

#include <string>
#include <vector>

#include "voxroad/cover/cover.hpp"

namespace voxroad {

/// Tiles of a layout with their regions and figures (CoverStats: free_voxels, candidates_grown,
/// regions_pruned, centre_coverage; the others are not sent).
struct CoveredTiles {
  std::vector<int> tiles;
  std::vector<std::vector<Region>> regions;  ///< regions[i]: of tile tiles[i]
  std::vector<CoverStats> stats;             ///< stats[i]: of tile tiles[i]
};

/// The bytes of `covered` (its three lists of one length, asserted).
std::string encodeCoveredTiles(const CoveredTiles& covered);

/// `covered` from its bytes. @throws InputError if they are not what encodeCoveredTiles of
/// this build writes (another tag, truncated, trailing bytes, counts past the end).
CoveredTiles decodeCoveredTiles(const std::string& bytes);

}  // namespace voxroad
