// Fuzz target: the point-cloud reader, read at 0.25 m, grids capped at 2 M voxels. An input
// starting with "ply" is a PLY file, any other a PCD file.
#include <cstring>

#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/pointcloud_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  const std::string path = voxroad::fuzz::writeInput(ply ? "cloud.ply" : "cloud.pcd", data, size);
  voxroad::PointCloudOptions options;
  options.resolution_m = 0.25;
  options.max_voxels = 2'000'000;
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readPointCloud(path, options); });
  return 0;
}
