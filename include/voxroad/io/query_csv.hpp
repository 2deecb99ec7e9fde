/// @file
/// Batches of queries as CSV: a header line `start_x,start_y,start_z,goal_x,goal_y,goal_z`
/// (or `start_x,start_y,goal_x,goal_y` for a 2D roadmap), then one start and goal per line in
/// world metres. Blank lines and lines starting with `#` are skipped.
#pragma once

#include <string>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// The queries of a query CSV, with the coordinates each point has (3, or 2 for X Y points,
/// whose z is 0 here: the caller puts them on the roadmap's layer).
struct QueryCsv {
  int dimensions = 3;
  std::vector<Vec3> starts;
  std::vector<Vec3> goals;  ///< as many as starts
  /// The file's line of each query, for messages.
  std::vector<std::size_t> lines;
};

/// Reads a query CSV (numbers parsed exactly, round-trip).
/// @throws InputError naming the file and the line for a missing or unknown header, a line
/// with another number of fields, a malformed or non-finite number, or a file without queries.
[[nodiscard]] QueryCsv readQueryCsv(const std::string& path);

}  // namespace voxroad
