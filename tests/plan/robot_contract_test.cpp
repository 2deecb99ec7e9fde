// The robot-body contract on the planning side: every point the exact checkers accept, every
// path of the roadmap planner and of RRTConnect with the voxel checkers keeps the sphere clear of
// every occupied voxel box of the original map, by brute force over all of them; and end
// points within the body's reach of an obstacle are refused.
#include <gtest/gtest.h>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <limits>
#include <random>

#include "voxroad/plan/ompl_planner.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/plan/segment_check.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr double kRadiusM = 0.17;  // not a multiple of the 0.1 m voxel
constexpr double kTolM = 1e-7;

// Two rooms joined by a doorway, with a pillar, at 0.1 m.
OccupancyGrid rooms() {
  OccupancyGrid g(40, 20, 10, 0.1, Vec3(0.5, -1.0, 0.0));
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 20; ++y) {
      if (y < 8 || y > 12 || z > 7) g.set({20, y, z}, kOccupied);
      if (y >= 4 && y < 7 && z < 10) g.set({8, y, z}, kOccupied);
    }
  return g;
}

// Distance from p to the nearest occupied voxel box of `map` or to the outside of the map.
double clearanceOf(const OccupancyGrid& map, const Vec3& p) {
  const Vec3 lo = map.cornerM(), hi = map.maxCornerM();
  double d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k)
    d = std::min({d, p[k] - lo[k], hi[k] - p[k]});
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map.at(i) == kFree) continue;
    const Voxel v = map.voxelOfIndex(i);
    const Vec3 a = map.minCornerOf(v), b = a + Vec3::Constant(map.resolutionM());
    d = std::min(d, (a - p).cwiseMax(p - b).cwiseMax(0.0).norm());
  }
  return d;
}

void expectSegmentClear(const OccupancyGrid& map, const Vec3& a, const Vec3& b) {
  for (int s = 0; s <= 40; ++s) {
    const Vec3 p = a + (b - a) * (s / 40.0);
    ASSERT_GE(clearanceOf(map, p), kRadiusM - kTolM) << p.transpose();
  }
}

class RobotContract : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = rooms();
    RoadmapOptions options;
    options.robot = RobotBody::sphere(kRadiusM);
    RoadmapStats stats;
    roadmap_ = std::make_shared<const Roadmap>(buildRoadmap(map_, options, &stats));
    ASSERT_EQ(stats.status, RoadmapStatus::kOk);
  }
  OccupancyGrid map_;
  std::shared_ptr<const Roadmap> roadmap_;
};

TEST_F(RobotContract, PointsAndSegmentsTheCheckerAcceptsAreClear) {
  const SegmentChecker checker(*roadmap_);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> ux(0.5, 4.5), uy(-1.0, 1.0), uz(0.0, 1.0);
  int free_points = 0, free_segments = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    if (checker.pointIsFree(p)) {
      ++free_points;
      ASSERT_GE(clearanceOf(map_, p), kRadiusM - kTolM) << p.transpose();
    }
    const Vec3 q = p + 0.4 * Vec3(uy(rng), uy(rng), uy(rng));
    if (i % 10 == 0 && checker.segmentIsFree(p, q)) {
      ++free_segments;
      expectSegmentClear(map_, p, q);
    }
  }
  EXPECT_GT(free_points, 300);
  EXPECT_GT(free_segments, 30);
}

TEST_F(RobotContract, PlannedPathsAreClear) {
  const Vec3 start(1.0, 0.5, 0.5), goal(4.2, 0.5, 0.4);
  const PlanResult r = planPath(*roadmap_, start, goal, {});
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  for (std::size_t i = 0; i + 1 < r.waypoints.size(); ++i)
    expectSegmentClear(map_, r.waypoints[i], r.waypoints[i + 1]);

  og::SimpleSetup ss(makePositionSpace(*roadmap_));
  setVoxelCheckers(ss.getSpaceInformation(), roadmap_);
  ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
  ob::ScopedState<> a(ss.getStateSpace()), b(ss.getStateSpace());
  for (unsigned k = 0; k < 3; ++k) {
    a[k] = start[k];
    b[k] = goal[k];
  }
  ss.setStartAndGoalStates(a, b);
  ASSERT_EQ(ss.solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const og::PathGeometric& path = ss.getSolutionPath();
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    expectSegmentClear(map_, statePosition(*ss.getStateSpace(), path.getState(i)),
                       statePosition(*ss.getStateSpace(), path.getState(i + 1)));
  }
}

// A start 1 mm from the wall's face and one 1 mm from the map's floor are refused, although
// their voxels are free in the map itself.
TEST_F(RobotContract, EndsWithinTheBodysReachAreRefused) {
  const Vec3 goal(4.2, 0.5, 0.4);
  const Vec3 near_wall(2.499, -0.5, 0.5);  // wall face at x = 2.5
  ASSERT_TRUE(
      map_.isFree(map_.voxelOf(near_wall).x, map_.voxelOf(near_wall).y, map_.voxelOf(near_wall).z));
  EXPECT_EQ(planPath(*roadmap_, near_wall, goal, {}).status, PlanStatus::kStartOccupied);
  EXPECT_EQ(planPath(*roadmap_, Vec3(1.0, 0.5, 0.001), goal, {}).status,
            PlanStatus::kStartOccupied);
  EXPECT_EQ(planPath(*roadmap_, goal, near_wall, {}).status, PlanStatus::kGoalOccupied);
}

}  // namespace
}  // namespace voxroad
