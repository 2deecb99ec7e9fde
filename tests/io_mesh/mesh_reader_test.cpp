#include "voxroad/io/mesh_reader.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using Triangle = std::array<Vec3, 3>;

/// Independent brute-force triangle–box overlap: projections on all 13 separating axes
/// (3 box axes, the triangle normal, 9 edge cross products) of a closed box [lo, hi].
bool bruteOverlap(const Triangle& t, const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const Vec3 e[3] = {t[1] - t[0], t[2] - t[1], t[0] - t[2]};
  axes.push_back(e[0].cross(e[1]));
  for (int a = 0; a < 3; ++a) {
    for (const Vec3& edge : e)
      axes.push_back(Vec3::Unit(a).cross(edge));
  }
  for (const Vec3& axis : axes) {
    if (axis.squaredNorm() == 0.0) continue;
    double tmin = 1e300, tmax = -1e300, bmin = 1e300, bmax = -1e300;
    for (const Vec3& p : t) {
      tmin = std::min(tmin, axis.dot(p));
      tmax = std::max(tmax, axis.dot(p));
    }
    for (int c = 0; c < 8; ++c) {
      const Vec3 q((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      bmin = std::min(bmin, axis.dot(q));
      bmax = std::max(bmax, axis.dot(q));
    }
    if (tmin > bmax || tmax < bmin) return false;
  }
  return true;
}

/// The expected grid cells: every voxel (as a box shifted down by 1e-7 voxel, the reader's
/// half-open convention) tested against every triangle.
std::vector<std::uint8_t> bruteCells(const OccupancyGrid& grid,
                                     const std::vector<Triangle>& triangles) {
  std::vector<std::uint8_t> cells(grid.size(), kFree);
  const double res = grid.resolutionM();
  const Vec3 shift = Vec3::Constant(1e-7 * res);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const Vec3 lo = grid.minCornerOf(grid.voxelOfIndex(i)) - shift;
    const Vec3 hi = lo + Vec3::Constant(res);
    for (const Triangle& t : triangles) {
      if (bruteOverlap(t, lo, hi)) {
        cells[i] = kOccupied;
        break;
      }
    }
  }
  return cells;
}

/// The 12 triangles of the axis-aligned box [lo, hi].
std::vector<Triangle> boxTriangles(const Vec3& lo, const Vec3& hi) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[i] = Vec3((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Triangle> out;
  for (const auto& q : quads) {
    out.push_back({c[q[0]], c[q[1]], c[q[2]]});
    out.push_back({c[q[0]], c[q[2]], c[q[3]]});
  }
  return out;
}

std::string objOf(const std::vector<Triangle>& triangles) {
  std::ostringstream out;
  out.precision(17);
  for (const Triangle& t : triangles) {
    for (const Vec3& p : t)
      out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    out << "f " << 3 * i + 1 << ' ' << 3 * i + 2 << ' ' << 3 * i + 3 << '\n';
  }
  return out.str();
}

std::string stlOf(const std::vector<Triangle>& triangles) {
  std::ostringstream out;
  out.precision(17);
  out << "solid test\n";
  for (const Triangle& t : triangles) {
    const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    out << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (const Vec3& p : t)
      out << "   vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid test\n";
  return out.str();
}

/// A tiny COLLADA file with one triangle (file units) and the given unit and up axis.
std::string colladaOf(const Triangle& t, const std::string& meter, const std::string& up_axis) {
  std::ostringstream pos;
  pos.precision(17);
  for (const Vec3& p : t)
    pos << p.x() << ' ' << p.y() << ' ' << p.z() << ' ';
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter=")" +
         meter + R"(" name="unit"/><up_axis>)" + up_axis + R"(</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri"><mesh>
      <source id="tri-pos">
        <float_array id="tri-pos-array" count="9">)" +
         pos.str() + R"(</float_array>
        <technique_common><accessor source="#tri-pos-array" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene" name="scene">
      <node id="n" name="n"><instance_geometry url="#tri"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}

MeshOptions withResolution(double res) {
  MeshOptions o;
  o.resolution_m = res;
  return o;
}

TEST(MeshReader, UnitCubeObjSurfaceVoxels) {
  const auto tris = boxTriangles(Vec3::Zero(), Vec3::Ones());
  const auto path = test::writeBytes(test::tempDir() / "cube.obj", objOf(tris));
  MeshStats stats;
  const OccupancyGrid grid = readMesh(path.string(), withResolution(0.25), &stats);
  EXPECT_EQ(stats.triangles, 12u);
  EXPECT_EQ(stats.triangles_cropped, 0u);
  EXPECT_DOUBLE_EQ(stats.unit_scale, 1.0);
  EXPECT_EQ(stats.up_axis, "Z_UP");
  // Faces on x = 0 and x = 1 lie in voxels 0 and 4 (half-open voxels): 5 voxels per axis.
  ASSERT_EQ(grid.dims(), Vec3i(5, 5, 5));
  EXPECT_TRUE(grid.cornerM().isZero());
  EXPECT_EQ(grid.cells(), bruteCells(grid, tris));
  // The shell is the whole grid boundary; the 3 x 3 x 3 inside stays free.
  EXPECT_EQ(grid.countOccupied(), 125u - 27u);
  EXPECT_TRUE(grid.isFree(Voxel{2, 2, 2}));
  EXPECT_TRUE(grid.isOccupied(Voxel{4, 4, 4}));
}

// Points, lines and triangles with a non-finite corner are counted and reported, not dropped
// silently; the triangles alone occupy voxels.
TEST(MeshReader, SkippedPrimitivesAreCountedAndReported) {
  const auto tris = boxTriangles(Vec3::Zero(), Vec3::Ones());
  const std::string text = objOf(tris) +
                           "v 5 5 5\nv 6 6 6\nv nan 0 0\n"
                           "l 37 38\nl 1 37\nl 2 38\np 37\nf 39 1 2\n";
  const auto path = test::writeBytes(test::tempDir() / "cube_lines.obj", text);
  std::vector<std::string> warnings;
  MeshOptions o = withResolution(0.25);
  o.on_warning = [&warnings](const std::string& w) { warnings.push_back(w); };
  MeshStats stats;
  const OccupancyGrid grid = readMesh(path.string(), o, &stats);
  EXPECT_EQ(stats.triangles, 12u);
  EXPECT_EQ(stats.lines_skipped, 3u);
  EXPECT_EQ(stats.points_skipped, 1u);
  EXPECT_EQ(stats.triangles_non_finite, 1u);
  ASSERT_EQ(grid.dims(), Vec3i(5, 5, 5));  // the far line does not widen the map
  EXPECT_EQ(grid.cells(), bruteCells(grid, tris));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("12 triangles read; skipped 3 lines, 1 points and 1 triangles with "
                             "a non-finite corner"),
            std::string::npos)
      << warnings[0];
  // Nothing skipped: no warning.
  warnings.clear();
  const auto clean = test::writeBytes(test::tempDir() / "cube.obj", objOf(tris));
  (void)readMesh(clean.string(), o);
  EXPECT_TRUE(warnings.empty());
  // Lines only: the error says what was skipped.
  const auto lines = test::writeBytes(test::tempDir() / "lines.obj", "v 0 0 0\nv 1 1 1\nl 1 2\n");
  test::expectInputErrorWith([&] { (void)readMesh(lines.string(), o); },
                             "the mesh has no triangles (1 lines, 0 points");
}

TEST(MeshReader, FillClosedFillsTheCubeInterior) {
  const auto tris = boxTriangles(Vec3(0.1, 0.1, 0.1), Vec3(0.9, 0.9, 0.9));
  const auto path = test::writeBytes(test::tempDir() / "cube.obj", objOf(tris));
  MeshOptions o = withResolution(0.1);
  o.padding_m = 0.3;
  const OccupancyGrid surface = readMesh(path.string(), o);
  o.fill_closed = true;
  const OccupancyGrid filled = readMesh(path.string(), o);
  ASSERT_EQ(filled.dims(), surface.dims());
  const Voxel centre = filled.voxelOf(Vec3(0.5, 0.5, 0.5));
  EXPECT_TRUE(surface.isFree(centre));
  EXPECT_TRUE(filled.isOccupied(centre));
  EXPECT_TRUE(filled.isFree(filled.voxelOf(Vec3(-0.1, 0.5, 0.5))));  // padding stays free
  // Filled = surface plus every voxel enclosed by it.
  std::size_t inside = 0;
  for (std::size_t i = 0; i < filled.size(); ++i) {
    if (surface.at(i) == kOccupied) {
      EXPECT_EQ(filled.at(i), kOccupied);
    }
    const Vec3 c = filled.centreOf(filled.voxelOfIndex(i));
    const bool enclosed = (c.array() > 0.1).all() && (c.array() < 0.9).all();
    if (enclosed) {
      ++inside;
      EXPECT_EQ(filled.at(i), kOccupied);
    } else if (surface.at(i) == kFree) {
      EXPECT_EQ(filled.at(i), kFree) << i;
    }
  }
  EXPECT_GT(inside, 0u);
}

TEST(MeshReader, TiltedTriangleStlMatchesBruteForce) {
  // Coordinates are multiples of 1/64 (exact in the file's float32).
  const std::vector<Triangle> tris = {{Vec3(0.015625, 0.046875, 0.5),
                                       Vec3(1.234375, 0.40625, 0.078125),
                                       Vec3(0.5625, 0.984375, 0.90625)}};
  const auto path = test::writeBytes(test::tempDir() / "tri.stl", stlOf(tris));
  for (double res : {0.1, 0.0625, 0.03}) {
    MeshOptions o = withResolution(res);
    o.padding_m = 0.05;
    MeshStats stats;
    const OccupancyGrid grid = readMesh(path.string(), o, &stats);
    EXPECT_EQ(stats.triangles, 1u);
    EXPECT_EQ(grid.cells(), bruteCells(grid, tris)) << "res " << res;
    EXPECT_GT(grid.countOccupied(), 0u);
    for (const Vec3& p : tris[0])
      EXPECT_TRUE(grid.isOccupied(grid.voxelOf(p)));
  }
}

TEST(MeshReader, CropDropsFarTrianglesAndClipsTheBox) {
  auto tris = boxTriangles(Vec3::Zero(), Vec3::Ones());
  const auto stray = boxTriangles(Vec3(500, 500, 0), Vec3(501, 501, 1));
  tris.insert(tris.end(), stray.begin(), stray.end());
  const auto path = test::writeBytes(test::tempDir() / "stray.obj", objOf(tris));
  MeshOptions o = withResolution(0.25);
  o.crop_m = AlignedBox{Vec3(-1, -1, -1), Vec3(10, 10, 0.5)};
  MeshStats stats;
  const OccupancyGrid grid = readMesh(path.string(), o, &stats);
  EXPECT_EQ(stats.triangles, 24u);
  // The stray box and the cube's top face (z = 1) do not touch the crop box.
  EXPECT_EQ(stats.triangles_cropped, 14u);
  EXPECT_EQ(grid.dims(), Vec3i(5, 5, 3));
  EXPECT_TRUE(grid.cornerM().isZero());

  o.crop_m = AlignedBox{Vec3(100, 100, 100), Vec3(101, 101, 101)};
  test::expectInputError(path, [&](const std::string& p) { (void)readMesh(p, o); },
                         {"no triangle touches", "crop"});
}

TEST(MeshReader, ColladaUnitAndUpAxis) {
  // Inches, y up: the triangle's "up" side (file y = 50 in) becomes z = 1.27 m.
  const Triangle t = {Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(0, 50, 0)};
  const auto dir = test::tempDir();
  const auto path = test::writeBytes(dir / "tri.dae", colladaOf(t, "0.0254", "Y_UP"));
  MeshStats stats;
  const OccupancyGrid grid = readMesh(path.string(), withResolution(0.1), &stats);
  EXPECT_DOUBLE_EQ(stats.unit_scale, 0.0254);
  EXPECT_EQ(stats.up_axis, "Y_UP");
  EXPECT_EQ(stats.triangles, 1u);
  EXPECT_EQ(grid.dims(), Vec3i(26, 1, 13));
  EXPECT_NEAR(grid.cornerM().norm(), 0.0, 1e-6);
  EXPECT_TRUE(grid.isOccupied(grid.voxelOf(Vec3(2.5, 0.0, 0.0))));
  EXPECT_TRUE(grid.isOccupied(grid.voxelOf(Vec3(0.0, 0.0, 1.25))));
  EXPECT_TRUE(grid.isFree(grid.voxelOf(Vec3(2.4, 0.0, 1.2))));

  // The same triangle in a z-up centimetre file stays flat (z = 0).
  const auto flat = test::writeBytes(dir / "flat.dae", colladaOf(t, "0.01", "Z_UP"));
  const OccupancyGrid g2 = readMesh(flat.string(), withResolution(0.1), &stats);
  EXPECT_EQ(stats.up_axis, "Z_UP");
  EXPECT_EQ(g2.nz(), 1);
  EXPECT_NEAR(g2.nx() * 0.1, 1.05, 0.06);
  EXPECT_TRUE(g2.isOccupied(g2.voxelOf(Vec3(0.95, 0.02, 0.0))));
}

TEST(MeshReader, Errors) {
  const auto dir = test::tempDir();
  const auto read = [](const MeshOptions& o) {
    return [o](const std::string& p) { (void)readMesh(p, o); };
  };
  const MeshOptions ok = withResolution(0.1);
  test::expectInputError(dir / "missing.obj", read(ok), {"cannot read the mesh"});
  test::expectInputError(test::writeBytes(dir / "garbage.stl", "solid x\n facet oops\n"), read(ok),
                         {});
  test::expectInputError(test::writeBytes(dir / "points.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n"),
                         read(ok), {"no triangles"});
  test::expectInputError(test::writeBytes(dir / "mesh.ply", "ply\n"), read(ok),
                         {"unsupported extension '.ply'"});
  const auto cube =
      test::writeBytes(dir / "cube.obj", objOf(boxTriangles(Vec3::Zero(), Vec3::Ones())));
  try {
    (void)readMesh(cube.string(), MeshOptions{});
    ADD_FAILURE() << "no InputError without a resolution";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MeshOptions.resolution_m"), std::string::npos);
  }
  MeshOptions bad_pad = ok;
  bad_pad.padding_m = -1;
  EXPECT_THROW(readMesh(cube.string(), bad_pad), InputError);
  MeshOptions bad_crop = ok;
  bad_crop.crop_m = AlignedBox{Vec3::Ones(), Vec3::Zero()};
  EXPECT_THROW(readMesh(cube.string(), bad_crop), InputError);
}

TEST(MeshReader, SharedWillowGarageCroppedIsABuilding) {
  VOXROAD_REQUIRE_SHARED(path, "meshes/gazebo_models/willowgarage_collision.dae");
  // The stray geometry ~770 m away is line primitives (ignored: they have no triangle), so
  // even the uncropped triangle box is the building; the crop keeps every triangle.
  MeshOptions o = withResolution(0.2);
  o.crop_m = AlignedBox{Vec3(-5, -5, -1), Vec3(100, 100, 10)};
  MeshStats stats;
  const OccupancyGrid grid = readMesh(path, o, &stats);
  EXPECT_DOUBLE_EQ(stats.unit_scale, 0.0254);
  EXPECT_EQ(stats.up_axis, "Z_UP");
  EXPECT_GT(stats.triangles, 10000u);
  EXPECT_EQ(stats.triangles_cropped, 0u);
  const Vec3 size = grid.maxCornerM() - grid.cornerM();
  EXPECT_GT(size.x(), 40.0);
  EXPECT_LT(size.x(), 80.0);
  EXPECT_GT(size.y(), 30.0);
  EXPECT_LT(size.y(), 80.0);
  EXPECT_GT(size.z(), 2.0);  // one storey, z up
  EXPECT_LT(size.z(), 6.0);
  EXPECT_GT(grid.countOccupied(), 0u);
  EXPECT_GT(grid.countFree(), grid.countOccupied());
  const OccupancyGrid whole = readMesh(path, withResolution(0.2));
  EXPECT_EQ(whole.dims(), grid.dims());

  // A crop that cuts the building in half drops triangles and halves the box.
  o.crop_m = AlignedBox{Vec3(-5, -5, -1), Vec3(30, 100, 10)};
  const OccupancyGrid half = readMesh(path, o, &stats);
  EXPECT_GT(stats.triangles_cropped, 0u);
  EXPECT_LT(half.maxCornerM().x(), 30.3);
}

TEST(MeshReader, SharedOsrfOfficeLoads) {
  VOXROAD_REQUIRE_SHARED(path, "meshes/gazebo_models/osrf_first_office.dae");
  MeshStats stats;
  const OccupancyGrid grid = readMesh(path, withResolution(0.2), &stats);
  EXPECT_GT(stats.triangles, 100u);
  EXPECT_DOUBLE_EQ(stats.unit_scale, 0.0254);
  const Vec3 size = grid.maxCornerM() - grid.cornerM();
  EXPECT_GT(size.x(), 10.0);
  EXPECT_LT(size.x(), 50.0);
  EXPECT_LT(size.z(), 10.0);
  EXPECT_GT(grid.countOccupied(), 0u);
}

// A grid above max_voxels is refused before it is allocated, with the limit in the message.
TEST(MeshReader, MaxVoxelsRefusedBeforeAllocation) {
  const std::string path = std::string(VOXROAD_TESTS_DIR) + "/apps/tetrahedron.obj";
  MeshOptions o;
  o.resolution_m = 0.25;
  const OccupancyGrid fits = readMesh(path, o);
  o.max_voxels = fits.size() - 1;
  test::expectInputErrorWith([&] { (void)readMesh(path, o); },
                             "more than the limit of " + std::to_string(fits.size() - 1) +
                                 " (MeshOptions::max_voxels, --max-voxels)");
  o.max_voxels = fits.size();
  EXPECT_EQ(readMesh(path, o).size(), fits.size());
}

// assimp loops without end on a COLLADA index list with a non-integer token: the reader
// refuses the file before assimp sees it, naming the line and the token.
TEST(MeshReader, ColladaIndexListWithATokenIsRefused) {
  MeshOptions o;
  o.resolution_m = 0.1;
  test::expectInputErrorWith(
      [&] { (void)readMesh(std::string(VOXROAD_TESTS_DIR) + "/apps/index_token.dae", o); },
      "line 13: <p> holds 'x', not an index");
}

}  // namespace
}  // namespace voxroad
