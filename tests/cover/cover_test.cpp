// Full free-space cover on random small maps (fixed seeds), maps with disconnected pockets and
// 1-voxel passages, and one shared forest map: 100 % grid coverage, safe regions, exact stats,
// determinism and thread independence.
#include "voxroad/cover/cover.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/error.hpp"
#include "voxroad/io/nrrd.hpp"

namespace voxroad {
namespace {

OccupancyGrid randomMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  return test::randomMap(seed, nx, ny, nz, fill, {0.2, Vec3(-1.0, 0.5, 2.0), 4, 4});
}

// Three pockets split by full walls, one pocket joined to the next by a 1-voxel tunnel, and a
// bent 1-voxel tube closed at both ends.
OccupancyGrid pocketsMap() {
  OccupancyGrid g(20, 9, 7, 0.25);
  for (int z = 0; z < g.nz(); ++z)
    for (int y = 0; y < g.ny(); ++y) {
      g.set(Voxel{6, y, z}, kOccupied);
      g.set(Voxel{13, y, z}, kOccupied);
    }
  g.set(Voxel{13, 4, 3}, kFree);  // tunnel between the second and third pocket
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 3; ++z)
        g.set(Voxel{x, y, z}, kOccupied);
  for (int x = 0; x < 5; ++x)
    g.set(Voxel{x, 1, 1}, kFree);  // a sealed 1-voxel tube ...
  g.set(Voxel{4, 2, 1}, kFree);    // ... with a bend
  return g;
}

struct Counts {
  std::int64_t free = 0, grid = 0, centre = 0;
};

Counts bruteForceCounts(const OccupancyGrid& g, const std::vector<Region>& regions) {
  Counts c;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.at(i) != kFree) continue;
    ++c.free;
    const Voxel v = g.voxelOfIndex(i);
    const Vec3 p = g.centreOf(v);
    bool in_grid = false, in_poly = false;
    for (const Region& r : regions) {
      in_grid = in_grid ||
                std::binary_search(r.voxels.begin(), r.voxels.end(), static_cast<std::uint32_t>(i));
      in_poly = in_poly || r.polytope.contains(p);
    }
    c.grid += in_grid;
    c.centre += in_poly;
  }
  return c;
}

// Regions (in output order) needed for each fraction of coverCurveFractions().
std::vector<int> bruteForceCurve(const OccupancyGrid& g, const std::vector<Region>& regions,
                                 std::int64_t free_voxels) {
  std::vector<int> curve;
  for (double f : coverCurveFractions()) {
    std::vector<std::uint8_t> seen(g.size(), 0);
    std::int64_t covered = 0;
    int needed = -1;
    for (std::size_t r = 0; r < regions.size() && needed < 0; ++r) {
      for (std::uint32_t v : regions[r].voxels) {
        covered += seen[v] ? 0 : 1;
        seen[v] = 1;
      }
      if (static_cast<double>(covered) >= f * static_cast<double>(free_voxels)) {
        needed = static_cast<int>(r) + 1;
      }
    }
    curve.push_back(needed);
  }
  return curve;
}

void expectSameRegions(const std::vector<Region>& a, const std::vector<Region>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].voxels, b[i].voxels);
    EXPECT_EQ(a[i].polytope_raw.A(), b[i].polytope_raw.A());
    EXPECT_EQ(a[i].polytope_raw.b(), b[i].polytope_raw.b());
    EXPECT_EQ(a[i].polytope.b(), b[i].polytope.b());
    EXPECT_EQ(a[i].interior_point_m, b[i].interior_point_m);
  }
}

void checkCover(const OccupancyGrid& g, const CoverOptions& options) {
  CoverStats stats;
  const std::vector<Region> regions = coverFreeSpace(g, options, &stats);
  const Counts counts = bruteForceCounts(g, regions);
  ASSERT_GT(counts.free, 0);
  EXPECT_EQ(counts.grid, counts.free) << "grid coverage must be 100 %";
  EXPECT_EQ(stats.status, CoverStatus::kComplete);
  EXPECT_EQ(stats.regions, static_cast<int>(regions.size()));
  EXPECT_EQ(stats.free_voxels, counts.free);
  EXPECT_DOUBLE_EQ(stats.grid_coverage, 1.0);
  EXPECT_DOUBLE_EQ(stats.centre_coverage,
                   static_cast<double>(counts.centre) / static_cast<double>(counts.free));
  ASSERT_EQ(stats.regions_at_grid_coverage.size(), coverCurveFractions().size());
  EXPECT_EQ(stats.regions_at_grid_coverage, bruteForceCurve(g, regions, counts.free));
  for (const Region& r : regions) {
    EXPECT_EQ(countPenetrations(g, r), 0)
        << "seed " << r.seed.x << "," << r.seed.y << "," << r.seed.z;
    EXPECT_TRUE(regionInsideOwnGrid(g, r));
    EXPECT_GT(r.inscribed_radius_m, 0.0);
    EXPECT_TRUE(r.polytope.contains(r.interior_point_m));
  }
  // Determinism, and the same regions with two threads.
  CoverOptions two = options;
  two.threads = options.threads == 1 ? 2 : 1;
  expectSameRegions(regions, coverFreeSpace(g, options));
  expectSameRegions(regions, coverFreeSpace(g, two));
}

