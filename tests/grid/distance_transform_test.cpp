#include "voxroad/grid/distance_transform.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

/// Random grid from raw mt19937 output (the engine, unlike the distributions, is portable).
OccupancyGrid randomGrid(std::mt19937& rng, int nx, int ny, int nz, unsigned percent,
                         double res = 0.3) {
  OccupancyGrid g(nx, ny, nz, res, Vec3(1.0, -2.0, 0.5));
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.set(i, rng() % 100 < percent ? 1 : 0);
  }
  return g;
}

std::vector<double> bruteSquaredVoxels(const OccupancyGrid& g) {
  std::vector<double> d(g.size(), std::numeric_limits<double>::infinity());
  for (std::size_t a = 0; a < g.size(); ++a) {
    const Voxel va = g.voxelOfIndex(a);
    for (std::size_t b = 0; b < g.size(); ++b) {
      if (g.at(b) == kFree) continue;
      const Voxel vb = g.voxelOfIndex(b);
      const double dx = va.x - vb.x, dy = va.y - vb.y, dz = va.z - vb.z;
      d[a] = std::min(d[a], dx * dx + dy * dy + dz * dz);
    }
  }
  return d;
}

void expectMatchesBruteForce(const OccupancyGrid& g) {
  const std::vector<double> expected = bruteSquaredVoxels(g);
  const std::vector<float> sq = squaredDistanceTransformVoxels(g);
  const std::vector<float> metres = distanceTransformM(g);
  ASSERT_EQ(sq.size(), g.size());
  ASSERT_EQ(metres.size(), g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    ASSERT_EQ(static_cast<double>(sq[i]), expected[i])
        << "voxel " << i << " of " << g.nx() << "x" << g.ny() << "x" << g.nz();
    const double expected_m = std::sqrt(expected[i]) * g.resolutionM();
    if (std::isinf(expected_m)) {
      ASSERT_TRUE(std::isinf(metres[i]));
    } else {
      ASSERT_NEAR(metres[i], expected_m, 1e-6 * (1.0 + expected_m));
    }
  }
}

TEST(DistanceTransform, MatchesBruteForceOnRandomSmallGrids) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 60; ++trial) {
    const int nx = 1 + static_cast<int>(rng() % 12);
    const int ny = 1 + static_cast<int>(rng() % 12);
    const int nz = 1 + static_cast<int>(rng() % 12);
    const unsigned percent = rng() % 4 == 0 ? 1 : rng() % 40;
    expectMatchesBruteForce(randomGrid(rng, nx, ny, nz, percent));
  }
}

TEST(DistanceTransform, MatchesBruteForceOnThinAndWideGrids) {
  std::mt19937 rng(777);
  // Lines longer than the gather batch, and degenerate single-voxel axes.
  expectMatchesBruteForce(randomGrid(rng, 70, 9, 5, 2));
  expectMatchesBruteForce(randomGrid(rng, 1, 1, 40, 10));
  expectMatchesBruteForce(randomGrid(rng, 40, 1, 1, 10));
  expectMatchesBruteForce(randomGrid(rng, 1, 37, 3, 5));
}

TEST(DistanceTransform, MatchesBruteForceWithFewObstaclesOnLongLines) {
  // Few sites per line: parabolas far apart, with large values from the earlier passes, so
  // that some take over before the line's start or after its end.
  std::mt19937 rng(4242);
  for (int trial = 0; trial < 8; ++trial) {
    expectMatchesBruteForce(randomGrid(rng, 2 + trial, 45, 35, 1));
  }
}

TEST(DistanceTransform, ThreadCountDoesNotChangeTheResult) {
  std::mt19937 rng(99);
  for (const OccupancyGrid& g : {randomGrid(rng, 23, 17, 11, 8), randomGrid(rng, 5, 2, 3, 20),
                                 randomGrid(rng, 40, 1, 1, 10)}) {
    const std::vector<float> one = squaredDistanceTransformVoxels(g, 1);
    for (int threads : {2, 3, 7, 64}) {
      EXPECT_EQ(squaredDistanceTransformVoxels(g, threads), one) << threads << " threads";
    }
  }
  EXPECT_THROW(squaredDistanceTransformVoxels(randomGrid(rng, 3, 3, 3, 10), 0), InputError);
}

TEST(DistanceTransform, RejectsAxesLongerThanSupported) {
  const OccupancyGrid g((1 << 20) + 1, 1, 1, 0.01);
  try {
    squaredDistanceTransformVoxels(g);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1048577 x 1 x 1 voxels; at most 1048576 per axis"),
              std::string::npos)
        << e.what();
  }
}

TEST(DistanceTransform, SingleObstacleGivesEuclideanDistance) {
  OccupancyGrid g(9, 7, 5, 0.5);
  g.set({2, 3, 4}, kOccupied);
  const std::vector<float> d = distanceTransformM(g);
  EXPECT_EQ(d[g.linearIndex(2, 3, 4)], 0.0f);
  EXPECT_FLOAT_EQ(d[g.linearIndex(8, 0, 0)], static_cast<float>(0.5 * std::sqrt(36 + 9 + 16)));
}

TEST(DistanceTransform, EmptyMapIsInfinite) {
  const OccupancyGrid g(5, 4, 3, 0.2);
  for (float v : distanceTransformM(g)) {
    EXPECT_TRUE(std::isinf(v) && v > 0);
  }
}

OccupancyGrid bruteInflate26(const OccupancyGrid& g, int r) {
  OccupancyGrid out = g;
  for (std::size_t a = 0; a < g.size(); ++a) {
    const Voxel v = g.voxelOfIndex(a);
    for (std::size_t b = 0; b < g.size() && out.at(a) == kFree; ++b) {
      const Voxel w = g.voxelOfIndex(b);
      const int cheb = std::max({std::abs(v.x - w.x), std::abs(v.y - w.y), std::abs(v.z - w.z)});
      if (g.at(b) != kFree && cheb <= r) out.set(a, kOccupied);
    }
  }
  return out;
}

TEST(InflateVoxels26, MatchesBruteForce) {
  std::mt19937 rng(4242);
  for (int trial = 0; trial < 30; ++trial) {
    const OccupancyGrid g =
        randomGrid(rng, 1 + static_cast<int>(rng() % 11), 1 + static_cast<int>(rng() % 11),
                   1 + static_cast<int>(rng() % 11), rng() % 10);
    for (int r : {1, 2, 3, 20}) {
      EXPECT_EQ(inflateVoxels26(g, r).cells(), bruteInflate26(g, r).cells())
          << "trial " << trial << " r " << r;
    }
  }
}

TEST(InflateVoxels26, OneVoxelGivesCube) {
  OccupancyGrid g(5, 5, 5, 0.3);
  g.set({0, 2, 4}, kOccupied);
  const OccupancyGrid out = inflateVoxels26(g, 1);
  EXPECT_EQ(out.countOccupied(), 2u * 3u * 2u);  // clipped at the map faces
  EXPECT_TRUE(out.isOccupied({1, 3, 3}));
  EXPECT_TRUE(out.isFree({2, 2, 4}));
}

TEST(InflateVoxels26, ZeroIsIdentityAndNegativeThrows) {
  std::mt19937 rng(6);
  const OccupancyGrid g = randomGrid(rng, 6, 5, 4, 20);
  EXPECT_EQ(inflateVoxels26(g, 0).cells(), g.cells());
  EXPECT_THROW(inflateVoxels26(g, -1), InputError);
}

}  // namespace
}  // namespace voxroad
