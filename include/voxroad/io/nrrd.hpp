/// @file
/// NRRD occupancy maps (uint8, 3D, `raw` or `gzip` encoding; 0 free, non-zero occupied).
///
/// `space origin` is the centre of voxel (0,0,0) and `space directions` must be axis-aligned
/// with one common voxel size; the grid's corner is `origin - res/2`. See docs/formats.md.
#pragma once

#include <string>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Reads an NRRD map. @throws InputError naming the file and the field (or "data") that is
/// malformed, unsupported or truncated; never returns a partial map.
OccupancyGrid readNrrd(const std::string& path);

/// Encoding written by writeNrrd.
enum class NrrdEncoding { kRaw, kGzip };

/// Writes an NRRD map readable by readNrrd (and by other NRRD tools).
/// @throws InputError if the file cannot be written.
void writeNrrd(const OccupancyGrid& grid, const std::string& path,
               NrrdEncoding encoding = NrrdEncoding::kRaw);

}  // namespace voxroad
