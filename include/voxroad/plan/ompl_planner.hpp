/// @file
/// OMPL integration: the roadmap as an OMPL planner, and validity / motion checkers on the
/// roadmap's (inflated) voxel occupancy that OMPL's own planners can use.
///
/// The only voxroad header that includes OMPL. States are positions: either a 3D
/// ompl::base::RealVectorStateSpace, or the position part of an ompl::base::SE3StateSpace
/// (see statePosition; the rotation is ignored by the checkers, and RoadmapPlanner's path
/// states take the start's rotation, the last one the goal's). Typical use:
///
/// @code
///   auto roadmap = std::make_shared<voxroad::Roadmap>(voxroad::loadRoadmap("f.vrm"));
///   ompl::geometric::SimpleSetup ss(voxroad::makePositionSpace(*roadmap));
///   voxroad::setVoxelCheckers(ss.getSpaceInformation(), roadmap);
///   ss.setPlanner(std::make_shared<voxroad::RoadmapPlanner>(ss.getSpaceInformation(), roadmap));
///   ss.setStartAndGoalStates(start, goal);
///   ompl::base::PlannerStatus st = ss.solve(1.0);
/// @endcode
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/plan/segment_check.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// A 3D RealVectorStateSpace bounded by the roadmap's map box.
std::shared_ptr<ompl::base::RealVectorStateSpace> makePositionSpace(const Roadmap& roadmap);

/// Position of a state of a 3D RealVectorStateSpace or an SE3StateSpace.
/// @throws InputError for any other state space.
Vec3 statePosition(const ompl::base::StateSpace& space, const ompl::base::State* state);

/// Writes a position into a state of such a space (the rotation of an SE3 state is untouched).
/// @throws InputError for any other state space.
void setStatePosition(const ompl::base::StateSpace& space, const Vec3& p, ompl::base::State* state);

/// State validity: the state's position is free (SegmentChecker::pointIsFree on the roadmap's
/// inflated occupancy; the contact rule of segment_check.hpp). clearance() is the distance
/// transform (metres, centre of the state's voxel to the nearest occupied voxel centre, on
/// the inflated occupancy) — an approximation, not a bound.
class VoxelValidityChecker : public ompl::base::StateValidityChecker {
 public:
  /// @throws InputError if roadmap is null.
  VoxelValidityChecker(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const Roadmap> roadmap);
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  SegmentChecker checker_;
  std::vector<float> distance_m_;
};

/// Motion validity by the exact voxel traversal of SegmentChecker::segmentIsFree (no sampling
/// resolution: a motion is valid exactly when its straight segment touches no occupied
/// voxel's interior).
class VoxelMotionValidator : public ompl::base::MotionValidator {
 public:
  /// @throws InputError if roadmap is null.
  VoxelMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const Roadmap> roadmap);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// lastValid.second: the largest fraction (to 1e-9 of the motion, by bisection) whose prefix
  /// is free; lastValid.first (if not null) is set to that state.
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override;

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  SegmentChecker checker_;
};

/// Installs VoxelValidityChecker and VoxelMotionValidator on si (before setup()).
void setVoxelCheckers(const ompl::base::SpaceInformationPtr& si,
                      const std::shared_ptr<const Roadmap>& roadmap);

/// The roadmap query (roadmap_query.hpp) as an OMPL planner. Exact, optimizing (shortest path
/// through the chosen region sequence, within refine_tolerance), undirected, not
/// multithreaded, no approximate solutions. One start and one goal state (a GoalState, or a
/// GoalSampleableRegion whose first sample is used). The termination condition is polled
/// during the search and the refinement.
///
/// Statuses of solve(): EXACT_SOLUTION; INVALID_START (start outside the map, occupied, or not
/// covered); INVALID_GOAL (likewise); TIMEOUT; ABORT for a goal proven unreachable (different
/// graph components), with lastPlanStatus() == PlanStatus::kUnreachable and a
/// SolutionNonExistenceProof set on the problem definition; UNRECOGNIZED_GOAL_TYPE. The exact
/// reason is lastPlanStatus() / lastResult().message.
class RoadmapPlanner : public ompl::base::Planner {
 public:
  /// @throws InputError if roadmap is null or was loaded without its grids.
  RoadmapPlanner(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const Roadmap> roadmap);
  ~RoadmapPlanner() override;

  void setup() override;
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  /// Forgets the last query and result; keeps the roadmap.
  void clear() override;
  /// Forgets the start and goal of the last query (Planner::clearQuery); keeps the roadmap.
  void clearQuery() override;
  /// Vertices: every region's interior point (vertex i = region i, tag 0), then every edge's
  /// witness point (tag 1); edges: region u - witness(u, v) - region v, weighted by length.
  /// Each segment lies in one convex region, so every PlannerData edge is a valid motion.
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// Options of the query; time_limit_s is ignored (the termination condition rules).
  const PlannerOptions& options() const { return options_; }
  /// @throws InputError if the options are invalid.
  void setOptions(const PlannerOptions& options);

  void setAlternatives(int alternatives);
  int getAlternatives() const { return options_.alternatives; }
  void setHeuristicWeight(double weight);
  double getHeuristicWeight() const { return options_.heuristic_weight; }
  void setRefineTolerance(double tolerance_m);
  double getRefineTolerance() const { return options_.refine_tolerance_m; }
  void setRefineMaxSweeps(int sweeps);
  int getRefineMaxSweeps() const { return options_.refine_max_sweeps; }
  void setPullTransitions(bool pull);
  bool getPullTransitions() const { return options_.pull_transitions; }
  void setExactTransitionSearch(bool exact);
  bool getExactTransitionSearch() const { return options_.exact_transition_search; }
  void setChooseDirection(bool choose);
  bool getChooseDirection() const { return options_.choose_direction; }
  void setStraighten(bool straighten);
  bool getStraighten() const { return options_.straighten; }

  /// Status and details of the last solve() (PlanResult::message says why it failed).
  PlanStatus lastPlanStatus() const { return last_.status; }
  const PlanResult& lastResult() const { return last_; }

 private:
  /// Sets one field of the options, validated like setOptions.
  template <typename T>
  void setOption(T PlannerOptions::*field, T value) {
    PlannerOptions o = options_;
    o.*field = value;
    setOptions(o);
  }

  std::shared_ptr<const Roadmap> roadmap_;
  std::unique_ptr<RoadmapQuery> query_;
  PlannerOptions options_;
  PlanResult last_;
  /// States referenced by getPlannerData (PlannerData does not own them); freed with the
  /// planner or by clear().
  mutable std::vector<ompl::base::State*> data_states_;
  void freeDataStates() const;
};

}  // namespace voxroad
