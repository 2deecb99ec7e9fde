// updateRoadmap: on random edits of several maps (boxes added and removed in a tile's core, on a
// seam, at a map corner; 3D and 2D maps; a body that inflates the edit) the update writes the
// same bytes as a full build of the edited map, rebuilds exactly the tiles whose window changed,
// and builds everything (saying why) when the old roadmap's options or records do not allow
// reuse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/cover/cover.hpp"
#include "voxroad/grid/robot_body.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad {
namespace {

// n = 12 (a halo of 4 voxels) and cores of 6 voxels: a small edit changes a few windows only.
RoadmapOptions tiledOptions(int tile_voxels = 6, int threads = 1) {
  RoadmapOptions o;
  o.cover.decomposition.max_expansions = 12;
  o.cover.tile_voxels = tile_voxels;
  o.cover.threads = threads;
  o.graph.threads = threads;
  return o;
}

// The bytes saveRoadmap writes for `rm`.
std::string fileBytes(const Roadmap& rm, const std::string& name) {
  const std::string path = (test::tempDir() / name).string();
  saveRoadmap(rm, path);
  return test::readBytes(path);
}

// `rm` as a file loads it: what `voxroad update` starts from.
Roadmap throughFile(const Roadmap& rm) {
  const std::string path = (test::tempDir() / "old.vrm").string();
  saveRoadmap(rm, path);
  return loadRoadmap(path);
}

// The tiles whose window holds a voxel of different occupancy in `a` and `b` (same frame),
// voxel by voxel.
std::vector<int> tilesWithChanges(const TileLayout& layout, const OccupancyGrid& a,
                                  const OccupancyGrid& b) {
  std::vector<int> tiles;
  for (int t = 0; t < layout.count(); ++t) {
    const VoxelBox w = layout.window(t);
    bool changed = false;
    for (int z = w.lo.z; z <= w.hi.z && !changed; ++z)
      for (int y = w.lo.y; y <= w.hi.y && !changed; ++y)
        for (int x = w.lo.x; x <= w.hi.x && !changed; ++x)
          changed = a.at(a.linearIndex(x, y, z)) != b.at(b.linearIndex(x, y, z));
    if (changed) tiles.push_back(t);
  }
  return tiles;
}

// Sets the voxels of `box` (clipped to the map) to `value`.
void paint(OccupancyGrid& g, const VoxelBox& box, std::uint8_t value) {
  for (int z = std::max(0, box.lo.z); z <= std::min(g.nz() - 1, box.hi.z); ++z)
    for (int y = std::max(0, box.lo.y); y <= std::min(g.ny() - 1, box.hi.y); ++y)
      for (int x = std::max(0, box.lo.x); x <= std::min(g.nx() - 1, box.hi.x); ++x)
        g.set(Voxel{x, y, z}, value);
}

// Updates the roadmap of `before` (through its file) to `after` and checks the update against a
// full build of `after`: the same bytes, the tiles rebuilt those whose window changed (after the
// inflation), the other tiles' regions reused. Returns the update's figures.
UpdateStats expectUpdateIsTheBuild(const OccupancyGrid& before, const OccupancyGrid& after,
                                   const RoadmapOptions& options) {
  const Roadmap old = throughFile(buildRoadmap(before, options));
  RoadmapStats stats;
  UpdateStats update;
  // As `voxroad update` does: from the file's parts, without a Roadmap of them.
  const std::string path = (test::tempDir() / "old.vrm").string();
  saveRoadmap(old, path);
  const Roadmap updated = updateRoadmap(loadRoadmapContent(path), after, options, &stats, &update);
  const Roadmap full = buildRoadmap(after, options);
  EXPECT_EQ(fileBytes(updated, "updated.vrm"), fileBytes(full, "full.vrm"));
  EXPECT_EQ(update.full_rebuild_reason, "");
  const TileLayout layout(options.cover, after.dims());
  EXPECT_EQ(update.tiles, layout.count());
  const OccupancyGrid inflated_before = old.occupancyGrid(), inflated_after = full.occupancyGrid();
  EXPECT_EQ(update.rebuilt_tiles, tilesWithChanges(layout, inflated_before, inflated_after));
  EXPECT_EQ(stats.status, RoadmapStatus::kOk);
  EXPECT_EQ(stats.regions, static_cast<int>(full.regionCount()));
  return update;
}

TEST(UpdateRoadmap, RandomEditsOfRandomMapsGiveTheFullBuild) {
  std::mt19937_64 rng(31);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const OccupancyGrid map = test::graphTestMap(seed, 26, 20, 10, 0.08 + 0.04 * seed);
    for (int edit = 0; edit < 4; ++edit) {
      SCOPED_TRACE("seed " + std::to_string(seed) + ", edit " + std::to_string(edit));
      OccupancyGrid edited = map;
      const auto at = [&](int n) {
        return static_cast<int>(rng() % static_cast<std::uint64_t>(n));
      };
      const Voxel lo{at(map.nx()), at(map.ny()), at(map.nz())};
      const Voxel hi{lo.x + at(3), lo.y + at(3), lo.z + at(3)};
      paint(edited, VoxelBox{lo, hi}, edit % 2 == 0 ? kOccupied : kFree);
      const UpdateStats u = expectUpdateIsTheBuild(map, edited, tiledOptions());
      EXPECT_LT(u.rebuilt_tiles.size(), static_cast<std::size_t>(u.tiles));
    }
  }
}

