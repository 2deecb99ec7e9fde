// The robot-body contract end to end: every region of roadmaps built for a sphere, a box or a
// cylinder keeps the body clear of every occupied voxel box of the original map and inside the
// map, by the independent exact check of clearance_check.hpp. The check itself is shown to
// fail on roadmaps that break the contract.
#include <gtest/gtest.h>

#include <vector>

#include "clearance/clearance_check.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

// A small forest at 0.3 m and a room with a pillar, a shelf and a doorway at 0.1 m.
OccupancyGrid smallForest() {
  ForestOptions o;
  o.size_m = Vec3(9.0, 4.5, 3.6);
  o.obstacles = 14;
  o.keep_free_m = {};
  o.seed = 7;
  return generateForest(o);
}

OccupancyGrid room() {
  OccupancyGrid g(30, 22, 12, 0.1, Vec3(-1.0, 2.0, 0.0));
  for (int z = 0; z < 12; ++z) {
    for (int y = 0; y < 22; ++y) {
      if (y < 9 || y > 12 || z > 8) g.set({15, y, z}, kOccupied);  // wall with a doorway
    }
    for (int y = 4; y < 7; ++y)
      for (int x = 5; x < 8; ++x)
        g.set({x, y, z}, kOccupied);  // pillar
  }
  for (int y = 14; y < 20; ++y)
    for (int x = 20; x < 27; ++x)
      g.set({x, y, 5}, kOccupied);  // a shelf in mid-air
  return g;
}

Roadmap buildFor(const OccupancyGrid& map, const RobotBody& body) {
  RoadmapOptions options;
  options.robot = body;
  RoadmapStats stats;
  Roadmap rm = buildRoadmap(map, options, &stats);
  EXPECT_NE(stats.status, RoadmapStatus::kComponentMismatch) << body.describe();
  return rm;
}

void expectClear(const OccupancyGrid& map, const RobotBody& body) {
  const Roadmap rm = buildFor(map, body);
  ASSERT_FALSE(rm.regions().empty()) << body.describe();
  const test::ClearanceReport report = test::checkClearance(rm.regions(), map, body);
  EXPECT_EQ(report.violations, 0U) << body.describe() << ": worst region " << report.worst_region
                                   << ", clearance " << report.min_clearance_m;
  EXPECT_GT(report.pairs_checked, 0U);
  if (body.shape == RobotShape::kSphere) {
    EXPECT_GE(report.min_clearance_m, body.radius_m - test::kClearanceCheckTolM) << body.describe();
  }
}

TEST(RobotClearance, SpheresOnAForestAndARoom) {
  const OccupancyGrid forest = smallForest();
  for (double r : {0.05, 0.1, 0.15, 0.2, 0.3, 0.45})
    expectClear(forest, RobotBody::sphere(r));
  const OccupancyGrid rooms = room();
  for (double r : {0.05, 0.1, 0.15, 0.23})
    expectClear(rooms, RobotBody::sphere(r));
}

TEST(RobotClearance, BoxesAndCylinders) {
  const OccupancyGrid forest = smallForest();
  const OccupancyGrid rooms = room();
  for (const Vec3& h : {Vec3(0.2, 0.1, 0.05), Vec3(0.35, 0.5, 0.2)}) {
    expectClear(forest, RobotBody::box(h));
    expectClear(rooms, RobotBody::box(h));
  }
  for (const auto& [r, height] : {std::pair{0.1, 0.4}, std::pair{0.25, 0.65}}) {
    expectClear(forest, RobotBody::cylinder(r, height));
    expectClear(rooms, RobotBody::cylinder(r, height));
  }
}

// A 2D map (a floor plan of one layer): every body is its footprint, and the outside of the map
// above and below the layer does not count (it would block every cell).
OccupancyGrid floor2d() {
  OccupancyGrid g(34, 26, 1, 0.1, Vec3(-1.0, 2.0, 0.0));
  g.markPlanar();
  for (int y = 0; y < 26; ++y) {
    if (y < 10 || y > 14) g.set({16, y, 0}, kOccupied);  // wall with a doorway
  }
  for (int y = 4; y < 7; ++y)
    for (int x = 5; x < 8; ++x)
      g.set({x, y, 0}, kOccupied);  // pillar
  for (int k = 0; k < 8; ++k)
    g.set({22 + k, 17 + k / 2, 0}, kOccupied);  // a diagonal wall
  return g;
}

