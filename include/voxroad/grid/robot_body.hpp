/// @file
/// The robot's body and the obstacle inflation that keeps it clear of every occupied voxel.
///
/// Contract (docs/robot.md): a roadmap built for a body B keeps B clear of the map. Every point
/// p of every region is a valid reference point of the robot: the body placed at p has no
/// interior point in common with any occupied voxel box, nor with the outside of the map
/// (which counts as occupied). For a sphere of radius r this is "p is at distance >= r from
/// every occupied voxel box". Inflation enforces it voxel by voxel: a free voxel stays free
/// only if the body placed anywhere in its closed box clears every occupied box (box-to-box
/// distances, not centre distances), so every region grown on the inflated map satisfies the
/// contract, and so does every point that the planner's checkers accept.
///
/// On a 2D map (VoxelFrame::isPlanar: one layer, a floor plan for a ground robot) the body is
/// its footprint on the floor: a disc of `radius_m` for a sphere or a cylinder (whose height
/// the plan cannot check), the rectangle of the x and y half-extents for a box. Every point of
/// every region then keeps the footprint clear of every occupied cell's square and inside the
/// plan; z does not count, and neither does the outside of the map above or below the layer.
///
/// Distances are compared to within kBodyToleranceM: a clearance that falls short of the body
/// by less than that (rounding in `size / resolution`) counts as clear.
#pragma once

#include <string>

#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Clearance shortfall (metres) that inflation tolerates; see the file comment.
inline constexpr double kBodyToleranceM = 1e-9;

/// Shapes of a robot body. The reference point is the point a region or a path holds.
enum class RobotShape {
  kPoint,     ///< no body: only the occupied voxels themselves are avoided
  kSphere,    ///< a ball of `radius_m` centred on the reference point
  kBox,       ///< an axis-aligned box of `half_extents_m` centred on the reference point
  kCylinder,  ///< a vertical cylinder of `radius_m` standing on the reference point, `height_m`
              ///< tall
};

/// "point", "sphere", "box" or "cylinder".
const char* toString(RobotShape shape);

/// A robot body (value type). Build one with the named constructors; they validate.
struct RobotBody {
  RobotShape shape = RobotShape::kPoint;
  double radius_m = 0.0;               ///< sphere and cylinder radius
  Vec3 half_extents_m = Vec3::Zero();  ///< box half-extents along x, y, z
  double height_m = 0.0;               ///< cylinder height above the reference point

  static RobotBody point() { return {}; }
  /// A sphere; radius 0 gives point(). @throws InputError unless radius_m is finite and >= 0.
  static RobotBody sphere(double radius_m);
  /// An axis-aligned box. @throws InputError unless every half-extent is finite and > 0.
  static RobotBody box(const Vec3& half_extents_m);
  /// A vertical cylinder on the reference point. @throws InputError unless radius_m and
  /// height_m are finite and > 0.
  static RobotBody cylinder(double radius_m, double height_m);

  bool isPoint() const { return shape == RobotShape::kPoint; }

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;

  /// One line for people: "sphere, radius 0.2 m", "box, half-extents 0.3 x 0.2 x 0.1 m", ...
  std::string describe() const;

  friend bool operator==(const RobotBody& a, const RobotBody& b) {
    return a.shape == b.shape && a.radius_m == b.radius_m && a.half_extents_m == b.half_extents_m &&
           a.height_m == b.height_m;
  }
  friend bool operator!=(const RobotBody& a, const RobotBody& b) { return !(a == b); }
};

/// The map as the body's reference point sees it: a copy of `grid` in which every voxel whose
/// closed box holds a reference point from which the body would overlap an occupied voxel box
/// or leave the map is occupied (file comment; on a 2D map, the footprint). A point body
/// returns the grid unchanged.
/// O(size) time for every shape and size; `threads` (>= 1) share the distance transform, the
/// result does not depend on it.
/// @throws InputError, before any allocation, if the body is invalid, threads < 1, the grid
/// with one layer around it exceeds 2^31 - 1 voxels, or (sphere, cylinder) an axis has more
/// than 2^20 - 2 voxels.
[[nodiscard]] OccupancyGrid inflateForBody(const OccupancyGrid& grid, const RobotBody& body,
                                           int threads = 1);

/// inflateForBody for a sphere of `radius_m` (0 returns the grid unchanged).
/// @throws InputError if radius_m is negative or not finite.
OccupancyGrid inflate(const OccupancyGrid& grid, double radius_m);

}  // namespace voxroad
