// Fuzz target: the mesh reader. The first byte chooses the format of the rest (OBJ, STL or
// COLLADA); read at 0.25 m, grids capped at 2 M voxels.
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kNames[] = {"mesh.obj", "mesh.stl", "mesh.dae"};
  const std::string path = voxroad::fuzz::writeInput(kNames[data[0] % 3], data + 1, size - 1);
  voxroad::MeshOptions options;
  options.resolution_m = 0.25;
  options.max_voxels = 2'000'000;
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readMesh(path, options); });
  return 0;
}
