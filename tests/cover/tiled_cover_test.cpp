// The tiled cover: every region is the expansion of its seed on the whole map (the halo is wide
// enough), the roadmap contract holds across seams (full grid coverage, safe regions, edges
// equal to the brute-force overlaps, graph components = free components) on random maps and on
// free space that winds along tile boundaries and through tile corners, and the output does not
// depend on the number of threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/cover/cover.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad {
namespace {

using EdgeSet = std::set<std::pair<int, int>>;

// n = 12: a halo of 4 voxels (tileHaloVoxels), so that a tile's crop is much smaller than
// these maps.
CoverOptions tiled(int tile_voxels, int threads = 1) {
  CoverOptions o;
  o.decomposition.max_expansions = 12;
  o.tile_voxels = tile_voxels;
  o.threads = threads;
  return o;
}

// A 1-voxel corridor along the tile boundaries of cores of 8 (and 4) voxels: x = 7 and x = 8
// (the last and first columns of two cores), then y = 16, then x = 23, on one layer of a solid
// block whose sides are cut into cores of exactly 8 (and 4).
OccupancyGrid seamCorridorMap() {
  OccupancyGrid g(32, 32, 5, 0.1, Vec3(0.0, 0.0, 0.0));
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  for (int y = 1; y <= 20; ++y)
    g.set({7, y, 2}, kFree);
  for (int y = 1; y <= 20; y += 4)
    g.set({8, y, 2}, kFree);
  for (int x = 7; x <= 23; ++x)
    g.set({x, 16, 2}, kFree);
  for (int y = 3; y <= 16; ++y)
    g.set({23, y, 2}, kFree);
  for (int z = 1; z <= 3; ++z)
    g.set({23, 3, z}, kFree);
  return g;
}

// A square spiral of 1-voxel corridors around the tile corner (8, 8) of cores of 8 (and 4),
// crossing it on every turn, in two layers joined by one shaft, plus a sealed pocket at another
// corner.
OccupancyGrid cornerSpiralMap() {
  OccupancyGrid g(24, 24, 4, 0.1, Vec3(-1.0, 2.0, 0.5));
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  for (int z : {1, 2}) {
    for (int r = 1; r <= 7; r += 2) {
      for (int t = -r; t <= r; ++t) {
        g.set({8 + t, 8 - r, z}, kFree);
        g.set({8 + t, 8 + r, z}, kFree);
        g.set({8 - r, 8 + t, z}, kFree);
        g.set({8 + r, 8 + t, z}, kFree);
      }
      // The ring's gap and the bridge to the next ring: a spiral, not nested rings.
      if (r + 2 <= 7) {
        g.set({8 + r, 8, z}, kOccupied);
        g.set({8 + r + 1, 8 + 1, z}, kFree);
      }
    }
  }
  g.set({8, 1, 1}, kFree);
  g.set({8, 1, 2}, kFree);
  g.set({16, 16, 3}, kFree);
  return g;
}

void expectContract(const OccupancyGrid& g, const Roadmap& rm, const RoadmapStats& s) {
  EXPECT_EQ(s.status, RoadmapStatus::kOk);
  EXPECT_DOUBLE_EQ(s.grid_coverage, 1.0);
  const FreeComponents free = labelFreeComponents(g);
  EXPECT_EQ(s.graph_components, free.count);
  EXPECT_EQ(rm.componentCount(), free.count);
  EdgeSet brute, graph;
  for (std::size_t a = 0; a < rm.regionCount(); ++a) {
    EXPECT_EQ(countPenetrations(g, rm.regions()[a]), 0) << a;
    for (std::size_t b = a + 1; b < rm.regionCount(); ++b) {
      if (test::regionsJoined(rm.regions()[a], rm.regions()[b]))
        brute.insert({static_cast<int>(a), static_cast<int>(b)});
    }
  }
  for (const RegionEdgeRecord& e : rm.edges())
    graph.insert({static_cast<int>(e.u), static_cast<int>(e.v)});
  EXPECT_EQ(graph, brute);
  for (std::size_t v = 0; v < g.size(); ++v) {
    if (g.at(v) != kFree) continue;
    const std::vector<int> at = rm.regionsHolding(v);
    ASSERT_FALSE(at.empty()) << "free voxel " << v << " in no grid";
    for (const int r : at)
      EXPECT_EQ(rm.componentOf(r), rm.componentOf(at.front()));
  }
}

Roadmap buildTiled(const OccupancyGrid& g, int tile_voxels, RoadmapStats* s, int threads = 1) {
  RoadmapOptions options;
  options.cover = tiled(tile_voxels, threads);
  options.graph.threads = threads;
  return buildRoadmap(g, options, s);
}

TEST(TiledCover, RegionsAreTheExpansionsOfTheirSeedsOnTheWholeMap) {
  const OccupancyGrid g = test::graphTestMap(4, 30, 22, 12, 0.1);
  CoverOptions options = tiled(7);
  options.centre_repair = false;  // repairs grow with fewer attempts: not this comparison
  ASSERT_EQ(tileHaloVoxels(options), 4);
  CoverStats stats;
  const std::vector<Region> regions = coverFreeSpace(g, options, &stats);
  EXPECT_EQ(stats.tile_voxels, 7);
  EXPECT_EQ(stats.tiles, 5 * 4 * 2);
  ASSERT_FALSE(regions.empty());
  for (const Region& r : regions) {
    const Region whole = growRegion(g, r.seed, options.decomposition);
    EXPECT_EQ(r.voxels, whole.voxels);
    EXPECT_EQ(r.shape, whole.shape);
    EXPECT_EQ(r.polytope_raw.A(), whole.polytope_raw.A());
    EXPECT_EQ(r.polytope_raw.b(), whole.polytope_raw.b());
    EXPECT_EQ(r.polytope.b(), whole.polytope.b());
    EXPECT_EQ(r.interior_point_m, whole.interior_point_m);
  }
}

TEST(TiledCover, RandomMapsKeepTheContractAcrossSeams) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const OccupancyGrid g = test::graphTestMap(seed, 20, 16, 12, 0.1 + 0.05 * seed);
    for (const int tile : {5, 8}) {
      SCOPED_TRACE(tile);
      RoadmapStats s;
      const Roadmap rm = buildTiled(g, tile, &s);
      EXPECT_GT(s.cover.tiles, 1);
      expectContract(g, rm, s);
    }
  }
}

