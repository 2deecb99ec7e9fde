// Covered tiles as bytes: every field of every region survives the round trip bit for bit, a
// build whose tiles go through bytes writes the same roadmap file, and malformed bytes are
// refused. Tiles covered on a map's bits are those covered on its grid.
#include "voxroad/cover/tile_bytes.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad {
namespace {

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expectSamePolytope(const HPolytope& a, const HPolytope& b) {
  ASSERT_EQ(a.rows(), b.rows());
  for (int r = 0; r < a.rows(); ++r) {
    for (int c = 0; c < 3; ++c)
      EXPECT_TRUE(sameBits(a.A()(r, c), b.A()(r, c)));
    EXPECT_TRUE(sameBits(a.b()[r], b.b()[r]));
  }
}

void expectSameRegion(const Region& a, const Region& b) {
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.box.lo, b.box.lo);
  EXPECT_EQ(a.box.hi, b.box.hi);
  EXPECT_EQ(a.voxels, b.voxels);
  expectSamePolytope(a.polytope_raw, b.polytope_raw);
  expectSamePolytope(a.polytope, b.polytope);
  EXPECT_EQ(a.shape, b.shape);
  for (int c = 0; c < 3; ++c)
    EXPECT_TRUE(sameBits(a.interior_point_m[c], b.interior_point_m[c]));
  EXPECT_TRUE(sameBits(a.inscribed_radius_m, b.inscribed_radius_m));
}

CoverOptions tiledOptions() {
  CoverOptions o;
  o.tile_voxels = 8;
  return o;
}

// Covers tiles as coverTiles does, through the bytes (as another process would send them).
std::vector<std::vector<Region>> throughBytes(const OccupancyGrid& grid,
                                              const CoverOptions& options, const TileLayout& layout,
                                              const std::vector<int>& tiles,
                                              std::vector<CoverStats>* stats,
                                              const std::function<void(double)>& progress) {
  CoveredTiles covered;
  covered.tiles = tiles;
  covered.regions = coverTiles(grid, options, layout, tiles, &covered.stats, progress);
  CoveredTiles back = decodeCoveredTiles(encodeCoveredTiles(covered));
  EXPECT_EQ(back.tiles, tiles);
  if (stats) *stats = std::move(back.stats);
  return std::move(back.regions);
}

TEST(TileBytes, RegionsAndFiguresSurviveBitForBit) {
  const OccupancyGrid g = test::graphTestMap(3, 20, 17, 9, 0.1);
  const CoverOptions options = tiledOptions();
  const TileLayout layout(options, g.frame().dims());
  ASSERT_GT(layout.count(), 4);
  CoveredTiles covered;
  for (int t = 0; t < layout.count(); t += 2)
    covered.tiles.push_back(t);
  covered.regions = coverTiles(g, options, layout, covered.tiles, &covered.stats);
  const CoveredTiles back = decodeCoveredTiles(encodeCoveredTiles(covered));
  ASSERT_EQ(back.tiles, covered.tiles);
  ASSERT_EQ(back.regions.size(), covered.regions.size());
  std::size_t regions = 0;
  for (std::size_t k = 0; k < covered.regions.size(); ++k) {
    ASSERT_EQ(back.regions[k].size(), covered.regions[k].size());
    for (std::size_t i = 0; i < covered.regions[k].size(); ++i)
      expectSameRegion(back.regions[k][i], covered.regions[k][i]);
    regions += covered.regions[k].size();
    EXPECT_EQ(back.stats[k].free_voxels, covered.stats[k].free_voxels);
    EXPECT_EQ(back.stats[k].candidates_grown, covered.stats[k].candidates_grown);
    EXPECT_EQ(back.stats[k].regions_pruned, covered.stats[k].regions_pruned);
    EXPECT_TRUE(sameBits(back.stats[k].centre_coverage, covered.stats[k].centre_coverage));
  }
  EXPECT_GT(regions, 20U);
}

// A worker of a distributed build covers its tiles on the map's bits: every field of every
// region and the figures are those of the grid's cover, for a tiled layout and a one-tile one.
TEST(TileBytes, CoverTilesOnBitsIsCoverTilesOnTheGrid) {
  OccupancyGrid g = test::graphTestMap(4, 20, 17, 9, 0.1);
  g.setCornerM(Vec3(-0.0, 1.25, -3.5));
  const OccupancyBits bits(g);
  for (const int tile_voxels : {8, 64}) {
    SCOPED_TRACE(testing::Message() << "tiles of " << tile_voxels);
    CoverOptions options;
    options.tile_voxels = tile_voxels;
    const TileLayout layout(options, g.frame().dims());
    ASSERT_EQ(layout.count() > 1, tile_voxels == 8);
    std::vector<int> tiles;
    for (int t = layout.count() - 1; t >= 0; t -= 2)
      tiles.push_back(t);
    std::vector<CoverStats> want_stats, got_stats;
    const auto want = coverTiles(g, options, layout, tiles, &want_stats);
    const auto got = coverTiles(bits, options, layout, tiles, &got_stats);
    ASSERT_EQ(got.size(), want.size());
    std::size_t regions = 0;
    for (std::size_t k = 0; k < want.size(); ++k) {
      ASSERT_EQ(got[k].size(), want[k].size());
      for (std::size_t i = 0; i < want[k].size(); ++i)
        expectSameRegion(got[k][i], want[k][i]);
      regions += want[k].size();
      EXPECT_EQ(got_stats[k].free_voxels, want_stats[k].free_voxels);
      EXPECT_EQ(got_stats[k].candidates_grown, want_stats[k].candidates_grown);
      EXPECT_EQ(got_stats[k].regions_pruned, want_stats[k].regions_pruned);
      EXPECT_TRUE(sameBits(got_stats[k].centre_coverage, want_stats[k].centre_coverage));
    }
    EXPECT_GT(regions, 10U);
  }
}

