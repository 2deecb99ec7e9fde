/// @file
/// Shortest-path queries through a roadmap's convex regions, without OMPL types.
///
/// A query locates the start and the goal, returns the straight segment when it lies in the
/// union of the regions, and otherwise runs A* over the region graph, from the end whose straight
/// view of the other is blocked sooner (one state per region; edge weight: the distance between
/// successive transition points, each an edge's witness pulled towards the straight line to the
/// search's target; heuristic: the Euclidean distance to the target), refines the chosen region
/// sequence to the shortest path with one waypoint in each consecutive intersection (a convex
/// problem, solved by block-coordinate descent with exact closed-form subproblems, runs of
/// collinear waypoints straightened in one step), shortcuts through regions that contain two path
/// points, and tries the search in the other direction and re-searches as alternatives
/// (docs/planning.md). Every path is re-checked by SegmentChecker, then straightened where that
/// exact check proves a shortcut free (unless PlannerOptions::straighten is off: the path then
/// stays in the union of its regions).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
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
  /// Further region sequences after the first (>= 0): the first is the search's in the other
  /// direction (region-level search only), the others re-search with every
  /// refined transition point so far as the edges' costs. Each costs about one more search.
  /// Default 0: alternatives rarely shorten the paths of the benchmark scenarios
  /// (docs/planning.md), except on short searches (short_search_expansions).
  int alternatives = 0;
  /// With alternatives = 0: when the first region search expanded at most this many regions,
  /// the search in the other direction is tried too, as alternatives = 1 would (>= 0; 0:
  /// never). A short search costs microseconds, and on open maps of regions side by side the
  /// two directions often find different sequences (docs/planning.md, "Contact edges").
  int short_search_expansions = 8;
  /// Weight w >= 1 on the A* heuristic (weighted A*): the search then settles for a region
  /// sequence whose search cost is within w of the best one's and expands far fewer regions
  /// on long queries. 1 = plain A*. Refinement removes most of the difference (default 1.05,
  /// chosen in docs/planning.md).
  double heuristic_weight = 1.05;
  /// Refinement stops when a full sweep over the waypoints shortens the path by less than this
  /// (metres, > 0). Each waypoint subproblem is solved exactly (closed-form candidates).
  double refine_tolerance_m = 1e-4;
  /// Upper bound on refinement sweeps per sequence (>= 1).
  int refine_max_sweeps = 100;
  /// false (default): A* with one state per region, entered at the transition point of the
  /// edge it was first reached through — fast (about the region count of states) but the
  /// witness path it finds is not always the shortest one. true: one state per (edge,
  /// direction), the exact shortest path through the transition points (about 2 x edges
  /// states, so much slower; docs/planning.md).
  bool exact_transition_search = false;
  /// Region-level search only. true (default): the transition point of an edge is the edge's
  /// witness moved towards the straight line from the region's entry point to the goal, as
  /// far as the intersection allows — the cost of a region sequence then follows the path
  /// refinement would find much more closely (docs/planning.md has the figures). false: the
  /// witness itself.
  bool pull_transitions = true;
  /// Region-level search only. true (default): the first search runs from the goal to the start
  /// when the straight segment between them, walked through the regions from the goal, leaves
  /// them sooner than walked from the start. A search floods the free space in front of
  /// obstacles near its target (low heuristic, long way round), so starting at the more
  /// obstructed end expands fewer regions (docs/planning.md). false: always from the start.
  bool choose_direction = true;
  /// true (default): the checked path is straightened where the exact voxel check
  /// (SegmentChecker) proves a shortcut free: straight from the start to the goal when that
  /// segment is free, otherwise each kept waypoint skips the following ones as long as the
  /// segment to the next is free. The path is then what a user would draw, but a straightened
  /// segment may leave the union of the regions (it touches occupied voxels' faces where the
  /// regions' chamfers do not): its entry in PlanResult::regions is a region holding both its ends,
  /// or -1. false: every segment stays in one region (for users of the regions, e.g. GCS).
  bool straighten = true;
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
  kStartNotCovered,   ///< the start is free but in no region and cannot be joined to one (or
                      ///< it lies outside the engine's height band)
  kGoalNotCovered,    ///< the goal is free but in no region and cannot be joined to one (or
                      ///< it lies outside the engine's height band)
  kUnreachable,       ///< no start region shares a graph component with a goal region (a
                      ///< proof), or no way inside the engine's height band
  kTimeout,           ///< the time limit (or the stop request) came before a path
  kValidationFailed,  ///< every candidate path failed the segment re-check (a bug; report it)
};
const char* toString(PlanStatus status);