TEST(TiledCover, CorridorsAlongSeamsAndSpiralsThroughCornersStayConnected) {
  for (const OccupancyGrid& g : {seamCorridorMap(), cornerSpiralMap()}) {
    for (const int tile : {4, 8}) {
      SCOPED_TRACE(tile);
      const TileLayout layout(tiled(tile), g.dims());
      ASSERT_EQ(layout.core(0).hi.x, tile - 1);
      ASSERT_EQ(layout.core(1).lo.x, tile);
      RoadmapStats s;
      const Roadmap rm = buildTiled(g, tile, &s);
      expectContract(g, rm, s);
    }
  }
}

// Layouts of many small maps against brute force: along each axis the cores meet end to end,
// are at most tile_voxels long and differ by at most one voxel, and are as few as that allows;
// tileOf names the core of every voxel; forEachWindowHolding names exactly the windows holding
// it.
TEST(TiledCover, LayoutsOfSmallMapsAgainstBruteForce) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3i dims(1 + static_cast<int>(rng() % 17), 1 + static_cast<int>(rng() % 13),
                     1 + static_cast<int>(rng() % 9));
    CoverOptions options = tiled(1 + static_cast<int>(rng() % 7));
    options.decomposition.max_expansions = 1 + static_cast<int>(rng() % 30);
    const TileLayout layout(options, dims);
    SCOPED_TRACE(testing::Message() << dims.transpose() << " tiles of " << options.tile_voxels);
    const Vec3i n = layout.tilesPerAxis();
    for (int k = 0; k < 3; ++k) {
      const int side = std::min(options.tile_voxels, dims.maxCoeff());
      EXPECT_EQ(n[k], (dims[k] + side - 1) / side);
    }
    for (int t = 0; t < layout.count(); ++t) {
      const VoxelBox core = layout.core(t), window = layout.window(t);
      const int lo[3] = {core.lo.x, core.lo.y, core.lo.z},
                hi[3] = {core.hi.x, core.hi.y, core.hi.z};
      for (int k = 0; k < 3; ++k) {
        const int length = hi[k] - lo[k] + 1;
        EXPECT_GE(length, dims[k] / n[k]);
        EXPECT_LE(length, (dims[k] + n[k] - 1) / n[k]);
      }
      const int h = layout.haloVoxels();
      EXPECT_EQ(window.lo.x, std::max(0, core.lo.x - h));
      EXPECT_EQ(window.hi.y, std::min(dims.y() - 1, core.hi.y + h));
      EXPECT_EQ(window.hi.z, std::min(dims.z() - 1, core.hi.z + h));
    }
    for (int z = 0; z < dims.z(); ++z)
      for (int y = 0; y < dims.y(); ++y)
        for (int x = 0; x < dims.x(); ++x) {
          const Voxel v{x, y, z};
          int holding = 0;
          std::set<int> windows;
          for (int t = 0; t < layout.count(); ++t) {
            holding += layout.core(t).contains(v) ? 1 : 0;
            if (layout.window(t).contains(v)) windows.insert(t);
          }
          ASSERT_EQ(holding, 1);
          ASSERT_TRUE(layout.core(layout.tileOf(v)).contains(v));
          std::set<int> visited;
          layout.forEachWindowHolding(v, [&](int t) { visited.insert(t); });
          ASSERT_EQ(visited, windows);
        }
  }
}

