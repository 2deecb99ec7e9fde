// Fuzz target: the NRRD reader.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/nrrd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = voxroad::fuzz::writeInput("input.nrrd", data, size);
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readNrrd(path); });
  return 0;
}
