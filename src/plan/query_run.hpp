// Internal: one query of a RoadmapQuery, from the located ends to the validated path
// (docs/planning.md). run() is the orchestrator; the region searches (region_search.cpp), the
// straight walk and the shortcuts (straight_paths.cpp) and the refinement (refinement.cpp) are
// its units.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "plan/query_ends.hpp"
#include "plan/query_engine.hpp"
#include "plan/refinement.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/plan/segment_check.hpp"

namespace voxroad {

/// One region sequence with its transition points and the end points it uses.
struct Candidate {
  std::vector<int> sequence;
  std::vector<int> edges;
  std::vector<Vec3> points;  ///< one per edge
  std::size_t start_index = 0;
  std::size_t goal_index = 0;
};

class QueryRun {
 public:
  QueryRun(QueryEngine& engine, const Roadmap& roadmap, const SegmentChecker& checker,
           const Vec3& start, const Vec3& goal, const PlannerOptions& options,
           const std::function<bool()>& should_stop);
  QueryRun(const QueryRun&) = delete;
  QueryRun& operator=(const QueryRun&) = delete;

  /// The whole query: locate the ends, test reachability, the straight segment, the search,
  /// refinement, shortcuts and alternatives, then validation.
  PlanResult run();

 private:
  // ---- query_run.cpp: results and lengths
  PlanResult fail(PlanStatus status, const std::string& message);
  /// With a height band: the failure of an end outside it, else none.
  std::optional<PlanResult> endOutsideBand();
  /// With a height band: the ends keep only their regions whose points lie in the band; the
  /// failure of an end joined to no region inside it, else none.
  std::optional<PlanResult> keepEndsInBand();
  /// p's height lies in the band (to kGeometryTolerance).
  bool inBand(const Vec3& p) const;
  /// "z in [lo, hi] m".
  std::string bandText() const;
  PlanResult finish();
  /// Fills result_.waypoints / regions from `c` (no two consecutive waypoints equal) and
  /// re-checks every segment.
  bool assemble(const Candidate& c);
  /// Joining segments' lengths (zero for an end inside its regions).
  double startOffset(std::size_t i) const { return (start_ - s_.points[i]).norm(); }
  double goalOffset(std::size_t i) const { return (goal_ - g_.points[i]).norm(); }
  /// Admissible and consistent (times heuristic_weight): every path ends at the goal.
  double heuristic(const Vec3& x) const { return weight_ * (x - goal_).norm(); }
  double totalLength(const Candidate& c) const;
  /// Sets up index_in_s / index_in_g and sizes the region search's arrays.
  void prepareWorkspace();
  /// Refinement and shortcuts of `c` (one round).
  void refineCandidate(Candidate& c);

  // ---- region_search.cpp: the searches over the region graph
  const Vec3& transitionOf(int e) const;
  void overrideTransition(int e, const Vec3& point) { overrides_[e] = point; }
  Vec3 pulledTransition(const QueryEngine::Arc& arc, int from, const Vec3& here,
                        const Vec3& target) const;
  int regionOf(std::size_t state) const;
  const Vec3& pointOf(std::size_t state) const;
  /// A* over transition states (exact_transition_search).
  bool searchEdges(Candidate& out);
  /// Region-level A* (the default), from the goal's regions when `backward`.
  bool searchRegions(Candidate& out, bool backward);
  bool searchChosen(Candidate& out) {
    return options_.exact_transition_search ? searchEdges(out)
                                            : searchRegions(out, first_backward_);
  }

  // ---- straight_paths.cpp: the straight segment and the shortcuts
  double walkStraight(const std::vector<int>& first, const Vec3& a, const Vec3& b,
                      std::vector<int>& sequence, std::vector<Vec3>& exits) const;
  bool straightCandidate(Candidate& out);
  bool shortcut(Candidate& c) const;
  /// PlannerOptions::straighten on the checked result_.
  void straighten();
  /// A region of result_.regions[i, j) holding waypoints i and j, or -1.
  int regionHolding(std::size_t i, std::size_t j) const;

  QueryEngine& engine_;
  const Roadmap& roadmap_;
  const SegmentChecker& checker_;
  const Vec3 start_;
  const Vec3 goal_;
  const PlannerOptions& options_;
  const Clock::time_point t0_;
  StopRule stop_;
  const double tol_;
  const double weight_;
  PlanResult result_;
  QueryEnd s_;
  QueryEnd g_;
  std::optional<QueryEngine::Lease> lease_;
  QueryEngine::Workspace* ws_ = nullptr;
  /// Transition point of each edge: its witness, or the refined waypoint of an earlier
  /// sequence (alternatives), kept here (a few dozen edges: no per-edge array to clear).
  std::unordered_map<int, Vec3> overrides_;
  // The transition-state search: state 2e + 0 enters ends[e].second through edge e, 2e + 1
  // enters ends[e].first; state 2E + i is start region i; state 2E + S is the goal.
  std::size_t edge_count_ = 0;
  std::size_t first_start_ = 0;
  std::size_t goal_state_ = 0;
  std::vector<double> edge_cost_;
  std::vector<std::size_t> edge_parent_;
  std::vector<char> edge_closed_;
  std::size_t region_count_ = 0;
  bool first_backward_ = false;  ///< the region-level search of round 0 runs from the goal
  double forward_reach_ = 0.0;   ///< how far the straight walk from the start got (0..1)
};

}  // namespace voxroad
