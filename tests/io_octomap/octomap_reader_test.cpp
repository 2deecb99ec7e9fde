#include "voxroad/io/octomap_reader.hpp"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <octomap/OcTreeStamped.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr double kRes = 0.1;

/// Centre of tree voxel index (i, j, k) (index = key - 2^15) at resolution res.
octomap::point3d centreOfIndex(int i, int j, int k, double res = kRes) {
  return octomap::point3d(static_cast<float>((i + 0.5) * res), static_cast<float>((j + 0.5) * res),
                          static_cast<float>((k + 0.5) * res));
}

/// A small tree at 0.1 m: occupied (0,0,0) and (3,2,1), free (1,0,0) and (-2,0,0).
/// Known box: x [-2, 4), y [0, 3), z [0, 2) in indices.
octomap::OcTree smallTree() {
  octomap::OcTree tree(kRes);
  tree.updateNode(centreOfIndex(0, 0, 0), true);
  tree.updateNode(centreOfIndex(3, 2, 1), true);
  tree.updateNode(centreOfIndex(1, 0, 0), false);
  tree.updateNode(centreOfIndex(-2, 0, 0), false);
  return tree;
}

/// Writes `tree` as a .bt file in `dir` (default: a fresh test folder).
std::string writeBt(octomap::OcTree& tree, const std::filesystem::path& dir = test::tempDir(),
                    const std::string& name = "tree.bt") {
  const std::string path = (dir / name).string();
  EXPECT_TRUE(tree.writeBinary(path));
  return path;
}

/// Expects `what()` of an InputError thrown by readOctomap to contain each fragment.
void expectError(const std::string& path, const std::vector<std::string>& fragments,
                 const OctomapOptions& options = {}) {
  try {
    (void)readOctomap(path, options);
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    for (const std::string& f : fragments) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "'" << e.what() << "' lacks '" << f << "'";
    }
  }
}

TEST(OctomapReader, SmallTreeExactVoxelsUnknownOccupied) {
  octomap::OcTree tree = smallTree();
  const std::string path = writeBt(tree);
  OctomapStats stats;
  const OccupancyGrid grid = readOctomap(path, {}, &stats);
  ASSERT_EQ(grid.dims(), Vec3i(6, 3, 2));
  EXPECT_DOUBLE_EQ(grid.resolutionM(), kRes);
  EXPECT_NEAR(grid.cornerM().x(), -0.2, 1e-12);
  EXPECT_NEAR(grid.cornerM().y(), 0.0, 1e-12);
  EXPECT_NEAR(grid.cornerM().z(), 0.0, 1e-12);
  EXPECT_EQ(stats.occupied_leaves, 2u);
  EXPECT_EQ(stats.free_leaves, 2u);
  EXPECT_EQ(stats.unknown_voxels, 36u - 4u);
  // Grid x = index + 2.
  EXPECT_TRUE(grid.isFree(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isFree(Voxel{3, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{5, 2, 1}));
  EXPECT_EQ(grid.countFree(), 2u);
  EXPECT_EQ(grid.voxelOf(Vec3(0.05, 0.05, 0.05)), (Voxel{2, 0, 0}));
}

TEST(OctomapReader, SmallTreeUnknownFree) {
  octomap::OcTree tree = smallTree();
  const std::string path = writeBt(tree);
  OctomapOptions options;
  options.unknown = UnknownPolicy::kFree;
  const OccupancyGrid grid = readOctomap(path, options);
  ASSERT_EQ(grid.dims(), Vec3i(6, 3, 2));
  EXPECT_EQ(grid.countOccupied(), 2u);
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{5, 2, 1}));
  EXPECT_TRUE(grid.isFree(Voxel{4, 1, 1}));
}

TEST(OctomapReader, OtFileGivesSameGrid) {
  octomap::OcTree tree = smallTree();
  const std::filesystem::path dir = test::tempDir();
  const std::string bt = writeBt(tree, dir);
  const std::string ot = (dir / "tree.ot").string();
  ASSERT_TRUE(tree.write(ot));
  const OccupancyGrid a = readOctomap(bt);
  const OccupancyGrid b = readOctomap(ot);
  EXPECT_EQ(a.dims(), b.dims());
  EXPECT_EQ(a.cornerM(), b.cornerM());
  EXPECT_EQ(a.cells(), b.cells());
}

