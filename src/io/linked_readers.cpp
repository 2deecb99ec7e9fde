// readMap with the optional readers this build links (target voxroad::maps).
#include "voxroad/io/read_map.hpp"

#if VOXROAD_HAVE_IO_OCTOMAP
#include "voxroad/io/octomap_reader.hpp"
#endif
#if VOXROAD_HAVE_IO_PCL
#include "voxroad/io/pointcloud_reader.hpp"
#endif
#if VOXROAD_HAVE_IO_MESH
#include "voxroad/io/mesh_reader.hpp"
#endif

namespace voxroad {

OptionalMapReaders linkedMapReaders() {
  OptionalMapReaders readers;
#if VOXROAD_HAVE_IO_OCTOMAP
  readers.octomap = [](const std::string& path, const OctomapOptions& o) {
    return readOctomap(path, o);
  };
#endif
#if VOXROAD_HAVE_IO_PCL
  readers.point_cloud = [](const std::string& path, const PointCloudOptions& o) {
    return readPointCloud(path, o);
  };
#endif
#if VOXROAD_HAVE_IO_MESH
  readers.mesh = [](const std::string& path, const MeshOptions& o) { return readMesh(path, o); };
#endif
  return readers;
}

OccupancyGrid readMap(const std::string& path, const MapReadOptions& options) {
  return readMapWith(path, options, linkedMapReaders());
}

}  // namespace voxroad
