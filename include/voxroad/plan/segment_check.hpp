/// @file
/// Exact collision test of points and straight segments against the occupied voxels of a
/// roadmap's (inflated) occupancy, shared by the roadmap planner and the OMPL validators.
///
/// Contact rule: a point is blocked when every voxel whose closed box, grown by `tol_m`,
/// contains it is occupied (outside the map counts as occupied). So a point on a face, edge or
/// corner shared with at least one free voxel is free (the roadmap's polytopes lie in the union
/// of closed free voxel boxes and touch such faces), while a point on a face between two
/// occupied voxels is blocked: the blocked set is the interior of the union of occupied voxels,
/// less a tol_m-thin layer along free space. A segment is in collision exactly when one of its
/// points is blocked.
#pragma once

#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Default contact tolerance (metres) of SegmentChecker: points within this distance of a free
/// voxel's box count as free. Equal to kGeometryTolerance, the tolerance to which region
/// polytopes are known to avoid occupied voxels.
inline constexpr double kContactToleranceM = kGeometryTolerance;

/// Exact point and segment checks on a roadmap's occupancy. Holds a reference to the roadmap,
/// which must outlive it. Thread-safe (const methods only).
class SegmentChecker {
 public:
  /// @throws InputError if tol_m is negative, not finite, or not below a quarter voxel.
  explicit SegmentChecker(const Roadmap& roadmap, double tol_m = kContactToleranceM);

  /// True if p_world is not blocked (contact rule above).
  bool pointIsFree(const Vec3& p_world) const { return segmentIsFree(p_world, p_world); }

  /// True if no point of the closed segment a -> b is blocked.
  ///
  /// Method: Amanatides–Woo traversal. The segment is cut at every parameter where it crosses
  /// a voxel boundary plane (the traversal's tMax steps; ties give empty pieces, skipped). Along
  /// the open part of a piece the set of voxels whose grown box contains the point is smallest
  /// at the piece's midpoint, so the piece is free exactly when its midpoint is (up to 8
  /// voxels looked at when the midpoint lies on a face, edge or corner). Cost: O(voxels
  /// crossed).
  bool segmentIsFree(const Vec3& a_world, const Vec3& b_world) const;

  double toleranceM() const { return tol_m_; }

 private:
  /// True if voxel v (grid units) is occupied or outside the map.
  bool blocked(const Voxel& voxel) const;
  const Roadmap& roadmap_;
  double tol_m_;
};

}  // namespace voxroad
