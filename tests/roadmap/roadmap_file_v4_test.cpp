// Roadmap files of versions 1 to 4 (written before version 5 by the same layout that
// file_v4::encode still writes): they load to the same roadmap, and every error path (missing
// file, wrong magic, truncation at many lengths, flipped bytes, corrupted counts and fields) is
// an InputError naming the file and the problem.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "roadmap/roadmap_file_test_util.hpp"
#include "roadmap/roadmap_file_v4.hpp"
#include "test_util.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"
#include "voxroad/version.hpp"

namespace voxroad {
namespace {

using test::Bytes;
using test::expectLoadError;
using test::readBytes;
using test::withoutVoxels;
using test::writeBytes;

std::uint64_t getU64(const Bytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}
std::uint32_t getU32(const Bytes& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}
void putU64(Bytes& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putU32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putF64(Bytes& b, std::size_t at, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  putU64(b, at, bits);
}

// Recomputes the trailing FNV-1a 64 checksum, so a test reaches the structural check it targets.
void reseal(Bytes& b) {
  std::uint64_t h = 14695981039346656037ULL;
  for (std::size_t i = 0; i + 8 < b.size(); ++i) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  putU64(b, b.size() - 8, h);
}

// Offsets of the file's sections, found by walking the documented layout.
struct Layout {
  std::size_t writer;           // writer string (version 3)
  std::size_t robot;            // robot body section (version 3)
  std::size_t occupancy_count;  // u64 occupancy voxel count
  std::size_t region_count;     // u64 region count
  std::size_t region0;          // first region record
  std::size_t edge_count;       // u64 edge count
};

Layout layoutOf(const Bytes& b, std::size_t edges) {
  Layout l{};
  std::size_t at = 68;
  at += 4 + getU32(b, at);  // source
  at += 4 + getU32(b, at);  // unknown policy
  l.writer = at;
  at += 4 + getU32(b, at);  // writer
  l.robot = at;
  at += 36;  // robot body
  at += 8;   // decomposition options
  at += 20;  // cover options
  l.occupancy_count = at;
  at += 8;
  at += 8 + getU64(b, at);
  l.region_count = at;
  l.region0 = at + 8;
  l.edge_count = b.size() - 8 - 48 * edges - 8;
  return l;
}

class RoadmapFileV4Test : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_GT(boost::num_edges(roadmap_.graph()), 10u);
    dir_ = test::tempDir();
    good_ = (dir_ / "good.vrm").string();
    const file_codec::Bytes v4 = file_v4::encode(roadmap_);
    bytes_.assign(v4.begin(), v4.end());
    writeBytes(good_, bytes_);
    layout_ = layoutOf(bytes_, boost::num_edges(roadmap_.graph()));
    ASSERT_EQ(getU64(bytes_, layout_.region_count), roadmap_.regions().size());
    ASSERT_EQ(getU64(bytes_, layout_.edge_count), boost::num_edges(roadmap_.graph()));
  }
  std::string variant(const std::string& name, const Bytes& bytes) const {
    const std::string path = (dir_ / name).string();
    writeBytes(path, bytes);
    return path;
  }

  const Roadmap roadmap_ = test::fileTestRoadmap();
  std::filesystem::path dir_;
  std::string good_;
  Bytes bytes_;
  Layout layout_{};
};

void expectSamePolytope(const HPolytope& a, const HPolytope& b) {
  ASSERT_EQ(a.rows(), b.rows());
  // Loading renormalises each (already unit) row, which may move it by an ulp.
  for (int i = 0; i < a.rows(); ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a.A()(i, k), b.A()(i, k), 1e-15);
    EXPECT_NEAR(a.b()[i], b.b()[i], 1e-14 * (1.0 + std::abs(a.b()[i])));
  }
}

