// The robot-body contract on the planning side: every point the exact checkers accept and every
// path of the roadmap planner keep the sphere clear of every occupied voxel box of the original
// map, by brute force over all of them; end points within the body's reach of an obstacle are
// refused. (OMPL's planners with the voxel checkers: ompl_robot_contract_test.cpp.)
#include <gtest/gtest.h>

#include <random>

#include "plan/robot_contract_util.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/plan/segment_check.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

using test::clearanceOf;
using test::expectSegmentClear;
using test::kRadiusM;
using test::kTolM;

class RobotContract : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = test::rooms();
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
