// coverBound: the packing voxels share no grid (checked by growing every seed again), the bound
// never exceeds a real cover nor the exact minimum on tiny maps, grids are nested in
// max_expansions (which extends the bound to smaller n), thread independence and errors.
#include "voxroad/cover/cover_bound.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/cover/cover.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

OccupancyGrid randomMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  return test::randomMap(seed, nx, ny, nz, fill, {0.2, Vec3(0.5, -1.0, 0.0), 3, 3});
}

std::vector<std::vector<std::uint32_t>> allGrids(const OccupancyGrid& g,
                                                 const DecompositionOptions& d) {
  std::vector<std::vector<std::uint32_t>> grids;
  for (std::size_t v = 0; v < g.size(); ++v) {
    if (g.at(v) == kFree) grids.push_back(growRegion(g, g.voxelOfIndex(v), d).voxels.toVector());
  }
  return grids;
}

bool holds(const std::vector<std::uint32_t>& grid, std::uint32_t v) {
  return std::binary_search(grid.begin(), grid.end(), v);
}

TEST(CoverBound, SealedSingleVoxelsNeedOneRegionEach) {
  OccupancyGrid g(9, 5, 5, 0.1);
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  for (int x = 1; x < 9; x += 2)
    g.set(Voxel{x, 2, 2}, kFree);
  const CoverBound b = coverBound(g, CoverOptions::defaultDecomposition());
  EXPECT_EQ(b.free_voxels, 4);
  EXPECT_EQ(b.region_lower_bound, 4);
  EXPECT_EQ(b.single_grid_voxels, 4);
  EXPECT_DOUBLE_EQ(b.max_centre_coverage, 1.0);
}

TEST(CoverBound, PackingSharesNoGridAndNeverExceedsACover) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const OccupancyGrid g = randomMap(seed, 14, 11, 8, 0.2 + 0.05 * static_cast<double>(seed));
    for (const ExpansionMode mode : {ExpansionMode::kShapeAware, ExpansionMode::kLegacy}) {
      SCOPED_TRACE("map " + std::to_string(seed) + " mode " + toString(mode));
      CoverOptions o;
      o.decomposition.mode = mode;
      const CoverBound b = coverBound(g, o.decomposition);
      ASSERT_EQ(b.region_lower_bound, static_cast<std::int64_t>(b.packing.size()));
      ASSERT_GT(b.region_lower_bound, 0);
      for (const auto& grid : allGrids(g, o.decomposition)) {
        const auto n = std::count_if(b.packing.begin(), b.packing.end(),
                                     [&](std::uint32_t v) { return holds(grid, v); });
        ASSERT_LE(n, 1) << "a grid holds two packing voxels";
      }
      // The repair's regions have fewer attempts, so their grids are inside grids of the bound
      // (which still holds) but their polytopes are not bounded by it.
      CoverStats stats;
      const std::vector<Region> cover = coverFreeSpace(g, o, &stats);
      EXPECT_LE(b.region_lower_bound, static_cast<std::int64_t>(cover.size()));
      o.centre_repair = false;
      o.centre_coverage_goal = 1.0;
      CoverStats plain;
      EXPECT_LE(b.region_lower_bound,
                static_cast<std::int64_t>(coverFreeSpace(g, o, &plain).size()));
      EXPECT_GE(b.max_centre_coverage, plain.centre_coverage - 1e-12);
      EXPECT_LE(b.max_centre_coverage, 1.0);
    }
  }
}

// The smallest number of grids (from all seeds) that hold every free voxel, by enumeration.
int minimumCover(const std::vector<std::vector<std::uint32_t>>& grids,
                 const std::vector<std::uint32_t>& free_voxels) {
  const int n = static_cast<int>(grids.size());
  int best = n;
  for (std::uint32_t mask = 1; mask < (1U << n); ++mask) {
    const int k = __builtin_popcount(mask);
    if (k >= best) continue;
    bool all = true;
    for (const std::uint32_t v : free_voxels) {
      bool in = false;
      for (int i = 0; i < n && !in; ++i)
        in = ((mask >> i) & 1U) && holds(grids[static_cast<std::size_t>(i)], v);
      if (!(all = in)) break;
    }
    if (all) best = k;
  }
  return best;
}

