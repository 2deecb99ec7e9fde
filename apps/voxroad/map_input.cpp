#include "map_input.hpp"

#include <sys/resource.h>

#include <filesystem>

#include "voxroad/error.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/io/nrrd.hpp"

namespace voxroad::cli {

void addMapOptions(CLI::App& cmd, MapArgs& args) {
  cmd.add_option("map", args.path, "Map file (.nrrd); default: the built-in forest map");
  cmd.add_option("--forest-seed", args.forest_seed, "Seed of the built-in forest map")
      ->capture_default_str();
}

OccupancyGrid loadMap(const MapArgs& args) {
  if (args.path.empty()) {
    ForestOptions forest;
    forest.seed = args.forest_seed;
    return generateForest(forest);
  }
  const std::string ext = std::filesystem::path(args.path).extension().string();
  if (ext == ".nrrd" || ext == ".nhdr") return readNrrd(args.path);
  throwInputError("map '", args.path, "': unsupported extension '", ext, "' (supported: .nrrd)");
}

std::string mapName(const MapArgs& args) {
  if (args.path.empty()) return "forest_seed_" + std::to_string(args.forest_seed);
  return std::filesystem::path(args.path).stem().string();
}

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace voxroad::cli
