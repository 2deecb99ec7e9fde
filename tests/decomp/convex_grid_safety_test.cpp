// Safety and output-contract properties of the expansion on random maps (fixed seeds) and on
// forest maps: every polytope is safe (exact test), lies in its own grid, and the region's
// fields are consistent; the output is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>

#include "test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/decomp/safe_corridor.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/io/nrrd.hpp"

namespace voxroad {
namespace {

using test::TestRng;

// Scattered voxels plus six solid blocks (large flat and stepped faces).
OccupancyGrid randomMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  return test::randomMap(seed, nx, ny, nz, fill, {0.2, Vec3(-1.0, 0.5, 2.0), 6, 5});
}

void expectRegionContract(const OccupancyGrid& g, const Region& r) {
  ASSERT_FALSE(r.voxels.empty());
  EXPECT_TRUE(std::is_sorted(r.voxels.begin(), r.voxels.end()));
  EXPECT_TRUE(std::adjacent_find(r.voxels.begin(), r.voxels.end()) == r.voxels.end());
  EXPECT_TRUE(std::binary_search(r.voxels.begin(), r.voxels.end(),
                                 static_cast<std::uint32_t>(g.linearIndex(r.seed))));
  for (std::uint32_t v : r.voxels) {
    const Voxel c = g.voxelOfIndex(v);
    ASSERT_TRUE(g.isFree(c));
    ASSERT_TRUE(r.box.contains(c));
  }
  EXPECT_EQ(countPenetrations(g, r), 0)
      << "seed " << r.seed.x << "," << r.seed.y << "," << r.seed.z;
  EXPECT_TRUE(regionInsideOwnGrid(g, r));
  EXPECT_GT(r.inscribed_radius_m, 0.0);
  EXPECT_TRUE(r.polytope.contains(r.interior_point_m));
  EXPECT_LE(r.irredundantConstraints(), r.rawConstraints());
  for (int i = 0; i < r.polytope_raw.rows(); ++i) {
    EXPECT_NEAR(r.polytope_raw.A().row(i).norm(), 1.0, 1e-12);
  }
  // Removing redundant rows must not change the set: compare on the vertices of the raw one.
  for (const Eigen::Vector3d& p : r.polytope_raw.vertices()) {
    EXPECT_TRUE(r.polytope.contains(p, 1e-9));
  }
  for (const Eigen::Vector3d& p : r.polytope.vertices()) {
    EXPECT_TRUE(r.polytope_raw.contains(p, 1e-9));
  }
}

struct SafetyCase {
  ExpansionMode mode;
  int max_expansions;
  double fill;
};

class RandomMapSafety : public ::testing::TestWithParam<SafetyCase> {};

TEST_P(RandomMapSafety, EveryRegionIsSafeAndWellFormed) {
  const SafetyCase c = GetParam();
  DecompositionOptions options;
  options.mode = c.mode;
  options.max_expansions = c.max_expansions;
  ConvexGridScratch scratch;
  for (std::uint64_t map_seed = 1; map_seed <= 4; ++map_seed) {
    const OccupancyGrid g = randomMap(map_seed, 26, 22, 18, c.fill);
    TestRng rng{map_seed * 977};
    int grown = 0;
    for (int attempt = 0; attempt < 400 && grown < 50; ++attempt) {
      const Voxel s{rng.below(g.nx()), rng.below(g.ny()), rng.below(g.nz())};
      if (!g.isFree(s)) continue;
      ++grown;
      const Region r = growRegion(g, s, options, scratch);
      SCOPED_TRACE(testing::Message()
                   << "map " << map_seed << " seed " << s.x << "," << s.y << "," << s.z);
      expectRegionContract(g, r);
    }
    EXPECT_EQ(grown, 50);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, RandomMapSafety,
                         ::testing::Values(SafetyCase{ExpansionMode::kLegacy, 36, 0.08},
                                           SafetyCase{ExpansionMode::kShapeAware, 36, 0.08},
                                           SafetyCase{ExpansionMode::kLegacy, 90, 0.03},
                                           SafetyCase{ExpansionMode::kShapeAware, 90, 0.03},
                                           SafetyCase{ExpansionMode::kShapeAware, 36, 0.2}),
                         [](const auto& info) {
                           return std::string(toString(info.param.mode)) + "_n" +
                                  std::to_string(info.param.max_expansions) + "_fill" +
                                  std::to_string(static_cast<int>(info.param.fill * 100));
                         });

TEST(ConvexGridDeterminism, SameInputGivesIdenticalRegions) {
  const OccupancyGrid g = randomMap(7, 24, 24, 16, 0.06);
  DecompositionOptions options;
  ConvexGridScratch a, b;
  // The second scratch first grows another region so that stale state would show.
  std::size_t first_free = 0;
  while (!g.isFree(g.voxelOfIndex(first_free)))
    ++first_free;
  (void)growRegion(g, g.voxelOfIndex(first_free), options, b);
  for (const Voxel s : {Voxel{12, 12, 8}, Voxel{3, 20, 2}, Voxel{22, 2, 14}}) {
    if (!g.isFree(s)) continue;
    const Region r1 = growRegion(g, s, options, a);
    const Region r2 = growRegion(g, s, options, b);
    EXPECT_EQ(r1.voxels, r2.voxels);
    EXPECT_EQ(r1.polytope_raw.A(), r2.polytope_raw.A());
    EXPECT_EQ(r1.polytope_raw.b(), r2.polytope_raw.b());
    EXPECT_EQ(r1.polytope.A(), r2.polytope.A());
    EXPECT_EQ(r1.interior_point_m, r2.interior_point_m);
  }
}

TEST(SafeCorridor, GeneratedForestCorridorIsSafeInBothModes) {
  ForestOptions forest;
  forest.seed = 3;
  const OccupancyGrid g = generateForest(forest);
  const auto path = planCorridorPath(g, Vec3(3, 6, 6), Vec3(47, 6, 6));
  ASSERT_TRUE(path.has_value());
  for (ExpansionMode mode : {ExpansionMode::kLegacy, ExpansionMode::kShapeAware}) {
    SCOPED_TRACE(toString(mode));
    CorridorOptions options;
    options.decomposition.mode = mode;
    ConvexGridScratch scratch;
    const SafeCorridor corridor = buildSafeCorridor(g, *path, options, scratch);
    ASSERT_GE(corridor.regions.size(), 10u);
    for (const Region& r : corridor.regions)
      expectRegionContract(g, r);
    // Every path sample before the end lies in some region.
    for (std::size_t i = 0; i + 1 < path->size(); ++i) {
      bool inside = false;
      for (const Region& r : corridor.regions)
        inside = inside || r.polytope.contains((*path)[i]);
      EXPECT_TRUE(inside) << "waypoint " << i;
    }
  }
}

// extent_regression.nrrd: voxels (80..90, 12..29, 7..23) of forest_01 inflated for a 0.1 m
// sphere (11 x 18 x 17 voxels of 0.3 m). From seed (4, 7, 5) with 60 attempts, a +z layer's
// recorded extent along -x once came from its last non-empty edge line, one voxel short of the
// layer's real cells; the next layer's shrink went unseen, and the polytope entered 8 occupied
// voxels. Every free voxel of the crop is a seed here, with three attempt counts.
TEST(ConvexGridSafety, LayerExtentsCountEveryCellOfTheLayer) {
  const OccupancyGrid g =
      readNrrd(std::string(VOXROAD_TESTS_DIR) + "/decomp/extent_regression.nrrd");
  DecompositionOptions options;
  options.max_expansions = 60;
  const Region first = growRegion(g, Voxel{4, 7, 5}, options);
  EXPECT_EQ(countPenetrations(g, first), 0);
  EXPECT_TRUE(regionInsideOwnGrid(g, first));
  ConvexGridScratch scratch;
  int seeds = 0;
  for (int n : {36, 60, 100}) {
    options.max_expansions = n;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (g.at(i) != kFree) continue;
      const Region r = growRegion(g, g.voxelOfIndex(i), options, scratch);
      ++seeds;
      ASSERT_TRUE(regionInsideOwnGrid(g, r)) << "seed " << i << ", n = " << n;
    }
  }
  EXPECT_GT(seeds, 1000);
}

// The same on the shared forest benchmark maps, from every 23rd free voxel (each map had a few
// regions outside their grid before the extents were measured over the layer).
TEST(ConvexGridSafety, ForestMapRegionsLieInTheirGrids) {
  if (test::sharedMapsDir().empty()) GTEST_SKIP() << "../shared/maps not found";
  ConvexGridScratch scratch;
  DecompositionOptions options;
  options.max_expansions = 60;
  for (const char* name : {"forest/forest_00.nrrd", "forest/forest_05.nrrd"}) {
    const OccupancyGrid g = readNrrd(test::sharedMap(name));
    for (std::size_t i = 0; i < g.size(); i += 23) {
      if (g.at(i) != kFree) continue;
      const Region r = growRegion(g, g.voxelOfIndex(i), options, scratch);
      ASSERT_TRUE(regionInsideOwnGrid(g, r)) << name << " seed " << i;
    }
  }
}

}  // namespace
}  // namespace voxroad
