// Map input shared by the subcommands: a file by extension (or --format), or the built-in
// forest map.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/unknown_policy.hpp"
#include "voxroad/io/read_map.hpp"

namespace voxroad::cli {

struct MapArgs {
  std::string path;    ///< empty: the built-in forest map
  std::string format;  ///< empty: from the extension
  std::uint64_t forest_seed = 0;
  double resolution_m = 0.0;  ///< bare images, point clouds; MovingAI voxel size (default 1)
  double height_m = 2.5;      ///< floor plans: extrusion height
  bool no_floor = false;
  bool no_ceiling = false;
  bool planar = false;               // --2d
  std::string unknown = "occupied";  ///< unknown cells: occupied | free
  int crop_margin_voxels = -1;       ///< MovingAI: crop to the blocked box plus this margin
  bool crop_margin_given = false;    ///< --crop-margin was on the command line
  std::uint64_t max_voxels = MapReadOptions{}.max_voxels;  ///< largest grid to allocate
  std::vector<double> crop_m;  ///< OctoMap, point clouds, meshes: x0 y0 z0 x1 y1 z1 (metres)
  bool fill = false;           ///< meshes: also occupy the inside of closed parts
  double reader_time_limit_s = 600.0;  ///< meshes: the read's time limit
  double reader_memory_gb = 0.0;       ///< meshes: its memory limit; 0: 3/4 of the RAM
  bool reader_limits_given = false;    ///< --reader-time-limit or --reader-memory-limit given
};

/// Adds the positional MAP argument and the map options.
void addMapOptions(CLI::App& cmd, MapArgs& args);

/// Adds the map options without the positional argument (for commands taking several maps).
void addMapReadOptions(CLI::App& cmd, MapArgs& args);

/// Reads the map (by --format or extension) or generates the built-in forest. The readers'
/// warnings are printed to stderr ("voxroad: warning: ...") and appended to `*warnings`.
/// @throws InputError naming the file and what is wrong.
OccupancyGrid loadMap(const MapArgs& args, std::vector<std::string>* warnings = nullptr);

/// @throws InputError if `output` names the same file as `input` (which would be overwritten
/// by what is made from it): `flag` is the output's option, e.g. "-o".
void refuseOverwritingInput(const std::string& input, const std::string& output,
                            const std::string& flag);

/// The policy of --unknown. @throws InputError naming the flag for any other text.
UnknownPolicy unknownPolicy(const std::string& name);

/// A short name for tables: the file stem, or "forest_seed_N".
std::string mapName(const MapArgs& args);

/// True if `path` has an extension loadMap reads.
bool isMapFile(const std::string& path);

/// The files named by --maps: each input is a file, or a folder whose files accepted by
/// `accept` are taken in name order. @throws InputError for a missing input or an empty folder
/// (`what` names the kind of file in the message).
std::vector<std::string> listMapFiles(const std::vector<std::string>& inputs,
                                      const std::function<bool(const std::string&)>& accept,
                                      const std::string& what);

/// Checks what loadMap can check without reading the file: a known format, --unknown, --crop,
/// and --resolution where the format needs it. @throws InputError naming the option or file.
void checkMapArgs(const MapArgs& args);

/// One map of a manifest (see readMapManifest).
struct ManifestMap {
  MapArgs map;          ///< path resolved against the manifest's folder, plus the line's options
  std::string name;     ///< --name on the line; empty: mapName
  std::string options;  ///< the line's options as written (after the path)
  int line = 0;         ///< line number in the manifest (1-based)
};

/// Reads a map manifest: one map per line, a path (relative paths are taken from the manifest's
/// folder) followed by that map's read options in the command-line syntax of addMapReadOptions
/// (parsed by the same option definitions), plus `--name NAME` for tables. Each line starts from
/// the default options. Tokens are separated by blanks; '...' or "..." quote a token; `#` starts
/// a comment; blank lines are ignored.
/// @throws InputError naming the manifest, the line number and the offending token for an
/// unknown option, a bad value, a missing or unreadable map file, or a manifest without maps.
std::vector<ManifestMap> readMapManifest(const std::string& path);

/// Peak resident set size of this process (MiB): since the last resetPeakRss when that worked,
/// else since the process started.
double peakRssMb();

/// Returns freed heap memory to the system (glibc) and resets the peak RSS high-water mark
/// (Linux /proc/self/clear_refs); false if the reset is not possible.
bool resetPeakRss();

}  // namespace voxroad::cli