// The roadmap file of a tiled build is the same for 1, 2 and 3 threads and for a re-run.
TEST(TiledCover, OutputIsTheSameForAnyThreadCount) {
  const OccupancyGrid g = test::graphTestMap(8, 26, 20, 10, 0.12);
  const std::filesystem::path dir = test::tempDir();
  std::vector<std::string> bytes;
  for (const int threads : {1, 2, 3, 2}) {
    RoadmapStats s;
    const Roadmap rm = buildTiled(g, 6, &s, threads);
    const std::string path = (dir / ("t" + std::to_string(threads) + ".vrm")).string();
    saveRoadmap(rm, path);
    std::ifstream in(path, std::ios::binary);
    bytes.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  for (std::size_t i = 1; i < bytes.size(); ++i)
    EXPECT_EQ(bytes[i], bytes[0]) << i;
  // The tiles are recorded: loaded, the roadmap says how it was covered.
  EXPECT_EQ(loadRoadmap((dir / "t1.vrm").string()).cover()->tile_voxels, 6);
}

// The automatic choice: one tile up to 2^24 voxels, cores of 256 above; an explicit side at
// least the map's is one tile; the cover reports what it used.
TEST(TiledCover, TheAutomaticChoiceAndTheStats) {
  const CoverOptions automatic;
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(300, 200, 100)), 300);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(1000, 1000, 129)), kAutoTileVoxels);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(600, 300, 300)), kAutoTileVoxels);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(1000, 1000, 128)), kAutoThinTileVoxels);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(1000, 1000, 50)), kAutoThinTileVoxels);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(4000, 100, 100)), kAutoThinTileVoxels);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(300, 60000, 1)), kAutoThinTileVoxels);
  EXPECT_EQ(resolveTileVoxels(automatic, Vec3i(300, 100, 1000)), kAutoThinTileVoxels);
  EXPECT_EQ(resolveTileVoxels(tiled(500), Vec3i(1000, 1000, 50)), 500);
  EXPECT_EQ(resolveTileVoxels(tiled(5000), Vec3i(1000, 1000, 50)), 1000);
  // The larger cores of thin maps read no more voxels per tile than the cubes of 3D maps.
  const auto largestWindow = [&](const Vec3i& dims) {
    const TileLayout layout(automatic, dims);
    std::int64_t most = 0;
    for (int t = 0; t < layout.count(); ++t) {
      const VoxelBox w = layout.window(t);
      most = std::max(
          most, std::int64_t{w.hi.x - w.lo.x + 1} * (w.hi.y - w.lo.y + 1) * (w.hi.z - w.lo.z + 1));
    }
    return most;
  };
  const std::int64_t cube = largestWindow(Vec3i(1024, 1024, 1024));
  EXPECT_EQ(cube, 280LL * 280 * 280);
  const std::int64_t thin = largestWindow(Vec3i(1152, 1152, kAutoThinSideVoxels));
  EXPECT_EQ(thin, 408LL * 408 * kAutoThinSideVoxels);
  EXPECT_LE(thin, cube);
  EXPECT_LE(largestWindow(Vec3i(1000, 1000, kAutoThinSideVoxels)), cube);
  EXPECT_LE(largestWindow(Vec3i(1006, 1674, 84)), cube);
  const OccupancyGrid g = test::graphTestMap(2, 24, 24, 10, 0.05);
  CoverStats one, tiles;
  (void)coverFreeSpace(g, tiled(0), &one);
  EXPECT_EQ(one.tiles, 1);
  EXPECT_EQ(one.tile_voxels, 24);
  const std::vector<Region> c = coverFreeSpace(g, tiled(12), &tiles);
  EXPECT_EQ(tiles.tiles, 2 * 2 * 1);
  EXPECT_EQ(tiles.tile_voxels, 12);
  EXPECT_EQ(tiles.regions, static_cast<int>(c.size()));
  EXPECT_DOUBLE_EQ(tiles.grid_coverage, 1.0);
  EXPECT_EQ(tiles.free_voxels, static_cast<std::int64_t>(g.countFree()));
}

