#include "voxroad/io/movingai.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

using test::writeBytes;

void expectMapError(const fs::path& file, std::initializer_list<std::string> fragments) {
  test::expectInputError(
      file, [](const std::string& p) { (void)readMovingAiMap(p); }, fragments);
}

void expectScenError(const fs::path& file, std::initializer_list<std::string> fragments) {
  test::expectInputError(
      file, [](const std::string& p) { readMovingAiScenarios(p); }, fragments);
}

/// Min and max voxel of the occupied voxels (max < min when there are none).
std::array<Vec3i, 2> occupiedBox(const OccupancyGrid& g) {
  Vec3i lo = g.dims();
  Vec3i hi = Vec3i::Constant(-1);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.at(i) == kFree) continue;
    const Voxel v = g.voxelOfIndex(i);
    lo = lo.cwiseMin(Vec3i(v.x, v.y, v.z));
    hi = hi.cwiseMax(Vec3i(v.x, v.y, v.z));
  }
  return {lo, hi};
}

/// Expects `crop` to hold exactly the occupied voxels of `full`, at the same world positions.
void expectSameWorld(const OccupancyGrid& full, const OccupancyGrid& crop) {
  EXPECT_EQ(full.resolutionM(), crop.resolutionM());
  EXPECT_EQ(full.countOccupied(), crop.countOccupied());
  for (std::size_t i = 0; i < crop.size(); ++i) {
    const Voxel v = crop.voxelOfIndex(i);
    const Voxel w = full.voxelOf(crop.centreOf(v));
    ASSERT_TRUE(full.inside(w));
    ASSERT_EQ(crop.at(i), full.at(full.linearIndex(w))) << v.x << " " << v.y << " " << v.z;
  }
}

TEST(MovingAiMapTest, ReadsBlockedVoxels) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "m.3dmap", "voxel 4 3 2\n0 0 0\n3 2 1\n\n1 2 0\r\n1 2 0\n  2 1 1  ");
  const OccupancyGrid g = readMovingAiMap((dir / "m.3dmap").string());
  EXPECT_EQ(g.dims(), Vec3i(4, 3, 2));
  EXPECT_EQ(g.resolutionM(), 1.0);
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  EXPECT_EQ(g.countOccupied(), 4u);
  for (const Voxel& v : {Voxel{0, 0, 0}, Voxel{3, 2, 1}, Voxel{1, 2, 0}, Voxel{2, 1, 1}}) {
    EXPECT_TRUE(g.isOccupied(v)) << v.x << " " << v.y << " " << v.z;
  }
  EXPECT_TRUE(g.isFree({1, 1, 1}));

  MovingAiOptions o;
  o.resolution_m = 0.25;
  const OccupancyGrid r = readMovingAiMap((dir / "m.3dmap").string(), o);
  EXPECT_EQ(r.resolutionM(), 0.25);
  EXPECT_EQ(r.cells(), g.cells());
}

TEST(MovingAiMapTest, CropKeepsWorldPositions) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "m.3dmap", "voxel 20 10 8\n5 4 3\n7 6 3\n6 5 5\n");
  const std::string path = (dir / "m.3dmap").string();
  const OccupancyGrid full = readMovingAiMap(path);
  MovingAiOptions o;
  o.resolution_m = 0.5;
  o.margin_voxels = 0;
  OccupancyGrid crop = readMovingAiMap(path, o);
  EXPECT_EQ(crop.dims(), Vec3i(3, 3, 3));
  EXPECT_EQ(crop.cornerM(), Vec3(2.5, 2.0, 1.5));
  EXPECT_TRUE(crop.isOccupied({0, 0, 0}));
  EXPECT_EQ(crop.countOccupied(), 3u);

  o.resolution_m = 1.0;
  o.margin_voxels = 2;
  crop = readMovingAiMap(path, o);
  EXPECT_EQ(crop.dims(), Vec3i(7, 7, 7));
  EXPECT_EQ(crop.cornerM(), Vec3(3.0, 2.0, 1.0));
  expectSameWorld(full, crop);

  o.margin_voxels = 4;  // clamped to the map: y and z on both sides
  crop = readMovingAiMap(path, o);
  EXPECT_EQ(crop.dims(), Vec3i(11, 10, 8));
  EXPECT_EQ(crop.cornerM(), Vec3(1.0, 0.0, 0.0));
  expectSameWorld(full, crop);

  writeBytes(dir / "empty.3dmap", "voxel 3 4 5\n");
  const OccupancyGrid empty = readMovingAiMap((dir / "empty.3dmap").string(), o);
  EXPECT_EQ(empty.dims(), Vec3i(3, 4, 5));  // nothing blocked: not cropped
  EXPECT_EQ(empty.countOccupied(), 0u);
}

