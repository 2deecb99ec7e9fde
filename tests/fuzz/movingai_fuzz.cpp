// Fuzz target: the MovingAI map and scenario readers.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/movingai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = voxroad::fuzz::writeInput("input.3dmap", data, size);
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readMovingAiMap(path); });
  voxroad::fuzz::expectOnlyInputErrors([&] { voxroad::readMovingAiScenarios(path); });
  return 0;
}
