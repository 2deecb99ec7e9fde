/// @file
/// Point clouds (`.pcd`, `.ply`) as dense occupancy grids.
///
/// Part of the optional target `voxroad::io_pcl` (built when PCL is found). The files are read
/// by voxroad's own parsers, not PCL's: PCL 1.13's PCD and PLY parsers corrupt their heap on
/// malformed files (found by fuzzing, docs/testing.md). The tests check that both read the
/// same points from every encoding and from the shared clouds.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/io/reader_options.hpp"

namespace voxroad {

/// What readPointCloud found (optional out-parameter).
struct PointCloudStats {
  std::size_t points_read = 0;        ///< points in the file (width * height)
  std::size_t points_non_finite = 0;  ///< dropped: a NaN or infinite coordinate
  std::size_t points_cropped = 0;     ///< dropped: outside options.crop_m
  std::size_t points_used = 0;        ///< points that made voxels occupied
  std::size_t occupied_voxels = 0;    ///< voxels holding at least one point
};

/// Reads a PCD (ascii, binary or binary_compressed) or PLY (ascii or binary) point cloud into a
/// grid: a voxel is occupied if it contains a used point, every other voxel is free.
///
/// The format is chosen by the extension (`.pcd` / `.ply`, any case). The fields `x`, `y`, `z`
/// (float32 or float64) are read; other fields are ignored. Points with a NaN or infinite
/// coordinate (e.g. the invalid pixels of an organised Kinect frame) are dropped and counted,
/// as are points outside `crop_m`. The map box is the bounding box of the remaining points
/// grown by `padding_m`; the grid's corner is its lower corner and every used point lies in a
/// voxel of the grid (`voxel = floor((p - corner) / resolution_m)`).
///
/// @param stats if not null, filled with the counts above.
/// @throws InputError naming the file when it is missing or unreadable, has an unsupported
/// extension, is malformed (naming the header line or field), declares more points than its
/// bytes can hold (checked before allocating), lacks an `x`, `y` or `z` field of type
/// float32/float64,
/// or has no point left after dropping non-finite and cropped points; naming the option when
/// `resolution_m` is not positive and finite, `padding_m` is negative or not finite, or
/// `crop_m` is not a box with lo < hi and finite corners; or when the grid would exceed 2^31
/// voxels.
[[nodiscard]] OccupancyGrid readPointCloud(const std::string& path,
                                           const PointCloudOptions& options,
                                           PointCloudStats* stats = nullptr);

}  // namespace voxroad