TEST(Cover, RandomMaps) {
  CoverOptions options;
  options.threads = 1;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    checkCover(randomMap(seed, 14, 11, 9, 0.12 + 0.05 * static_cast<double>(seed % 4)), options);
  }
}

TEST(Cover, OptionVariants) {
  const OccupancyGrid g = randomMap(21, 15, 12, 8, 0.15);
  CoverOptions options;
  options.threads = 1;
  options.prune_redundant = false;
  checkCover(g, options);
  options.prune_redundant = true;
  options.seeding = SeedingStrategy::kScanOrder;
  checkCover(g, options);
  options.centre_repair = false;
  checkCover(g, options);
  options.centre_repair = true;
  options.centre_repair_expansions = 0;
  checkCover(g, options);
  options.legacy_candidates = true;
  options.centre_coverage_goal = 0.9;
  checkCover(g, options);
  options.decomposition.mode = ExpansionMode::kLegacy;
  options.decomposition.max_expansions = 12;
  checkCover(g, options);
}

TEST(Cover, PruningNeverAddsRegions) {
  const OccupancyGrid g = randomMap(5, 16, 12, 10, 0.18);
  CoverOptions options;
  options.threads = 1;
  options.centre_coverage_goal = 1.0;
  CoverStats pruned, raw;
  (void)coverFreeSpace(g, options, &pruned);
  options.prune_redundant = false;
  (void)coverFreeSpace(g, options, &raw);
  EXPECT_LE(pruned.regions, raw.regions);
  EXPECT_DOUBLE_EQ(pruned.centre_coverage, raw.centre_coverage);
}

// A lower centre goal may only drop regions, never below the goal (or what was reachable).
TEST(Cover, CentreCoverageGoal) {
  const OccupancyGrid g = randomMap(8, 16, 12, 10, 0.2);
  CoverOptions options;
  options.legacy_candidates = true;
  CoverStats all, part;
  (void)coverFreeSpace(g, options, &all);
  options.centre_coverage_goal = 0.9;
  const std::vector<Region> regions = coverFreeSpace(g, options, &part);
  EXPECT_LE(part.regions, all.regions);
  EXPECT_GE(part.centre_coverage, std::min(0.9, all.centre_coverage) - 1e-12);
  EXPECT_EQ(bruteForceCounts(g, regions).grid, part.free_voxels);
}

// With the repair every centre is inside some candidate, so a goal of 1 keeps them all; without
// it some are lost on maps with chamfered corners. The result does not depend on the threads.
TEST(Cover, CentreRepairReachesEveryCentre) {
  int raised = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const OccupancyGrid g = randomMap(seed + 30, 18, 14, 10, 0.15);
    CoverOptions options;
    options.threads = 1;
    options.centre_coverage_goal = 1.0;
    options.centre_repair = false;
    CoverStats plain, repaired, repaired2;
    (void)coverFreeSpace(g, options, &plain);
    options.centre_repair = true;
    const std::vector<Region> one = coverFreeSpace(g, options, &repaired);
    options.threads = 2;
    const std::vector<Region> two = coverFreeSpace(g, options, &repaired2);
    EXPECT_DOUBLE_EQ(repaired.centre_coverage, 1.0) << "map " << seed;
    EXPECT_EQ(bruteForceCounts(g, one).centre, repaired.free_voxels) << "map " << seed;
    raised += plain.centre_coverage < 1.0 ? 1 : 0;
    EXPECT_EQ(bruteForceCounts(g, one).grid, repaired.free_voxels);
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t i = 0; i < one.size(); ++i)
      EXPECT_EQ(one[i].voxels, two[i].voxels);
  }
  EXPECT_GE(raised, 2);
}

