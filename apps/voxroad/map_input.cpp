#include "map_input.hpp"

#include <fcntl.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "guarded_read.hpp"
#include "heap_pages.hpp"
#include "number_checks.hpp"
#include "option_alias.hpp"
#include "tool_modules.hpp"
#include "voxroad/error.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/io/read_map.hpp"

namespace voxroad::cli {

namespace {

// The format of a map file: --format, else the extension; "" when neither names one.
std::string formatOf(const MapArgs& args) {
  if (!args.format.empty()) {
    const std::optional<MapFormat> f = parseMapFormat(args.format);
    return f ? toString(*f) : args.format;
  }
  const std::optional<MapFormat> f = mapFormatOfPath(args.path);
  return f ? toString(*f) : "";
}

// Calls read(collecting_options, warnings) with options whose warnings are collected, then
// hands them to options.on_warning: a module silences stdout and stderr while it reads, and a
// child process sends them back after the grid.
template <class Options, class Read>
OccupancyGrid relayWarnings(const Options& options, Read read) {
  std::vector<std::string> warnings;
  Options collecting = options;
  collecting.on_warning = [&warnings](const std::string& w) { warnings.push_back(w); };
  OccupancyGrid grid = read(collecting, warnings);
  if (options.on_warning) {
    for (const std::string& w : warnings)
      options.on_warning(w);
  }
  return grid;
}

// A reader that reads through its module, in this process.
template <class Options>
std::function<OccupancyGrid(const std::string&, const Options&)> moduleReader(const char* file,
                                                                              const char* symbol) {
  return [=](const std::string& path, const Options& options) {
    return relayWarnings(options, [&](const Options& o, std::vector<std::string>&) {
      return readThroughModule(file, symbol, path, o);
    });
  };
}

// A reader that reads through its module in a child process under `limits`. The module is
// loaded here, in the parent, so that the child finds it loaded: the limits are for the read,
// not for loading the library.
template <class Options>
std::function<OccupancyGrid(const std::string&, const Options&)> guardedModuleReader(
    const char* file, const char* symbol, const char* kind, const ReadLimits& limits) {
  return [=](const std::string& path, const Options& options) {
    moduleEntry(file, symbol);
    return relayWarnings(options, [&](const Options& o, std::vector<std::string>& warnings) {
      return readInChild(
          std::string(kind) + " '" + path + "'",
          [&] { return readThroughModule(file, symbol, path, o); }, limits, "--reader-time-limit",
          "--reader-memory-limit", &warnings);
    });
  };
}

// The optional readers, each through its module (loaded on first use).
OptionalMapReaders moduleReaders(const MapArgs& args) {
  OptionalMapReaders readers;
  // Meshes are read in a child process under these limits.
  [[maybe_unused]] ReadLimits limits;
  limits.time_limit_s = args.reader_time_limit_s;
  limits.memory_bytes = static_cast<std::uint64_t>(args.reader_memory_gb * (1 << 30));
#if VOXROAD_HAVE_IO_OCTOMAP
  readers.octomap = [](const std::string& path, const OctomapOptions& o) {
    return readThroughModule(VOXROAD_MODULE_FILE_IO_OCTOMAP, "voxroad_read_octomap_v1", path, o);
  };
#endif
#if VOXROAD_HAVE_IO_PCL
  readers.point_cloud =
      moduleReader<PointCloudOptions>(VOXROAD_MODULE_FILE_IO_PCL, "voxroad_read_point_cloud_v1");
#endif
  // assimp can loop and grow without end on a malformed file (found by fuzzing): meshes are
  // read in a child process.
#if VOXROAD_HAVE_IO_MESH
  readers.mesh = guardedModuleReader<MeshOptions>(VOXROAD_MODULE_FILE_IO_MESH,
                                                  "voxroad_read_mesh_v1", "mesh", limits);
#endif
  return readers;
}

}  // namespace

void refuseOverwritingInput(const std::string& input, const std::string& output,
                            const std::string& flag) {
  std::error_code ec;
  if (!input.empty() && std::filesystem::equivalent(input, output, ec)) {
    throwInputError(flag, " '", output, "' is the input file '", input,
                    "': write the output elsewhere");
  }
}

UnknownPolicy unknownPolicy(const std::string& name) {
  return parseUnknownPolicy(name, "--unknown");
}

namespace {

std::optional<AlignedBox> cropBox(const MapArgs& args) {
  if (args.crop_m.empty()) return std::nullopt;
  if (args.crop_m.size() != 6) throwInputError("--crop: expected 6 numbers x0 y0 z0 x1 y1 z1");
  AlignedBox box{Vec3(args.crop_m[0], args.crop_m[1], args.crop_m[2]),
                 Vec3(args.crop_m[3], args.crop_m[4], args.crop_m[5])};
  if (!(box.lo.array() < box.hi.array()).all()) {
    throwInputError("--crop: the low corner must be below the high corner on every axis");
  }
  return box;
}

}  // namespace

void addMapOptions(CLI::App& cmd, MapArgs& args) {
  cmd.add_option("map", args.path,
                 "Map file: .nrrd, floor plan .yaml/.pgm/.png, MovingAI .3dmap, OctoMap .bt/.ot, "
                 "point cloud .pcd/.ply, mesh .dae/.obj/.stl; default: the built-in forest map");
  addMapReadOptions(cmd, args);
}

void addMapReadOptions(CLI::App& cmd, MapArgs& args) {
  cmd.add_option(
      "--format", args.format,
      "nrrd | floorplan | movingai | octomap | pointcloud | mesh (default: by extension)");
  cmd.add_option("--forest-seed", args.forest_seed, "Seed of the built-in forest map")
      ->capture_default_str();
  cmd.add_option(
      "--resolution", args.resolution_m,
      "Voxel size (m): point clouds, meshes, bare floor-plan images, MovingAI maps (default "
      "1); floor-plan yaml, OctoMap: resample the map (any occupied cell occupies its voxel)");
  CLI::Option* height =
      cmd.add_option("--extrusion-height", args.height_m, "Floor plans: extrusion height (m)")
          ->capture_default_str();
  CLI::Option* old_height = addOldSpelling(cmd, "--height", args.height_m, height);
  CLI::Option* no_floor =
      cmd.add_flag("--no-floor", args.no_floor, "Floor plans: leave the bottom layer free");
  CLI::Option* no_ceiling =
      cmd.add_flag("--no-ceiling", args.no_ceiling, "Floor plans: leave the top layer free");
  cmd.add_flag("--2d", args.planar,
               "Floor plans: a 2D map of one layer, for ground robots (2D regions, points X Y; "
               "docs/2d.md)")
      ->excludes(height)
      ->excludes(old_height)
      ->excludes(no_floor)
      ->excludes(no_ceiling);
  cmd.add_option("--unknown", args.unknown, "Unknown cells: occupied | free")
      ->capture_default_str();
  cmd.add_option("--crop-margin", args.crop_margin_voxels,
                 "MovingAI: crop to the blocked voxels' box plus this margin (voxels)")
      ->each([&args](const std::string&) { args.crop_margin_given = true; });
  cmd.add_option("--max-voxels", args.max_voxels,
                 "MovingAI, OctoMap, point clouds, meshes: largest grid (voxels) to allocate; a "
                 "few header bytes or one stray point can ask for billions")
      ->capture_default_str()
      ->check(positive());
  cmd.add_option("--crop", args.crop_m,
                 "OctoMap, point clouds, meshes: crop box x0 y0 z0 x1 y1 z1 (m)")
      ->expected(6);
  cmd.add_flag("--fill", args.fill, "Meshes: also occupy the inside of closed parts");
  cmd.add_option("--reader-time-limit", args.reader_time_limit_s,
                 "Meshes: seconds the read may take (it runs in a child process)")
      ->capture_default_str()
      ->check(positive())
      ->each([&args](const std::string&) { args.reader_limits_given = true; });
  cmd.add_option("--reader-memory-limit", args.reader_memory_gb,
                 "Meshes: GiB of memory the read may use (default: 3/4 of the RAM)")
      ->check(positive())
      ->each([&args](const std::string&) { args.reader_limits_given = true; });
}

namespace {

// The library's read options for the command line's (checked by checkMapArgs); warnings are
// printed and appended to `*warnings` (if not null).
MapReadOptions readOptionsOf(const MapArgs& args, std::vector<std::string>* warnings) {
  MapReadOptions o;
  if (!args.format.empty()) o.format = parseMapFormat(args.format);
  o.resolution_m = args.resolution_m;
  o.unknown = unknownPolicy(args.unknown);
  o.crop_m = cropBox(args);
  o.floorplan_planar = args.planar;
  o.floorplan_height_m = args.height_m;
  o.floorplan_floor = !args.no_floor;
  o.floorplan_ceiling = !args.no_ceiling;
  // A default margin (bench commands set one) applies to MovingAI maps only.
  if (formatOf(args) == "movingai") o.movingai_margin_voxels = args.crop_margin_voxels;
  o.max_voxels = args.max_voxels;
  o.mesh_fill_closed = args.fill;
  o.on_warning = [warnings](const std::string& warning) {
    std::cerr << "voxroad: warning: " << warning << "\n";
    if (warnings) warnings->push_back(warning);
  };
  return o;
}

}  // namespace

// The checks that name the command line's flags come first; checkMapRead does the rest (the
// format, its reader) in the library's words.
void checkMapArgs(const MapArgs& args) {
  unknownPolicy(args.unknown);
  cropBox(args);
  if (!(std::isfinite(args.resolution_m) && args.resolution_m >= 0.0)) {
    throwInputError("--resolution: expected a positive number of metres, got ", args.resolution_m);
  }
  if (!(std::isfinite(args.height_m) && args.height_m > 0.0)) {
    throwInputError("--extrusion-height: expected a positive number of metres, got ",
                    args.height_m);
  }
  if (!args.format.empty() && !parseMapFormat(args.format)) {
    throwInputError("--format: unknown format '", args.format,
                    "' (nrrd | floorplan | movingai | octomap | pointcloud | mesh)");
  }
  if (args.path.empty()) return;
  const std::string format = formatOf(args);
  const bool has_resolution = args.resolution_m > 0.0;
  // Options that a format does not use are errors, not silently ignored.
  if (args.crop_margin_given && format != "movingai") {
    throwInputError("--crop-margin: only MovingAI maps use it; '", args.path, "' is a ", format,
                    " map",
                    format == "octomap" || format == "pointcloud" || format == "mesh"
                        ? " (--crop X0 Y0 Z0 X1 Y1 Z1 crops it)"
                        : "");
  }
  if (!args.crop_m.empty() && (format == "nrrd" || format == "floorplan" || format == "movingai")) {
    throwInputError("--crop: only OctoMap, point-cloud and mesh maps use it; '", args.path,
                    "' is a ", format, " map",
                    format == "movingai" ? " (--crop-margin N crops it)" : "");
  }
  if (args.reader_limits_given && format != "mesh") {
    throwInputError("--reader-time-limit and --reader-memory-limit: only meshes use them; '",
                    args.path, "' is a ", format, " map");
  }
  if (args.planar && format != "floorplan") {
    throwInputError("--2d: only floor plans are read as 2D maps; '", args.path, "' is a ", format,
                    " map");
  }
  if (args.fill && format != "mesh") {
    throwInputError("--fill: only meshes use it; '", args.path, "' is a ", format, " map");
  }
  if (has_resolution && format == "nrrd") {
    throwInputError("--resolution: an NRRD file gives its own voxel size; '", args.path,
                    "' is one");
  }
  if (format == "floorplan") {
    std::string ext = std::filesystem::path(args.path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".yaml" && ext != ".yml" && !has_resolution) {
      throwInputError("map '", args.path,
                      "': a bare floor-plan image needs --resolution (m); a yaml file gives it");
    }
  }
  if ((format == "pointcloud" || format == "mesh") && !has_resolution) {
    throwInputError("map '", args.path, "': a ", format == "mesh" ? "mesh" : "point cloud",
                    " needs --resolution (m)");
  }
  checkMapRead(args.path, readOptionsOf(args, nullptr), moduleReaders(args));
}

OccupancyGrid loadMap(const MapArgs& args, std::vector<std::string>* warnings) {
  if (args.path.empty()) {
    ForestOptions forest;
    forest.seed = args.forest_seed;
    return generateForest(forest);
  }
  checkMapArgs(args);
  return readMapWith(args.path, readOptionsOf(args, warnings), moduleReaders(args));
}

bool isMapFile(const std::string& path) {
  return mapFormatOfPath(path).has_value();
}

std::string mapName(const MapArgs& args) {
  if (args.path.empty()) return "forest_seed_" + std::to_string(args.forest_seed);
  return std::filesystem::path(args.path).stem().string();
}

std::vector<std::string> listMapFiles(const std::vector<std::string>& inputs,
                                      const std::function<bool(const std::string&)>& accept,
                                      const std::string& what) {
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    if (std::filesystem::is_directory(in)) {
      std::vector<std::string> found;
      for (const auto& e : std::filesystem::directory_iterator(in)) {
        if (e.is_regular_file() && accept(e.path().string())) found.push_back(e.path().string());
      }
      std::sort(found.begin(), found.end());
      if (found.empty()) throwInputError("--maps: no ", what, " file in folder '", in, "'");
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::is_regular_file(in)) {
      files.push_back(in);
    } else {
      throwInputError("--maps: '", in, "' is neither a file nor a folder");
    }
  }
  return files;
}

