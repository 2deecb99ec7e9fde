// readMapWith: the format by extension or by name, the options each reader gets, and the
// refusals (unknown format, missing reader, an option the format does not use).
#include "voxroad/io/read_map.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_util.hpp"
#include "voxroad/io/floorplan.hpp"
#include "voxroad/io/movingai.hpp"
#include "voxroad/io/nrrd.hpp"

namespace voxroad {
namespace {

const std::string kSandbox = std::string(VOXROAD_PROJECT_MAPS_DIR) + "/tb3_sandbox.yaml";

void expectSameGrid(const OccupancyGrid& a, const OccupancyGrid& b) {
  EXPECT_EQ(a.dims(), b.dims());
  EXPECT_EQ(a.resolutionM(), b.resolutionM());
  EXPECT_EQ(a.cornerM(), b.cornerM());
  EXPECT_EQ(a.cells(), b.cells());
}

TEST(ReadMap, FormatsByExtensionAndName) {
  EXPECT_EQ(mapFormatOfPath("a/b.NRRD"), MapFormat::kNrrd);
  EXPECT_EQ(mapFormatOfPath("b.nhdr"), MapFormat::kNrrd);
  EXPECT_EQ(mapFormatOfPath("plan.Yml"), MapFormat::kFloorplan);
  EXPECT_EQ(mapFormatOfPath("plan.png"), MapFormat::kFloorplan);
  EXPECT_EQ(mapFormatOfPath("x.3dmap"), MapFormat::kMovingAi);
  EXPECT_EQ(mapFormatOfPath("x.ot"), MapFormat::kOctomap);
  EXPECT_EQ(mapFormatOfPath("x.ply"), MapFormat::kPointCloud);
  EXPECT_EQ(mapFormatOfPath("x.STL"), MapFormat::kMesh);
  EXPECT_FALSE(mapFormatOfPath("x.xyz").has_value());
  EXPECT_FALSE(mapFormatOfPath("noextension").has_value());
  for (MapFormat f : {MapFormat::kNrrd, MapFormat::kFloorplan, MapFormat::kMovingAi,
                      MapFormat::kOctomap, MapFormat::kPointCloud, MapFormat::kMesh}) {
    EXPECT_EQ(parseMapFormat(toString(f)), f);
  }
  EXPECT_EQ(parseMapFormat("OctoMap"), MapFormat::kOctomap);
  EXPECT_FALSE(parseMapFormat("laz").has_value());
}

// The light formats read exactly as their own readers read them.
TEST(ReadMap, ReadsLikeEachReader) {
  const auto dir = test::tempDir();
  expectSameGrid(readMapWith(kSandbox, {}, {}), readFloorplan(kSandbox));
  MapReadOptions plan;
  plan.floorplan_height_m = 1.0;
  plan.floorplan_ceiling = false;
  plan.unknown = UnknownPolicy::kFree;
  FloorplanOptions direct;
  direct.height_m = 1.0;
  direct.ceiling = false;
  direct.unknown = UnknownPolicy::kFree;
  expectSameGrid(readMapWith(kSandbox, plan, {}), readFloorplan(kSandbox, direct));

  OccupancyGrid g(5, 4, 3, 0.2, Vec3(1, 2, 3));
  g.set(Voxel{1, 2, 1}, kOccupied);
  const std::string nrrd = (dir / "g.nrrd").string();
  writeNrrd(g, nrrd);
  expectSameGrid(readMapWith(nrrd, {}, {}), g);
  // By name, whatever the extension.
  const std::string renamed = (dir / "g.bin").string();
  writeNrrd(g, renamed);
  MapReadOptions as_nrrd;
  as_nrrd.format = MapFormat::kNrrd;
  expectSameGrid(readMapWith(renamed, as_nrrd, {}), g);

  const std::string movingai = (dir / "m.3dmap").string();
  std::ofstream(movingai) << "voxel 20 10 8\n5 4 3\n7 6 3\n6 5 5\n";
  MapReadOptions cropped;
  cropped.resolution_m = 0.5;
  cropped.movingai_margin_voxels = 1;
  MovingAiOptions m;
  m.resolution_m = 0.5;
  m.margin_voxels = 1;
  expectSameGrid(readMapWith(movingai, cropped, {}), readMovingAiMap(movingai, m));
}

// The optional readers get the options that concern them, and only through their function.
TEST(ReadMap, OptionalReadersGetTheirOptions) {
  OctomapOptions octomap;
  PointCloudOptions cloud;
  MeshOptions mesh;
  std::string seen;
  OptionalMapReaders readers;
  readers.octomap = [&](const std::string& path, const OctomapOptions& o) {
    seen = path;
    octomap = o;
    return OccupancyGrid(1, 1, 1, 1.0);
  };
  readers.point_cloud = [&](const std::string& path, const PointCloudOptions& o) {
    seen = path;
    cloud = o;
    return OccupancyGrid(2, 1, 1, 1.0);
  };
  readers.mesh = [&](const std::string& path, const MeshOptions& o) {
    seen = path;
    mesh = o;
    return OccupancyGrid(3, 1, 1, 1.0);
  };
  MapReadOptions o;
  o.crop_m = AlignedBox{Vec3(0, 0, 0), Vec3(1, 2, 3)};
  o.unknown = UnknownPolicy::kFree;
  o.resolution_m = 0.25;
  EXPECT_EQ(readMapWith("tree.bt", o, readers).nx(), 1);
  EXPECT_EQ(seen, "tree.bt");
  EXPECT_EQ(octomap.unknown, UnknownPolicy::kFree);
  EXPECT_EQ(octomap.resolution_m, 0.25);
  ASSERT_TRUE(octomap.crop_m.has_value());
  EXPECT_EQ(octomap.crop_m->hi, Vec3(1, 2, 3));
  EXPECT_EQ(readMapWith("scan.pcd", o, readers).nx(), 2);
  EXPECT_EQ(cloud.resolution_m, 0.25);
  EXPECT_TRUE(cloud.crop_m.has_value());
  o.mesh_fill_closed = true;
  EXPECT_EQ(readMapWith("house.obj", o, readers).nx(), 3);
  EXPECT_TRUE(mesh.fill_closed);
  EXPECT_EQ(mesh.resolution_m, 0.25);
}

TEST(ReadMap, RefusesWithAMessage) {
  const OptionalMapReaders none;
  test::expectInputErrorWith([&] { (void)readMapWith("m.xyz", {}, none); },
                             "unsupported format '.xyz'");
  test::expectInputErrorWith([&] { (void)readMapWith("t.bt", {}, none); }, "no OctoMap reader");
  MapReadOptions res;
  res.resolution_m = 0.1;
  test::expectInputErrorWith([&] { (void)readMapWith("s.pcd", res, none); },
                             "no point-cloud reader");
  test::expectInputErrorWith([&] { (void)readMapWith("s.obj", res, none); }, "no mesh reader");
  test::expectInputErrorWith([&] { (void)readMapWith("g.nrrd", res, none); },
                             "an NRRD file gives its own voxel size");
  test::expectInputErrorWith([&] { (void)readMapWith("plan.pgm", {}, none); },
                             "a bare floor-plan image needs a resolution");
  OptionalMapReaders fake;
  fake.point_cloud = [](const std::string&, const PointCloudOptions&) {
    return OccupancyGrid(1, 1, 1, 1.0);
  };
  test::expectInputErrorWith([&] { (void)readMapWith("s.pcd", {}, fake); },
                             "a point cloud needs a resolution");
  MapReadOptions crop;
  crop.crop_m = AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  test::expectInputErrorWith([&] { (void)readMapWith(kSandbox, crop, none); },
                             "crop_m is for OctoMap, point-cloud and mesh maps; this is a "
                             "floorplan map");
  MapReadOptions margin;
  margin.movingai_margin_voxels = 2;
  test::expectInputErrorWith([&] { (void)readMapWith(kSandbox, margin, none); },
                             "movingai_margin_voxels is for MovingAI maps");
  MapReadOptions planar;
  planar.floorplan_planar = true;
  test::expectInputErrorWith([&] { (void)readMapWith("g.nrrd", planar, none); },
                             "floorplan_planar (a 2D map) is for floor plans; this is a nrrd map");
  MapReadOptions fill;
  fill.mesh_fill_closed = true;
  test::expectInputErrorWith([&] { (void)readMapWith(kSandbox, fill, none); },
                             "mesh_fill_closed is for meshes");
  MapReadOptions bad;
  bad.resolution_m = -1.0;
  test::expectInputErrorWith([&] { (void)readMapWith(kSandbox, bad, none); },
                             "MapReadOptions.resolution_m must be finite and >= 0, got -1");
  bad = {};
  bad.crop_m = AlignedBox{Vec3(0, 0, 0), Vec3(1, 0, 1)};
  test::expectInputErrorWith([&] { (void)readMapWith("t.bt", bad, none); },
                             "low corner must be below");
  bad = {};
  bad.floorplan_height_m = 0.0;
  test::expectInputErrorWith([&] { (void)readMapWith(kSandbox, bad, none); }, "floorplan_height_m");
  test::expectInputErrorWith([&] { (void)readMapWith("missing.nrrd", {}, none); }, "missing.nrrd");
}

}  // namespace
}  // namespace voxroad
