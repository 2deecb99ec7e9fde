/// @file
/// The part of a roadmap that one query needs, for a graph-of-convex-sets solver: the regions
/// of a planned path, their neighbours up to k hops away in the region graph, and the graph's
/// edges among them, renumbered. A full roadmap of a building (thousands of regions, tens of
/// thousands of edges) is far beyond what GCS solves; a corridor is tens of regions.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// A subgraph of a roadmap's region graph. Local index i (0 <= i < regions.size()) stands for
/// roadmap region regions[i]; everything else is in local indices.
struct RegionCorridor {
  /// Roadmap region ids, ascending.
  std::vector<int> regions;
  /// hops[i]: graph distance of regions[i] from the nearest path region (0 for a path region).
  std::vector<int> hops;
  /// Every roadmap edge whose two ends are both in the corridor, once, as (u, v) with u < v,
  /// sorted. GCS solvers that take directed edges need each one both ways (directedEdges).
  std::vector<std::array<int, 2>> edges;
  /// Corridor regions whose polytope contains start_m (goal_m): where a GCS source (target)
  /// point connects. Empty when no end point was given.
  std::vector<int> start_regions;
  std::vector<int> goal_regions;
  /// The points start_regions and goal_regions hold. For corridorOfPlan: the path's start and
  /// goal, or, for an end that lies in no region and was joined to one by a straight free
  /// segment (PlanResult::region_path_regions -1 there), that segment's end inside the region, the
  /// second (second to last) point of PlanResult::region_path.
  Vec3 start_m = Vec3::Zero();
  Vec3 goal_m = Vec3::Zero();

  /// `edges` in both directions, sorted by (from, to): 2 * edges.size() pairs.
  std::vector<std::array<int, 2>> directedEdges() const;
  /// The local index of roadmap region `region`, or -1 if it is not in the corridor.
  int localIndexOf(int region) const;
};

/// The regions of `path_regions` (roadmap ids; -1 entries, the joining segments of a
/// PlanResult, are skipped; repeats are fine) and every region within `hops` graph hops of one,
/// with the edges among them. `start_m` and `goal_m`, when given, fill start_regions and
/// goal_regions (polytope containment within `tol_m`).
/// @throws InputError if hops < 0 or a region id is out of range.
[[nodiscard]] RegionCorridor corridorAround(const Roadmap& roadmap,
                                            const std::vector<int>& path_regions, int hops,
                                            const Vec3* start_m = nullptr,
                                            const Vec3* goal_m = nullptr,
                                            double tol_m = kGeometryTolerance);

/// The corridor of a solved plan: corridorAround(result.region_path_regions) with the first and
/// last points of result.region_path that lie in a region of the path as start and goal (see
/// RegionCorridor::start_m).
/// @throws InputError if the result is not kSolved, or as corridorAround.
[[nodiscard]] RegionCorridor corridorOfPlan(const Roadmap& roadmap, const PlanResult& result,
                                            int hops);

}  // namespace voxroad
