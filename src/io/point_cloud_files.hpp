// The point coordinates of PCD and PLY files, read by voxroad's own parsers (internal).
//
// PCL 1.13's PCD and PLY parsers corrupt their heap on malformed files (found by fuzzing,
// docs/testing.md), so readPointCloud does not use them: these parsers check every declared
// size against the file's before they allocate, and read only the x, y and z coordinates.
#pragma once

#include <string>
#include <vector>

#include "voxroad/error.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::io_detail {

/// Throws InputError "point cloud '<path>': <details>".
template <typename... Args>
[[noreturn]] void failPointCloud(const std::string& path, const Args&... details) {
  throwInputError("point cloud '", path, "': ", details...);
}

/// The x, y, z coordinates of every point of a PCD file (DATA ascii, binary or
/// binary_compressed), in file order, non-finite values included. The x, y and z fields must be
/// floats (TYPE F, SIZE 4 or 8, COUNT 1); other fields may be anything PCD allows.
/// @throws InputError "point cloud '<path>': ..." naming the header line or the field, for a
/// malformed header, a size the file cannot hold, a bad number or corrupt compressed data.
std::vector<Vec3> readPcdPoints(const std::string& path);

/// The x, y, z coordinates of every vertex of a PLY file (format ascii, binary_little_endian or
/// binary_big_endian), in file order, non-finite values included. The vertex element needs
/// float or double properties x, y and z; other elements (faces, ...) are skipped.
/// @throws InputError "point cloud '<path>': ..." as readPcdPoints.
std::vector<Vec3> readPlyPoints(const std::string& path);

}  // namespace voxroad::io_detail
