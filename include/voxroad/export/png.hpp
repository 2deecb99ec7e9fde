/// @file
/// An overhead PNG slice of a roadmap at one height: the picture of writeSvg (svg.hpp)
/// rasterised by voxroad itself (no renderer needed). Layout: docs/exports.md.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Largest image width or height writePng accepts (pixels).
inline constexpr int kPngMaxSidePx = 16384;

/// Options of writePng.
struct PngOptions {
  /// Height of the slice (world metres); unset: the middle of the map's z range.
  std::optional<double> z_m;
  /// Optional path drawn as a polyline (x, y of each point; z is ignored), its start marked by
  /// a green disc and its goal by a red one.
  std::vector<Eigen::Vector3d> path_m;
  /// With a path: draw only the regions it passes through (regionsAlongPath, in 3D).
  bool path_regions_only = false;
  double fill_opacity = 0.35;  ///< opacity of the region fills (0..1)
  int width_px = 1000;         ///< image width; the height follows the aspect ratio
};

/// Writes the slice at options.z_m as an 8-bit RGBA PNG (opaque), the same picture as writeSvg:
/// the map's xy rectangle plus a margin, y flipped (north up), width_px pixels wide. Layers,
/// bottom to top: white background, a 1 px black outline of the map, the occupied voxels of
/// the slice's voxel layer (grey #808080), each region's cross-section (sliceAtHeight) filled
/// with regionColour alpha-blended at fill_opacity and outlined 1 px in a darker shade of it,
/// the path as a 2 px black polyline with a disc of 4 px radius on its start (#1a9850) and its
/// goal (#d73027), and a scale bar (1, 2 or 5 times a power of ten metres,
/// labelled in a built-in pixel font) below the map. A pixel is painted by a shape when its
/// centre lies inside it (no anti-aliasing).
/// @throws InputError if z_m is outside the map's z range, fill_opacity is outside [0, 1],
/// width_px is not positive or the image would have a side above kPngMaxSidePx, or a path
/// point is not finite (naming the option and value), path_regions_only is set without a path,
/// or naming the path if the file cannot be written.
void writePng(const Roadmap& roadmap, const std::string& path, const PngOptions& options = {});

}  // namespace voxroad
