// The OMPL side: RoadmapPlanner through SimpleSetup and ompl::tools::Benchmark, the voxel
// validity / motion checkers (also under RRTConnect), statuses and planner data.
#include "voxroad/plan/ompl_planner.hpp"

#include <gtest/gtest.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <random>

#include "graph/graph_test_maps.hpp"
#include "plan/plan_test_util.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// A wall with a window between two halves of a 24 x 10 x 6 map (0.25 m voxels).
std::shared_ptr<const Roadmap> wallRoadmap(bool sealed = false) {
  OccupancyGrid g(24, 10, 6, 0.25, Vec3(1.0, -2.0, 0.0));
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 10; ++y)
      g.set(Voxel{12, y, z}, kOccupied);
  if (!sealed) {
    g.set(Voxel{12, 8, 3}, kFree);
    g.set(Voxel{12, 8, 2}, kFree);
  }
  RoadmapOptions options;
  return std::make_shared<const Roadmap>(buildRoadmap(g, options));
}

std::vector<Vec3> pathPoints(const og::PathGeometric& path, const ob::StateSpace& space) {
  std::vector<Vec3> points;
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    points.push_back(statePosition(space, path.getState(i)));
  return points;
}

struct PlanningSetup {
  std::shared_ptr<const Roadmap> roadmap;
  std::shared_ptr<og::SimpleSetup> ss;
  std::shared_ptr<RoadmapPlanner> planner;
};

PlanningSetup makeSetup(std::shared_ptr<const Roadmap> roadmap) {
  PlanningSetup s;
  s.roadmap = std::move(roadmap);
  s.ss = std::make_shared<og::SimpleSetup>(makePositionSpace(*s.roadmap));
  setVoxelCheckers(s.ss->getSpaceInformation(), s.roadmap);
  s.planner = std::make_shared<RoadmapPlanner>(s.ss->getSpaceInformation(), s.roadmap);
  s.ss->setPlanner(s.planner);
  return s;
}

void setEnds(og::SimpleSetup& ss, const Vec3& a, const Vec3& b) {
  ob::ScopedState<> start(ss.getStateSpace());
  ob::ScopedState<> goal(ss.getStateSpace());
  for (unsigned i = 0; i < 3; ++i) {
    start[i] = a[i];
    goal[i] = b[i];
  }
  ss.setStartAndGoalStates(start, goal);
}

