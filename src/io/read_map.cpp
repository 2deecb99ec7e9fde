#include "voxroad/io/read_map.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "voxroad/error.hpp"
#include "voxroad/io/floorplan.hpp"
#include "voxroad/io/movingai.hpp"
#include "voxroad/io/nrrd.hpp"

namespace voxroad {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string extensionOf(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string());
}

constexpr MapFormat kFormats[] = {MapFormat::kNrrd,    MapFormat::kFloorplan,  MapFormat::kMovingAi,
                                  MapFormat::kOctomap, MapFormat::kPointCloud, MapFormat::kMesh};

bool usesCrop(MapFormat f) {
  return f == MapFormat::kOctomap || f == MapFormat::kPointCloud || f == MapFormat::kMesh;
}

}  // namespace

const char* toString(MapFormat format) {
  switch (format) {
    case MapFormat::kNrrd:
      return "nrrd";
    case MapFormat::kFloorplan:
      return "floorplan";
    case MapFormat::kMovingAi:
      return "movingai";
    case MapFormat::kOctomap:
      return "octomap";
    case MapFormat::kPointCloud:
      return "pointcloud";
    case MapFormat::kMesh:
      return "mesh";
  }
  return "?";
}

std::optional<MapFormat> parseMapFormat(const std::string& name) {
  const std::string n = lower(name);
  for (MapFormat f : kFormats) {
    if (n == toString(f)) return f;
  }
  return std::nullopt;
}

std::optional<MapFormat> mapFormatOfPath(const std::string& path) {
  const std::string ext = extensionOf(path);
  if (ext == ".nrrd" || ext == ".nhdr") return MapFormat::kNrrd;
  if (ext == ".yaml" || ext == ".yml" || ext == ".pgm" || ext == ".png") {
    return MapFormat::kFloorplan;
  }
  if (ext == ".3dmap") return MapFormat::kMovingAi;
  if (ext == ".bt" || ext == ".ot") return MapFormat::kOctomap;
  if (ext == ".pcd" || ext == ".ply") return MapFormat::kPointCloud;
  if (ext == ".dae" || ext == ".obj" || ext == ".stl") return MapFormat::kMesh;
  return std::nullopt;
}

void MapReadOptions::validate() const {
  if (!(std::isfinite(resolution_m) && resolution_m >= 0.0)) {
    throwInputError("MapReadOptions.resolution_m must be finite and >= 0, got ", resolution_m);
  }
  if (crop_m && !(crop_m->lo.array() < crop_m->hi.array()).all()) {
    throwInputError(
        "MapReadOptions.crop_m: the low corner must be below the high corner on "
        "every axis");
  }
  if (!(std::isfinite(floorplan_height_m) && floorplan_height_m > 0.0)) {
    throwInputError("MapReadOptions.floorplan_height_m must be finite and > 0, got ",
                    floorplan_height_m);
  }
  if (movingai_margin_voxels < -1) {
    throwInputError("MapReadOptions.movingai_margin_voxels must be >= -1, got ",
                    movingai_margin_voxels);
  }
  if (max_voxels == 0) throwInputError("MapReadOptions.max_voxels must be > 0");
}

