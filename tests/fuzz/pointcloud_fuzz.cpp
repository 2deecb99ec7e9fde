// Fuzz target: the point-cloud reader. The first byte chooses the format of the rest: even a
// PCD file, odd a PLY file; read at 0.25 m, grids capped at 2 M voxels.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/pointcloud_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string path =
      voxroad::fuzz::writeInput(data[0] % 2 == 0 ? "cloud.pcd" : "cloud.ply", data + 1, size - 1);
  voxroad::PointCloudOptions options;
  options.resolution_m = 0.25;
  options.max_voxels = 2'000'000;
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readPointCloud(path, options); });
  return 0;
}
