// SegmentChecker (the exact voxel traversal behind VoxelMotionValidator) against brute force,
// and its contact rule on hand-made cases.
#include "voxroad/plan/segment_check.hpp"

#include <gtest/gtest.h>

#include <random>

#include "graph/graph_test_maps.hpp"
#include "plan/plan_test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

// A 4 x 4 x 4 map of 0.5 m voxels at corner (1, 2, 3) with voxel (1, 1, 1) occupied.
Roadmap singleBlock() {
  OccupancyGrid g(4, 4, 4, 0.5, Vec3(1.0, 2.0, 3.0));
  g.set(Voxel{1, 1, 1}, kOccupied);
  return test::mapOnlyRoadmap(g);
}

Vec3 at(const Roadmap& rm, double x, double y, double z) {
  return rm.frame().cornerM() + rm.frame().resolutionM() * Vec3(x, y, z);  // grid units -> world
}

TEST(SegmentCheck, ContactRule) {
  const Roadmap rm = singleBlock();
  const SegmentChecker c(rm);
  // Through the occupied voxel's interior.
  EXPECT_FALSE(c.segmentIsFree(at(rm, 0.5, 1.5, 1.5), at(rm, 3.5, 1.5, 1.5)));
  // Along its face (y = 1 plane): boundary contact is allowed.
  EXPECT_TRUE(c.segmentIsFree(at(rm, 0.5, 1.0, 1.5), at(rm, 3.5, 1.0, 1.5)));
  // Along an edge and through a corner.
  EXPECT_TRUE(c.segmentIsFree(at(rm, 0.5, 1.0, 1.0), at(rm, 3.5, 1.0, 1.0)));
  EXPECT_TRUE(c.segmentIsFree(at(rm, 0.0, 0.0, 0.0), at(rm, 1.0, 1.0, 1.0)));
  EXPECT_TRUE(c.segmentIsFree(at(rm, 0.5, 0.5, 0.5), at(rm, 3.5, 3.5, 0.5)));
  // Diagonal through the corner (1,1,1) and on into the block: invalid.
  EXPECT_FALSE(c.segmentIsFree(at(rm, 0.0, 0.0, 0.0), at(rm, 1.5, 1.5, 1.5)));
  // Along the face shared by two occupied voxels: inside the obstacle.
  {
    OccupancyGrid g(4, 4, 4, 0.5, Vec3(1.0, 2.0, 3.0));
    g.set(Voxel{1, 1, 1}, kOccupied);
    g.set(Voxel{2, 1, 1}, kOccupied);
    const Roadmap two = test::mapOnlyRoadmap(g);
    const SegmentChecker c2(two);
    EXPECT_FALSE(c2.segmentIsFree(at(two, 2.0, 1.2, 1.5), at(two, 2.0, 1.8, 1.5)));
    EXPECT_FALSE(c2.pointIsFree(at(two, 2.0, 1.5, 1.5)));
    EXPECT_TRUE(c2.pointIsFree(at(two, 2.0, 1.0, 1.5)));  // edge shared with free voxels
  }
  // Points: on the face is free, inside is not, a penetration of 1e-10 m is tolerated.
  EXPECT_TRUE(c.pointIsFree(at(rm, 1.0, 1.5, 1.5)));
  EXPECT_FALSE(c.pointIsFree(at(rm, 1.5, 1.5, 1.5)));
  EXPECT_TRUE(c.pointIsFree(at(rm, 1.0, 1.5, 1.5) + Vec3(1e-10, 0, 0)));
  EXPECT_FALSE(c.pointIsFree(at(rm, 1.0, 1.5, 1.5) + Vec3(1e-8, 0, 0)));
  // Outside the map is occupied; the map boundary itself is not.
  EXPECT_FALSE(c.pointIsFree(at(rm, -0.1, 0.5, 0.5)));
  EXPECT_TRUE(c.pointIsFree(at(rm, 4.0, 0.5, 0.5)));
  EXPECT_FALSE(c.segmentIsFree(at(rm, 3.5, 0.5, 0.5), at(rm, 4.5, 0.5, 0.5)));
  // A segment in the interior of free voxels only.
  EXPECT_TRUE(c.segmentIsFree(at(rm, 0.2, 0.2, 3.7), at(rm, 3.8, 3.9, 2.1)));
  EXPECT_THROW(SegmentChecker(rm, -1.0), InputError);
  EXPECT_THROW(SegmentChecker(rm, 0.2), InputError);
}

TEST(SegmentCheck, RandomSegmentsMatchBruteForce) {
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const OccupancyGrid g = test::graphTestMap(seed, 12, 10, 8, 0.15);
    const Roadmap rm = test::mapOnlyRoadmap(g);
    const SegmentChecker c(rm);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-0.05, 1.05);
    std::uniform_int_distribution<int> grid_pick(0, 12);
    const Vec3 extent = rm.frame().resolutionM() * rm.frame().dims().cast<double>();
    int free_count = 0;
    for (int i = 0; i < 1500; ++i) {
      Vec3 a;
      Vec3 b;
      if (i % 3 == 0) {
        // Endpoints on grid planes / lines: exercises ties and face-aligned segments.
        for (int axis = 0; axis < 3; ++axis) {
          a[axis] = rm.frame().cornerM()[axis] +
                    rm.frame().resolutionM() * std::min(grid_pick(rng), rm.frame().dims()[axis]);
          b[axis] = i % 2 == 0 ? a[axis]
                               : rm.frame().cornerM()[axis] +
                                     rm.frame().resolutionM() *
                                         std::min(grid_pick(rng), rm.frame().dims()[axis]);
        }
      } else {
        for (int axis = 0; axis < 3; ++axis) {
          a[axis] = rm.frame().cornerM()[axis] + extent[axis] * u(rng);
          b[axis] = i % 5 == 0 ? a[axis] : rm.frame().cornerM()[axis] + extent[axis] * u(rng);
        }
        if (i % 7 == 0) b = a + 0.1 * (b - a);  // short segments
      }
      const bool exact = c.segmentIsFree(a, b);
      ASSERT_EQ(exact, test::bruteSegmentIsFree(rm, a, b, kContactToleranceM))
          << "seed " << seed << " a " << a.transpose() << " b " << b.transpose();
      if (exact) {
        ++free_count;
        EXPECT_FALSE(test::sampledSegmentHits(rm, a, b, 0.01 * rm.frame().resolutionM(), 1e-7));
      }
      EXPECT_EQ(c.segmentIsFree(a, b), c.segmentIsFree(b, a));
    }
    EXPECT_GT(free_count, 50);
  }
}

}  // namespace
}  // namespace voxroad