TEST(TileBytes, ABuildThroughBytesWritesTheSameFile) {
  const auto dir = test::tempDir();
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const OccupancyGrid g = test::graphTestMap(seed, 22, 15, 10, 0.08);
    RoadmapOptions options;
    options.cover = tiledOptions();
    options.cover.threads = 2;
    RoadmapStats local_stats, remote_stats;
    const Roadmap local = buildRoadmap(g, options, &local_stats);
    const Roadmap remote = buildRoadmap(g, options, &remote_stats, {}, throughBytes);
    ASSERT_GT(local_stats.cover.tiles, 4);
    const auto a = dir / "local.vrm", b = dir / "remote.vrm";
    saveRoadmap(local, a.string());
    saveRoadmap(remote, b.string());
    EXPECT_EQ(test::readBytes(a), test::readBytes(b)) << "seed " << seed;
    EXPECT_EQ(remote_stats.cover.regions, local_stats.cover.regions);
    EXPECT_EQ(remote_stats.cover.candidates_grown, local_stats.cover.candidates_grown);
    EXPECT_EQ(remote_stats.cover.centre_coverage, local_stats.cover.centre_coverage);
  }
}

// The order tiles start in (and are handed out in): most free core voxels first, ties by position.
TEST(TileBytes, LargestTilesComeFirst) {
  const OccupancyGrid g = test::graphTestMap(5, 30, 20, 9, 0.15);
  const TileLayout layout(tiledOptions(), g.frame().dims());
  std::vector<int> tiles;
  for (int t = layout.count() - 1; t >= 0; --t)
    tiles.push_back(t);
  const std::vector<std::size_t> order = largestTilesFirst(g, layout, tiles);
  ASSERT_EQ(order.size(), tiles.size());
  std::vector<std::int64_t> free;
  for (const std::size_t k : order) {
    const VoxelBox core = layout.core(tiles[k]);
    std::int64_t n = 0;
    for (int z = core.lo.z; z <= core.hi.z; ++z)
      for (int y = core.lo.y; y <= core.hi.y; ++y)
        for (int x = core.lo.x; x <= core.hi.x; ++x)
          n += g.isFree(x, y, z);
    free.push_back(n);
  }
  for (std::size_t i = 1; i < order.size(); ++i) {
    EXPECT_GE(free[i - 1], free[i]);
    if (free[i - 1] == free[i]) {
      EXPECT_LT(order[i - 1], order[i]);
    }
  }
  EXPECT_NE(free.front(), free.back());
}

TEST(TileBytes, MalformedBytesAreRefused) {
  const OccupancyGrid g = test::graphTestMap(1, 12, 10, 6, 0.1);
  const CoverOptions options = tiledOptions();
  const TileLayout layout(options, g.frame().dims());
  CoveredTiles covered;
  covered.tiles = {0, 1};
  covered.regions = coverTiles(g, options, layout, covered.tiles, &covered.stats);
  const std::string bytes = encodeCoveredTiles(covered);
  for (std::size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 97) {
    test::expectInputErrorWith([&] { (void)decodeCoveredTiles(bytes.substr(0, cut)); },
                               "covered tiles: ");
  }
  test::expectInputErrorWith([&] { (void)decodeCoveredTiles(bytes + "x"); }, "trailing bytes");
  std::string other = bytes;
  other[8 + 14] = '9';  // the tag's format number
  test::expectInputErrorWith([&] { (void)decodeCoveredTiles(other); }, "covered tiles: written by");
}

// Varints of 2^64 - 1 written over every place of the bytes (a gap or a length that would wrap
// past 2^64 among them): each is refused or decodes to valid regions, never an abort.
TEST(TileBytes, HugeVarintsAnywhereAreRefusedOrValid) {
  const OccupancyGrid g = test::graphTestMap(1, 12, 10, 6, 0.1);
  const CoverOptions options = tiledOptions();
  const TileLayout layout(options, g.frame().dims());
  CoveredTiles covered;
  covered.tiles = {0};
  covered.regions = coverTiles(g, options, layout, covered.tiles, &covered.stats);
  const std::string bytes = encodeCoveredTiles(covered);
  int refused = 0;
  for (std::size_t at = 0; at + 10 <= bytes.size(); ++at) {
    std::string bad = bytes;
    for (std::size_t k = 0; k < 9; ++k)
      bad[at + k] = static_cast<char>(0xFF);
    bad[at + 9] = 0x01;
    try {
      const CoveredTiles back = decodeCoveredTiles(bad);
      for (const std::vector<Region>& tile : back.regions) {
        for (const Region& r : tile) {
          std::uint64_t end = 0;
          for (const VoxelRuns::Run& run : r.voxels.runs()) {
            EXPECT_TRUE(run.count > 0 && run.first >= end);
            end = run.end();
          }
          EXPECT_LE(end, std::uint64_t{1} << 32);
        }
      }
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace voxroad
