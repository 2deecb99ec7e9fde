// Fuzz target: the point-cloud reader on PCD files, read at 0.25 m, grids capped at 2 M voxels.
// Replayed in every build; not in the CI fuzz run: within a minute it finds inputs on which
// PCL 1.13's PCD and PLY parsers corrupt their heap (the corruption is inside PCL), which is why
// the tool reads point clouds in a child process (apps/voxroad/guarded_read.hpp).
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/pointcloud_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = voxroad::fuzz::writeInput("cloud.pcd", data, size);
  voxroad::PointCloudOptions options;
  options.resolution_m = 0.25;
  options.max_voxels = 2'000'000;
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readPointCloud(path, options); });
  return 0;
}