// Asked for more repair attempts than the walk has, the repair still reaches every centre.
TEST(Cover, CentreRepairWithMoreAttemptsThanTheWalk) {
  const OccupancyGrid g = randomMap(33, 18, 14, 10, 0.15);
  CoverOptions options;
  options.centre_coverage_goal = 1.0;
  options.decomposition.max_expansions = 6;
  options.centre_repair_expansions = 50;
  CoverStats stats;
  const std::vector<Region> regions = coverFreeSpace(g, options, &stats);
  EXPECT_DOUBLE_EQ(stats.centre_coverage, 1.0);
  EXPECT_EQ(bruteForceCounts(g, regions).centre, stats.free_voxels);
}

// The default goal keeps at least that share of the centres.
TEST(Cover, DefaultGoalKeepsItsShareOfTheCentres) {
  const OccupancyGrid g = randomMap(40, 20, 16, 12, 0.15);
  CoverStats stats;
  const std::vector<Region> regions = coverFreeSpace(g, {}, &stats);
  const double goal = CoverOptions{}.centre_coverage_goal;
  EXPECT_GE(static_cast<double>(bruteForceCounts(g, regions).centre),
            std::ceil(goal * static_cast<double>(stats.free_voxels) - 1e-9));
}

TEST(Cover, DisconnectedPocketsAndThinPassages) {
  CoverOptions options;
  options.threads = 2;
  checkCover(pocketsMap(), options);
}

TEST(Cover, NoFreeSpace) {
  OccupancyGrid g(4, 4, 4, 0.5);
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  CoverStats stats;
  stats.status = CoverStatus::kComplete;
  EXPECT_TRUE(coverFreeSpace(g, {}, &stats).empty());
  EXPECT_EQ(stats.status, CoverStatus::kNoFreeSpace);
  EXPECT_EQ(stats.regions, 0);
}

TEST(Cover, SingleFreeVoxel) {
  OccupancyGrid g(3, 3, 3, 0.5);
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  g.set(Voxel{1, 1, 1}, kFree);
  CoverStats stats;
  const std::vector<Region> regions = coverFreeSpace(g, {}, &stats);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_DOUBLE_EQ(stats.centre_coverage, 1.0);
}

TEST(Cover, ProgressEndsAtOne) {
  std::vector<double> seen;
  (void)coverFreeSpace(randomMap(3, 10, 10, 10, 0.2), {}, nullptr,
                       [&](double f) { seen.push_back(f); });
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
}

TEST(CoverOptions, ValidateNamesTheField) {
  CoverOptions o;
  o.threads = -1;
  try {
    o.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CoverOptions.threads"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  o = CoverOptions{};
  o.centre_coverage_goal = 0.0;
  EXPECT_THROW(o.validate(), InputError);
  o = CoverOptions{};
  o.centre_repair_expansions = -2;
  test::expectInputErrorWith([&] { o.validate(); },
                             "centre_repair_expansions: must be >= 0, got -2");
  o = CoverOptions{};
  o.decomposition.max_expansions = -3;
  try {
    (void)coverFreeSpace(OccupancyGrid(2, 2, 2, 1.0), o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_expansions"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parseSeedingStrategy("scan_order"), SeedingStrategy::kScanOrder);
  EXPECT_STREQ(toString(parseSeedingStrategy("max_clearance")), "max_clearance");
  EXPECT_THROW(parseSeedingStrategy("random"), InputError);
}

TEST(Cover, SharedForestMap) {
  VOXROAD_REQUIRE_SHARED(path, "forest/forest_00.nrrd");
  const OccupancyGrid g = readNrrd(path);
  CoverOptions options;
  options.threads = 1;
  CoverStats stats;
  const std::vector<Region> regions = coverFreeSpace(g, options, &stats);
  std::vector<std::uint8_t> covered(g.size(), 0);
  for (const Region& r : regions) {
    for (std::uint32_t v : r.voxels)
      covered[v] = 1;
  }
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.at(i) == kFree) {
      ASSERT_TRUE(covered[i]) << "free voxel " << i << " not covered";
    }
  }
  EXPECT_DOUBLE_EQ(stats.grid_coverage, 1.0);
  EXPECT_GE(stats.centre_coverage, 0.99);
  for (std::size_t i = 0; i < regions.size(); i += 97) {
    EXPECT_EQ(countPenetrations(g, regions[i]), 0);
  }
}

}  // namespace
}  // namespace voxroad