TEST(CoverBound, NotAboveTheExactMinimumOnTinyMaps) {
  int checked = 0, bound_sum = 0;
  for (std::uint64_t seed = 1; seed <= 40 && checked < 8; ++seed) {
    const OccupancyGrid g = randomMap(seed, 4, 4, 2, 0.3);
    std::vector<std::uint32_t> free_voxels;
    for (std::size_t v = 0; v < g.size(); ++v) {
      if (g.at(v) == kFree) free_voxels.push_back(static_cast<std::uint32_t>(v));
    }
    if (free_voxels.size() < 6 || free_voxels.size() > 16) continue;
    SCOPED_TRACE("map " + std::to_string(seed));
    const DecompositionOptions d = CoverOptions::defaultDecomposition();
    const int minimum = minimumCover(allGrids(g, d), free_voxels);
    const CoverBound b = coverBound(g, d);
    EXPECT_LE(b.region_lower_bound, minimum);
    bound_sum += static_cast<int>(b.region_lower_bound);
    ++checked;
  }
  EXPECT_EQ(checked, 8);
  EXPECT_GT(bound_sum, checked);  // not only maps that one region covers
}

TEST(CoverBound, GridsAreNestedInMaxExpansions) {
  const OccupancyGrid g = randomMap(11, 16, 12, 10, 0.25);
  DecompositionOptions small = CoverOptions::defaultDecomposition(), large = small;
  small.max_expansions = 12;
  large.max_expansions = 60;
  const auto a = allGrids(g, small), b = allGrids(g, large);
  ASSERT_EQ(a.size(), b.size());
  int strictly_larger = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(std::includes(b[i].begin(), b[i].end(), a[i].begin(), a[i].end())) << "seed " << i;
    strictly_larger += b[i].size() > a[i].size() ? 1 : 0;
  }
  EXPECT_GT(strictly_larger, 0);
  EXPECT_GE(coverBound(g, small).region_lower_bound, coverBound(g, large).region_lower_bound);
}

TEST(CoverBound, ThreadsDoNotChangeTheResult) {
  const OccupancyGrid g = randomMap(5, 30, 20, 12, 0.3);
  const DecompositionOptions d = CoverOptions::defaultDecomposition();
  const CoverBound one = coverBound(g, d, 1), three = coverBound(g, d, 3);
  EXPECT_EQ(one.packing, three.packing);
  EXPECT_EQ(one.grid_voxel_entries, three.grid_voxel_entries);
  EXPECT_EQ(one.single_grid_voxels, three.single_grid_voxels);
  EXPECT_DOUBLE_EQ(one.max_centre_coverage, three.max_centre_coverage);
}

TEST(CoverBound, InvalidArgumentsAreInputErrors) {
  const OccupancyGrid g = randomMap(2, 6, 6, 6, 0.2);
  test::expectInputErrorWith([&] { coverBound(g, CoverOptions::defaultDecomposition(), -1); },
                             "threads must be >= 0, got -1");
  DecompositionOptions bad;
  bad.max_expansions = -3;
  EXPECT_THROW(coverBound(g, bad), InputError);
}

TEST(CoverBound, EmptyMap) {
  OccupancyGrid g(3, 3, 3, 0.5);
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  const CoverBound b = coverBound(g, {});
  EXPECT_EQ(b.free_voxels, 0);
  EXPECT_EQ(b.region_lower_bound, 0);
  EXPECT_DOUBLE_EQ(b.max_centre_coverage, 1.0);
}

}  // namespace
}  // namespace voxroad
