// Internal: the first step of a roadmap query, where its start and goal enter the regions.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/plan/segment_check.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// A located query end: the regions containing it, or, when it lies in none, the regions it
/// is joined to by a free straight segment.
struct QueryEnd {
  PlanStatus status = PlanStatus::kSolved;
  std::vector<int> regions;
  /// Per region: where the path enters (start) or leaves (goal) it: the end itself, or the
  /// joining segment's end on the region's boundary.
  std::vector<Vec3> points;
  bool joined = false;  ///< the end lies in no region; points are joined to it
};

/// `polytope` cut to the height band z in [band[0], band[1]] (two more rows).
inline HPolytope cutToBand(HPolytope polytope, const std::array<double, 2>& band) {
  polytope.addHalfspace(Vec3(0, 0, 1), band[1]);
  polytope.addHalfspace(Vec3(0, 0, -1), -band[0]);
  return polytope;
}

/// First point of the segment p -> c (c inside `poly`) that lies in `poly`, nudged a
/// millionth of the segment inside; c when the clip is degenerate.
Vec3 entryPoint(const HPolytope& poly, const Vec3& p, const Vec3& c);

/// Locates one end p of a query. Outside the map or in an occupied voxel: that status. In
/// regions (`locate(p)`, the ids of the polytopes containing p): those. Free but in none: joined
/// to every region of its voxel's convex grids whose boundary (or interior point) it sees by a
/// free straight segment; kStartNotCovered / kGoalNotCovered when there is none. With a height
/// band (`band`, or null) the joins aim at the regions cut to the band: at the interior point
/// moved into the band when the cut region holds it, else at the cut region's Chebyshev centre.
template <class Locate>
QueryEnd locateQueryEnd(const Roadmap& roadmap, const SegmentChecker& checker, const Locate& locate,
                        const Vec3& p, bool is_start, const std::array<double, 2>* band = nullptr) {
  QueryEnd end;
  const std::optional<std::size_t> voxel = roadmap.frame().linearAt(p);
  if (!voxel) {
    end.status = is_start ? PlanStatus::kStartOutside : PlanStatus::kGoalOutside;
    return end;
  }
  if (!checker.pointIsFree(p)) {
    end.status = is_start ? PlanStatus::kStartOccupied : PlanStatus::kGoalOccupied;
    return end;
  }
  end.regions = locate(p);
  if (!end.regions.empty()) {
    end.points.assign(end.regions.size(), p);
    return end;
  }
  for (const int r : roadmap.regionsHolding(*voxel)) {
    const Region& region = roadmap.regions()[static_cast<std::size_t>(r)];
    HPolytope cut;
    Vec3 inner = region.interior_point_m;
    if (band) {
      cut = cutToBand(region.polytope, *band);
      // A region that misses the band, or meets it in a face only, has no edge in it either.
      const ChebyshevBall ball = cut.chebyshevCentre();
      if (ball.radius_m <= kGeometryTolerance) continue;
      inner.z() = std::clamp(inner.z(), (*band)[0], (*band)[1]);
      if (!cut.contains(inner)) inner = ball.centre;
    }
    const HPolytope& target = band ? cut : region.polytope;
    for (const Vec3& c : {entryPoint(target, p, inner), inner}) {
      if (checker.segmentIsFree(p, c)) {
        end.regions.push_back(r);
        end.points.push_back(c);
        break;
      }
    }
  }
  end.joined = true;
  if (end.regions.empty())
    end.status = is_start ? PlanStatus::kStartNotCovered : PlanStatus::kGoalNotCovered;
  return end;
}

/// True if a region of the start and a region of the goal share a graph component. Exact: the
/// graph is connected exactly where the covered free space is.
bool endsShareComponent(const Roadmap& roadmap, const QueryEnd& start, const QueryEnd& goal);

}  // namespace voxroad