class OmplPlanner : public ::testing::Test {
 protected:
  void SetUp() override { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
};

TEST_F(OmplPlanner, SolvesThroughSimpleSetup) {
  PlanningSetup s = makeSetup(wallRoadmap());
  const Vec3 a(1.5, -1.5, 0.5);
  const Vec3 b(6.5, -1.5, 1.0);
  setEnds(*s.ss, a, b);
  const ob::PlannerStatus st = s.ss->solve(1.0);
  ASSERT_EQ(st, ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_TRUE(s.ss->haveExactSolutionPath());
  const og::PathGeometric& path = s.ss->getSolutionPath();
  EXPECT_TRUE(path.check());  // OMPL's own check, with VoxelMotionValidator
  const std::vector<Vec3> points = pathPoints(path, *s.ss->getStateSpace());
  EXPECT_EQ(points.front(), a);
  EXPECT_EQ(points.back(), b);
  test::expectPathFree(*s.roadmap, points);
  EXPECT_NEAR(path.length(), s.planner->lastResult().length_m, 1e-9);
  // A second query after clearQuery reuses the roadmap.
  s.ss->getProblemDefinition()->clearSolutionPaths();
  s.planner->clearQuery();
  setEnds(*s.ss, b, a);
  EXPECT_EQ(s.ss->solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(s.planner->lastPlanStatus(), PlanStatus::kSolved);
}

TEST_F(OmplPlanner, Statuses) {
  {
    PlanningSetup s = makeSetup(wallRoadmap(true));
    setEnds(*s.ss, Vec3(1.5, -1.5, 0.5), Vec3(6.5, -1.5, 1.0));
    EXPECT_EQ(s.ss->solve(0.5), ob::PlannerStatus::ABORT);
    EXPECT_EQ(s.planner->lastPlanStatus(), PlanStatus::kUnreachable);
    EXPECT_TRUE(s.ss->getProblemDefinition()->hasSolutionNonExistenceProof());
  }
  {
    // Start in the wall: OMPL's own start check (the validity checker) already rejects it.
    PlanningSetup s = makeSetup(wallRoadmap());
    setEnds(*s.ss, Vec3(4.1, -1.5, 0.5), Vec3(6.5, -1.5, 1.0));
    EXPECT_EQ(s.ss->solve(0.5), ob::PlannerStatus::INVALID_START);
  }
  {
    PlanningSetup s = makeSetup(wallRoadmap());
    setEnds(*s.ss, Vec3(1.5, -1.5, 0.5), Vec3(4.1, -1.5, 1.0));
    EXPECT_EQ(s.ss->solve(0.5), ob::PlannerStatus::INVALID_GOAL);
  }
}

TEST_F(OmplPlanner, PlannerDataAndParams) {
  PlanningSetup s = makeSetup(wallRoadmap());
  s.ss->setup();
  ob::PlannerData data(s.ss->getSpaceInformation());
  s.planner->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), s.roadmap->regions().size() + boost::num_edges(s.roadmap->graph()));
  EXPECT_EQ(data.numEdges(), 4 * boost::num_edges(s.roadmap->graph()));
  // Every planner-data edge is a valid motion.
  for (unsigned v = 0; v < data.numVertices(); ++v) {
    std::vector<unsigned> out;
    data.getEdges(v, out);
    for (const unsigned w : out)
      EXPECT_TRUE(s.ss->getSpaceInformation()->checkMotion(data.getVertex(v).getState(),
                                                           data.getVertex(w).getState()));
  }
  EXPECT_TRUE(s.planner->params().setParam("alternatives", "5"));
  EXPECT_EQ(s.planner->getAlternatives(), 5);
  EXPECT_DOUBLE_EQ(s.planner->getHeuristicWeight(), PlannerOptions{}.heuristic_weight);
  EXPECT_TRUE(s.planner->params().setParam("heuristic_weight", "1.2"));
  EXPECT_DOUBLE_EQ(s.planner->getHeuristicWeight(), 1.2);
  EXPECT_TRUE(s.planner->params().setParam("refine_tolerance", "1e-5"));
  EXPECT_DOUBLE_EQ(s.planner->getRefineTolerance(), 1e-5);
  EXPECT_TRUE(s.planner->getPullTransitions());
  EXPECT_TRUE(s.planner->params().setParam("pull_transitions", "0"));
  EXPECT_FALSE(s.planner->getPullTransitions());
  EXPECT_TRUE(s.planner->params().setParam("exact_transition_search", "1"));
  EXPECT_TRUE(s.planner->getExactTransitionSearch());
  EXPECT_TRUE(s.planner->getChooseDirection());
  EXPECT_TRUE(s.planner->params().setParam("choose_direction", "0"));
  EXPECT_FALSE(s.planner->getChooseDirection());
  EXPECT_TRUE(s.planner->getStraighten());
  EXPECT_TRUE(s.planner->params().setParam("straighten", "0"));
  EXPECT_FALSE(s.planner->getStraighten());
  EXPECT_TRUE(s.planner->getSpecs().optimizingPaths);
  EXPECT_FALSE(s.planner->getSpecs().approximateSolutions);
}

TEST_F(OmplPlanner, RunsUnderBenchmark) {
  PlanningSetup s = makeSetup(wallRoadmap());
  setEnds(*s.ss, Vec3(1.5, -1.5, 0.5), Vec3(6.5, -1.5, 1.0));
  ompl::tools::Benchmark bench(*s.ss, "voxroad");
  bench.addPlanner(s.planner);
  bench.addPlanner(std::make_shared<og::RRTConnect>(s.ss->getSpaceInformation()));
  ompl::tools::Benchmark::Request request(0.2, 1024.0, 2, 0.05, false, false, false);
  bench.benchmark(request);
  const auto& exp = bench.getRecordedExperimentData();
  ASSERT_EQ(exp.planners.size(), 2U);
  ASSERT_EQ(exp.planners[0].runs.size(), 2U);
  for (const auto& run : exp.planners[0].runs)
    EXPECT_EQ(run.at("solved BOOLEAN"), "1");
}

TEST_F(OmplPlanner, RrtConnectWithTheVoxelCheckers) {
  PlanningSetup s = makeSetup(wallRoadmap());
  s.ss->setPlanner(std::make_shared<og::RRTConnect>(s.ss->getSpaceInformation()));
  setEnds(*s.ss, Vec3(1.5, -1.5, 0.5), Vec3(6.5, -1.5, 1.0));
  ASSERT_EQ(s.ss->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const std::vector<Vec3> points = pathPoints(s.ss->getSolutionPath(), *s.ss->getStateSpace());
  test::expectPathFree(*s.roadmap, points);
}

TEST_F(OmplPlanner, MotionValidatorMatchesBruteForce) {
  const OccupancyGrid g = test::graphTestMap(4, 10, 8, 6, 0.2);
  auto rm = std::make_shared<Roadmap>(test::mapOnlyRoadmap(g));
  auto space = makePositionSpace(*rm);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  setVoxelCheckers(si, rm);
  si->setup();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ob::State* s1 = si->allocState();
  ob::State* s2 = si->allocState();
  ob::State* last = si->allocState();
  int invalid = 0;
  for (int i = 0; i < 500; ++i) {
    Vec3 a;
    Vec3 b;
    for (int axis = 0; axis < 3; ++axis) {
      const double ext = rm->frame().resolutionM() * rm->frame().dims()[axis];
      a[axis] = rm->frame().cornerM()[axis] + ext * u(rng);
      b[axis] = rm->frame().cornerM()[axis] + ext * u(rng);
    }
    setStatePosition(*space, a, s1);
    setStatePosition(*space, b, s2);
    const bool ok = si->checkMotion(s1, s2);
    ASSERT_EQ(ok, test::bruteSegmentIsFree(*rm, a, b, kContactToleranceM));
    EXPECT_EQ(si->isValid(s1), test::bruteSegmentIsFree(*rm, a, a, kContactToleranceM));
    if (!ok) {
      ++invalid;
      std::pair<ob::State*, double> lv(last, 0.0);
      EXPECT_FALSE(si->getMotionValidator()->checkMotion(s1, s2, lv));
      const Vec3 p = statePosition(*space, last);
      EXPECT_TRUE(test::bruteSegmentIsFree(*rm, a, a + (lv.second - 1e-8) * (b - a), 1e-9) ||
                  lv.second < 1e-8);
      EXPECT_FALSE(
          test::bruteSegmentIsFree(*rm, a, a + std::min(1.0, lv.second + 1e-8) * (b - a), 1e-9));
      EXPECT_NEAR((p - (a + lv.second * (b - a))).norm(), 0.0, 1e-9);
    }
  }
  EXPECT_GT(invalid, 50);
  si->freeState(s1);
  si->freeState(s2);
  si->freeState(last);
}

TEST_F(OmplPlanner, PositionPartOfSe3) {
  auto roadmap = wallRoadmap();
  auto se3 = std::make_shared<ob::SE3StateSpace>();
  ob::RealVectorBounds bounds(3);
  for (unsigned axis = 0; axis < 3; ++axis) {
    bounds.setLow(axis, roadmap->frame().cornerM()[axis]);
    bounds.setHigh(
        axis, roadmap->frame().cornerM()[axis] +
                  roadmap->frame().resolutionM() * roadmap->frame().dims()[static_cast<int>(axis)]);
  }
  se3->setBounds(bounds);
  og::SimpleSetup ss(se3);
  setVoxelCheckers(ss.getSpaceInformation(), roadmap);
  auto planner = std::make_shared<RoadmapPlanner>(ss.getSpaceInformation(), roadmap);
  ss.setPlanner(planner);
  ob::ScopedState<ob::SE3StateSpace> start(se3);
  ob::ScopedState<ob::SE3StateSpace> goal(se3);
  start->setXYZ(1.5, -1.5, 0.5);
  start->rotation().setIdentity();
  goal->setXYZ(6.5, -1.5, 1.0);
  goal->rotation().setAxisAngle(0, 0, 1, 1.0);
  ss.setStartAndGoalStates(start, goal);
  ASSERT_EQ(ss.solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
  test::expectPathFree(*roadmap, pathPoints(ss.getSolutionPath(), *se3));
  EXPECT_TRUE(ss.getSolutionPath().check());
}

}  // namespace
}  // namespace voxroad
