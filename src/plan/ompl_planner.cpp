#include "voxroad/plan/ompl_planner.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SolutionNonExistenceProof.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <cmath>

#include "voxroad/error.hpp"
#include "voxroad/grid/distance_transform.hpp"

namespace voxroad {

namespace ob = ompl::base;

namespace {

const Roadmap& requireRoadmap(const std::shared_ptr<const Roadmap>& roadmap, const char* who) {
  if (!roadmap) throwInputError(who, ": the roadmap is null");
  return *roadmap;
}

/// The non-existence proof of an unreachable goal: the start and goal regions' components.
class ComponentProof : public ob::SolutionNonExistenceProof {
 public:
  explicit ComponentProof(ob::SpaceInformationPtr si)
      : ob::SolutionNonExistenceProof(std::move(si)) {}
};

}  // namespace

std::shared_ptr<ob::RealVectorStateSpace> makePositionSpace(const Roadmap& roadmap) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  const VoxelFrame& frame = roadmap.frame();
  for (int axis = 0; axis < 3; ++axis) {
    bounds.setLow(static_cast<unsigned>(axis), frame.cornerM()[axis]);
    bounds.setHigh(static_cast<unsigned>(axis),
                   frame.cornerM()[axis] + frame.resolutionM() * frame.dims()[axis]);
  }
  space->setBounds(bounds);
  return space;
}

Vec3 statePosition(const ob::StateSpace& space, const ob::State* state) {
  if (space.getType() == ob::STATE_SPACE_SE3) {
    const auto* se3 = state->as<ob::SE3StateSpace::StateType>();
    return {se3->getX(), se3->getY(), se3->getZ()};
  }
  if (space.getType() == ob::STATE_SPACE_REAL_VECTOR && space.getDimension() == 3) {
    const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
  }
  throwInputError("voxroad planning: state space '", space.getName(),
                  "' is neither a 3D RealVectorStateSpace nor an SE3StateSpace");
}

void setStatePosition(const ob::StateSpace& space, const Vec3& p, ob::State* state) {
  if (space.getType() == ob::STATE_SPACE_SE3) {
    state->as<ob::SE3StateSpace::StateType>()->setXYZ(p.x(), p.y(), p.z());
    return;
  }
  if (space.getType() == ob::STATE_SPACE_REAL_VECTOR && space.getDimension() == 3) {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    v[0] = p.x();
    v[1] = p.y();
    v[2] = p.z();
    return;
  }
  throwInputError("voxroad planning: state space '", space.getName(),
                  "' is neither a 3D RealVectorStateSpace nor an SE3StateSpace");
}

// ---- VoxelValidityChecker --------------------------------------------------------------------

VoxelValidityChecker::VoxelValidityChecker(const ob::SpaceInformationPtr& si,
                                           std::shared_ptr<const Roadmap> roadmap)
    : ob::StateValidityChecker(si),
      roadmap_(std::move(roadmap)),
      checker_(requireRoadmap(roadmap_, "VoxelValidityChecker")),
      distance_m_(distanceTransformM(roadmap_->occupancyGrid())) {
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::APPROXIMATE;
}

bool VoxelValidityChecker::isValid(const ob::State* state) const {
  return checker_.pointIsFree(statePosition(*si_->getStateSpace(), state));
}

double VoxelValidityChecker::clearance(const ob::State* state) const {
  const Vec3 p = statePosition(*si_->getStateSpace(), state);
  const std::optional<std::size_t> linear = roadmap_->frame().linearAt(p);
  return linear ? distance_m_[*linear] : 0.0;
}

// ---- VoxelMotionValidator ---------------------------------------------------------------------

VoxelMotionValidator::VoxelMotionValidator(const ob::SpaceInformationPtr& si,
                                           std::shared_ptr<const Roadmap> roadmap)
    : ob::MotionValidator(si),
      roadmap_(std::move(roadmap)),
      checker_(requireRoadmap(roadmap_, "VoxelMotionValidator")) {}

bool VoxelMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const ob::StateSpace& space = *si_->getStateSpace();
  const bool ok = checker_.segmentIsFree(statePosition(space, s1), statePosition(space, s2));
  if (ok) {
    ++valid_;
  } else {
    ++invalid_;
  }
  return ok;
}

