// Internal: the picture layout and the occupied runs shared by the SVG and PNG slices.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/export/common.hpp"

namespace voxroad {

namespace detail {

/// Largest 1, 2 or 5 times a power of ten not above target (> 0).
double niceLength(double target);

/// Geometry of an overhead slice picture (svg, png), in world metres: the map's xy rectangle
/// plus a margin of 4 % of its larger side on the left, right and top, and a band of 2.5
/// margins below it holding the scale bar.
struct SliceLayout {
  Eigen::Vector3d lo_m;  ///< map box, minimum corner
  Eigen::Vector3d hi_m;  ///< map box, maximum corner
  double z_m = 0.0;      ///< slice height
  int layer = 0;         ///< voxel layer containing z_m (clamped to the map)
  double margin_m = 0.0;
  double left_m = 0.0;    ///< world x of the picture's left edge
  double top_m = 0.0;     ///< world y of the picture's top edge (north up)
  double width_m = 0.0;   ///< picture width
  double height_m = 0.0;  ///< picture height
  double line_m = 0.0;    ///< outline stroke width
  double bar_m = 0.0;     ///< scale bar length (niceLength of a quarter of the map width)
  double bar_y_m = 0.0;   ///< world y of the scale bar (below the map)
};

/// Validates the options of an overhead slice and computes its layout. `format` ("svg",
/// "png") starts the messages. z_m unset: the middle of the map's z range.
/// @throws InputError if the map has no voxels, z_m is outside the map's z range,
/// fill_opacity is outside [0, 1], width_px is not positive or a path point is not finite
/// (naming the option and value).
SliceLayout sliceLayout(const Roadmap& roadmap, const std::string& format,
                        std::optional<double> z_m, double fill_opacity, double width_px,
                        const std::vector<Eigen::Vector3d>& path_m);

/// A run of occupied voxels along x: voxels (x, y, layer) to (x + length - 1, y, layer).
struct VoxelRun {
  int x = 0;
  int y = 0;
  int length = 0;
};

/// Colours of the path's start and goal markers (the html view's too).
inline constexpr Rgb kStartColour{0x1a, 0x98, 0x50};
inline constexpr Rgb kGoalColour{0xd7, 0x30, 0x27};

/// Which regions a slice draws: all, or with path_regions_only those along the path (a flag
/// per region).
/// @throws InputError naming `format` if path_regions_only is set without a path.
std::vector<char> regionsToDraw(const Roadmap& roadmap, const std::string& format,
                                const std::vector<Eigen::Vector3d>& path_m, bool path_regions_only);

/// The occupied voxels of one layer of the roadmap's map merged into runs along x, ordered by
/// y, then x.
std::vector<VoxelRun> occupiedRuns(const Roadmap& roadmap, int layer);

}  // namespace detail

}  // namespace voxroad