TEST_F(RoadmapFileV4Test, RoundTripIsIdentical) {
  const Roadmap loaded = loadRoadmap(good_);
  EXPECT_EQ(loaded.frame().dims(), roadmap_.frame().dims());
  EXPECT_EQ(loaded.frame().resolutionM(), roadmap_.frame().resolutionM());
  EXPECT_EQ(loaded.frame().cornerM(), roadmap_.frame().cornerM());
  EXPECT_EQ(loaded.map().robot, roadmap_.map().robot);
  EXPECT_EQ(loaded.writer(), std::string("voxroad ") + kVersion);
  EXPECT_TRUE(loaded.map().robot_clearance_exact);
  EXPECT_EQ(loaded.map().source, roadmap_.map().source);
  EXPECT_EQ(loaded.map().unknown_policy, roadmap_.map().unknown_policy);
  EXPECT_EQ(loaded.decomposition().mode, roadmap_.decomposition().mode);
  EXPECT_EQ(loaded.decomposition().max_expansions, roadmap_.decomposition().max_expansions);
  EXPECT_EQ(loaded.decomposition().remove_redundant, roadmap_.decomposition().remove_redundant);
  EXPECT_EQ(loaded.decomposition().compute_interior_point,
            roadmap_.decomposition().compute_interior_point);
  ASSERT_TRUE(roadmap_.cover().has_value());
  ASSERT_TRUE(loaded.cover().has_value());
  EXPECT_EQ(loaded.cover()->seeding, roadmap_.cover()->seeding);
  EXPECT_EQ(loaded.cover()->prune_redundant, roadmap_.cover()->prune_redundant);
  EXPECT_EQ(loaded.cover()->legacy_candidates, roadmap_.cover()->legacy_candidates);
  EXPECT_EQ(loaded.cover()->legacy_max_expansions, roadmap_.cover()->legacy_max_expansions);
  EXPECT_EQ(loaded.cover()->centre_repair, roadmap_.cover()->centre_repair);
  EXPECT_EQ(loaded.cover()->centre_repair_expansions, roadmap_.cover()->centre_repair_expansions);
  EXPECT_EQ(loaded.cover()->centre_coverage_goal, roadmap_.cover()->centre_coverage_goal);
  EXPECT_EQ(loaded.cover()->decomposition.max_expansions, roadmap_.decomposition().max_expansions);
  EXPECT_EQ(loaded.occupancyBits(), roadmap_.occupancyBits());
  ASSERT_EQ(loaded.regions().size(), roadmap_.regions().size());
  for (std::size_t i = 0; i < loaded.regions().size(); ++i) {
    const Region& a = loaded.regions()[i];
    const Region& b = roadmap_.regions()[i];
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.box.lo, b.box.lo);
    EXPECT_EQ(a.box.hi, b.box.hi);
    EXPECT_EQ(a.voxels, b.voxels);
    EXPECT_EQ(a.interior_point_m, b.interior_point_m);
    EXPECT_EQ(a.inscribed_radius_m, b.inscribed_radius_m);
    expectSamePolytope(a.polytope_raw, b.polytope_raw);
    expectSamePolytope(a.polytope, b.polytope);
  }
  ASSERT_EQ(boost::num_edges(loaded.graph()), boost::num_edges(roadmap_.graph()));
  auto [la, lend] = boost::edges(loaded.graph());
  auto [ra, rend] = boost::edges(roadmap_.graph());
  for (; la != lend; ++la, ++ra) {
    EXPECT_EQ(boost::source(*la, loaded.graph()), boost::source(*ra, roadmap_.graph()));
    EXPECT_EQ(boost::target(*la, loaded.graph()), boost::target(*ra, roadmap_.graph()));
    EXPECT_EQ(loaded.graph()[*la].witness_m, roadmap_.graph()[*ra].witness_m);
    EXPECT_EQ(loaded.graph()[*la].overlap_radius_m, roadmap_.graph()[*ra].overlap_radius_m);
    EXPECT_EQ(loaded.graph()[*la].length_m, roadmap_.graph()[*ra].length_m);
  }
  EXPECT_EQ(loaded.componentCount(), roadmap_.componentCount());
  EXPECT_EQ(loaded.components().component, roadmap_.components().component);
  EXPECT_EQ(loaded.index().entries(), roadmap_.index().entries());
  // The occupancy grid survives exactly, and queries give the same answers.
  const OccupancyGrid grid = test::graphTestMap(7, 16, 11, 9, 0.08);
  EXPECT_EQ(loaded.occupancyGrid().cells(), grid.cells());
  for (std::size_t i = 0; i < roadmap_.regions().size(); ++i) {
    const Vec3& p = roadmap_.regions()[i].interior_point_m;
    EXPECT_EQ(loaded.locate(p), roadmap_.locate(p));
    EXPECT_FALSE(loaded.isOccupiedAt(p));
  }
  EXPECT_TRUE(loaded.isOccupiedAt(grid.cornerM() - Vec3::Constant(0.01)));
  EXPECT_FALSE(loaded.frame().linearAt(grid.cornerM() - Vec3::Constant(0.01)).has_value());
  EXPECT_FALSE(loaded.frame().linearAt(grid.maxCornerM()).has_value());
  for (const Voxel& v : {Voxel{0, 0, 0}, Voxel{15, 10, 8}, Voxel{3, 7, 2}}) {
    EXPECT_EQ(loaded.frame().linearAt(grid.centreOf(v)),
              std::optional<std::size_t>(grid.linearIndex(v)));
  }
  // Saving the loaded roadmap again (as version 5) gives a file that loads to the same regions.
  const std::string again = (dir_ / "again.vrm").string();
  saveRoadmap(loaded, again);
  EXPECT_EQ(loadRoadmap(again).regions().size(), loaded.regions().size());
}

