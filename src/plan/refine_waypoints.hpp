// Internal: the refinement step of RoadmapQuery on its own, for tests against brute force.
#pragma once

#include <vector>

#include "voxroad/decomp/region.hpp"
#include "voxroad/plan/roadmap_query.hpp"

namespace voxroad {

/// Shortens the path start -> waypoints -> goal through `sequence` (region ids into `regions`),
/// with waypoint k kept in the intersection of regions sequence[k] and sequence[k + 1] (the
/// refinement's problem). `waypoints` (size sequence.size() - 1): in a feasible start, out the
/// refined points.
/// @returns the number of sweeps run.
int refineWaypoints(const std::vector<Region>& regions, const std::vector<int>& sequence,
                    const Vec3& start, const Vec3& goal, std::vector<Vec3>& waypoints,
                    const PlannerOptions& options);

}  // namespace voxroad
