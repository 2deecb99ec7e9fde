// Fuzz target: the floor-plan reader. The first byte chooses what the rest is: a bare image
// (PGM or PNG, by content) read at 0.1 m, or a map_server yaml next to a fixed 3 x 2 PGM.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/floorplan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  voxroad::FloorplanOptions options;
  options.height_m = 0.3;
  if (data[0] % 2 == 0) {
    options.resolution_m = 0.1;
    const std::string path = voxroad::fuzz::writeInput("plan.img", data + 1, size - 1);
    voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readFloorplan(path, options); });
    return 0;
  }
  static const std::string image = [] {
    const std::uint8_t pgm[] = {'P', '5',  '\n', '3', ' ', '2', '\n', '2', '5',
                                '5', '\n', 0,    254, 205, 254, 254,  0};
    return voxroad::fuzz::writeInput("plan.pgm", pgm, sizeof pgm);
  }();
  (void)image;
  const std::string path = voxroad::fuzz::writeInput("plan.yaml", data + 1, size - 1);
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readFloorplan(path, options); });
  return 0;
}
