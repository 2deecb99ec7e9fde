/// @file
/// An overhead SVG slice of a roadmap at one height: occupied voxels, region cross-sections, an
/// optional path and a scale bar. Layout: docs/exports.md.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Cross-section of a bounded polytope with the plane z = z_m: a convex polygon in world (x, y)
/// metres, counter-clockwise (y up), without repeated or collinear points (to tol). Empty when
/// the plane misses the polytope or cuts it in less than a polygon of positive area (a point or
/// a segment, e.g. at the top face). Computed by clipping the polytope's xy bounding box by each
/// row restricted to the plane. Requires a bounded polytope (assertion in vertices()).
std::vector<Eigen::Vector2d> sliceAtHeight(const HPolytope& polytope, double z_m,
                                           double tol = kGeometryTolerance);

/// Options of writeSvg.
struct SvgOptions {
  /// Height of the slice (world metres); unset: the middle of the map's z range.
  std::optional<double> z_m;
  /// Optional path drawn as a polyline (x, y of each point; z is ignored), its start marked by
  /// a green disc and its goal by a red one.
  std::vector<Eigen::Vector3d> path_m;
  /// With a path: draw only the regions it passes through (regionsAlongPath, in 3D).
  bool path_regions_only = false;
  double fill_opacity = 0.35;  ///< opacity of the region fills (0..1)
  double width_px = 1000.0;    ///< `width` attribute; `height` follows the aspect ratio
};

/// Writes the slice at options.z_m as SVG. The viewBox is in world metres with y flipped (SVG
/// y = -world y, so north is up): the map's xy rectangle plus a margin. Layers, bottom to top:
/// the occupied voxels of the slice's voxel layer (grey squares, merged into runs along x),
/// each region's cross-section (sliceAtHeight) filled with regionColour at fill_opacity and
/// outlined, the path (`polyline` "path") with its start and goal (`circle` "start", "goal"), and
/// a scale bar (1, 2 or 5 times a power of ten metres) below the map.
/// @throws InputError if z_m is outside the map's z range, fill_opacity is outside [0, 1],
/// width_px is not positive, a path point is not finite (naming the option and value) or
/// path_regions_only is set without a path, or
/// naming the path if the file cannot be written.
void writeSvg(const Roadmap& roadmap, const std::string& path, const SvgOptions& options = {});

}  // namespace voxroad
