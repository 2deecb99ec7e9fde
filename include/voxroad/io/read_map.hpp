/// @file
/// One call to read any map voxroad reads, by format or file extension: what `voxroad build
/// MAP` does.
///
/// `readMap` (target `voxroad::maps`, which links every optional reader this build has) reads
/// all formats. `readMapWith` (target `voxroad::io`) takes the optional readers as functions,
/// for programs that link or load them their own way; a format whose reader is missing is
/// refused with a message.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/unknown_policy.hpp"
#include "voxroad/io/reader_options.hpp"

namespace voxroad {

/// Map file formats.
enum class MapFormat {
  kNrrd,        ///< .nrrd, .nhdr (io/nrrd.hpp)
  kFloorplan,   ///< ROS map_server .yaml, or a bare .pgm/.png image (io/floorplan.hpp)
  kMovingAi,    ///< MovingAI .3dmap (io/movingai.hpp)
  kOctomap,     ///< OctoMap .bt, .ot (io/octomap_reader.hpp, optional target)
  kPointCloud,  ///< .pcd, .ply (io/pointcloud_reader.hpp, optional target)
  kMesh,        ///< .dae, .obj, .stl (io/mesh_reader.hpp, optional target)
};

/// "nrrd", "floorplan", "movingai", "octomap", "pointcloud", "mesh".
const char* toString(MapFormat format);
/// The format of a name as toString gives it (any case); nullopt for any other text.
std::optional<MapFormat> parseMapFormat(const std::string& name);
/// The format of a file by its extension (any case); nullopt for an extension no reader takes.
std::optional<MapFormat> mapFormatOfPath(const std::string& path);

/// Options of readMap. Each field says which formats use it; setting one that the map's format
/// does not use is an error (so that nothing is silently ignored).
struct MapReadOptions {
  /// Unset: from the file's extension.
  std::optional<MapFormat> format;
  /// Voxel size (metres). 0: the file's own (NRRD header, floor-plan yaml, OctoMap tree; 1 m for
  /// MovingAI). Required (> 0) for point clouds, meshes and bare floor-plan images; for a
  /// floor-plan yaml or an OctoMap tree another value resamples the map (a voxel is occupied
  /// when it overlaps an occupied cell).
  double resolution_m = 0.0;
  /// Floor plans and OctoMap trees: what unknown cells become.
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// OctoMap, point clouds, meshes: the part of the map to read (world metres).
  std::optional<AlignedBox> crop_m;
  /// Floor plans: read as a 2D map of one layer (FloorplanOptions::planar); the height, floor
  /// and ceiling fields below are then not used.
  bool floorplan_planar = false;
  /// Floor plans: extrusion height (metres, > 0).
  double floorplan_height_m = 2.5;
  /// Floor plans: occupy the bottom (floor) and top (ceiling) voxel layers.
  bool floorplan_floor = true;
  bool floorplan_ceiling = true;
  /// MovingAI: crop to the blocked voxels' box plus this margin (voxels); -1: no crop.
  int movingai_margin_voxels = -1;
  /// MovingAI, OctoMap, point clouds, meshes: largest grid (voxels) to allocate, checked
  /// before the allocation (a few header bytes, a stray point or a tiny resolution can ask for
  /// billions).
  std::uint64_t max_voxels = 500'000'000;
  /// Meshes: also occupy the inside of closed parts.
  bool mesh_fill_closed = false;
  /// Called with the readers' warnings (FloorplanOptions, PointCloudOptions and MeshOptions
  /// `on_warning`). Empty: none.
  std::function<void(const std::string&)> on_warning;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// The readers of the formats whose libraries are optional targets (empty: not available).
struct OptionalMapReaders {
  std::function<OccupancyGrid(const std::string& path, const OctomapOptions&)> octomap;
  std::function<OccupancyGrid(const std::string& path, const PointCloudOptions&)> point_cloud;
  std::function<OccupancyGrid(const std::string& path, const MeshOptions&)> mesh;
};

/// The format readMap would use for `path` with `options`, after every check that needs no
/// reading: a known format, its reader available, the options valid and used by that format.
/// @throws InputError naming the file, the field and the value.
MapFormat checkMapRead(const std::string& path, const MapReadOptions& options,
                       const OptionalMapReaders& readers);

/// Reads the map at `path` (checkMapRead first), with `readers` for the optional formats.
/// @throws InputError naming the file and what is wrong.
[[nodiscard]] OccupancyGrid readMapWith(const std::string& path, const MapReadOptions& options,
                                        const OptionalMapReaders& readers);

/// The readers of the optional targets this build has (target `voxroad::maps`).
OptionalMapReaders linkedMapReaders();

/// Reads any map this build reads (target `voxroad::maps`): readMapWith with linkedMapReaders().
/// @throws InputError naming the file and what is wrong.
[[nodiscard]] OccupancyGrid readMap(const std::string& path, const MapReadOptions& options = {});

}  // namespace voxroad
