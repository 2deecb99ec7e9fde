// Fuzz target: the covered-tile bytes a voxroad-mpi rank receives (decodeCoveredTiles). The
// input follows the tag of this build, so that mutations reach the tile and region decoders.
#include <string>

#include "fuzz/fuzz_input.hpp"
#include "voxroad/cover/tile_bytes.hpp"

namespace {

// The bytes of no tiles without their tile count: the tag of this build.
const std::string& tagBytes() {
  static const std::string tag = [] {
    std::string empty = voxroad::encodeCoveredTiles(voxroad::CoveredTiles{});
    empty.resize(empty.size() - sizeof(std::uint64_t));
    return empty;
  }();
  return tag;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = tagBytes() + std::string(reinterpret_cast<const char*>(data), size);
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::decodeCoveredTiles(bytes); });
  return 0;
}
