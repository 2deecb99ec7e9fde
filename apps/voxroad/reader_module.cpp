// The entry point of one optional reader module (tool_modules.hpp), built once per reader
// with VOXROAD_MODULE_IO_OCTOMAP, VOXROAD_MODULE_IO_PCL or VOXROAD_MODULE_IO_MESH.
#include <type_traits>

#include "tool_modules.hpp"

// Defines entry point `name` (a ReaderEntry<voxroad::Options>) that calls voxroad::read.
#define VOXROAD_READER_ENTRY(name, Options, read)                                             \
  extern "C" __attribute__((visibility("default"))) bool name(                                \
      const std::string& path, const voxroad::Options& options, voxroad::OccupancyGrid& grid, \
      voxroad::cli::ModuleError& error) {                                                     \
    return voxroad::cli::runInModule(error, [&] { grid = voxroad::read(path, options); });    \
  }                                                                                           \
  static_assert(std::is_same_v<decltype(&name), voxroad::cli::ReaderEntry<voxroad::Options>>, \
                "the entry point must match the tool's ReaderEntry")

#if VOXROAD_MODULE_IO_OCTOMAP
#include "voxroad/io/octomap_reader.hpp"
VOXROAD_READER_ENTRY(voxroad_read_octomap_v1, OctomapOptions, readOctomap);
#endif

#if VOXROAD_MODULE_IO_PCL
#include "voxroad/io/pointcloud_reader.hpp"
VOXROAD_READER_ENTRY(voxroad_read_point_cloud_v1, PointCloudOptions, readPointCloud);
#endif

#if VOXROAD_MODULE_IO_MESH
#include "voxroad/io/mesh_reader.hpp"
VOXROAD_READER_ENTRY(voxroad_read_mesh_v1, MeshOptions, readMesh);
#endif