TEST(MovingAiMapTest, MalformedFilesNameTheLine) {
  const fs::path dir = test::tempDir();
  const auto check = [&](const std::string& name, const std::string& text,
                         std::initializer_list<std::string> fragments) {
    writeBytes(dir / name, text);
    expectMapError(dir / name, fragments);
  };
  check("empty.3dmap", "", {"line 1", "empty file"});
  check("header.3dmap", "voxels 3 3 3\n", {"line 1", "voxel X Y Z"});
  check("size0.3dmap", "voxel 3 0 3\n", {"line 1", "size 2", "positive", "'0'"});
  check("size_text.3dmap", "voxel 3 3 x\n", {"line 1", "size 3", "'x'"});
  check("size_missing.3dmap", "voxel 3 3\n", {"line 1", "size 3"});
  check("header_extra.3dmap", "voxel 3 3 3 3\n", {"line 1", "extra text"});
  check("outside.3dmap", "voxel 3 3 3\n0 0 0\n1 3 1\n", {"line 3", "outside", "coordinate 2"});
  check("negative.3dmap", "voxel 3 3 3\n\n-1 0 0\n", {"line 3", "outside", "coordinate 1"});
  check("short.3dmap", "voxel 3 3 3\n1 1\n", {"line 2", "expected 'x y z'"});
  check("long.3dmap", "voxel 3 3 3\n1 1 1 1\n", {"line 2", "exactly 'x y z'"});
  check("text.3dmap", "voxel 3 3 3\n1 a 1\n", {"line 2", "coordinate 2", "'a'", "integer"});
  check("float.3dmap", "voxel 3 3 3\n1 1.5 1\n", {"line 2", "'1.5'"});
  check("huge.3dmap", "voxel 2000 2000 2000\n", {"exceed", "2^31 - 1"});
  expectMapError(dir / "missing.3dmap", {"not found"});
}

TEST(MovingAiMapTest, OptionsAreValidated) {
  MovingAiOptions o;
  EXPECT_NO_THROW(o.validate());
  o.resolution_m = 0.0;
  EXPECT_THROW(o.validate(), InputError);
  o = MovingAiOptions{};
  o.margin_voxels = -2;
  EXPECT_THROW(o.validate(), InputError);
}

TEST(MovingAiScenarioTest, ParsesProblems) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "s.3dscen",
             "version 1\nm.3dmap\n1 2 3 4 5 6 7.5 1.25\n\n0 0 0 9 9 9 15.58845727 1.000\r\n");
  std::string name;
  const std::vector<MovingAiProblem> p = readMovingAiScenarios((dir / "s.3dscen").string(), &name);
  EXPECT_EQ(name, "m.3dmap");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].start, Vec3i(1, 2, 3));
  EXPECT_EQ(p[0].goal, Vec3i(4, 5, 6));
  EXPECT_DOUBLE_EQ(p[0].optimal_length, 7.5);
  EXPECT_DOUBLE_EQ(p[0].heuristic_ratio, 1.25);
  EXPECT_EQ(p[1].goal, Vec3i(9, 9, 9));
  EXPECT_DOUBLE_EQ(p[1].optimal_length, 15.58845727);
}

TEST(MovingAiScenarioTest, MalformedFilesNameTheLine) {
  const fs::path dir = test::tempDir();
  const auto check = [&](const std::string& name, const std::string& text,
                         std::initializer_list<std::string> fragments) {
    writeBytes(dir / name, text);
    expectScenError(dir / name, fragments);
  };
  check("empty.3dscen", "", {"line 1", "empty"});
  check("noversion.3dscen", "m.3dmap\n1 2 3 4 5 6 7 1\n", {"line 1", "version 1"});
  check("version2.3dscen", "version 2\nm.3dmap\n", {"line 1", "unsupported version '2'"});
  check("noname.3dscen", "version 1\n", {"line 2", "map's file name"});
  check("twonames.3dscen", "version 1\na b\n", {"line 2", "alone"});
  check("seven.3dscen", "version 1\nm\n1 2 3 4 5 6 7 1\n1 2 3 4 5 6 7\n",
        {"line 4", "expected 8 values"});
  check("nine.3dscen", "version 1\nm\n1 2 3 4 5 6 7 1 1\n", {"line 3", "more than 8"});
  check("negative.3dscen", "version 1\nm\n1 2 -3 4 5 6 7 1\n", {"line 3", "value 3", "'-3'"});
  check("fraction.3dscen", "version 1\nm\n1 2 3 4.5 5 6 7 1\n", {"line 3", "value 4"});
  check("nan.3dscen", "version 1\nm\n1 2 3 4 5 6 nan 1\n", {"line 3", "optimal_length", "'nan'"});
  check("ratio.3dscen", "version 1\nm\n1 2 3 4 5 6 7 x\n", {"line 3", "heuristic_ratio", "'x'"});
}

// ---- Real benchmark files (shared maps folder) ------------------------------------------------