// A file whose size is unknown until read (a pipe, as with `voxroad info <(...)`) is read to
// its end; the truncated pipe still fails the checks.
TEST_F(RoadmapFileV4Test, ReadsFromAPipe) {
  for (const bool truncated : {false, true}) {
    const std::string fifo = (dir_ / (truncated ? "short.fifo" : "whole.fifo")).string();
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const std::size_t n = truncated ? bytes_.size() / 2 : bytes_.size();
    std::thread writer([&] {
      std::ofstream out(fifo, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes_.data()), static_cast<std::streamsize>(n));
    });
    // The reader takes the whole stream before it checks anything, so the writer never
    // blocks; join before asserting.
    std::size_t regions = 0, entries = 0;
    std::string error;
    try {
      const Roadmap loaded = loadRoadmap(fifo);
      regions = loaded.regions().size();
      entries = loaded.index().entries();
    } catch (const InputError& e) {
      error = e.what();
    }
    writer.join();
    if (truncated) {
      EXPECT_NE(error.find("truncated"), std::string::npos) << error;
    } else {
      EXPECT_EQ(error, "");
      EXPECT_EQ(regions, roadmap_.regions().size());
      EXPECT_EQ(entries, roadmap_.index().entries());
    }
  }
}

TEST_F(RoadmapFileV4Test, MissingFile) {
  expectLoadError((dir_ / "does_not_exist.vrm").string(), "cannot open");
}

TEST_F(RoadmapFileV4Test, WrongMagic) {
  Bytes b = bytes_;
  b[0] = 'X';
  expectLoadError(variant("magic.vrm", b), "wrong magic");
  expectLoadError(variant("empty.vrm", {}), "wrong magic");
}

// A 2D map is a header flag: it survives a round trip, is refused before version 4 and on a
// map of several layers, and no other flag is known.
TEST_F(RoadmapFileV4Test, The2DMapFlag) {
  EXPECT_FALSE(loadRoadmap(good_).isPlanar());
  OccupancyGrid plan(12, 9, 1, 0.1, Vec3(1.0, 2.0, 0.5));
  plan.set({5, 4, 0}, kOccupied);
  plan.markPlanar();
  const Roadmap flat = buildRoadmap(plan, RoadmapOptions{});
  const std::string path = (dir_ / "plan.vrm").string();
  saveRoadmap(flat, path);
  const Roadmap loaded = loadRoadmap(path);
  EXPECT_TRUE(loaded.isPlanar());
  EXPECT_EQ(loaded.frame(), flat.frame());
  const file_codec::Bytes flat_v4 = file_v4::encode(flat);
  Bytes b(flat_v4.begin(), flat_v4.end());
  EXPECT_TRUE(loadRoadmap(variant("plan_v4.vrm", b)).isPlanar());
  putU32(b, 8, 3);
  reseal(b);
  expectLoadError(variant("v3_flag.vrm", b), "reserved flags must be 0");
  b = bytes_;
  putU32(b, 12, 1);
  reseal(b);
  expectLoadError(variant("layers.vrm", b), "a 2D map has one layer");
  b = bytes_;
  putU32(b, 12, 2);
  reseal(b);
  expectLoadError(variant("flag2.vrm", b), "unknown flags 2");
}