TEST(RobotClearance, FootprintsOnA2DMap) {
  const OccupancyGrid plan = floor2d();
  ASSERT_TRUE(plan.frame().isPlanar());
  for (double r : {0.05, 0.1, 0.15, 0.23, 0.3})
    expectClear(plan, RobotBody::sphere(r));
  for (const Vec3& h : {Vec3(0.2, 0.1, 0.05), Vec3(0.35, 0.25, 3.0)})
    expectClear(plan, RobotBody::box(h));
  for (const auto& [r, height] : {std::pair{0.1, 0.4}, std::pair{0.25, 5.0}})
    expectClear(plan, RobotBody::cylinder(r, height));
  // The footprint of a sphere is the disc of a cylinder of any height: the same map.
  EXPECT_EQ(inflateForBody(plan, RobotBody::sphere(0.15)).cells(),
            inflateForBody(plan, RobotBody::cylinder(0.15, 2.0)).cells());
  // And a roadmap built for a point breaks the disc's contract.
  EXPECT_GT(test::checkClearance(buildFor(plan, RobotBody::point()).regions(), plan,
                                 RobotBody::sphere(0.1))
                .violations,
            0U);
}

// The check can fail: a roadmap built for a point, then checked for a body, breaks it; so does
// one whose occupancy was inflated by voxel centre distance (the former rule).
TEST(RobotClearance, CheckFindsRoadmapsThatBreakTheContract) {
  const OccupancyGrid rooms = room();
  const Roadmap point = buildFor(rooms, RobotBody::point());
  for (const RobotBody& body : {RobotBody::sphere(0.05), RobotBody::box(Vec3(0.05, 0.05, 0.05)),
                                RobotBody::cylinder(0.05, 0.2)}) {
    EXPECT_GT(test::checkClearance(point.regions(), rooms, body).violations, 0U) << body.describe();
  }
  // Centre-distance inflation by 0.15 m blocks only the face neighbours of each obstacle.
  OccupancyGrid centre = rooms;
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    if (rooms.at(i) == kFree) continue;
    const Voxel v = rooms.voxelOfIndex(i);
    for (const Voxel& n :
         {Voxel{v.x + 1, v.y, v.z}, Voxel{v.x - 1, v.y, v.z}, Voxel{v.x, v.y + 1, v.z},
          Voxel{v.x, v.y - 1, v.z}, Voxel{v.x, v.y, v.z + 1}, Voxel{v.x, v.y, v.z - 1}}) {
      if (rooms.inside(n)) centre.set(n, kOccupied);
    }
  }
  const Roadmap old = buildFor(centre, RobotBody::point());
  const test::ClearanceReport report =
      test::checkClearance(old.regions(), rooms, RobotBody::sphere(0.15));
  EXPECT_GT(report.violations, 0U);
  EXPECT_LT(report.min_clearance_m, 0.1);
}

TEST(RobotClearance, ExactDistanceOfKnownShapes) {
  const std::vector<Vec3> cube =
      test::bruteForceVertices(HPolytope::fromBox(AlignedBox{Vec3::Zero(), Vec3::Ones()}));
  EXPECT_EQ(cube.size(), 8U);
  EXPECT_DOUBLE_EQ(
      test::exactHullBoxDistance(cube, AlignedBox{Vec3::Constant(2), Vec3::Constant(3)}),
      std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(test::exactHullBoxDistance(cube, AlignedBox{Vec3(1.5, 0, 0), Vec3(2, 1, 1)}),
                   0.5);
  EXPECT_EQ(test::exactHullBoxDistance(cube, AlignedBox{Vec3::Constant(0.5), Vec3::Constant(2)}),
            0.0);
}

}  // namespace
}  // namespace voxroad
