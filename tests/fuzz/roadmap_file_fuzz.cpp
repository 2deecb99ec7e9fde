// Fuzz target: the roadmap file loader, both ways of loading.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = voxroad::fuzz::writeInput("input.vrm", data, size);
  for (const bool keep : {true, false}) {
    voxroad::RoadmapLoadOptions options;
    options.keep_voxels = keep;
    voxroad::fuzz::expectOnlyInputErrors(
        [&] { (void)voxroad::loadRoadmap(path, nullptr, options); });
  }
  return 0;
}