bool VoxelMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                       std::pair<ob::State*, double>& lastValid) const {
  const ob::StateSpace& space = *si_->getStateSpace();
  const Vec3 a = statePosition(space, s1);
  const Vec3 b = statePosition(space, s2);
  if (checker_.segmentIsFree(a, b)) {
    ++valid_;
    return true;
  }
  ++invalid_;
  // Bisection on the free prefix a -> a + t (b - a).
  double lo = 0.0;
  double hi = 1.0;
  if (!checker_.pointIsFree(a)) hi = 0.0;
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    if (checker_.segmentIsFree(a, a + mid * (b - a))) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  lastValid.second = lo;
  if (lastValid.first != nullptr) space.interpolate(s1, s2, lo, lastValid.first);
  return false;
}

void setVoxelCheckers(const ob::SpaceInformationPtr& si,
                      const std::shared_ptr<const Roadmap>& roadmap) {
  si->setStateValidityChecker(std::make_shared<VoxelValidityChecker>(si, roadmap));
  si->setMotionValidator(std::make_shared<VoxelMotionValidator>(si, roadmap));
}

// ---- RoadmapPlanner ---------------------------------------------------------------------------

RoadmapPlanner::RoadmapPlanner(const ob::SpaceInformationPtr& si,
                               std::shared_ptr<const Roadmap> roadmap)
    : ob::Planner(si, "VoxroadRoadmap"),
      roadmap_(std::move(roadmap)),
      query_(std::make_unique<RoadmapQuery>(requireRoadmap(roadmap_, "RoadmapPlanner"))) {
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = true;
  specs_.directed = false;
  specs_.multithreaded = false;
  specs_.recognizedGoal = ob::GOAL_SAMPLEABLE_REGION;
  declareParam<int>("alternatives", this, &RoadmapPlanner::setAlternatives,
                    &RoadmapPlanner::getAlternatives, "0:1:20");
  declareParam<double>("heuristic_weight", this, &RoadmapPlanner::setHeuristicWeight,
                       &RoadmapPlanner::getHeuristicWeight, "1:0.01:3");
  declareParam<double>("refine_tolerance", this, &RoadmapPlanner::setRefineTolerance,
                       &RoadmapPlanner::getRefineTolerance, "1e-9:1e-6:1e-2");
  declareParam<int>("refine_max_sweeps", this, &RoadmapPlanner::setRefineMaxSweeps,
                    &RoadmapPlanner::getRefineMaxSweeps, "1:1:1000");
  declareParam<bool>("pull_transitions", this, &RoadmapPlanner::setPullTransitions,
                     &RoadmapPlanner::getPullTransitions, "0,1");
  declareParam<bool>("exact_transition_search", this, &RoadmapPlanner::setExactTransitionSearch,
                     &RoadmapPlanner::getExactTransitionSearch, "0,1");
  declareParam<bool>("choose_direction", this, &RoadmapPlanner::setChooseDirection,
                     &RoadmapPlanner::getChooseDirection, "0,1");
  declareParam<bool>("straighten", this, &RoadmapPlanner::setStraighten,
                     &RoadmapPlanner::getStraighten, "0,1");
}

RoadmapPlanner::~RoadmapPlanner() {
  freeDataStates();
}

void RoadmapPlanner::freeDataStates() const {
  for (ob::State* s : data_states_)
    si_->freeState(s);
  data_states_.clear();
}

void RoadmapPlanner::setOptions(const PlannerOptions& options) {
  options.validate();
  options_ = options;
}

void RoadmapPlanner::setAlternatives(int alternatives) {
  setOption(&PlannerOptions::alternatives, alternatives);
}

void RoadmapPlanner::setHeuristicWeight(double weight) {
  setOption(&PlannerOptions::heuristic_weight, weight);
}

void RoadmapPlanner::setRefineTolerance(double tolerance_m) {
  setOption(&PlannerOptions::refine_tolerance_m, tolerance_m);
}

void RoadmapPlanner::setRefineMaxSweeps(int sweeps) {
  setOption(&PlannerOptions::refine_max_sweeps, sweeps);
}

void RoadmapPlanner::setPullTransitions(bool pull) {
  setOption(&PlannerOptions::pull_transitions, pull);
}

void RoadmapPlanner::setExactTransitionSearch(bool exact) {
  setOption(&PlannerOptions::exact_transition_search, exact);
}

void RoadmapPlanner::setChooseDirection(bool choose) {
  setOption(&PlannerOptions::choose_direction, choose);
}

void RoadmapPlanner::setStraighten(bool straighten) {
  setOption(&PlannerOptions::straighten, straighten);
}

void RoadmapPlanner::setup() {
  ob::Planner::setup();
  // Throws for an unsupported space now rather than in solve().
  ob::State* probe = si_->allocState();
  statePosition(*si_->getStateSpace(), probe);
  si_->freeState(probe);
}