// Edits placed on purpose: inside one core, across a seam between cores, at the map's corner;
// an obstacle removed; two edits at once; and the same with 2 threads.
TEST(UpdateRoadmap, EditsInACoreOnASeamAndAtACorner) {
  const OccupancyGrid map = test::graphTestMap(6, 30, 24, 12, 0.1);
  const std::vector<VoxelBox> boxes = {
      {{14, 14, 7}, {15, 15, 8}},   // inside the core of one tile (cores of 6: 12..17)
      {{11, 5, 5}, {12, 6, 6}},     // across the seam x = 11 | 12
      {{0, 0, 0}, {1, 1, 1}},       // the map's corner
      {{28, 23, 11}, {29, 23, 11}}  // the far corner
  };
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    SCOPED_TRACE(i);
    OccupancyGrid added = map, removed = map;
    paint(added, boxes[i], kOccupied);
    paint(removed, boxes[i], kFree);
    expectUpdateIsTheBuild(map, added, tiledOptions());
    expectUpdateIsTheBuild(map, removed, tiledOptions(6, 2));
  }
  OccupancyGrid both = map;
  paint(both, boxes[0], kOccupied);
  paint(both, boxes[2], kFree);
  const UpdateStats u = expectUpdateIsTheBuild(map, both, tiledOptions());
  EXPECT_GT(u.regions_reused, 0);
  EXPECT_GT(u.edges_reused, 0);
}

// Options under which regions of one tile often share a sort key (legacy and shape-aware
// candidates from one seed, every candidate kept): the ties the ordering argument is about.
TEST(UpdateRoadmap, RegionsWithTheSameSortKeyInAKeptTile) {
  const OccupancyGrid map = test::graphTestMap(12, 24, 20, 8, 0.12);
  RoadmapOptions options = tiledOptions();
  options.cover.legacy_candidates = true;
  options.cover.legacy_max_expansions = 12;
  options.cover.prune_redundant = false;
  options.cover.seeding = SeedingStrategy::kScanOrder;
  options.cover.decomposition.compute_interior_point = false;
  const Roadmap built = buildRoadmap(map, options);
  const TileLayout layout(options.cover, map.dims());
  int ties = 0;
  for (std::size_t r = 1; r < built.regionCount() - *built.bridgeRegions(); ++r) {
    const Region &a = built.regions()[r - 1], &b = built.regions()[r];
    ties += a.box.lo.x + a.box.hi.x == b.box.lo.x + b.box.hi.x &&
            a.box.lo.y + a.box.hi.y == b.box.lo.y + b.box.hi.y &&
            a.box.lo.z + a.box.hi.z == b.box.lo.z + b.box.hi.z &&
            layout.tileOf(a.seed) == layout.tileOf(b.seed);
  }
  EXPECT_GT(ties, 10);
  OccupancyGrid edited = map;
  paint(edited, VoxelBox{{10, 10, 3}, {11, 11, 4}}, kOccupied);
  expectUpdateIsTheBuild(map, edited, options);
}

