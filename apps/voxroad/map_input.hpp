// Map input shared by the subcommands: a file by extension, or the built-in forest map.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad::cli {

struct MapArgs {
  std::string path;  ///< empty: the built-in forest map
  std::uint64_t forest_seed = 0;
};

/// Adds the positional MAP argument and --forest-seed.
void addMapOptions(CLI::App& cmd, MapArgs& args);

/// Reads the map (by extension) or generates the built-in forest. @throws InputError.
OccupancyGrid loadMap(const MapArgs& args);

/// A short name for tables: the file stem, or "forest_seed_N".
std::string mapName(const MapArgs& args);

/// Peak resident set size of this process so far (MiB).
double peakRssMb();

}  // namespace voxroad::cli
