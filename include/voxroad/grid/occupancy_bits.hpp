/// @file
/// OccupancyBits: a map's occupancy as one bit per voxel, for holding a whole map where only
/// windows of it are worked on at a time (the tiles of a distributed cover): an eighth of an
/// OccupancyGrid, which holds a byte per voxel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/voxel_frame.hpp"

namespace voxroad {

/// Occupancy bits over a frame (value type). Bit `linear % 64` of word `linear / 64` is 1 for an
/// occupied voxel (packOccupancy's layout); bits past the last voxel are 0.
class OccupancyBits {
 public:
  OccupancyBits() = default;
  /// The bits of `grid` (packOccupancy).
  explicit OccupancyBits(const OccupancyGrid& grid);
  /// Bits made elsewhere, e.g. received from another process.
  /// @throws InputError if their number is not that of the frame's voxels, or a bit past the
  /// last voxel is set.
  OccupancyBits(const VoxelFrame& frame, std::vector<std::uint64_t> words);

  const VoxelFrame& frame() const { return frame_; }
  std::size_t size() const { return frame_.voxelCount(); }
  const std::vector<std::uint64_t>& words() const& { return words_; }
  /// The words of bits that are no longer needed, without a copy.
  std::vector<std::uint64_t> words() && { return std::move(words_); }
  bool occupied(std::size_t linear) const { return (words_[linear / 64] >> (linear % 64)) & 1U; }

  /// The grid of voxel box `box` of the frame (a 2D map's crop stays one), its corner where the
  /// box's first voxel lies. @throws InputError if the box is empty or not inside the frame.
  OccupancyGrid crop(const VoxelBox& box) const;
  /// The number of free voxels in `box`. @throws InputError as crop.
  std::size_t countFree(const VoxelBox& box) const;

 private:
  VoxelFrame frame_;
  std::vector<std::uint64_t> words_;
};

}  // namespace voxroad
