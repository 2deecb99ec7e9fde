// The robot-body contract for OMPL's planners: RRTConnect with the voxel validity and motion
// checkers of a roadmap built for a sphere returns a path that keeps the sphere clear of every
// occupied voxel box of the original map (brute force over all of them).
#include <gtest/gtest.h>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include "plan/robot_contract_util.hpp"
#include "voxroad/plan/ompl_planner.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

TEST(OmplRobotContract, RrtConnectPathsAreClear) {
  const OccupancyGrid map = test::rooms();
  RoadmapOptions options;
  options.robot = RobotBody::sphere(test::kRadiusM);
  const auto roadmap = std::make_shared<const Roadmap>(buildRoadmap(map, options));
  og::SimpleSetup ss(makePositionSpace(*roadmap));
  setVoxelCheckers(ss.getSpaceInformation(), roadmap);
  ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
  const Vec3 start(1.0, 0.5, 0.5), goal(4.2, 0.5, 0.4);
  ob::ScopedState<> a(ss.getStateSpace()), b(ss.getStateSpace());
  for (unsigned k = 0; k < 3; ++k) {
    a[k] = start[k];
    b[k] = goal[k];
  }
  ss.setStartAndGoalStates(a, b);
  ASSERT_EQ(ss.solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const og::PathGeometric& path = ss.getSolutionPath();
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    test::expectSegmentClear(map, statePosition(*ss.getStateSpace(), path.getState(i)),
                             statePosition(*ss.getStateSpace(), path.getState(i + 1)));
  }
}

}  // namespace
}  // namespace voxroad