// Version 1-2 files: no robot body section (their radius is a sphere's, applied by centre
// distance, so the clearance is not exact) and, in version 1, no cover options.
Bytes olderVersion(const Bytes& current, const Layout& layout, std::uint32_t version) {
  Bytes b = current;
  if (version < 2) {
    const std::size_t cover_at = layout.occupancy_count - 20;
    b.erase(b.begin() + static_cast<std::ptrdiff_t>(cover_at),
            b.begin() + static_cast<std::ptrdiff_t>(cover_at + 20));
  }
  b.erase(b.begin() + static_cast<std::ptrdiff_t>(layout.writer),
          b.begin() + static_cast<std::ptrdiff_t>(layout.robot + 36));
  putU32(b, 8, version);
  reseal(b);
  return b;
}

TEST_F(RoadmapFileV4Test, VersionTwoRadiusIsACentreDistanceSphere) {
  std::uint32_t version = 0;
  const Roadmap old = loadRoadmap(variant("v2.vrm", olderVersion(bytes_, layout_, 2)), &version);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(old.map().robot, RobotBody::sphere(0.15));
  EXPECT_FALSE(old.map().robot_clearance_exact);
  EXPECT_EQ(old.regions().size(), roadmap_.regions().size());
}

TEST_F(RoadmapFileV4Test, CorruptedRobotBody) {
  Bytes b = bytes_;
  b[layout_.robot] = 4;
  reseal(b);
  expectLoadError(variant("shape.vrm", b), "robot shape must be 0 to 3, got 4");
  b = bytes_;
  b[layout_.writer - 1] = 'd';  // "free" -> "fred"
  reseal(b);
  expectLoadError(variant("unknown.vrm", b),
                  "unknown policy must be 'occupied' or 'free', got 'fred'");
  b = bytes_;
  putF64(b, layout_.robot + 28, -1.0);  // cylinder height (after shape, 3 reserved, half-extents)
  reseal(b);
  expectLoadError(variant("height.vrm", b),
                  "invalid robot body: RobotBody.height_m: must be > 0 and finite, got -1");
}

// A version-1 file (no cover options) still loads, to the same regions and edges; a roadmap
// without recorded cover options saves and loads as such.
TEST_F(RoadmapFileV4Test, ReadsVersionOneAndUnrecordedCoverOptions) {
  std::uint32_t version = 0;
  const Roadmap old = loadRoadmap(variant("v1.vrm", olderVersion(bytes_, layout_, 1)), &version);
  EXPECT_EQ(version, 1u);
  EXPECT_FALSE(old.cover().has_value());
  EXPECT_EQ(old.regions().size(), roadmap_.regions().size());
  EXPECT_EQ(boost::num_edges(old.graph()), boost::num_edges(roadmap_.graph()));
  const std::string again = (dir_ / "unrecorded.vrm").string();
  saveRoadmap(old, again);
  const Roadmap reloaded = loadRoadmap(again, &version);
  EXPECT_EQ(version, kRoadmapFormatVersion);
  EXPECT_FALSE(reloaded.cover().has_value());
  EXPECT_EQ(reloaded.regions().size(), roadmap_.regions().size());
}

TEST_F(RoadmapFileV4Test, CorruptedCoverOptions) {
  const std::size_t at = layout_.occupancy_count - 20;
  {
    Bytes b = bytes_;
    putF64(b, at + 12, 1.5);  // centre_coverage_goal
    reseal(b);
    expectLoadError(variant("goal.vrm", b),
                    "invalid cover options: CoverOptions.centre_coverage_goal: must be in (0, 1]");
  }
  {
    Bytes b = bytes_;
    b[at + 1] = 5;  // seeding
    reseal(b);
    expectLoadError(variant("seeding.vrm", b), "seeding must be 0 or 1, got 5");
  }
  {
    Bytes b = bytes_;
    b[at + 2] |= 8;  // an unknown flag
    reseal(b);
    expectLoadError(variant("cover_flags.vrm", b), "cover flags must be below 8");
  }
  {
    Bytes b = bytes_;
    b[at] = 0;  // not recorded, yet the fields are set
    reseal(b);
    expectLoadError(variant("unrecorded.vrm", b), "seeding must be 0 (options not recorded)");
  }
}

