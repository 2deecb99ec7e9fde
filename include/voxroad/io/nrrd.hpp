/// @file
/// NRRD occupancy maps (uint8, 3D, `raw` or `gzip` encoding; 0 free, non-zero occupied).
///
/// `space origin` is the centre of voxel (0,0,0) and `space directions` must be axis-aligned
/// with one common voxel size; the grid's corner is `origin - res/2`. See docs/formats.md.
#pragma once

#include <string>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Reads an NRRD map.
///
/// Accepted: magic NRRD0001..NRRD0005; `type` uint8 / uchar / unsigned char / uint8_t;
/// `dimension: 3`; `sizes`; the voxel size from `space directions` (diagonal, positive, equal)
/// or from `spacings` (positive, equal); optional `space origin` (default 0, so the corner is
/// -res/2); `encoding` raw or gzip / gz (a gzip or zlib stream, several gzip members allowed).
/// Ignored: comments, `key:=value` lines, `endian` and every other field. Rejected: detached
/// data (`data file`), non-zero `line skip` / `byte skip`. Data bytes other than 0 are occupied.
/// @throws InputError naming the file and the field ("magic", "header", a field name, or
/// "data" with expected and actual byte counts) that is missing, malformed, unsupported,
/// truncated or followed by extra bytes; never returns a partial map.
[[nodiscard]] OccupancyGrid readNrrd(const std::string& path);

/// Encoding written by writeNrrd.
enum class NrrdEncoding { kRaw, kGzip };

/// Writes an NRRD0004 map readable by readNrrd (and by other NRRD tools): uint8 cells 0 / 1,
/// `space directions` and `space origin` in shortest round-trip notation, raw or gzip data.
/// The reader recovers the corner as origin - res/2: exactly when corner + res/2 is exact in
/// floating point (corner 0, or corners on a coarse binary grid), else to within an ulp or so.
/// @throws InputError if the grid is empty or the file cannot be written.
void writeNrrd(const OccupancyGrid& grid, const std::string& path,
               NrrdEncoding encoding = NrrdEncoding::kRaw);

}  // namespace voxroad
