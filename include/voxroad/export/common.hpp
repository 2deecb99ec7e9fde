/// @file
/// Pieces shared by the export writers: region names, the region colour palette, round-trip
/// number formatting, checked output files and the layout of the overhead slices (svg, png).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace voxroad {

class Roadmap;

/// An 8-bit sRGB colour.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

/// Colour of a region (deterministic: the same id always gives the same colour on every
/// platform). Hues step by the golden ratio so that regions with nearby ids differ clearly;
/// saturation and value alternate between two levels. Negative ids are treated as 0.
Rgb regionColour(int region);

/// The colour as "#rrggbb".
std::string hexColour(const Rgb& colour);

/// Name of region `region` among `region_count` regions: "region_" followed by the id
/// zero-padded to max(5, digits of region_count - 1), so that sorting the names as strings
/// sorts them by id (e.g. "region_00042").
std::string regionName(std::size_t region, std::size_t region_count);

/// The regions a path passes through: the ids, ascending, of the regions whose polytope meets
/// (within tol_m) a segment of the polyline path_m (for a single point, contains it). What the
/// views draw with their "path regions only" option.
std::vector<int> regionsAlongPath(const Roadmap& roadmap,
                                  const std::vector<Eigen::Vector3d>& path_m, double tol_m = 1e-9);

/// Shortest decimal text that reads back to exactly `value` (round-trip), always with a
/// decimal point in the mantissa ("3.0", "0.1", "1.0e-05", "-0.0"), so that YAML 1.1 readers
/// see a float and JSON readers a number. Non-finite values give "nan", "inf" or "-inf".
std::string formatNumber(double value);

}  // namespace voxroad
