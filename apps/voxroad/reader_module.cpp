// The entry point of one optional reader module (reader_modules.hpp), built once per reader
// with VOXROAD_MODULE_IO_OCTOMAP, VOXROAD_MODULE_IO_PCL or VOXROAD_MODULE_IO_MESH.
#include "reader_modules.hpp"

#define VOXROAD_MODULE_ENTRY extern "C" __attribute__((visibility("default")))

#if VOXROAD_MODULE_IO_OCTOMAP
#include "voxroad/io/octomap_reader.hpp"

VOXROAD_MODULE_ENTRY bool voxroad_read_octomap_v1(const std::string& path,
                                                  const voxroad::OctomapOptions& options,
                                                  voxroad::OccupancyGrid& grid,
                                                  voxroad::cli::ModuleError& error) {
  return voxroad::cli::runReader(error, [&] { grid = voxroad::readOctomap(path, options); });
}
#endif

#if VOXROAD_MODULE_IO_PCL
#include "voxroad/io/pointcloud_reader.hpp"

VOXROAD_MODULE_ENTRY bool voxroad_read_point_cloud_v1(const std::string& path,
                                                      const voxroad::PointCloudOptions& options,
                                                      voxroad::OccupancyGrid& grid,
                                                      voxroad::cli::ModuleError& error) {
  return voxroad::cli::runReader(error, [&] { grid = voxroad::readPointCloud(path, options); });
}
#endif

#if VOXROAD_MODULE_IO_MESH
#include "voxroad/io/mesh_reader.hpp"

VOXROAD_MODULE_ENTRY bool voxroad_read_mesh_v1(const std::string& path,
                                               const voxroad::MeshOptions& options,
                                               voxroad::OccupancyGrid& grid,
                                               voxroad::cli::ModuleError& error) {
  return voxroad::cli::runReader(error, [&] { grid = voxroad::readMesh(path, options); });
}
#endif