/// Result of a query (like Ceres' Summary).
struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  /// Start, then one point per transition, then the goal (empty unless kSolved). When the start
  /// (goal) lies in no region but was joined to one by a free straight segment, the joining
  /// segment's end in that region (on the segment to its interior point, just inside the
  /// boundary, or the interior point itself) follows the start (precedes the goal) as an extra
  /// waypoint.
  std::vector<Vec3> waypoints;
  /// No two consecutive waypoints are equal, except: the start is the goal (two waypoints, or
  /// with straighten off, for an end in no region, out along the joining segment and back), or
  /// with straighten off one end is the point where the other end's joining segment enters its
  /// region (the path keeps one empty segment in that region, which corridors need).
  /// regions[i] contains the segment waypoints[i] -> waypoints[i + 1] (size waypoints - 1);
  /// -1 for a joining or straightened segment outside every region (checked by SegmentChecker
  /// only).
  std::vector<int> regions;
  /// The path inside the regions that the straightening (PlannerOptions::straighten) started
  /// from: every segment in its region of region_path_regions, but a joining one (-1). Equal to
  /// waypoints / regions without the straightening. corridorOfPlan takes its regions from it.
  std::vector<Vec3> region_path;
  std::vector<int> region_path_regions;
  double length_m = 0.0;              ///< length of the returned path
  double region_path_length_m = 0.0;  ///< length of region_path
  double unrefined_length_m = 0.0;    ///< first A* path through the witnesses, before refinement
  int sequences_tried = 0;            ///< region sequences refined (first one included)
  int refine_sweeps = 0;              ///< total refinement sweeps
  long long search_expansions = 0;    ///< states expanded by all A* searches
  double locate_ms = 0.0;             ///< locating the start and the goal
  double search_ms = 0.0;             ///< all A* searches
  double refine_ms = 0.0;             ///< all refinements
  double validate_ms = 0.0;           ///< segment re-checks
  double straighten_ms = 0.0;         ///< the straightening's segment checks
  double total_ms = 0.0;              ///< whole query
  std::string message;                ///< human-readable reason when not kSolved
};

/// Options of a RoadmapQuery engine, for all of its queries.
struct QueryEngineOptions {
  /// Keeps every path in the horizontal band z_lo <= z <= z_hi (world metres; 3D roadmaps
  /// only), e.g. a ground robot's height on an extruded floor plan, where the shortest path
  /// would dip towards the floor and back. Each region is cut to the band (two more rows); an
  /// edge is used when its two cut regions still meet (its witness moved into the band, or the
  /// Chebyshev centre of the cut intersection); the start and the goal must lie in the band.
  /// A search that finds no way inside the band reports kUnreachable. Unset (default): no band.
  std::optional<std::array<double, 2>> height_band_m;

  /// @throws InputError if the band is not finite or z_lo >= z_hi.
  void validate() const;
};

/// Reusable query engine on one roadmap: precomputes the adjacency of the region graph and
/// packs the polytopes once. Holds a reference to the roadmap, which must outlive it and stay
/// unchanged. Queries are const and may run concurrently; the engine keeps the search's arrays
/// (about 60 bytes per region) between queries, one set per query running at the same time.
class RoadmapQuery {
 public:
  /// @throws InputError if the roadmap was loaded without its grids, the options are invalid,
  /// or a height band is set on a 2D roadmap or misses the map's z range.
  explicit RoadmapQuery(const Roadmap& roadmap, const QueryEngineOptions& options = {});
  ~RoadmapQuery();
  RoadmapQuery(const RoadmapQuery&) = delete;
  RoadmapQuery& operator=(const RoadmapQuery&) = delete;

  /// Plans from start to goal (world metres). On a 2D roadmap (Roadmap::isPlanar) a start or
  /// goal whose z lies in the layer is taken at the layer's height (VoxelFrame::pointOnPlane),
  /// and so is every waypoint.
  /// @param should_stop optional extra stop request, polled like the time limit.
  /// @throws InputError if the options are invalid.
  [[nodiscard]] PlanResult plan(const Vec3& start, const Vec3& goal, const PlannerOptions& options,
                                const std::function<bool()>& should_stop = {}) const;

  const Roadmap& roadmap() const { return roadmap_; }
  const SegmentChecker& checker() const { return checker_; }
  const QueryEngineOptions& options() const { return options_; }

 private:
  struct Impl;
  const Roadmap& roadmap_;
  SegmentChecker checker_;
  QueryEngineOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// What is wrong with the start or the goal of a query that failed for it (kStartOutside to
/// kGoalNotCovered), naming the end `start_name` or `goal_name` and its point: "start (3, 6, 66)
/// is outside the map (0, 0, 0) - (50, 12, 12)". Empty for every other status.
std::string endFailureMessage(const Roadmap& roadmap, const PlanResult& result, const Vec3& start,
                              const Vec3& goal, const std::string& start_name = "start",
                              const std::string& goal_name = "goal");

/// One query without reuse (builds a RoadmapQuery).
/// @throws InputError if the options are invalid or the roadmap was loaded without its grids.
[[nodiscard]] PlanResult planPath(const Roadmap& roadmap, const Vec3& start, const Vec3& goal,
                                  const PlannerOptions& options = {});

}  // namespace voxroad