TEST(OctomapReader, PrunedLeafFillsAllItsVoxels) {
  octomap::OcTree tree(kRes);
  // A free 4x4x4 block at indices [4, 8)^3 (aligned: prunes to one depth-14 leaf) and one
  // occupied voxel so the box is larger than the block.
  for (int k = 4; k < 8; ++k) {
    for (int j = 4; j < 8; ++j) {
      for (int i = 4; i < 8; ++i) {
        tree.updateNode(centreOfIndex(i, j, k), false);
      }
    }
  }
  tree.updateNode(centreOfIndex(0, 0, 0), true);
  const std::string path = writeBt(tree);

  octomap::OcTree reread(kRes);
  ASSERT_TRUE(reread.readBinary(path));
  int big_leaves = 0;
  for (auto it = reread.begin_leafs(); it != reread.end_leafs(); ++it) {
    if (it.getDepth() == 14) ++big_leaves;
  }
  ASSERT_EQ(big_leaves, 1) << "the test block was not pruned into one leaf";
  ASSERT_EQ(reread.getNumLeafNodes(), 2u);

  OctomapStats stats;
  const OccupancyGrid grid = readOctomap(path, {}, &stats);
  EXPECT_EQ(stats.free_leaves, 1u);
  EXPECT_EQ(stats.occupied_leaves, 1u);
  ASSERT_EQ(grid.dims(), Vec3i(8, 8, 8));
  EXPECT_EQ(grid.countFree(), 64u);
  for (int k = 4; k < 8; ++k) {
    for (int j = 4; j < 8; ++j) {
      for (int i = 4; i < 8; ++i) {
        EXPECT_TRUE(grid.isFree(Voxel{i, j, k})) << i << " " << j << " " << k;
      }
    }
  }
  EXPECT_TRUE(grid.isOccupied(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{3, 4, 4}));  // unknown, next to the block
}

TEST(OctomapReader, CropSnapsToTreeVoxelsAndPadsWithUnknown) {
  octomap::OcTree tree = smallTree();
  const std::string path = writeBt(tree);
  OctomapOptions options;
  // x [0.02, 0.18] covers indices 0 and 1; y, z exactly one voxel.
  options.crop_m = AlignedBox{Vec3(0.02, 0.0, 0.0), Vec3(0.18, 0.1, 0.1)};
  OccupancyGrid grid = readOctomap(path, options);
  ASSERT_EQ(grid.dims(), Vec3i(2, 1, 1));
  EXPECT_NEAR(grid.cornerM().x(), 0.0, 1e-12);
  EXPECT_TRUE(grid.isOccupied(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isFree(Voxel{1, 0, 0}));

  // A crop reaching beyond the tree: the outside is unknown.
  options.crop_m = AlignedBox{Vec3(0.1, 0.0, 0.0), Vec3(0.5, 0.1, 0.1)};
  options.unknown = UnknownPolicy::kFree;
  grid = readOctomap(path, options);
  ASSERT_EQ(grid.dims(), Vec3i(4, 1, 1));
  EXPECT_EQ(grid.countFree(), 4u);
  options.unknown = UnknownPolicy::kOccupied;
  grid = readOctomap(path, options);
  EXPECT_EQ(grid.countFree(), 1u);
  EXPECT_TRUE(grid.isFree(Voxel{0, 0, 0}));
}

TEST(OctomapReader, ResampleIsConservative) {
  octomap::OcTree tree = smallTree();
  const std::string path = writeBt(tree);
  OctomapOptions options;
  options.resolution_m = 0.2;
  options.unknown = UnknownPolicy::kFree;
  const OccupancyGrid grid = readOctomap(path, options);
  // Box x [-0.2, 0.4), y [0, 0.3), z [0, 0.2) -> 3 x 2 x 1 voxels of 0.2 m.
  ASSERT_EQ(grid.dims(), Vec3i(3, 2, 1));
  EXPECT_DOUBLE_EQ(grid.resolutionM(), 0.2);
  EXPECT_TRUE(grid.isOccupied(Voxel{1, 0, 0}));  // holds index (0,0,0), occupied, and (1,0,0)
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 1, 0}));  // holds (3,2,1)
  EXPECT_EQ(grid.countOccupied(), 2u);
  options.unknown = UnknownPolicy::kOccupied;
  EXPECT_EQ(readOctomap(path, options).countFree(), 0u);  // every coarse voxel has unknown parts
}

