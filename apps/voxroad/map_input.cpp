#include "map_input.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

#include "voxroad/error.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/io/floorplan.hpp"
#include "voxroad/io/movingai.hpp"
#include "voxroad/io/nrrd.hpp"
#if VOXROAD_HAVE_IO_OCTOMAP
#include "voxroad/io/octomap_reader.hpp"
#endif
#if VOXROAD_HAVE_IO_PCL
#include "voxroad/io/pointcloud_reader.hpp"
#endif
#if VOXROAD_HAVE_IO_MESH
#include "voxroad/io/mesh_reader.hpp"
#endif

namespace voxroad::cli {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The format of a map file: --format, else the extension.
std::string formatOf(const MapArgs& args) {
  if (!args.format.empty()) return lower(args.format);
  const std::string ext = lower(std::filesystem::path(args.path).extension().string());
  if (ext == ".nrrd" || ext == ".nhdr") return "nrrd";
  if (ext == ".yaml" || ext == ".yml" || ext == ".pgm" || ext == ".png") return "floorplan";
  if (ext == ".3dmap") return "movingai";
  if (ext == ".bt" || ext == ".ot") return "octomap";
  if (ext == ".pcd" || ext == ".ply") return "pointcloud";
  if (ext == ".dae" || ext == ".obj" || ext == ".stl") return "mesh";
  return ext;
}

UnknownPolicy unknownPolicy(const std::string& name) {
  if (name == "occupied") return UnknownPolicy::kOccupied;
  if (name == "free") return UnknownPolicy::kFree;
  throwInputError("--unknown: expected 'occupied' or 'free', got '", name, "'");
}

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
      "Voxel size (m): point clouds, meshes, bare floor-plan images, MovingAI maps (default 1)");
  cmd.add_option("--height", args.height_m, "Floor plans: extrusion height (m)")
      ->capture_default_str();
  cmd.add_flag("--no-floor", args.no_floor, "Floor plans: leave the bottom layer free");
  cmd.add_flag("--no-ceiling", args.no_ceiling, "Floor plans: leave the top layer free");
  cmd.add_option("--unknown", args.unknown, "Unknown cells: occupied | free")
      ->capture_default_str();
  cmd.add_option("--crop-margin", args.crop_margin_voxels,
                 "MovingAI: crop to the blocked voxels' box plus this margin (voxels)");
  cmd.add_option("--crop", args.crop_m,
                 "OctoMap, point clouds, meshes: crop box x0 y0 z0 x1 y1 z1 (m)")
      ->expected(6);
  cmd.add_flag("--fill", args.fill, "Meshes: also occupy the inside of closed parts");
}

OccupancyGrid loadMap(const MapArgs& args) {
  if (args.path.empty()) {
    ForestOptions forest;
    forest.seed = args.forest_seed;
    return generateForest(forest);
  }
  const std::string format = formatOf(args);
  if (format == "nrrd") return readNrrd(args.path);
  if (format == "floorplan") {
    FloorplanOptions o;
    o.height_m = args.height_m;
    o.floor = !args.no_floor;
    o.ceiling = !args.no_ceiling;
    o.resolution_m = args.resolution_m;
    o.unknown = unknownPolicy(args.unknown);
    return readFloorplan(args.path, o);
  }
  if (format == "movingai") {
    MovingAiOptions o;
    if (args.resolution_m > 0.0) o.resolution_m = args.resolution_m;
    o.margin_voxels = args.crop_margin_voxels;
    return readMovingAiMap(args.path, o);
  }
  if (format == "octomap") {
#if VOXROAD_HAVE_IO_OCTOMAP
    OctomapOptions o;
    o.unknown = unknownPolicy(args.unknown);
    o.crop_m = cropBox(args);
    return readOctomap(args.path, o);
#else
    throwInputError("map '", args.path, "': this build has no OctoMap reader");
#endif
  }
  if (format == "pointcloud") {
#if VOXROAD_HAVE_IO_PCL
    if (!(args.resolution_m > 0.0)) {
      throwInputError("map '", args.path, "': a point cloud needs --resolution (m)");
    }
    PointCloudOptions o;
    o.resolution_m = args.resolution_m;
    o.crop_m = cropBox(args);
    return readPointCloud(args.path, o);
#else
    throwInputError("map '", args.path, "': this build has no point-cloud reader");
#endif
  }
  if (format == "mesh") {
#if VOXROAD_HAVE_IO_MESH
    if (!(args.resolution_m > 0.0)) {
      throwInputError("map '", args.path, "': a mesh needs --resolution (m)");
    }
    MeshOptions o;
    o.resolution_m = args.resolution_m;
    o.crop_m = cropBox(args);
    o.fill_closed = args.fill;
    return readMesh(args.path, o);
#else
    throwInputError("map '", args.path, "': this build has no mesh reader");
#endif
  }
  throwInputError("map '", args.path, "': unsupported format '", format,
                  "' (supported: nrrd, floorplan (.yaml, .pgm, .png), movingai (.3dmap), "
                  "octomap (.bt, .ot), pointcloud (.pcd, .ply), mesh (.dae, .obj, .stl))");
}

bool isMapFile(const std::string& path) {
  MapArgs a;
  a.path = path;
  const std::string f = formatOf(a);
  return f == "nrrd" || f == "floorplan" || f == "movingai" || f == "octomap" ||
         f == "pointcloud" || f == "mesh";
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

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace voxroad::cli
