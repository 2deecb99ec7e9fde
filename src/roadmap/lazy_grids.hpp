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

  /// The convex grid of region `id` of `roadmap` (sorted linear indices), checked as an eager
  /// load checks it. Decodes the region's block up to it; thread-safe (no state changes).
  /// @throws InputError naming the file if the block does not decode.
  std::vector<std::uint32_t> grid(const Roadmap& roadmap, std::size_t id) const;

  /// Bytes held.
  std::size_t bytes() const;

 private:
  std::string path_;
  std::vector<Block> blocks_;
};

}  // namespace voxroad::detail
