#include "clearance/clearance_check.hpp"

#include <CGAL/Gmpzf.h>
#include <CGAL/Homogeneous.h>
#include <CGAL/Polytope_distance_d.h>
#include <CGAL/Polytope_distance_d_traits_3.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace voxroad::test {
namespace {

using ExactKernel = CGAL::Homogeneous<double>;
using ExactTraits = CGAL::Polytope_distance_d_traits_3<ExactKernel, CGAL::Gmpzf, double>;
using ExactDistance = CGAL::Polytope_distance_d<ExactTraits>;

constexpr double kInf = std::numeric_limits<double>::infinity();

double pointBoxDistance(const Vec3& p, const AlignedBox& box) {
  const Vec3 gap = (box.lo - p).cwiseMax(p - box.hi).cwiseMax(0.0);
  return gap.norm();
}

double boxBoxDistance(const AlignedBox& a, const AlignedBox& b) {
  const Vec3 gap = (b.lo - a.hi).cwiseMax(a.lo - b.hi).cwiseMax(0.0);
  return gap.norm();
}

AlignedBox boundsOf(const std::vector<Vec3>& points) {
  AlignedBox box{Vec3::Constant(kInf), Vec3::Constant(-kInf)};
  for (const Vec3& p : points) {
    box.lo = box.lo.cwiseMin(p);
    box.hi = box.hi.cwiseMax(p);
  }
  return box;
}

/// A polytope as the check sees it: its rows, its brute-force vertices and their bounds.
struct CheckedPolytope {
  const HPolytope* rows = nullptr;
  std::vector<Vec3> vertices;
  AlignedBox bounds;
};

/// Distance between the polytope and `box`: exact when it is below `limit`, otherwise some
/// value >= limit. `exact_calls` counts the pairs that needed the exact computation.
double distanceBelow(const CheckedPolytope& p, const AlignedBox& box, double limit,
                     std::size_t& exact_calls) {
  double lower = boxBoxDistance(p.bounds, box);
  if (lower >= limit) return lower;
  const Vec3 centre = 0.5 * (box.lo + box.hi), half = 0.5 * (box.hi - box.lo);
  const HPolytope& h = *p.rows;
  for (int i = 0; i < h.rows(); ++i) {
    const Vec3 n = h.A().row(i).transpose();
    lower = std::max(lower, n.dot(centre) - n.cwiseAbs().dot(half) - h.b()[i]);
  }
  if (lower >= limit) return lower;
  double upper = kInf;
  for (const Vec3& v : p.vertices)
    upper = std::min(upper, pointBoxDistance(v, box));
  if (upper - std::max(lower, 0.0) <= 1e-12) return upper;
  ++exact_calls;
  return exactHullBoxDistance(p.vertices, box);
}

/// The voxel index range [lo, hi] of `map` that meets the world box, or false if none.
bool voxelRange(const OccupancyGrid& map, const AlignedBox& box, Voxel& lo, Voxel& hi) {
  const Vec3 a = ((box.lo - map.cornerM()) / map.resolutionM()).array().floor();
  const Vec3 b = ((box.hi - map.cornerM()) / map.resolutionM()).array().floor();
  const Vec3i dims = map.dims();
  int l[3], u[3];
  for (int k = 0; k < 3; ++k) {
    l[k] = static_cast<int>(std::max(0.0, a[k]));
    u[k] = static_cast<int>(std::min(static_cast<double>(dims[k] - 1), b[k]));
    if (l[k] > u[k]) return false;
  }
  lo = {l[0], l[1], l[2]};
  hi = {u[0], u[1], u[2]};
  return true;
}

template <typename Visit>
void forOccupiedIn(const OccupancyGrid& map, const AlignedBox& box, Visit visit) {
  Voxel lo, hi;
  if (!voxelRange(map, box, lo, hi)) return;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x)
        if (map.isOccupied({x, y, z})) visit(voxelWorldBox(map, Voxel{x, y, z}));
}

