/// @file
/// Dense 3D occupancy grid, the input of every voxroad stage.
///
/// Conventions (see docs/formats.md):
/// - voxel (i, j, k), x fastest: `linear = i + nx * (j + ny * k)`;
/// - `corner_m` is the world position of the corner of voxel (0, 0, 0); voxel (i, j, k) spans
///   `[corner + i * res, corner + (i + 1) * res)` on each axis, its centre is
///   `corner + (i + 0.5) * res`;
/// - cells are 0 (free) or 1 (occupied); anything outside the map counts as occupied.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "voxroad/grid/voxel_frame.hpp"

namespace voxroad {

/// Cell values.
enum : std::uint8_t { kFree = 0, kOccupied = 1 };

/// A dense occupancy grid (value type, copyable).
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  /// Creates an all-free grid. @throws InputError, before any allocation, if a dimension is
  /// not positive, the resolution is outside [kMinResolutionM, kMaxResolutionM], the corner is
  /// not finite or the map box reaches farther than kMaxWorldCoordinateM from the origin.
  OccupancyGrid(int nx, int ny, int nz, double resolution_m, const Vec3& corner_m = Vec3::Zero());
  /// An all-free grid of `frame` (a 2D map's too).
  explicit OccupancyGrid(const VoxelFrame& frame);
  /// Makes the grid a 2D map (VoxelFrame::isPlanar). @throws InputError unless it has one layer.
  void markPlanar() { frame_ = frame_.asPlanar(); }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  Vec3i dims() const { return {nx_, ny_, nz_}; }
  std::size_t size() const { return cells_.size(); }
  double resolutionM() const { return frame_.resolutionM(); }
  const Vec3& cornerM() const { return frame_.cornerM(); }
  /// Where the grid lies in the world.
  const VoxelFrame& frame() const { return frame_; }
  /// Moves the grid. @throws InputError if the map box would then break the constructor's
  /// limits.
  void setCornerM(const Vec3& corner_m);

  bool inside(int x, int y, int z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < nx_ && y < ny_ && z < nz_;
  }
  bool inside(const Voxel& v) const { return inside(v.x, v.y, v.z); }
  std::size_t linearIndex(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(nx_) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(ny_) * z);
  }
  std::size_t linearIndex(const Voxel& v) const { return linearIndex(v.x, v.y, v.z); }
  Voxel voxelOfIndex(std::size_t linear) const { return frame_.voxelOfIndex(linear); }

  /// Voxel containing world point p (floor((p - corner) / res)); may be outside the map.
  Voxel voxelOf(const Vec3& p_world) const;
  /// World position of a voxel's centre.
  Vec3 centreOf(const Voxel& v) const { return frame_.centreOf(v); }
  /// World position of a voxel's minimum corner.
  Vec3 minCornerOf(const Voxel& v) const { return frame_.minCornerOf(v); }
  /// Upper corner of the whole map box.
  Vec3 maxCornerM() const { return frame_.maxCornerM(); }

  /// True if the voxel is inside the map and free. Outside the map counts as occupied.
  bool isFree(int x, int y, int z) const {
    return inside(x, y, z) && cells_[linearIndex(x, y, z)] == kFree;
  }
  bool isFree(const Voxel& v) const { return isFree(v.x, v.y, v.z); }
  bool isOccupied(const Voxel& v) const { return !isFree(v); }

  std::uint8_t at(std::size_t linear) const { return cells_[linear]; }
  void set(std::size_t linear, std::uint8_t value) { cells_[linear] = value ? kOccupied : kFree; }
  void set(const Voxel& v, std::uint8_t value) { set(linearIndex(v), value); }

  /// Raw cells, x fastest; 0 free, 1 occupied.
  const std::vector<std::uint8_t>& cells() const { return cells_; }
  std::vector<std::uint8_t>& cells() { return cells_; }

  std::size_t countFree() const;
  std::size_t countOccupied() const { return size() - countFree(); }

 private:
  VoxelFrame frame_;
  int nx_ = 0, ny_ = 0, nz_ = 0;  ///< frame_.dims(), kept apart for the hot isFree path
  std::vector<std::uint8_t> cells_;
};

}  // namespace voxroad
