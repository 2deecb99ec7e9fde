// Internal: the grid blocks of a roadmap loaded without its grids (RoadmapLoadOptions::
// keep_voxels = false), kept as the file stores them (their checksums checked on load) and
// decoded one region at a time when a query asks which grids hold a voxel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace voxroad {
class Roadmap;
}  // namespace voxroad

namespace voxroad::detail {

class LazyGrids {
 public:
  /// One grid block of the file (docs/roadmap-format.md, "Grids").
  struct Block {
    std::size_t first_region = 0;
    std::size_t regions = 0;
    bool deflated = false;
    std::uint64_t decoded_bytes = 0;
    std::uint64_t file_offset = 0;
    std::vector<std::uint8_t> stored;
  };

  LazyGrids(std::string path, std::vector<Block> blocks)
      : path_(std::move(path)), blocks_(std::move(blocks)) {}

  /// Of `candidates` (region ids of `roadmap`, ascending), those whose grid holds voxel
  /// `linear`, each grid checked as an eager load checks it; each block is decoded once, up to
  /// its last candidate. Thread-safe (no state changes). @throws InputError naming the file if a
  /// block does not decode.
  std::vector<int> holding(const Roadmap& roadmap, const std::vector<int>& candidates,
                           std::size_t linear) const;

 private:
  std::string path_;
  std::vector<Block> blocks_;
};

}  // namespace voxroad::detail