// The edit of a map whose free space winds through it: the one corridor is cut (two free
// components where there was one) and joined again (the bridges change).
TEST(UpdateRoadmap, CorridorsCutAndJoinedAndBridgesMadeAgain) {
  OccupancyGrid map(30, 8, 4, 0.1);
  paint(map, VoxelBox{{0, 0, 0}, {29, 7, 3}}, kOccupied);
  paint(map, VoxelBox{{1, 2, 1}, {28, 3, 2}}, kFree);
  OccupancyGrid cut = map;
  paint(cut, VoxelBox{{15, 0, 0}, {15, 7, 3}}, kOccupied);
  expectUpdateIsTheBuild(map, cut, tiledOptions(5));
  expectUpdateIsTheBuild(cut, map, tiledOptions(5));
  // A map whose tiled cover needs many bridges: the old bridge tail is dropped and the
  // bridges made again, edits removing or adding some. Contact edges join the regions this
  // cover leaves side by side, so that it needs none: without them, it needs many.
  const OccupancyGrid cluttered = test::graphTestMap(1, 26, 20, 10, 0.3);
  RoadmapOptions no_contacts = tiledOptions();
  no_contacts.graph.contact_edges = false;
  ASSERT_GT(*buildRoadmap(cluttered, no_contacts).bridgeRegions(), 10u);
  for (const std::uint8_t value : {kOccupied, kFree}) {
    OccupancyGrid edited = cluttered;
    paint(edited, VoxelBox{{12, 8, 4}, {14, 10, 6}}, value);
    expectUpdateIsTheBuild(cluttered, edited, tiledOptions());
    expectUpdateIsTheBuild(cluttered, edited, no_contacts);
  }
}

TEST(UpdateRoadmap, A2DMapAndAnInflatingBody) {
  OccupancyGrid plan = test::graphTestMap(9, 40, 32, 1, 0.12);
  plan.markPlanar();
  OccupancyGrid edited = plan;
  paint(edited, VoxelBox{{20, 10, 0}, {22, 11, 0}}, kOccupied);
  expectUpdateIsTheBuild(plan, edited, tiledOptions(8));

  const OccupancyGrid map = test::graphTestMap(2, 24, 24, 10, 0.05);
  OccupancyGrid moved = map;
  paint(moved, VoxelBox{{4, 4, 4}, {4, 4, 4}}, kOccupied);
  RoadmapOptions sphere = tiledOptions();
  sphere.robot = RobotBody::sphere(0.12);  // more than a voxel: the edit grows
  expectUpdateIsTheBuild(map, moved, sphere);
}

// Nothing changed: no tile is covered again, every region and edge is reused. One tile (the
// untiled cover): an edit rebuilds it, no edit rebuilds nothing.
TEST(UpdateRoadmap, AnUnchangedMapAndAnUntiledCover) {
  const OccupancyGrid map = test::graphTestMap(4, 20, 16, 8, 0.1);
  const UpdateStats same = expectUpdateIsTheBuild(map, map, tiledOptions());
  EXPECT_TRUE(same.rebuilt_tiles.empty());
  EXPECT_GT(same.regions_reused, 0);
  OccupancyGrid edited = map;
  paint(edited, VoxelBox{{3, 3, 3}, {4, 4, 4}}, kOccupied);
  const UpdateStats one = expectUpdateIsTheBuild(map, edited, tiledOptions(0));
  EXPECT_EQ(one.tiles, 1);
  EXPECT_EQ(one.rebuilt_tiles, std::vector<int>{0});
  EXPECT_EQ(one.regions_reused, 0);
  EXPECT_TRUE(expectUpdateIsTheBuild(map, map, tiledOptions(0)).rebuilt_tiles.empty());
}