TEST_F(RoadmapFileV4Test, EveryTruncationThrows) {
  test::expectEveryTruncationFails(bytes_, (dir_ / "truncated.vrm").string(), 120);
}

TEST_F(RoadmapFileV4Test, FlippedByteFailsTheChecksum) {
  Bytes b = bytes_;
  // Lowest mantissa byte of the last edge's length: still a valid number, only the checksum
  // can tell.
  b[b.size() - 8 - 8] ^= 0x01;
  expectLoadError(variant("flipped.vrm", b), "checksum mismatch");
  Bytes c = bytes_;
  c[c.size() - 1] ^= 0x80;
  expectLoadError(variant("flipped_sum.vrm", c), "checksum mismatch");
}

TEST_F(RoadmapFileV4Test, EveryFlippedByteThrows) {
  const std::string path = (dir_ / "flip.vrm").string();
  for (std::size_t at = 0; at < bytes_.size(); at += 1 + bytes_.size() / 300) {
    Bytes b = bytes_;
    b[at] ^= 0x5A;
    writeBytes(path, b);
    EXPECT_THROW(loadRoadmap(path), InputError) << "byte " << at;
    EXPECT_THROW(loadRoadmap(path, nullptr, withoutVoxels()), InputError) << "byte " << at;
  }
}

// Loaded without the grids, a roadmap has everything else, and locate() (over the boxes, with
// no index) answers as with the index, also on voxel faces, edges and corners.
TEST_F(RoadmapFileV4Test, WithoutVoxelsKeepsTheRestAndLocatesAlike) {
  const Roadmap full = loadRoadmap(good_);
  std::uint32_t version = 0;
  const Roadmap lean = loadRoadmap(good_, &version, withoutVoxels());
  EXPECT_EQ(version, 4u);
  EXPECT_EQ(lean.occupancyBits(), full.occupancyBits());
  EXPECT_FALSE(lean.hasGrids());
  ASSERT_EQ(lean.regions().size(), full.regions().size());
  for (std::size_t i = 0; i < lean.regions().size(); ++i) {
    EXPECT_TRUE(lean.regions()[i].voxels.empty());
    EXPECT_EQ(lean.regions()[i].box.lo, full.regions()[i].box.lo);
    EXPECT_EQ(lean.regions()[i].box.hi, full.regions()[i].box.hi);
    EXPECT_EQ(lean.regions()[i].polytope.A(), full.regions()[i].polytope.A());
    EXPECT_EQ(lean.regions()[i].polytope.b(), full.regions()[i].polytope.b());
    EXPECT_EQ(lean.regions()[i].interior_point_m, full.regions()[i].interior_point_m);
  }
  EXPECT_EQ(boost::num_edges(lean.graph()), boost::num_edges(full.graph()));
  EXPECT_EQ(lean.components().component, full.components().component);
  EXPECT_EQ(lean.componentCount(), full.componentCount());

  // Interior points, and points on and near voxel corners, edges and faces (the index is asked
  // for the voxels within twice the tolerance: offsets up to three tolerances).
  std::vector<Vec3> points;
  for (const Region& r : full.regions())
    points.push_back(r.interior_point_m);
  const double res = full.frame().resolutionM();
  const double tol = kGeometryTolerance;
  for (int x = 0; x <= full.frame().dims().x(); x += 3) {
    for (int y = 0; y <= full.frame().dims().y(); y += 2) {
      for (int z = 0; z <= full.frame().dims().z(); ++z) {
        const Vec3 corner = full.frame().cornerM() + res * Vec3(x, y, z);
        for (const double k : {0.0, 1.0, -1.0, 1.5, -1.5, 2.0, -2.0, 2.5, -2.5, 3.0, -3.0}) {
          const Vec3 d = Vec3::Constant(k * tol);
          points.push_back(corner + d);                                  // a voxel corner
          points.push_back(corner + Vec3(0.5 * res, d.y(), d.z()));      // an edge
          points.push_back(corner + Vec3(0.5 * res, 0.5 * res, d.z()));  // a face
          points.push_back(corner + Vec3(d.x(), 0.5 * res, -d.z()));     // another edge
        }
        points.push_back(corner + Vec3(0.31 * res, 0.62 * res, 0.47 * res));
      }
    }
  }
  int found = 0;
  for (const Vec3& p : points) {
    const std::vector<int> ids = full.locate(p);
    EXPECT_EQ(lean.locate(p), ids) << p.transpose();
    found += ids.empty() ? 0 : 1;
  }
  EXPECT_GT(found, static_cast<int>(points.size()) / 2);

  EXPECT_FALSE(lean.hasGrids());
  EXPECT_TRUE(full.hasGrids());
  const std::string lean_path = (dir_ / "lean.vrm").string();
  test::expectInputErrorWith([&] { saveRoadmap(lean, lean_path); }, "loaded without its grids");
  EXPECT_FALSE(std::filesystem::exists(lean_path));
}

