// Internal: edge witnesses on a lattice of the map, so that a roadmap file stores a witness and
// its radius as small integers (docs/roadmap-format.md) and reads them back bit for bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/voxel_frame.hpp"

namespace voxroad {

/// Witness coordinates are multiples of 1/256 voxel from the map's corner; overlap radii are
/// multiples of 1/65536 voxel.
inline constexpr double kWitnessStepsPerVoxel = 256.0;
inline constexpr double kRadiusStepsPerVoxel = 65536.0;

/// Coordinate k of lattice point q (the one expression the graph and the file both use).
inline double latticeCoordinate(const VoxelFrame& frame, int k, std::int64_t q) {
  return frame.cornerM()[k] +
         frame.resolutionM() * (static_cast<double>(q) / kWitnessStepsPerVoxel);
}

/// The radius of lattice step count q.
inline double latticeRadius(const VoxelFrame& frame, std::int64_t q) {
  return frame.resolutionM() * (static_cast<double>(q) / kRadiusStepsPerVoxel);
}

/// The lattice step of coordinate k of p (nearest), and of radius r (nearest).
inline std::int64_t latticeStep(const VoxelFrame& frame, int k, double p) {
  return std::llround((p - frame.cornerM()[k]) / frame.resolutionM() * kWitnessStepsPerVoxel);
}
inline std::int64_t radiusStep(const VoxelFrame& frame, double r) {
  return std::llround(r / frame.resolutionM() * kRadiusStepsPerVoxel);
}

/// A ball inside `ball` whose centre is a lattice point and whose radius is a lattice radius
/// above min_radius_m; nullopt when `ball` is too thin for one (the caller keeps `ball`).
inline std::optional<Witness> latticeBall(const VoxelFrame& frame, const Witness& ball,
                                          double min_radius_m) {
  Witness out;
  for (int k = 0; k < 3; ++k)
    out.point[k] = latticeCoordinate(frame, k, latticeStep(frame, k, ball.point[k]));
  // The moved ball lies in the old one when its radius is smaller by the move; the margin
  // covers the rounding of the distance and of the lattice radius.
  const double margin = 1e-12 * (1.0 + ball.point.cwiseAbs().maxCoeff());
  const double room = ball.radius_m - (out.point - ball.point).norm() - margin;
  if (!(room > 0.0)) return std::nullopt;
  const double steps = std::floor(room / frame.resolutionM() * kRadiusStepsPerVoxel);
  out.radius_m = latticeRadius(frame, static_cast<std::int64_t>(steps));
  if (!(out.radius_m > min_radius_m) || out.radius_m > room) return std::nullopt;
  return out;
}

}  // namespace voxroad