TEST(OctomapReader, OddResolutionSyntheticTree) {
  const double res = 0.0781254;
  octomap::OcTree tree(res);
  tree.updateNode(centreOfIndex(-3, 5, 2, res), true);
  tree.updateNode(centreOfIndex(4, -1, 0, res), false);
  const std::string path = writeBt(tree);
  const OccupancyGrid grid = readOctomap(path);
  ASSERT_EQ(grid.dims(), Vec3i(8, 7, 3));
  EXPECT_DOUBLE_EQ(grid.resolutionM(), res);
  EXPECT_NEAR(grid.cornerM().x(), -3 * res, 1e-12);
  EXPECT_NEAR(grid.cornerM().y(), -1 * res, 1e-12);
  EXPECT_TRUE(grid.isFree(grid.voxelOf(Vec3((4.5) * res, -0.5 * res, 0.5 * res))));
  EXPECT_EQ(grid.voxelOf(Vec3((4.5) * res, -0.5 * res, 0.5 * res)), (Voxel{7, 0, 0}));
  EXPECT_EQ(grid.countFree(), 1u);
}

// Colour and time-stamped trees (octomap_server writes ColorOcTree .ot files) give the grid of
// the same occupancy as an OcTree.
TEST(OctomapReader, ColorAndStampedTreesGiveTheOcTreeGrid) {
  const std::filesystem::path dir = test::tempDir();
  octomap::OcTree plain = smallTree();
  const OccupancyGrid expected = readOctomap(writeBt(plain, dir));
  octomap::ColorOcTree color(kRes);
  octomap::OcTreeStamped stamped(kRes);
  for (const auto& [i, j, k, occupied] :
       {std::tuple{0, 0, 0, true}, {3, 2, 1, true}, {1, 0, 0, false}, {-2, 0, 0, false}}) {
    color.updateNode(centreOfIndex(i, j, k), occupied);
    stamped.updateNode(centreOfIndex(i, j, k), occupied);
  }
  color.setNodeColor(color.coordToKey(centreOfIndex(0, 0, 0)), 255, 0, 0);
  const std::string color_path = (dir / "color.ot").string();
  const std::string stamped_path = (dir / "stamped.ot").string();
  ASSERT_TRUE(color.write(color_path));
  ASSERT_TRUE(stamped.write(stamped_path));
  for (const std::string& path : {color_path, stamped_path}) {
    const OccupancyGrid g = readOctomap(path);
    EXPECT_EQ(g.dims(), expected.dims()) << path;
    EXPECT_EQ(g.cornerM(), expected.cornerM()) << path;
    EXPECT_EQ(g.cells(), expected.cells()) << path;
  }
}

TEST(OctomapReader, ErrorsNameTheFile) {
  const std::filesystem::path dir = test::tempDir();
  expectError((dir / "missing.bt").string(), {"missing.bt", "not found"});
  expectError(dir.string(), {dir.string(), "directory"});

  const std::string text = (dir / "text.bt").string();
  std::ofstream(text) << "hello, not an octree\n";
  expectError(text, {text, "not an OctoMap file", "hello"});

  octomap::OcTree empty(kRes);
  const std::string empty_path = (dir / "empty.bt").string();
  ASSERT_TRUE(empty.writeBinary(empty_path));
  expectError(empty_path, {empty_path, "no leaves"});

  octomap::OcTree tree = smallTree();
  const std::string good = writeBt(tree, dir, "good.bt");
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string truncated = (dir / "truncated.bt").string();
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  expectError(truncated, {truncated, "cannot parse"});
}

TEST(OctomapReader, OptionErrors) {
  octomap::OcTree tree = smallTree();
  const std::string path = writeBt(tree);
  OctomapOptions options;
  options.resolution_m = -1.0;
  expectError(path, {"OctomapOptions.resolution_m", "-1"}, options);
  options.resolution_m = 0.0;
  options.crop_m = AlignedBox{Vec3(0, 0, 0), Vec3(1, 0, 1)};
  expectError(path, {"OctomapOptions.crop_m"}, options);
}

// ---- Shared real maps (skipped when ../shared/maps is absent) ----