// A region holding a voxel that the occupancy marks occupied is rejected by both ways of loading.
TEST_F(RoadmapFileV4Test, RegionOnAnOccupiedVoxel) {
  RoadmapContent bad = roadmap_.content();
  const std::uint32_t v = bad.regions[0].voxels.front();
  bad.occupancy_bits[v / 64] |= std::uint64_t{1} << (v % 64);
  const file_codec::Bytes bytes = file_v4::encode(Roadmap(std::move(bad)));
  expectLoadError(variant("occupied.vrm", Bytes(bytes.begin(), bytes.end())),
                  "region 0 contains occupied voxel " + std::to_string(v));
}

TEST_F(RoadmapFileV4Test, CorruptedCounts) {
  {
    Bytes b = bytes_;
    putU64(b, layout_.region_count, std::uint64_t{1} << 40);
    reseal(b);
    expectLoadError(variant("regions.vrm", b), "region count");
  }
  {
    Bytes b = bytes_;
    putU64(b, layout_.edge_count, 0xFFFFFFFFFFFFULL);
    reseal(b);
    expectLoadError(variant("edges.vrm", b), "edge count");
  }
  {
    Bytes b = bytes_;
    putU64(b, layout_.occupancy_count, 5);
    reseal(b);
    expectLoadError(variant("occupancy.vrm", b), "occupancy voxel count");
  }
  {
    Bytes b = bytes_;
    putU32(b, layout_.region0 + 68, 0xFFFFFFFFu);  // raw row count of region 0
    reseal(b);
    expectLoadError(variant("rows.vrm", b), "rows");
  }
  {
    Bytes b = bytes_;
    const std::size_t raw = getU32(b, layout_.region0 + 68);
    const std::size_t rows = getU32(b, layout_.region0 + 72);
    const std::size_t voxels = layout_.region0 + 76 + (raw + rows) * 32;
    putU64(b, voxels, std::uint64_t{1} << 40);
    reseal(b);
    expectLoadError(variant("voxels.vrm", b), "region 0 has");
  }
}

TEST_F(RoadmapFileV4Test, CorruptedFields) {
  {
    Bytes b = bytes_;
    putF64(b, layout_.region0 + 76, 2.0);  // first normal's x component of region 0
    reseal(b);
    expectLoadError(variant("normal.vrm", b), "unit normal");
  }
  {
    Bytes b = bytes_;
    putF64(b, layout_.region0 + 36, std::numeric_limits<double>::quiet_NaN());  // interior x
    reseal(b);
    expectLoadError(variant("nan.vrm", b), "not finite");
  }
  {
    Bytes b = bytes_;
    const std::size_t first_edge = layout_.edge_count + 8;
    putU32(b, first_edge + 4, static_cast<std::uint32_t>(roadmap_.regions().size()));
    reseal(b);
    expectLoadError(variant("endpoint.vrm", b), "endpoints");
  }
  {
    Bytes b = bytes_;
    putU32(b, 12, 3);  // the 2D-map flag and an unknown one
    reseal(b);
    expectLoadError(variant("flags.vrm", b), "unknown flags 3");
  }
  {
    Bytes b = bytes_;
    putU32(b, 16, 0);  // nx
    reseal(b);
    expectLoadError(variant("dims.vrm", b), "map dimension 0 must be positive");
  }
  {
    Bytes b = bytes_;
    b.insert(b.end() - 8, 0);  // a stray byte before the checksum
    reseal(b);
    expectLoadError(variant("stray.vrm", b), "unexpected bytes");
  }
}

}  // namespace
}  // namespace voxroad
