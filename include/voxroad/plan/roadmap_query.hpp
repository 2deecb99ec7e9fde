/// @file
/// Shortest-path queries through a roadmap's convex regions, without OMPL types.
///
/// A query locates the start and the goal, runs A* over the region graph (edge weight: the
/// distance between successive transition points start -> witness -> ... -> goal; heuristic:
/// the Euclidean distance to the goal, admissible and consistent), then
/// refines the chosen region sequence to the shortest path with one waypoint in each
/// consecutive intersection (a convex problem, solved by block-coordinate descent with exact
/// cutting-plane subproblems, docs/planning.md), and finally re-searches with the refined
/// transition points as edge costs to try a few alternative sequences. Every returned path
/// stays in the union of its regions and is re-checked by SegmentChecker.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "voxroad/plan/segment_check.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Options of a roadmap query.
struct PlannerOptions {
  /// Wall-clock budget of one query (seconds, > 0). When it runs out before A* finds a
  /// sequence the query reports kTimeout; once a path exists, refinement and alternatives stop
  /// early and the best path so far is returned.
  double time_limit_s = 1.0;
  /// Re-searches with refined transition points after the first refined path (>= 0).
  int alternatives = 3;
  /// Refinement stops when a full sweep over the waypoints shortens the path by less than this
  /// (metres, > 0). Each waypoint subproblem is solved to a certified gap of a tenth of it.
  double refine_tolerance_m = 1e-6;
  /// Upper bound on refinement sweeps per sequence (>= 1).
  int refine_max_sweeps = 100;
  /// Upper bound on cutting-plane iterations per waypoint subproblem (>= 1).
  int subproblem_max_iterations = 60;
  /// false (default): A* with one state per region, entered at the transition point of the
  /// edge it was first reached through — fast (about the region count of states) but the
  /// witness path it finds is not always the shortest one. true: one state per (edge,
  /// direction), the exact shortest path through the transition points (about 2 x edges
  /// states; roughly 10-100 times slower on the forest roadmap).
  bool exact_transition_search = false;
  /// Tolerance (metres) for "a point lies in a region's polytope" when locating the start and
  /// the goal (>= 0, below a quarter voxel).
  double locate_tolerance_m = kGeometryTolerance;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// Outcome of a query.
enum class PlanStatus {
  kSolved,            ///< a path was found and validated
  kStartOutside,      ///< the start is outside the map
  kGoalOutside,       ///< the goal is outside the map
  kStartOccupied,     ///< the start is in an occupied (inflated) voxel
  kGoalOccupied,      ///< the goal is in an occupied (inflated) voxel
  kStartNotCovered,   ///< the start is free but in no region and cannot be joined to one
  kGoalNotCovered,    ///< the goal is free but in no region and cannot be joined to one
  kUnreachable,       ///< no start region shares a graph component with a goal region (proof)
  kTimeout,           ///< the time limit (or the stop request) came before a path
  kValidationFailed,  ///< every candidate path failed the segment re-check (a bug; report it)
};
const char* toString(PlanStatus status);

/// Result of a query (like Ceres' Summary).
struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  /// Start, then one point per transition, then the goal (empty unless kSolved). When the start
  /// (goal) lies in no region but was joined to one by a free straight segment, the region's
  /// interior point follows the start (precedes the goal) as an extra waypoint.
  std::vector<Vec3> waypoints;
  /// regions[i] contains the segment waypoints[i] -> waypoints[i + 1] (size waypoints - 1);
  /// -1 for a joining segment outside every region (checked by SegmentChecker only).
  std::vector<int> regions;
  double length_m = 0.0;            ///< length of the returned path
  double unrefined_length_m = 0.0;  ///< first A* path through the witnesses, before refinement
  int sequences_tried = 0;          ///< region sequences refined (first one included)
  int refine_sweeps = 0;            ///< total refinement sweeps
  double locate_ms = 0.0;           ///< locating the start and the goal
  double search_ms = 0.0;           ///< all A* searches
  double refine_ms = 0.0;           ///< all refinements
  double validate_ms = 0.0;         ///< segment re-checks
  double total_ms = 0.0;            ///< whole query
  std::string message;              ///< human-readable reason when not kSolved
};

/// Reusable query engine on one roadmap: precomputes the adjacency of the region graph once.
/// Holds a reference to the roadmap, which must outlive it and stay unchanged. Queries are
/// const and may run concurrently.
class RoadmapQuery {
 public:
  /// @throws InputError if the roadmap's index is not current (rebuildIndex()).
  explicit RoadmapQuery(const Roadmap& roadmap);
  ~RoadmapQuery();
  RoadmapQuery(const RoadmapQuery&) = delete;
  RoadmapQuery& operator=(const RoadmapQuery&) = delete;

  /// Plans from start to goal (world metres).
  /// @param should_stop optional extra stop request, polled like the time limit.
  /// @throws InputError if the options are invalid.
  PlanResult plan(const Vec3& start, const Vec3& goal, const PlannerOptions& options,
                  const std::function<bool()>& should_stop = {}) const;

  const Roadmap& roadmap() const { return roadmap_; }
  const SegmentChecker& checker() const { return checker_; }

 private:
  struct Impl;
  const Roadmap& roadmap_;
  SegmentChecker checker_;
  std::unique_ptr<Impl> impl_;
};

/// One query without reuse (builds a RoadmapQuery).
/// @throws InputError if the options are invalid or the roadmap's index is not current.
PlanResult planPath(const Roadmap& roadmap, const Vec3& start, const Vec3& goal,
                    const PlannerOptions& options = {});

/// Length of the shortest path through `sequence` with waypoint k in the intersection of
/// regions k and k + 1 (the refinement's problem), written into `waypoints` (size
/// sequence.size() - 1, in: a feasible start, out: the refined points). Exposed for tests.
/// @returns the number of sweeps run.
int refineWaypoints(const Roadmap& roadmap, const std::vector<int>& sequence, const Vec3& start,
                    const Vec3& goal, std::vector<Vec3>& waypoints, const PlannerOptions& options);

}  // namespace voxroad