class Checker {
 public:
  Checker(const OccupancyGrid& map, const RobotBody& body, double cap_m)
      : map_(map), body_(body), cap_m_(cap_m), axes_(map.frame().isPlanar() ? 2 : 3) {
    report_.min_clearance_m = cap_m;
  }

  void check(int id, const HPolytope& polytope) {
    CheckedPolytope p{&polytope, bruteForceVertices(polytope), {}};
    if (p.vertices.empty()) return;
    p.bounds = boundsOf(p.vertices);
    switch (body_.shape) {
      case RobotShape::kPoint:
        return;
      case RobotShape::kSphere:
        return checkSphere(id, p);
      case RobotShape::kBox:
        return checkBox(id, p);
      case RobotShape::kCylinder:
        // On a 2D map a cylinder is its footprint, the disc of a sphere.
        return axes_ == 2 ? checkSphere(id, p) : checkCylinder(id, p);
    }
  }

  const ClearanceReport& report() const { return report_; }

 private:
  // Pairs closer than `needed` break the contract; the minimum is tracked up to the cap.
  double limit(double needed) const {
    return std::max(needed, std::min(report_.min_clearance_m, cap_m_));
  }

  void record(int id, double value, double needed) {
    ++report_.pairs_checked;
    if (value < needed) ++report_.violations;
    if (value < report_.min_clearance_m) {
      report_.min_clearance_m = value;
      report_.worst_region = id;
    }
  }

  AlignedBox grown(const AlignedBox& box, const Vec3& by) const {
    return {box.lo - by, box.hi + by};
  }

  // The distance from the polytope to the outside of the map is attained at a vertex.
  double outsideDistanceXY(const std::vector<Vec3>& vertices, int axes) const {
    const Vec3 lo = map_.cornerM(), hi = map_.maxCornerM();
    double d = kInf;
    for (const Vec3& v : vertices)
      for (int k = 0; k < axes; ++k)
        d = std::min({d, v[k] - lo[k], hi[k] - v[k]});
    return d;
  }

  // On a 2D map the polytope and the obstacles span the same layer, so their distance is the
  // distance in x-y, and only x and y have an outside.
  void checkSphere(int id, const CheckedPolytope& p) {
    const double needed = body_.radius_m - kClearanceCheckTolM;
    record(id, outsideDistanceXY(p.vertices, axes_), needed);
    const AlignedBox reach = grown(p.bounds, Vec3::Constant(std::max(cap_m_, needed)));
    forOccupiedIn(map_, reach, [&](const AlignedBox& obstacle) {
      record(id, distanceBelow(p, obstacle, limit(needed), report_.exact_calls), needed);
    });
  }

  // The box body at p overlaps an obstacle's interior exactly when p is inside the obstacle
  // grown by the half-extents: the polytope must keep a positive distance from the obstacle
  // grown by (half-extents - tolerance).
  void checkBox(int id, const CheckedPolytope& p) {
    Vec3 h = body_.half_extents_m - Vec3::Constant(kClearanceCheckTolM);
    if (axes_ == 2) h.z() = 0.0;  // the footprint
    const Vec3 lo = map_.cornerM(), hi = map_.maxCornerM();
    double outside = kInf;
    for (const Vec3& v : p.vertices)
      for (int k = 0; k < axes_; ++k)
        outside = std::min({outside, v[k] - lo[k] - h[k], hi[k] - v[k] - h[k]});
    record(id, outside, 0.0);
    const AlignedBox reach = grown(p.bounds, h + Vec3::Constant(cap_m_));
    forOccupiedIn(map_, reach, [&](const AlignedBox& obstacle) {
      const double d = distanceBelow(p, grown(obstacle, h), limit(1e-12), report_.exact_calls);
      record(id, d, 1e-12);
    });
  }

