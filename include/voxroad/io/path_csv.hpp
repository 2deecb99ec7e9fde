/// @file
/// Paths as CSV: a header line `x,y,z`, then one waypoint per line in world metres.
#pragma once

#include <string>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Reads a path CSV (numbers parsed exactly, round-trip). @throws InputError naming the file and
/// the line for a missing header, a malformed or non-finite number, or an empty path.
std::vector<Vec3> readPathCsv(const std::string& path);

/// Writes a path CSV with shortest round-trip number formatting.
void writePathCsv(const std::vector<Vec3>& points, const std::string& path);

}  // namespace voxroad
