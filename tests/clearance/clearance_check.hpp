// An independent check of the robot-body contract (docs/robot.md): for every region polytope
// and every occupied voxel box of the original (not inflated) map near it, the body placed at
// any point of the polytope stays clear of the box and inside the map.
//
// On a 2D map (one layer) the body is its footprint: a disc for a sphere or a cylinder, the x-y
// rectangle of a box; x and y alone have an outside.
//
// It shares no code with the inflation: the polytope's vertices come from its rows by brute
// force (every triple of planes), and distances between a polytope and a box are exact
// (CGAL's Polytope_distance_d with exact arithmetic), after cheap bounds that settle most pairs:
// a separating plane (a face of the polytope, or the bounding boxes) gives a lower bound, the
// nearest vertex an upper bound, and only pairs where the two differ go to CGAL.
#pragma once

#include <cstddef>
#include <vector>

#include "voxroad/decomp/region.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/robot_body.hpp"

namespace voxroad::test {

/// Tolerance (metres) of the check: the implementation's kBodyToleranceM plus the error of
/// vertices computed from the rows.
inline constexpr double kClearanceCheckTolM = 1e-7;

/// What the check found over all regions.
struct ClearanceReport {
  /// Sphere: the smallest distance from a polytope to an occupied box or to the outside of the
  /// map, or `cap` when nothing is closer than that. Box and cylinder: the smallest margin by
  /// which a polytope clears an obstacle grown by the body (0 when one is not cleared).
  double min_clearance_m = 0.0;
  int worst_region = -1;          ///< region where the minimum was found (-1: none closer)
  std::size_t violations = 0;     ///< (region, obstacle) pairs that break the contract
  std::size_t pairs_checked = 0;  ///< (region, obstacle) pairs looked at
  std::size_t exact_calls = 0;    ///< pairs settled by the exact distance
};

/// Checks every region against `map` (the map before inflation) for `body`. For a sphere, the
/// reported minimum is exact up to `cap_m` (default: radius + one voxel).
ClearanceReport checkClearance(const std::vector<Region>& regions, const OccupancyGrid& map,
                               const RobotBody& body, double cap_m = -1.0);

/// Vertices of {p : A p <= b} by brute force over all triples of rows (no deduplication).
std::vector<Vec3> bruteForceVertices(const HPolytope& polytope, double tol = 1e-9);

/// Exact Euclidean distance between the convex hull of `points` and an axis-aligned box.
double exactHullBoxDistance(const std::vector<Vec3>& points, const AlignedBox& box);

}  // namespace voxroad::test
