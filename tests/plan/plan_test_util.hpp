// Brute-force references shared by the planning tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "roadmap/roadmap_test_util.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::test {

/// Reference contact rule: p is blocked when every voxel whose closed box grown by tol contains
/// p is occupied or outside the map (looks at the 27 voxels around p's voxel).
/// A roadmap of the map alone (no regions): enough for the segment and point checks.
inline Roadmap mapOnlyRoadmap(const OccupancyGrid& grid) {
  return assembleRoadmap(grid);
}

inline bool bruteBlocked(const Roadmap& rm, const Vec3& p, double tol) {
  const double res = rm.frame().resolutionM();
  const Vec3 q = (p - rm.frame().cornerM()) / res;
  const Eigen::Vector3i base = q.array().floor().cast<int>();
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Eigen::Vector3i v = base + Eigen::Vector3i(dx, dy, dz);
        const Vec3 lo = rm.frame().cornerM() + res * v.cast<double>() - Vec3::Constant(tol);
        const Vec3 hi =
            rm.frame().cornerM() + res * (v.cast<double>() + Vec3::Ones()) + Vec3::Constant(tol);
        if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
        bool inside = true;
        for (int axis = 0; axis < 3; ++axis)
          inside = inside && v[axis] >= 0 && v[axis] < rm.frame().dims()[axis];
        if (!inside) continue;
        const std::size_t linear =
            static_cast<std::size_t>(v.x()) +
            static_cast<std::size_t>(rm.frame().dims().x()) *
                (static_cast<std::size_t>(v.y()) +
                 static_cast<std::size_t>(rm.frame().dims().y()) * static_cast<std::size_t>(v.z()));
        if (!rm.isOccupied(linear)) return false;
      }
  return true;
}

/// Reference segment check: cuts a -> b at every grid-plane crossing (computed for every plane
/// of the map, then sorted) and tests each piece's midpoint with bruteBlocked.
inline bool bruteSegmentIsFree(const Roadmap& rm, const Vec3& a, const Vec3& b, double tol) {
  const double res = rm.frame().resolutionM();
  std::vector<double> ts = {0.0, 1.0};
  for (int axis = 0; axis < 3; ++axis) {
    if (a[axis] == b[axis]) continue;
    for (int k = -1; k <= rm.frame().dims()[axis] + 1; ++k) {
      const double plane = rm.frame().cornerM()[axis] + res * k;
      const double t = (plane - a[axis]) / (b[axis] - a[axis]);
      if (t > 0.0 && t < 1.0) ts.push_back(t);
    }
  }
  std::sort(ts.begin(), ts.end());
  if (bruteBlocked(rm, a, tol) || bruteBlocked(rm, b, tol)) return false;
  for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
    if (bruteBlocked(rm, a + (b - a) * (0.5 * (ts[i] + ts[i + 1])), tol)) return false;
  }
  return true;
}

/// Dense sampling: true if some sample of a -> b (step <= step_m) lies more than `depth`
/// inside an occupied voxel (a sufficient test for a collision).
inline bool sampledSegmentHits(const Roadmap& rm, const Vec3& a, const Vec3& b, double step_m,
                               double depth) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = a + (b - a) * (static_cast<double>(i) / n);
    const Vec3 q = (p - rm.frame().cornerM()) / rm.frame().resolutionM();
    bool inside_map = true;
    for (int axis = 0; axis < 3; ++axis)
      inside_map = inside_map && q[axis] >= 0.0 && q[axis] < rm.frame().dims()[axis];
    if (!inside_map) continue;
    if (!rm.isOccupiedAt(p)) continue;
    const Vec3 f = q - q.array().floor().matrix();
    const double margin = std::min(f.minCoeff(), (Vec3::Ones() - f).minCoeff());
    if (margin * rm.frame().resolutionM() > depth) return true;
  }
  return false;
}

/// Expects every segment of a path to be free, by the exact brute force and by sampling.
inline void expectPathFree(const Roadmap& rm, const std::vector<Vec3>& path) {
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    EXPECT_TRUE(bruteSegmentIsFree(rm, path[k], path[k + 1], 1e-9)) << "segment " << k;
    EXPECT_FALSE(
        sampledSegmentHits(rm, path[k], path[k + 1], 0.01 * rm.frame().resolutionM(), 1e-7))
        << "segment " << k;
  }
}

/// Random free voxel centre of a roadmap's occupancy.
inline Vec3 randomFreeCentre(const Roadmap& rm, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, rm.frame().voxelCount() - 1);
  for (;;) {
    const std::size_t i = pick(rng);
    if (rm.isOccupied(i)) continue;
    const auto nx = static_cast<std::size_t>(rm.frame().dims().x());
    const auto ny = static_cast<std::size_t>(rm.frame().dims().y());
    const Vec3 v(static_cast<double>(i % nx), static_cast<double>((i / nx) % ny),
                 static_cast<double>(i / (nx * ny)));
    return rm.frame().cornerM() + rm.frame().resolutionM() * (v + Vec3::Constant(0.5));
  }
}

}  // namespace voxroad::test
