#include "voxroad/grid/voxel_astar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "voxroad/grid/distance_transform.hpp"
#include "voxroad/grid/forest_generator.hpp"

namespace voxroad {
namespace {

/// True if the move a -> b is a 26-neighbour step whose whole bounding box is free.
bool moveAllowed(const OccupancyGrid& g, const Voxel& a, const Voxel& b) {
  const int dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != 1) return false;
  for (int x = std::min(a.x, b.x); x <= std::max(a.x, b.x); ++x) {
    for (int y = std::min(a.y, b.y); y <= std::max(a.y, b.y); ++y) {
      for (int z = std::min(a.z, b.z); z <= std::max(a.z, b.z); ++z) {
        if (!g.isFree(x, y, z)) return false;
      }
    }
  }
  return true;
}

double stepLength(const Voxel& a, const Voxel& b) {
  return std::sqrt(static_cast<double>((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                                       (a.z - b.z) * (a.z - b.z)));
}

/// Shortest distances (voxel units) from `start` by plain label correcting: relax every edge
/// until nothing changes. Slow but shares nothing with the A* implementation.
std::vector<double> bruteDistances(const OccupancyGrid& g, const Voxel& start) {
  std::vector<double> d(g.size(), std::numeric_limits<double>::infinity());
  d[g.linearIndex(start)] = 0.0;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (std::isinf(d[i])) continue;
      const Voxel a = g.voxelOfIndex(i);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const Voxel b{a.x + dx, a.y + dy, a.z + dz};
            if (!moveAllowed(g, a, b)) continue;
            const double nd = d[i] + stepLength(a, b);
            double& db = d[g.linearIndex(b)];
            if (nd < db - 1e-12) {
              db = nd;
              changed = true;
            }
          }
        }
      }
    }
  }
  return d;
}

void expectValidPath(const OccupancyGrid& g, const VoxelPath& p, const Voxel& start,
                     const Voxel& goal) {
  ASSERT_FALSE(p.voxels.empty());
  EXPECT_EQ(p.voxels.front(), start);
  EXPECT_EQ(p.voxels.back(), goal);
  double length = 0.0;
  for (std::size_t i = 0; i < p.voxels.size(); ++i) {
    ASSERT_TRUE(g.isFree(p.voxels[i])) << "voxel " << i;
    if (i == 0) continue;
    ASSERT_TRUE(moveAllowed(g, p.voxels[i - 1], p.voxels[i])) << "move " << i;
    length += stepLength(p.voxels[i - 1], p.voxels[i]);
  }
  EXPECT_NEAR(p.length_m, length * g.resolutionM(), 1e-9);
}

Voxel randomFreeVoxel(const OccupancyGrid& g, std::mt19937& rng) {
  for (;;) {
    const Voxel v = g.voxelOfIndex(rng() % g.size());
    if (g.isFree(v)) return v;
  }
}

TEST(VoxelAStar, MatchesBruteForceOnRandomMaps) {
  std::mt19937 rng(2024);
  int reachable = 0, unreachable = 0;
  for (int trial = 0; trial < 80; ++trial) {
    OccupancyGrid g(2 + static_cast<int>(rng() % 8), 2 + static_cast<int>(rng() % 8),
                    1 + static_cast<int>(rng() % 7), 0.25);
    const unsigned percent = rng() % 45;
    for (std::size_t i = 0; i < g.size(); ++i) {
      g.set(i, rng() % 100 < percent ? 1 : 0);
    }
    if (g.countFree() == 0) continue;
    const Voxel start = randomFreeVoxel(g, rng);
    const Voxel goal = randomFreeVoxel(g, rng);
    const std::vector<double> d = bruteDistances(g, start);
    const double expected = d[g.linearIndex(goal)];
    const std::optional<VoxelPath> p = voxelAStar(g, start, goal);
    if (std::isinf(expected)) {
      EXPECT_FALSE(p.has_value()) << "trial " << trial;
      ++unreachable;
      continue;
    }
    ASSERT_TRUE(p.has_value()) << "trial " << trial;
    ++reachable;
    expectValidPath(g, *p, start, goal);
    EXPECT_NEAR(p->length_m, expected * g.resolutionM(), 1e-9) << "trial " << trial;
  }
  // The fixed seed must exercise both outcomes.
  EXPECT_GT(reachable, 20);
  EXPECT_GT(unreachable, 3);
}

TEST(VoxelAStar, StraightLineInEmptyMap) {
  const OccupancyGrid g(10, 10, 10, 0.5);
  const std::optional<VoxelPath> p = voxelAStar(g, {0, 0, 0}, {9, 9, 9});
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->voxels.size(), 10u);
  EXPECT_NEAR(p->length_m, 9 * std::sqrt(3.0) * 0.5, 1e-12);
  expectValidPath(g, *p, {0, 0, 0}, {9, 9, 9});
}