TEST(MovingAiRealTest, SimpleMapAndScenarios) {
  VOXROAD_REQUIRE_SHARED(map_path, "movingai/Simple.3dmap");
  VOXROAD_REQUIRE_SHARED(scen_path, "movingai/Simple.3dmap.3dscen");
  const OccupancyGrid g = readMovingAiMap(map_path);
  EXPECT_EQ(g.dims(), Vec3i(105, 132, 105));
  EXPECT_EQ(g.countOccupied(), 512u);  // 512 distinct blocked lines
  EXPECT_TRUE(g.isOccupied({50, 50, 50}));
  EXPECT_TRUE(g.isOccupied({54, 81, 54}));  // the last line

  std::string name;
  const std::vector<MovingAiProblem> problems = readMovingAiScenarios(scen_path, &name);
  EXPECT_EQ(name, "Simple.3dmap");
  ASSERT_EQ(problems.size(), 10000u);
  EXPECT_EQ(problems[0].start, Vec3i(56, 76, 52));
  EXPECT_EQ(problems[0].goal, Vec3i(48, 85, 45));
  EXPECT_DOUBLE_EQ(problems[0].optimal_length, 15.31710829);
  EXPECT_DOUBLE_EQ(problems[0].heuristic_ratio, 1.054);
  EXPECT_EQ(problems[1].start, Vec3i(57, 47, 47));
  EXPECT_DOUBLE_EQ(problems[1].optimal_length, 28.12022691);
  for (const MovingAiProblem& p : problems) {
    const Voxel s{p.start.x(), p.start.y(), p.start.z()};
    const Voxel t{p.goal.x(), p.goal.y(), p.goal.z()};
    ASSERT_TRUE(g.isFree(s));
    ASSERT_TRUE(g.isFree(t));
    // The voxel-graph optimum is never shorter than the straight line.
    EXPECT_GE(p.optimal_length + 1e-6, (p.goal - p.start).cast<double>().norm());
  }
}

TEST(MovingAiRealTest, CropRemovesThePaddingOnly) {
  for (const char* name : {"movingai/Simple.3dmap", "movingai/Complex.3dmap"}) {
    VOXROAD_REQUIRE_SHARED(path, name);
    const OccupancyGrid full = readMovingAiMap(path);
    const std::array<Vec3i, 2> box = occupiedBox(full);
    MovingAiOptions o;
    o.margin_voxels = 1;
    const OccupancyGrid crop = readMovingAiMap(path, o);
    EXPECT_EQ(crop.dims(), (box[1] - box[0] + Vec3i::Constant(3)).eval()) << name;
    EXPECT_EQ(crop.cornerM(), (box[0] - Vec3i::Ones()).cast<double>().eval()) << name;
    // The levels have about 50 voxels of padding: the crop starts near voxel 49.
    EXPECT_GE(box[0].minCoeff(), 40) << name;
    expectSameWorld(full, crop);
  }
}

TEST(MovingAiRealTest, ComplexMap) {
  VOXROAD_REQUIRE_SHARED(path, "movingai/Complex.3dmap");
  const OccupancyGrid g = readMovingAiMap(path);
  EXPECT_EQ(g.dims(), Vec3i(246, 154, 205));
  EXPECT_EQ(g.countOccupied(), 46298u);
  EXPECT_TRUE(g.isOccupied({72, 55, 58}));
}

TEST(MovingAiRealTest, LargeMapsCroppedAndScenarioStartsFree) {
  for (const char* name : {"A1", "BC1", "DA1"}) {
    VOXROAD_REQUIRE_SHARED(path, std::string("movingai/") + name + ".3dmap");
    VOXROAD_REQUIRE_SHARED(scen, std::string("movingai/") + name + ".3dmap.3dscen");
    MovingAiOptions o;
    o.margin_voxels = 50;  // the whole level plus its padding
    const OccupancyGrid g = readMovingAiMap(path, o);
    const std::vector<MovingAiProblem> problems = readMovingAiScenarios(scen);
    EXPECT_EQ(problems.size(), 10000u) << name;
    for (const MovingAiProblem& p : problems) {
      const Voxel s = g.voxelOf((p.start.cast<double>().array() + 0.5).matrix());
      ASSERT_TRUE(g.isFree(s)) << name << " start " << p.start.transpose();
    }
  }
}

// A 25-byte file can declare a 2-billion-voxel grid: refused before allocating, with the
// blocked voxels' box and a crop hint; cropping makes the same file readable.
TEST(MovingAi, HugeDeclaredGridNeedsACrop) {
  const std::filesystem::path file = test::tempDir() / "huge.3dmap";
  test::writeBytes(file, "voxel 2000 1000 1000\n5 6 7\n");
  test::expectInputError(file, [](const std::string& p) { (void)readMovingAiMap(p); },
                         {"2000000000 voxels", "more than the limit of 500000000",
                          "(5, 6, 7) - (5, 6, 7)", "--crop-margin 5"});
  MovingAiOptions cropped;
  cropped.margin_voxels = 2;
  EXPECT_EQ(readMovingAiMap(file.string(), cropped).dims(), Vec3i(5, 5, 5));
}

}  // namespace
}  // namespace voxroad