// The layout: cores tile the map (each voxel in the core tileOf names), windows are the cores
// grown by the halo and clipped, forEachWindowHolding names exactly the windows holding a
// voxel; coverTiles of any tiles, in any order, gives those tiles' part of the cover.
TEST(TiledCover, CoverTilesGivesEachTilesPartOfTheCover) {
  const OccupancyGrid g = test::graphTestMap(5, 23, 17, 9, 0.1);
  const CoverOptions options = tiled(7);
  const TileLayout layout(options, g.dims());
  EXPECT_EQ(layout.tilesPerAxis(), Vec3i(4, 3, 2));
  EXPECT_EQ(layout.haloVoxels(), tileHaloVoxels(options));
  // Each axis is cut into equal cores (to one voxel): 23 = 5 + 6 + 6 + 6, 17 = 5 + 6 + 6, 9 = 4
  // + 5.
  const auto lengths = [&](int k) {
    std::multiset<int> got;
    const Vec3i& n = layout.tilesPerAxis();
    for (int i = 0; i < n[k]; ++i) {
      const VoxelBox core = layout.core(k == 0 ? i : k == 1 ? n.x() * i : n.x() * n.y() * i);
      got.insert(k == 0   ? core.hi.x - core.lo.x + 1
                 : k == 1 ? core.hi.y - core.lo.y + 1
                          : core.hi.z - core.lo.z + 1);
    }
    return got;
  };
  EXPECT_EQ(lengths(0), (std::multiset<int>{5, 6, 6, 6}));
  EXPECT_EQ(lengths(1), (std::multiset<int>{5, 6, 6}));
  EXPECT_EQ(lengths(2), (std::multiset<int>{4, 5}));
  std::vector<int> cores(g.size(), 0);
  std::vector<std::set<int>> windows(g.size());
  for (int t = 0; t < layout.count(); ++t) {
    const VoxelBox core = layout.core(t), window = layout.window(t);
    for (int z = core.lo.z; z <= core.hi.z; ++z)
      for (int y = core.lo.y; y <= core.hi.y; ++y)
        for (int x = core.lo.x; x <= core.hi.x; ++x) {
          ++cores[g.linearIndex(x, y, z)];
          EXPECT_EQ(layout.tileOf(Voxel{x, y, z}), t);
        }
    for (int z = window.lo.z; z <= window.hi.z; ++z)
      for (int y = window.lo.y; y <= window.hi.y; ++y)
        for (int x = window.lo.x; x <= window.hi.x; ++x)
          windows[g.linearIndex(x, y, z)].insert(t);
    EXPECT_EQ(window.lo.x, std::max(0, core.lo.x - layout.haloVoxels()));
    EXPECT_EQ(window.hi.z, std::min(g.nz() - 1, core.hi.z + layout.haloVoxels()));
  }
  EXPECT_EQ(std::count(cores.begin(), cores.end(), 1), static_cast<std::ptrdiff_t>(g.size()));
  for (std::size_t v = 0; v < g.size(); ++v) {
    std::set<int> visited;
    layout.forEachWindowHolding(g.voxelOfIndex(v), [&](int t) { visited.insert(t); });
    ASSERT_EQ(visited, windows[v]) << v;
  }
  std::vector<std::vector<Region>> parts(static_cast<std::size_t>(layout.count()));
  for (const std::vector<int>& tiles : {std::vector<int>{5, 2, 17}, std::vector<int>{0, 1, 3, 4},
                                        std::vector<int>{6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16},
                                        std::vector<int>{23, 22, 21, 20, 19, 18}}) {
    std::vector<CoverStats> stats;
    std::vector<std::vector<Region>> got = coverTiles(g, options, layout, tiles, &stats);
    ASSERT_EQ(got.size(), tiles.size());
    ASSERT_EQ(stats.size(), tiles.size());
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      EXPECT_EQ(stats[i].regions, static_cast<int>(got[i].size()));
      for (const Region& r : got[i])
        EXPECT_EQ(layout.tileOf(r.seed), tiles[i]);
      parts[static_cast<std::size_t>(tiles[i])] = std::move(got[i]);
    }
  }
  std::vector<Region> joined;
  for (std::vector<Region>& part : parts) {
    for (Region& r : part)
      joined.push_back(std::move(r));
  }
  const std::vector<Region> whole = coverFreeSpace(g, options);
  ASSERT_EQ(joined.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(joined[i].voxels, whole[i].voxels) << i;
    EXPECT_EQ(joined[i].polytope.b(), whole[i].polytope.b()) << i;
    EXPECT_EQ(joined[i].interior_point_m, whole[i].interior_point_m) << i;
  }
  test::expectInputErrorWith([&] { (void)coverTiles(g, options, layout, {24}); },
                             "coverTiles: tile 24 is not a tile of the layout's 24");
  test::expectInputErrorWith(
      [&] {
        (void)coverTiles(g, options, layout, {3, 3});
      },
      "or is listed twice");
  test::expectInputErrorWith([&] { (void)coverTiles(g, tiled(8), layout, {0}); },
                             "not that of this grid and these options");
  test::expectInputErrorWith([&] { (void)TileLayout(options, Vec3i(4, 0, 2)); },
                             "sides must be positive, got 4 x 0 x 2");
  // Coordinates near 2^31: the cores still meet end to end and name their own tile.
  const int most = std::numeric_limits<int>::max();
  const TileLayout huge(tiled(1 << 20), Vec3i(most, 3, 1));
  ASSERT_EQ(huge.tilesPerAxis(), Vec3i(2048, 1, 1));
  int next = 0;
  for (int t = 0; t < huge.count(); ++t) {
    const VoxelBox core = huge.core(t);
    ASSERT_EQ(core.lo.x, next);
    ASSERT_LE(core.hi.x - core.lo.x + 1, 1 << 20);
    ASSERT_EQ(huge.tileOf(core.lo), t);
    ASSERT_EQ(huge.tileOf(core.hi), t);
    next = core.hi.x + 1;
  }
  EXPECT_EQ(next - 1, most - 1);
  EXPECT_EQ(huge.window(huge.count() - 1).hi.x, most - 1);
  std::set<int> last;
  huge.forEachWindowHolding(Voxel{most - 1, 0, 0}, [&](int t) { last.insert(t); });
  EXPECT_EQ(last, (std::set<int>{huge.count() - 1}));
  test::expectInputErrorWith([&] { (void)TileLayout(tiled(1), Vec3i(most, most, most)); },
                             "makes more than 2^22 tiles");
  const TileLayout one(tiled(0), g.dims());
  EXPECT_EQ(one.count(), 1);
  EXPECT_EQ(one.haloVoxels(), 0);
  EXPECT_EQ(one.window(0).hi, (Voxel{22, 16, 8}));
  CoverOptions threads = tiled(0);
  threads.threads = 3;
  EXPECT_TRUE(threads.sameResultAs(tiled(0)));
  EXPECT_FALSE(tiled(7).sameResultAs(tiled(0)));
  CoverOptions goal = tiled(0);
  goal.centre_coverage_goal = 0.5;
  EXPECT_FALSE(goal.sameResultAs(tiled(0)));
}

TEST(TiledCover, InvalidTileSizeNamesTheField) {
  CoverOptions o;
  o.tile_voxels = -3;
  test::expectInputErrorWith([&] { o.validate(); }, "CoverOptions.tile_voxels");
}

}  // namespace
}  // namespace voxroad
