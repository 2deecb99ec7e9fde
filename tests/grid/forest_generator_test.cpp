#include "voxroad/grid/forest_generator.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <utility>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

TEST(ForestGenerator, DefaultMapHasPaperDimensions) {
  const OccupancyGrid g = generateForest(ForestOptions{});
  EXPECT_EQ(g.nx(), 167);
  EXPECT_EQ(g.ny(), 40);
  EXPECT_EQ(g.nz(), 40);
  EXPECT_EQ(g.resolutionM(), 0.3);
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
}

TEST(ForestGenerator, IsDeterministicPerSeed) {
  ForestOptions a;
  a.seed = 7;
  const OccupancyGrid g1 = generateForest(a);
  const OccupancyGrid g2 = generateForest(a);
  EXPECT_EQ(g1.cells(), g2.cells());
  ForestOptions b = a;
  b.seed = 8;
  EXPECT_NE(generateForest(b).cells(), g1.cells());
}

TEST(ForestGenerator, KeepFreeBlocksAreFree) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    ForestOptions o;
    o.seed = seed;
    o.obstacles = 3000;  // dense enough that the blocks would be hit without the rule
    o.fill_probability = 1.0;
    const OccupancyGrid g = generateForest(o);
    for (const Vec3& p : o.keep_free_m) {
      const Voxel c = g.voxelOf(p);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            EXPECT_TRUE(g.isFree({c.x + dx, c.y + dy, c.z + dz})) << "seed " << seed;
          }
        }
      }
    }
    EXPECT_GT(g.countOccupied(), g.size() / 4);
  }
}

TEST(ForestGenerator, OccupiedFractionIsPlausible) {
  // The shared Python maps hold 4.4 - 5.1 % occupied voxels (400 cubes of ~70 voxels, half full).
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    ForestOptions o;
    o.seed = seed;
    const OccupancyGrid g = generateForest(o);
    const double fraction = static_cast<double>(g.countOccupied()) / static_cast<double>(g.size());
    EXPECT_GT(fraction, 0.035) << "seed " << seed;
    EXPECT_LT(fraction, 0.065) << "seed " << seed;
  }
}

TEST(ForestGenerator, FullCubeHasRoundedSideAndIsContiguous) {
  // side = round(side_m / res) voxels: 1.0 / 0.3 = 3.33 -> 3, 1.2 -> 4, 1.4 -> 4.67 -> 5.
  const std::pair<double, int> cases[] = {{1.0, 3}, {1.2, 4}, {1.4, 5}, {0.3, 1}};
  for (const auto& [side_m, side] : cases) {
    int unclipped = 0;
    for (std::uint64_t seed = 0; seed < 30; ++seed) {
      ForestOptions o;
      o.seed = seed;
      o.size_m = Vec3(12.0, 12.0, 12.0);
      o.obstacles = 1;
      o.min_side_m = side_m;
      o.max_side_m = side_m;
      o.fill_probability = 1.0;
      o.keep_free_m.clear();
      const OccupancyGrid g = generateForest(o);
      Vec3i lo = Vec3i::Constant(1000), hi = Vec3i::Constant(-1);
      for (std::size_t i = 0; i < g.size(); ++i) {
        if (g.at(i) == kFree) continue;
        const Voxel v = g.voxelOfIndex(i);
        lo = lo.cwiseMin(Vec3i(v.x, v.y, v.z));
        hi = hi.cwiseMax(Vec3i(v.x, v.y, v.z));
      }
      ASSERT_GE(hi.minCoeff(), 0) << "seed " << seed;
      const Vec3i extent = hi - lo + Vec3i::Ones();
      EXPECT_EQ(static_cast<std::size_t>(extent.prod()), g.countOccupied()) << "seed " << seed;
      EXPECT_LE(extent.maxCoeff(), side);
      // x0 = int(c / res) - side / 2 with c in [0, 12): the full cube unless a map face clips it.
      if (lo.minCoeff() > 0 && hi.maxCoeff() < 39) {
        EXPECT_EQ(extent, Vec3i::Constant(side)) << "seed " << seed << " side_m " << side_m;
        ++unclipped;
      }
    }
    EXPECT_GT(unclipped, 10) << "side_m " << side_m;
  }
}

TEST(ForestGenerator, NoObstaclesGivesEmptyMap) {
  ForestOptions o;
  o.obstacles = 0;
  EXPECT_EQ(generateForest(o).countOccupied(), 0u);
}

void expectInvalid(const ForestOptions& o, const std::string& field, const std::string& value) {
  try {
    o.validate();
    FAIL() << "no exception for " << field;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(field), std::string::npos) << what;
    EXPECT_NE(what.find(value), std::string::npos) << what;
  }
  EXPECT_THROW(generateForest(o), InputError);
}

TEST(ForestGenerator, ValidateNamesTheBadField) {
  EXPECT_NO_THROW(ForestOptions{}.validate());
  ForestOptions o;
  o.resolution_m = -0.3;
  expectInvalid(o, "resolution_m", "-0.3");
  o = ForestOptions{};
  o.resolution_m = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(o, "resolution_m", "nan");
  o = ForestOptions{};
  o.size_m.y() = 0.0;
  expectInvalid(o, "size_m.y", "0");
  o = ForestOptions{};
  o.size_m.z() = 0.1;
  expectInvalid(o, "size_m.z", "0.1");
  o = ForestOptions{};
  o.obstacles = -4;
  expectInvalid(o, "obstacles", "-4");
  o = ForestOptions{};
  o.min_side_m = -1.0;
  expectInvalid(o, "min_side_m", "-1");
  o = ForestOptions{};
  o.max_side_m = 0.5;
  expectInvalid(o, "max_side_m", "0.5");
  o = ForestOptions{};
  o.fill_probability = 1.5;
  expectInvalid(o, "fill_probability", "1.5");
  o = ForestOptions{};
  o.keep_free_m[1] = Vec3(47.0, 13.0, 6.0);
  expectInvalid(o, "keep_free_m[1].y", "13");
  o = ForestOptions{};
  o.size_m = Vec3(1e6, 1e6, 1e6);
  expectInvalid(o, "size_m", "voxels");
}

}  // namespace
}  // namespace voxroad
