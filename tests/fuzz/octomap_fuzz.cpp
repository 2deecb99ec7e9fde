// Fuzz target: the OctoMap reader (.bt binary trees), grids capped at 2 M voxels.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/octomap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = voxroad::fuzz::writeInput("input.bt", data, size);
  voxroad::OctomapOptions options;
  options.max_voxels = 2'000'000;
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readOctomap(path, options); });
  return 0;
}