namespace {

// The tokens of a manifest line: blank-separated, '...' or "..." quote, '#' at the start of a
// token begins a comment.
std::vector<std::string> manifestTokens(const std::string& line, const std::string& where) {
  std::vector<std::string> tokens;
  std::string token;
  bool in_token = false;
  char quote = 0;
  for (const char c : line) {
    if (quote != 0) {
      if (c == quote) {
        quote = 0;
      } else {
        token += c;
      }
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_token = true;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      if (in_token) tokens.push_back(token);
      token.clear();
      in_token = false;
    } else if (c == '#' && !in_token) {
      break;
    } else {
      token += c;
      in_token = true;
    }
  }
  if (quote != 0) throwInputError(where, ": unterminated quote ", quote, token);
  if (in_token) tokens.push_back(token);
  return tokens;
}

}  // namespace

std::vector<ManifestMap> readMapManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwInputError("manifest '", path, "': cannot read the file");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::vector<ManifestMap> maps;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    const std::string where = detail::concat("manifest '", path, "' line ", line);
    std::vector<std::string> tokens = manifestTokens(text, where);
    if (tokens.empty()) continue;
    ManifestMap entry;
    entry.line = line;
    // The line's options, by the command line's own option definitions.
    CLI::App parser{"manifest line"};
    parser.set_help_flag();
    parser.add_option("map", entry.map.path, "Map file")->required();
    addMapReadOptions(parser, entry.map);
    parser.add_option("--name", entry.name, "Name of the map in tables and JSON");
    std::vector<std::string> reversed(tokens.rbegin(), tokens.rend());
    parser.allow_extras();
    try {
      parser.parse(reversed);
    } catch (const CLI::ParseError& e) {
      throwInputError(where, ": ", e.what());
    }
    const std::vector<std::string> extra = parser.remaining();
    if (!extra.empty()) {
      throwInputError(where, ": unknown option or unexpected token '", extra.front(), "'",
                      extra.size() > 1 ? " (and what follows)" : "");
    }
    const std::string written = entry.map.path;
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      if (tokens[i] == written) {
        tokens.erase(tokens.begin() + static_cast<std::ptrdiff_t>(i));
        break;
      }
    }
    std::ostringstream options;
    for (std::size_t i = 0; i < tokens.size(); ++i)
      options << (i > 0 ? " " : "") << tokens[i];
    entry.options = options.str();
    const std::filesystem::path p(written);
    entry.map.path =
        (p.is_absolute() || folder.empty() ? p : folder / p).lexically_normal().string();
    std::error_code ec;
    if (std::filesystem::is_directory(entry.map.path, ec)) {
      throwInputError(where, ": '", written, "' is a folder; list one map file per line");
    }
    if (!std::filesystem::is_regular_file(entry.map.path, ec)) {
      throwInputError(where, ": map file '", written, "' not found (looked for '", entry.map.path,
                      "')");
    }
    try {
      checkMapArgs(entry.map);
    } catch (const InputError& e) {
      throwInputError(where, ": ", e.what());
    }
    maps.push_back(std::move(entry));
  }
  if (maps.empty()) throwInputError("manifest '", path, "': no map listed");
  return maps;
}

double peakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      return std::stod(line.substr(6)) / 1024.0;  // kB
    }
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

bool resetPeakRss() {
#ifdef __GLIBC__
  malloc_trim(0);  // give freed heap back first, so the new mark starts from what is in use
#endif
  adviseHugePagesForHeap(kAdvisedHeapBytes);  // the trim also gave back the advised heap
  const int fd = ::open("/proc/self/clear_refs", O_WRONLY);
  if (fd < 0) return false;
  const bool ok = ::write(fd, "5", 1) == 1;  // 5: reset the peak RSS (VmHWM)
  ::close(fd);
  return ok;
}

}  // namespace voxroad::cli