void RoadmapPlanner::clear() {
  ob::Planner::clear();
  last_ = PlanResult();
  freeDataStates();
}

void RoadmapPlanner::clearQuery() {
  ob::Planner::clearQuery();
  last_ = PlanResult();
}

ob::PlannerStatus RoadmapPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  last_ = PlanResult();
  const ob::StateSpace& space = *si_->getStateSpace();
  const ob::State* start = pis_.nextStart();
  if (start == nullptr) {
    last_.status = PlanStatus::kStartOutside;
    last_.message = "no valid start state";
    return ob::PlannerStatus::INVALID_START;
  }
  const auto* goal_region = pdef_->getGoal()->as<ob::GoalSampleableRegion>();
  if (goal_region == nullptr || !goal_region->canSample()) {
    last_.message = "the goal cannot be sampled";
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  const ob::State* goal = pis_.nextGoal(ptc);
  if (goal == nullptr) {
    last_.status = PlanStatus::kGoalOutside;
    last_.message = "no valid goal state";
    return ob::PlannerStatus::INVALID_GOAL;
  }
  PlannerOptions options = options_;
  options.time_limit_s = 1e9;
  const std::function<bool()> stop = [&ptc]() { return ptc.eval(); };
  last_ = query_->plan(statePosition(space, start), statePosition(space, goal), options, stop);
  switch (last_.status) {
    case PlanStatus::kSolved:
      break;
    case PlanStatus::kStartOutside:
    case PlanStatus::kStartOccupied:
    case PlanStatus::kStartNotCovered:
      return ob::PlannerStatus::INVALID_START;
    case PlanStatus::kGoalOutside:
    case PlanStatus::kGoalOccupied:
    case PlanStatus::kGoalNotCovered:
      return ob::PlannerStatus::INVALID_GOAL;
    case PlanStatus::kUnreachable:
      pdef_->setSolutionNonExistenceProof(std::make_shared<ComponentProof>(si_));
      return ob::PlannerStatus::ABORT;
    case PlanStatus::kTimeout:
      return ob::PlannerStatus::TIMEOUT;
    case PlanStatus::kValidationFailed:
      return ob::PlannerStatus::CRASH;
  }
  auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
  const std::size_t n = last_.waypoints.size();
  for (std::size_t k = 0; k < n; ++k) {
    ob::State* s = si_->allocState();
    si_->copyState(s, k + 1 == n ? goal : start);
    setStatePosition(space, last_.waypoints[k], s);
    path->append(s);
    si_->freeState(s);
  }
  ob::PlannerSolution solution(path);
  solution.setPlannerName(getName());
  pdef_->addSolutionPath(solution);
  return ob::PlannerStatus::EXACT_SOLUTION;
}

void RoadmapPlanner::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  freeDataStates();
  const ob::StateSpace& space = *si_->getStateSpace();
  const Roadmap& rm = *roadmap_;
  const auto stateAt = [&](const Vec3& p) {
    ob::State* s = si_->allocState();
    if (space.getType() == ob::STATE_SPACE_SE3)
      s->as<ob::SE3StateSpace::StateType>()->rotation().setIdentity();
    setStatePosition(space, p, s);
    data_states_.push_back(s);
    return s;
  };
  std::vector<unsigned> region_vertex;
  region_vertex.reserve(rm.regions().size());
  for (const Region& region : rm.regions())
    region_vertex.push_back(
        data.addVertex(ob::PlannerDataVertex(stateAt(region.interior_point_m), 0)));
  for (auto [it, end] = boost::edges(rm.graph()); it != end; ++it) {
    const std::size_t ru = boost::source(*it, rm.graph());
    const std::size_t rv = boost::target(*it, rm.graph());
    const Vec3& w = rm.graph()[*it].witness_m;
    const unsigned wi = data.addVertex(ob::PlannerDataVertex(stateAt(w), 1));
    const unsigned u = region_vertex[ru];
    const unsigned v = region_vertex[rv];
    const double du = (w - rm.regions()[ru].interior_point_m).norm();
    const double dv = (w - rm.regions()[rv].interior_point_m).norm();
    data.addEdge(u, wi, ob::PlannerDataEdge(), ob::Cost(du));
    data.addEdge(wi, u, ob::PlannerDataEdge(), ob::Cost(du));
    data.addEdge(v, wi, ob::PlannerDataEdge(), ob::Cost(dv));
    data.addEdge(wi, v, ob::PlannerDataEdge(), ob::Cost(dv));
  }
}

}  // namespace voxroad