MapFormat checkMapRead(const std::string& path, const MapReadOptions& options,
                       const OptionalMapReaders& readers) {
  options.validate();
  const std::optional<MapFormat> found = options.format ? options.format : mapFormatOfPath(path);
  if (!found) {
    throwInputError("map '", path, "': unsupported format '", extensionOf(path),
                    "' (supported: nrrd, floorplan (.yaml, .pgm, .png), movingai (.3dmap), "
                    "octomap (.bt, .ot), pointcloud (.pcd, .ply), mesh (.dae, .obj, .stl))");
  }
  const MapFormat format = *found;
  const char* name = toString(format);
  if (options.crop_m && !usesCrop(format)) {
    throwInputError("map '", path,
                    "': MapReadOptions.crop_m is for OctoMap, point-cloud and mesh "
                    "maps; this is a ",
                    name, " map");
  }
  if (options.movingai_margin_voxels >= 0 && format != MapFormat::kMovingAi) {
    throwInputError("map '", path,
                    "': MapReadOptions.movingai_margin_voxels is for MovingAI "
                    "maps; this is a ",
                    name, " map");
  }
  if (options.floorplan_planar && format != MapFormat::kFloorplan) {
    throwInputError("map '", path,
                    "': MapReadOptions.floorplan_planar (a 2D map) is for floor plans; this is a ",
                    name, " map");
  }
  if (options.mesh_fill_closed && format != MapFormat::kMesh) {
    throwInputError("map '", path, "': MapReadOptions.mesh_fill_closed is for meshes; this is a ",
                    name, " map");
  }
  const bool has_resolution = options.resolution_m > 0.0;
  switch (format) {
    case MapFormat::kNrrd:
      if (has_resolution) {
        throwInputError("map '", path,
                        "': an NRRD file gives its own voxel size; "
                        "MapReadOptions.resolution_m must be 0");
      }
      break;
    case MapFormat::kFloorplan: {
      const std::string ext = extensionOf(path);
      if (ext != ".yaml" && ext != ".yml" && !has_resolution) {
        throwInputError("map '", path,
                        "': a bare floor-plan image needs a resolution "
                        "(MapReadOptions.resolution_m); a yaml file gives it");
      }
      break;
    }
    case MapFormat::kMovingAi:
      break;
    case MapFormat::kOctomap:
      if (!readers.octomap) throwInputError("map '", path, "': this build has no OctoMap reader");
      break;
    case MapFormat::kPointCloud:
      if (!readers.point_cloud) {
        throwInputError("map '", path, "': this build has no point-cloud reader");
      }
      if (!has_resolution) {
        throwInputError("map '", path,
                        "': a point cloud needs a resolution "
                        "(MapReadOptions.resolution_m)");
      }
      break;
    case MapFormat::kMesh:
      if (!readers.mesh) throwInputError("map '", path, "': this build has no mesh reader");
      if (!has_resolution) {
        throwInputError("map '", path,
                        "': a mesh needs a resolution (MapReadOptions.resolution_m)");
      }
      break;
  }
  return format;
}

OccupancyGrid readMapWith(const std::string& path, const MapReadOptions& options,
                          const OptionalMapReaders& readers) {
  switch (checkMapRead(path, options, readers)) {
    case MapFormat::kNrrd:
      return readNrrd(path);
    case MapFormat::kFloorplan: {
      FloorplanOptions o;
      o.planar = options.floorplan_planar;
      o.height_m = options.floorplan_height_m;
      o.floor = options.floorplan_floor;
      o.ceiling = options.floorplan_ceiling;
      o.resolution_m = options.resolution_m;
      o.unknown = options.unknown;
      o.on_warning = options.on_warning;
      return readFloorplan(path, o);
    }
    case MapFormat::kMovingAi: {
      MovingAiOptions o;
      if (options.resolution_m > 0.0) o.resolution_m = options.resolution_m;
      o.margin_voxels = options.movingai_margin_voxels;
      o.max_voxels = options.max_voxels;
      return readMovingAiMap(path, o);
    }
    case MapFormat::kOctomap: {
      OctomapOptions o;
      o.unknown = options.unknown;
      o.crop_m = options.crop_m;
      o.resolution_m = options.resolution_m;
      o.max_voxels = options.max_voxels;
      return readers.octomap(path, o);
    }
    case MapFormat::kPointCloud: {
      PointCloudOptions o;
      o.resolution_m = options.resolution_m;
      o.crop_m = options.crop_m;
      o.max_voxels = options.max_voxels;
      o.on_warning = options.on_warning;
      return readers.point_cloud(path, o);
    }
    case MapFormat::kMesh: {
      MeshOptions o;
      o.resolution_m = options.resolution_m;
      o.crop_m = options.crop_m;
      o.fill_closed = options.mesh_fill_closed;
      o.max_voxels = options.max_voxels;
      o.on_warning = options.on_warning;
      return readers.mesh(path, o);
    }
  }
  VOXROAD_ASSERT(false, "checkMapRead returned an unknown format");
  std::abort();
}

}  // namespace voxroad
