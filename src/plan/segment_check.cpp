#include "voxroad/plan/segment_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {

SegmentChecker::SegmentChecker(const Roadmap& roadmap, double tol_m)
    : roadmap_(roadmap), tol_m_(tol_m) {
  if (!(std::isfinite(tol_m) && tol_m >= 0.0 && tol_m < roadmap.frame().resolutionM() / 4.0)) {
    throwInputError("contact tolerance: expected 0 <= tol < resolution / 4 = ",
                    roadmap.frame().resolutionM() / 4.0, " m, got ", tol_m);
  }
}

bool SegmentChecker::blocked(const Voxel& voxel) const {
  const VoxelFrame& frame = roadmap_.frame();
  return !frame.inside(voxel) || roadmap_.isOccupied(frame.linearIndex(voxel));
}

bool SegmentChecker::segmentIsFree(const Vec3& a_world, const Vec3& b_world) const {
  const double res = roadmap_.frame().resolutionM();
  const Eigen::Array3d q0 = roadmap_.frame().toVoxelUnits(a_world).array();
  const Eigen::Array3d d = ((b_world - a_world) / res).array();
  const double tol = tol_m_ / res;
  if (!q0.allFinite() || !d.allFinite()) return false;
  const Eigen::Array3d q1 = q0 + d;
  const Eigen::Array3d dims = roadmap_.frame().dims().cast<double>().array();
  if ((q0 < -tol).any() || (q1 < -tol).any() || (q0 > dims + tol).any() || (q1 > dims + tol).any())
    return false;

  // A point is blocked when every voxel whose closed box, grown by tol, contains it is occupied
  // (or outside the map): at most two candidate indices per axis.
  const auto blockedAt = [&](const Eigen::Array3d& m) {
    int lo[3];
    int hi[3];
    for (int axis = 0; axis < 3; ++axis) {
      const double cell = std::floor(m[axis]);
      const double frac = m[axis] - cell;
      lo[axis] = static_cast<int>(cell) - (frac <= tol ? 1 : 0);
      hi[axis] = static_cast<int>(cell) + (frac >= 1.0 - tol ? 1 : 0);
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x)
          if (!blocked(Voxel{x, y, z})) return false;
    return true;
  };

  // Amanatides–Woo: next boundary plane per axis, as a plane index (no accumulated error).
  Eigen::Array3d next_plane;
  for (int axis = 0; axis < 3; ++axis) {
    next_plane[axis] = d[axis] > 0.0 ? std::floor(q0[axis]) + 1.0 : std::ceil(q0[axis]) - 1.0;
  }
  const auto t_max = [&](int axis) {
    return d[axis] == 0.0 ? std::numeric_limits<double>::infinity()
                          : (next_plane[axis] - q0[axis]) / d[axis];
  };
  double t_prev = 0.0;
  for (;;) {
    int axis_min = 0;
    double t_next = t_max(0);
    for (int axis = 1; axis < 3; ++axis) {
      const double t = t_max(axis);
      if (t < t_next) {
        t_next = t;
        axis_min = axis;
      }
    }
    const double t_end = std::min(t_next, 1.0);
    if (t_end > t_prev) {
      if (blockedAt(q0 + d * (0.5 * (t_prev + t_end)))) return false;
      t_prev = t_end;
    }
    if (t_next >= 1.0) break;
    next_plane[axis_min] += d[axis_min] > 0.0 ? 1.0 : -1.0;
  }
  return true;
}

}  // namespace voxroad