TEST(OctomapShared, Fr078Tidyup) {
  VOXROAD_REQUIRE_SHARED(path, "octomap/fr_078_tidyup.bt");
  OctomapStats stats;
  const OccupancyGrid grid = readOctomap(path, {}, &stats);
  EXPECT_DOUBLE_EQ(grid.resolutionM(), 0.05);
  EXPECT_EQ(grid.dims(), Vec3i(256, 280, 94));  // 12.8 x 14 x 4.7 m
  // The known box lies on the tree's 5 cm voxel grid.
  for (int a = 0; a < 3; ++a) {
    const double r = grid.cornerM()[a] / 0.05;
    EXPECT_NEAR(r, std::round(r), 1e-6);
  }
  EXPECT_NEAR(grid.cornerM().x(), -10.45, 1e-9);
  EXPECT_NEAR(grid.maxCornerM().z(), 3.4, 1e-9);
  EXPECT_GT(stats.occupied_leaves, 100000u);
  EXPECT_GT(stats.free_leaves, stats.occupied_leaves);
  EXPECT_GT(stats.unknown_voxels, 0u);
  // Free space is a real part of the room but unknown (occupied here) dominates a scan's box.
  const double free_fraction = static_cast<double>(grid.countFree()) / grid.size();
  EXPECT_GT(free_fraction, 0.2);
  EXPECT_LT(free_fraction, 0.6);
  OctomapOptions free_unknown;
  free_unknown.unknown = UnknownPolicy::kFree;
  const OccupancyGrid optimistic = readOctomap(path, free_unknown);
  EXPECT_EQ(optimistic.countFree(), grid.countFree() + stats.unknown_voxels);
  const double occupied_fraction = static_cast<double>(optimistic.countOccupied()) / grid.size();
  EXPECT_GT(occupied_fraction, 0.01);
  EXPECT_LT(occupied_fraction, 0.1);
}

TEST(OctomapShared, Geb079) {
  VOXROAD_REQUIRE_SHARED(path, "octomap/geb079.bt");
  OctomapStats stats;
  const OccupancyGrid grid = readOctomap(path, {}, &stats);
  EXPECT_NEAR(grid.resolutionM(), 0.08, 1e-9);
  const Vec3 extent = grid.maxCornerM() - grid.cornerM();
  EXPECT_GT(extent.x(), 30.0);  // a corridor floor, about 39 x 15 x 3 m
  EXPECT_LT(extent.z(), 4.0);
  EXPECT_GT(grid.countFree(), 100000u);
  EXPECT_GT(stats.occupied_leaves, 10000u);
}

TEST(OctomapShared, MazeOddResolution) {
  VOXROAD_REQUIRE_SHARED(path, "octomap/upo_heuristic_planners/maze.bt");
  OctomapStats stats;
  const OccupancyGrid grid = readOctomap(path, {}, &stats);
  EXPECT_NEAR(grid.resolutionM(), 0.19532, 1e-6);
  EXPECT_EQ(grid.dims(), Vec3i(256, 256, 36));
  EXPECT_EQ(stats.unknown_voxels, 0u);  // the simulated world is fully known
  EXPECT_EQ(grid.countOccupied(), 282579u);
  // Grid voxels coincide with tree voxels: a voxel centre maps back to the same tree voxel.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path));
  int checked = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs() && checked < 2000; ++it, ++checked) {
    const octomap::point3d c = it.getCoordinate();
    const Voxel v = grid.voxelOf(Vec3(c.x(), c.y(), c.z()));
    ASSERT_TRUE(grid.inside(v));
    EXPECT_EQ(grid.isOccupied(v), tree.isNodeOccupied(*it));
  }
}

TEST(OctomapShared, LaberynthHasNoFreeLeaves) {
  VOXROAD_REQUIRE_SHARED(path, "octomap/upo_heuristic_planners/laberynth.bt");
  OctomapStats stats;
  const OccupancyGrid safe = readOctomap(path, {}, &stats);
  EXPECT_EQ(stats.free_leaves, 0u);
  EXPECT_GT(stats.occupied_leaves, 0u);
  EXPECT_NEAR(safe.resolutionM(), 0.0781254, 1e-9);
  // Well defined, not an error: with unknown = occupied nothing is free.
  EXPECT_GT(safe.size(), 0u);
  EXPECT_EQ(safe.countFree(), 0u);
  OctomapOptions options;
  options.unknown = UnknownPolicy::kFree;
  const OccupancyGrid optimistic = readOctomap(path, options);
  EXPECT_EQ(optimistic.dims(), safe.dims());
  EXPECT_EQ(optimistic.countFree(), stats.unknown_voxels);
  EXPECT_GT(optimistic.countFree(), optimistic.size() / 10);
}

// A grid above max_voxels is refused before it is allocated, with the limit in the message.
TEST(OctomapReader, MaxVoxelsRefusedBeforeAllocation) {
  const std::string path = std::string(VOXROAD_TESTS_DIR) + "/apps/small_room.bt";
  OctomapOptions o;
  const OccupancyGrid fits = readOctomap(path, o);
  o.max_voxels = fits.size() - 1;
  test::expectInputErrorWith([&] { (void)readOctomap(path, o); },
                             "(OctomapOptions::max_voxels, --max-voxels)");
  o.max_voxels = fits.size();
  EXPECT_EQ(readOctomap(path, o).size(), fits.size());
}

}  // namespace
}  // namespace voxroad