  // The cylinder standing at p spans [p_z, p_z + height]: it meets an obstacle's interior
  // when p_z is in (lo_z - height, hi_z) and p is within the radius of the obstacle in x-y.
  // So the polytope cut to that z range must keep the radius from the obstacle's column.
  void checkCylinder(int id, const CheckedPolytope& p) {
    const double needed = body_.radius_m - kClearanceCheckTolM;
    const double height = body_.height_m - kClearanceCheckTolM;
    record(id, outsideDistanceXY(p.vertices, 2), needed);
    double top = kInf;
    for (const Vec3& v : p.vertices)
      top = std::min(top, map_.maxCornerM().z() - (v.z() + height));
    record(id, top >= 0.0 ? kInf : -1.0, 0.0);
    AlignedBox reach = grown(p.bounds, Vec3(1, 1, 0) * std::max(cap_m_, needed));
    reach.hi.z() += height;
    forOccupiedIn(map_, reach, [&](const AlignedBox& obstacle) {
      HPolytope cut = *p.rows;
      cut.addHalfspace(Vec3::UnitZ(), obstacle.hi.z() - kClearanceCheckTolM);
      cut.addHalfspace(-Vec3::UnitZ(), -(obstacle.lo.z() - height + kClearanceCheckTolM));
      CheckedPolytope q{&cut, bruteForceVertices(cut), {}};
      if (q.vertices.empty()) return;
      q.bounds = boundsOf(q.vertices);
      AlignedBox column = obstacle;
      column.lo.z() = std::min(column.lo.z(), q.bounds.lo.z()) - 1.0;
      column.hi.z() = std::max(column.hi.z(), q.bounds.hi.z()) + 1.0;
      record(id, distanceBelow(q, column, limit(needed), report_.exact_calls), needed);
    });
  }

  const OccupancyGrid& map_;
  const RobotBody& body_;
  double cap_m_;
  int axes_;  // 2 on a 2D map
  ClearanceReport report_;
};

}  // namespace

std::vector<Vec3> bruteForceVertices(const HPolytope& polytope, double tol) {
  std::vector<Vec3> out;
  const int m = polytope.rows();
  const auto& A = polytope.A();
  const auto& b = polytope.b();
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      for (int k = j + 1; k < m; ++k) {
        Eigen::Matrix3d M;
        M.row(0) = A.row(i);
        M.row(1) = A.row(j);
        M.row(2) = A.row(k);
        const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
        if (lu.rank() < 3) continue;
        const Vec3 v = lu.solve(Vec3(b[i], b[j], b[k]));
        if (((A * v - b).array() <= tol).all()) out.push_back(v);
      }
  return out;
}

double exactHullBoxDistance(const std::vector<Vec3>& points, const AlignedBox& box) {
  std::vector<ExactKernel::Point_3> p, q;
  p.reserve(points.size());
  for (const Vec3& v : points)
    p.emplace_back(v.x(), v.y(), v.z());
  for (int c = 0; c < 8; ++c) {
    q.emplace_back((c & 1) ? box.hi.x() : box.lo.x(), (c & 2) ? box.hi.y() : box.lo.y(),
                   (c & 4) ? box.hi.z() : box.lo.z());
  }
  const ExactDistance distance(p.begin(), p.end(), q.begin(), q.end());
  return std::sqrt(CGAL::to_double(distance.squared_distance_numerator()) /
                   CGAL::to_double(distance.squared_distance_denominator()));
}

ClearanceReport checkClearance(const std::vector<Region>& regions, const OccupancyGrid& map,
                               const RobotBody& body, double cap_m) {
  if (cap_m < 0.0) {
    cap_m = std::max({body.radius_m, body.half_extents_m.maxCoeff(), 0.0}) + map.resolutionM();
  }
  Checker checker(map, body, cap_m);
  for (std::size_t id = 0; id < regions.size(); ++id)
    checker.check(static_cast<int>(id), regions[id].polytope);
  return checker.report();
}

}  // namespace voxroad::test