// Another option, another frame or an old roadmap without the build record: everything is
// built again, the reason is given, and the result is still the full build.
TEST(UpdateRoadmap, WhatCannotBeReusedIsBuiltAgain) {
  const OccupancyGrid map = test::graphTestMap(3, 20, 16, 8, 0.1);
  const Roadmap old = throughFile(buildRoadmap(map, tiledOptions()));
  const auto expectFullBuild = [&](const Roadmap& from, const OccupancyGrid& to,
                                   const RoadmapOptions& options, const std::string& reason) {
    UpdateStats u;
    const Roadmap updated = updateRoadmap(from, to, options, nullptr, &u);
    EXPECT_NE(u.full_rebuild_reason.find(reason), std::string::npos) << u.full_rebuild_reason;
    EXPECT_EQ(static_cast<int>(u.rebuilt_tiles.size()), u.tiles);
    EXPECT_EQ(u.regions_reused, 0);
    EXPECT_EQ(fileBytes(updated, "updated.vrm"), fileBytes(buildRoadmap(to, options), "full.vrm"));
  };
  RoadmapOptions other = tiledOptions();
  other.cover.decomposition.max_expansions = 10;
  expectFullBuild(old, map, other, "other cover or decomposition options");
  other = tiledOptions();
  other.cover.centre_coverage_goal = 0.99;
  expectFullBuild(old, map, other, "other cover or decomposition options");
  expectFullBuild(old, map, tiledOptions(7), "tiles of 6 voxels, this build uses 7");
  other = tiledOptions();
  other.graph.min_overlap_radius_m = 1e-4;
  expectFullBuild(old, map, other, "another min_overlap_radius_m");
  const OccupancyGrid larger = test::graphTestMap(3, 21, 16, 8, 0.1);
  expectFullBuild(old, larger, tiledOptions(), "another size, voxel or corner");
  RoadmapContent unrecorded = old.content();
  unrecorded.bridge_regions.reset();
  expectFullBuild(Roadmap(unrecorded), map, tiledOptions(), "before version 6");
  unrecorded.cover.reset();
  expectFullBuild(Roadmap(unrecorded), map, tiledOptions(), "does not record its cover options");
  // Another writer's roadmap, or regions not in a build's order (a roadmap assembled by hand):
  // built again, not trusted.
  RoadmapContent foreign = old.content();
  foreign.writer = "voxroad 0.0.1";
  expectFullBuild(Roadmap(foreign), map, tiledOptions(), "written by voxroad 0.0.1, this is");
  RoadmapContent cubic = old.content();
  cubic.cubic_tiles = true;
  expectFullBuild(Roadmap(cubic), map, tiledOptions(), "its tiles were cubes");
  RoadmapContent shuffled = old.content();
  std::swap(shuffled.regions[1], shuffled.regions[shuffled.regions.size() / 2]);
  shuffled.edges.clear();
  expectFullBuild(Roadmap(shuffled), map, tiledOptions(), "not in the order of a build");
  // The threads are not part of the result: nothing to rebuild.
  UpdateStats two;
  const Roadmap on_two = updateRoadmap(old, map, tiledOptions(6, 2), nullptr, &two);
  EXPECT_EQ(two.full_rebuild_reason, "");
  EXPECT_TRUE(two.rebuilt_tiles.empty());
  EXPECT_EQ(fileBytes(on_two, "two.vrm"), fileBytes(old, "one.vrm"));

  const std::string path = (test::tempDir() / "lean.vrm").string();
  saveRoadmap(old, path);
  RoadmapLoadOptions lean;
  lean.keep_voxels = false;
  const Roadmap without = loadRoadmap(path, nullptr, lean);
  test::expectInputErrorWith([&] { (void)updateRoadmap(without, map, tiledOptions()); },
                             "loaded without its grids");
}

}  // namespace
}  // namespace voxroad