TEST(VoxelAStar, DoesNotCutCorners) {
  // Diagonal blocked by one occupied voxel of its 2x2 block: the only way is not diagonal.
  OccupancyGrid g(2, 2, 1, 1.0);
  g.set({1, 0, 0}, kOccupied);
  const std::optional<VoxelPath> p = voxelAStar(g, {0, 0, 0}, {1, 1, 0});
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->voxels.size(), 3u);  // (0,0) -> (0,1) -> (1,1)
  EXPECT_NEAR(p->length_m, 2.0, 1e-12);
  g.set({0, 1, 0}, kOccupied);
  EXPECT_FALSE(voxelAStar(g, {0, 0, 0}, {1, 1, 0}).has_value());

  // A body diagonal needs all 8 voxels of its cube free.
  OccupancyGrid c(2, 2, 2, 1.0);
  c.set({1, 1, 0}, kOccupied);
  const std::optional<VoxelPath> q = voxelAStar(c, {0, 0, 0}, {1, 1, 1});
  ASSERT_TRUE(q.has_value());
  EXPECT_GT(q->voxels.size(), 2u);
  EXPECT_NEAR(q->length_m, 1.0 + std::sqrt(2.0), 1e-12);
}

TEST(VoxelAStar, BreaksTiesByLargerGThenSmallerIndex) {
  // Equal f: the deeper node first, so (0,0) -> (1,1) -> (2,1) rather than the straight step.
  const OccupancyGrid open(3, 3, 1, 1.0);
  const std::optional<VoxelPath> p = voxelAStar(open, {0, 0, 0}, {2, 1, 0});
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->voxels, (std::vector<Voxel>{{0, 0, 0}, {1, 1, 0}, {2, 1, 0}}));
  // Equal f and g around a blocked middle voxel: the side with smaller linear indices.
  OccupancyGrid g(3, 3, 1, 1.0);
  g.set({1, 1, 0}, kOccupied);
  const std::optional<VoxelPath> q = voxelAStar(g, {0, 1, 0}, {2, 1, 0});
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->voxels, (std::vector<Voxel>{{0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}}));
}

TEST(VoxelAStar, UnreachableAndInvalidEndpointsGiveNullopt) {
  OccupancyGrid g(9, 6, 5, 0.3);
  for (int y = 0; y < 6; ++y) {
    for (int z = 0; z < 5; ++z) {
      g.set({4, y, z}, kOccupied);
    }
  }
  EXPECT_FALSE(voxelAStar(g, {1, 1, 1}, {7, 3, 3}).has_value());
  EXPECT_FALSE(voxelAStar(g, {1, 1, 1}, {4, 1, 1}).has_value());   // goal occupied
  EXPECT_FALSE(voxelAStar(g, {4, 2, 2}, {1, 1, 1}).has_value());   // start occupied
  EXPECT_FALSE(voxelAStar(g, {-1, 0, 0}, {1, 1, 1}).has_value());  // start outside
  EXPECT_FALSE(voxelAStar(g, {1, 1, 1}, {9, 0, 0}).has_value());   // goal outside
  EXPECT_TRUE(voxelAStar(g, {1, 1, 1}, {3, 5, 4}).has_value());
}

TEST(VoxelAStar, StartEqualsGoal) {
  const OccupancyGrid g(3, 3, 3, 0.3);
  const std::optional<VoxelPath> p = voxelAStar(g, {1, 2, 0}, {1, 2, 0});
  ASSERT_TRUE(p.has_value());
  ASSERT_EQ(p->voxels.size(), 1u);
  EXPECT_EQ(p->voxels[0], (Voxel{1, 2, 0}));
  EXPECT_EQ(p->length_m, 0.0);
}

TEST(VoxelAStar, ForestPathIsDeterministicAndOptimal) {
  ForestOptions o;
  o.seed = 3;
  const OccupancyGrid g = inflateVoxels26(generateForest(o), 1);
  const Voxel start = g.voxelOf(Vec3(3.0, 6.0, 6.0)), goal = g.voxelOf(Vec3(47.0, 6.0, 6.0));
  ASSERT_TRUE(g.isFree(start) && g.isFree(goal));
  const std::optional<VoxelPath> a = voxelAStar(g, start, goal);
  const std::optional<VoxelPath> b = voxelAStar(g, start, goal);
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(a->voxels, b->voxels);
  expectValidPath(g, *a, start, goal);
  EXPECT_GE(a->length_m, (g.centreOf(goal) - g.centreOf(start)).norm() - 1e-9);
  const std::vector<double> d = bruteDistances(g, start);
  EXPECT_NEAR(a->length_m, d[g.linearIndex(goal)] * g.resolutionM(), 1e-9);
}

}  // namespace
}  // namespace voxroad
