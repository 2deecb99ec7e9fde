// Roadmap file, version 8: a save -> load round trip is exact (every row, witness and grid bit
// for bit) and deterministic; every error path (wrong magic, newer version, truncation,
// flipped bytes, a corrupt section table, structural errors inside each section behind valid
// checksums) is an InputError naming the file and the problem, in both ways of loading.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "roadmap/file_codec.hpp"
#include "roadmap/roadmap_file_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/decomp/convex_grid.hpp"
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

std::uint64_t getLe(const Bytes& b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}
void putLe(Bytes& b, std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i)
    b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// A version-6 file taken apart by its documented layout: the header up to the section table,
// and each section decoded; assemble() writes it back (sections stored, checksums recomputed),
// so a test reaches the structural check it targets.
struct SectionedFile {
  struct Section {
    std::uint8_t kind = 0;
    std::uint32_t items = 0;
    Bytes decoded;
    // When set: the section is written deflated, as these bytes, claiming `claimed` decoded
    // bytes.
    std::optional<Bytes> deflated;
    std::uint64_t claimed = 0;
  };
  Bytes head;  // magic to the build record
  std::vector<Section> sections;

  explicit SectionedFile(const Bytes& b) {
    std::size_t at = 68;
    for (int s = 0; s < 3; ++s)
      at += 4 + getLe(b, at, 4);
    at += 84;
    head.assign(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(at));
    const std::size_t count = getLe(b, at, 4);
    at += 4;
    for (std::size_t i = 0; i < count; ++i, at += 40) {
      Section s;
      s.kind = b[at];
      const std::uint8_t encoding = b[at + 1];
      s.items = static_cast<std::uint32_t>(getLe(b, at + 4, 4));
      const std::size_t offset = getLe(b, at + 8, 8);
      const std::size_t stored = getLe(b, at + 16, 8);
      const std::size_t decoded = getLe(b, at + 24, 8);
      s.decoded.resize(decoded);
      if (encoding == 0) {
        s.decoded.assign(b.begin() + static_cast<std::ptrdiff_t>(offset),
                         b.begin() + static_cast<std::ptrdiff_t>(offset + stored));
      } else {
        uLongf size = decoded;
        EXPECT_EQ(uncompress(s.decoded.data(), &size, b.data() + offset, stored), Z_OK);
      }
      sections.push_back(std::move(s));
    }
  }

  Bytes assemble() const {
    Bytes out = head;
    const std::size_t table = out.size();
    out.resize(table + 4 + 40 * sections.size() + 8);
    putLe(out, table, sections.size(), 4);
    std::size_t offset = out.size();
    for (std::size_t i = 0; i < sections.size(); ++i) {
      const std::size_t e = table + 4 + 40 * i;
      const Section& s = sections[i];
      const Bytes& stored = s.deflated ? *s.deflated : s.decoded;
      out[e] = s.kind;
      out[e + 1] = s.deflated ? 1 : 0;
      putLe(out, e + 4, s.items, 4);
      putLe(out, e + 8, offset, 8);
      putLe(out, e + 16, stored.size(), 8);
      putLe(out, e + 24, s.deflated ? s.claimed : s.decoded.size(), 8);
      putLe(out, e + 32, file_codec::fnv1a64(stored.data(), stored.size()), 8);
      offset += stored.size();
    }
    putLe(out, out.size() - 8, file_codec::fnv1a64(out.data(), out.size() - 8), 8);
    for (const Section& s : sections) {
      const Bytes& stored = s.deflated ? *s.deflated : s.decoded;
      out.insert(out.end(), stored.begin(), stored.end());
    }
    return out;
  }
};

// Exactly the same roadmap: every number bit for bit (rows rebuilt from the stored integers
// are the ones the expansion made).
void expectSameRoadmap(const Roadmap& a, const Roadmap& b) {
  EXPECT_EQ(a.frame(), b.frame());
  EXPECT_EQ(a.map().robot, b.map().robot);
  EXPECT_EQ(a.map().source, b.map().source);
  EXPECT_EQ(a.occupancyBits(), b.occupancyBits());
  EXPECT_EQ(a.graphOptions().has_value(), b.graphOptions().has_value());
  if (a.graphOptions() && b.graphOptions()) {
    EXPECT_EQ(a.graphOptions()->min_overlap_radius_m, b.graphOptions()->min_overlap_radius_m);
  }
  EXPECT_EQ(a.bridgeRegions(), b.bridgeRegions());
  ASSERT_EQ(a.regionCount(), b.regionCount());
  for (std::size_t i = 0; i < a.regionCount(); ++i) {
    const Region& x = a.regions()[i];
    const Region& y = b.regions()[i];
    EXPECT_EQ(x.seed, y.seed) << i;
    EXPECT_EQ(x.box.lo, y.box.lo) << i;
    EXPECT_EQ(x.box.hi, y.box.hi) << i;
    EXPECT_EQ(x.voxels, y.voxels) << i;
    EXPECT_EQ(x.shape, y.shape) << i;
    EXPECT_EQ(x.polytope_raw.A(), y.polytope_raw.A()) << i;
    EXPECT_EQ(x.polytope_raw.b(), y.polytope_raw.b()) << i;
    EXPECT_EQ(x.polytope.A(), y.polytope.A()) << i;
    EXPECT_EQ(x.polytope.b(), y.polytope.b()) << i;
    EXPECT_EQ(x.interior_point_m, y.interior_point_m) << i;
    EXPECT_EQ(x.inscribed_radius_m, y.inscribed_radius_m) << i;
  }
  const std::vector<RegionEdgeRecord> ea = a.edges(), eb = b.edges();
  ASSERT_EQ(ea.size(), eb.size());
  for (std::size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].u, eb[i].u);
    EXPECT_EQ(ea[i].v, eb[i].v);
    EXPECT_EQ(ea[i].edge.witness_m, eb[i].edge.witness_m) << i;
    EXPECT_EQ(ea[i].edge.overlap_radius_m, eb[i].edge.overlap_radius_m) << i;
    EXPECT_EQ(ea[i].edge.length_m, eb[i].edge.length_m) << i;
  }
  EXPECT_EQ(a.components().component, b.components().component);
}

class RoadmapFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_GT(boost::num_edges(roadmap_.graph()), 10u);
    dir_ = test::tempDir();
    good_ = (dir_ / "good.vrm").string();
    saveRoadmap(roadmap_, good_);
    bytes_ = readBytes(good_);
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
};

TEST_F(RoadmapFileTest, RoundTripIsExact) {
  std::uint32_t version = 0;
  const Roadmap loaded = loadRoadmap(good_, &version);
  EXPECT_EQ(version, kRoadmapFormatVersion);
  EXPECT_EQ(loaded.writer(), std::string("voxroad ") + kVersion);
  expectSameRoadmap(loaded, roadmap_);
  ASSERT_TRUE(loaded.cover().has_value());
  EXPECT_EQ(loaded.cover()->seeding, SeedingStrategy::kScanOrder);
  EXPECT_EQ(loaded.cover()->centre_coverage_goal, 0.99);
  // Every region of the expansion is stored by its shape.
  for (const Region& r : loaded.regions())
    EXPECT_TRUE(r.shape.has_value());
  // Saving again gives the same bytes.
  const std::string again = (dir_ / "again.vrm").string();
  saveRoadmap(loaded, again);
  EXPECT_EQ(readBytes(again), bytes_);
}

// The witnesses lie on the map's lattice (1/256 voxel), so an edge takes a few bytes: the file
// of the test map is far smaller than the one of version 4 (92 bytes plus 32 per row per region
// and 48 per edge).
TEST_F(RoadmapFileTest, IsCompact) {
  std::size_t v4_bytes = 0;
  for (const Region& r : roadmap_.regions())
    v4_bytes += 92 + 32 * static_cast<std::size_t>(r.polytope_raw.rows() + r.polytope.rows()) +
                r.voxels.size();
  v4_bytes += 48 * roadmap_.edgeCount();
  EXPECT_LT(bytes_.size() * 8, v4_bytes);
  EXPECT_LT(bytes_.size(), 400 * roadmap_.regionCount());
}

// A region made by hand (no shape), with a grid that is not one interval per row and a
// polytope that is not a subset of its raw rows, is stored as numbers and a voxel list, and
// still comes back exactly.
TEST_F(RoadmapFileTest, RegionsWithoutAShapeRoundTrip) {
  RoadmapContent content = roadmap_.content();
  Region& r = content.regions[3];
  r.shape.reset();
  r.polytope = HPolytope(r.polytope.A(),
                         r.polytope.b() + Eigen::VectorXd::Constant(r.polytope.rows(), 1e-3));
  ASSERT_GE(r.voxels.size(), 3u);
  Region& gap = content.regions[5];
  gap.shape.reset();
  gap.voxels = {gap.voxels.front(), gap.voxels.back()};
  gap.seed = roadmap_.occupancyGrid().voxelOfIndex(gap.voxels.front());
  const Roadmap handmade(std::move(content));
  const std::string path = (dir_ / "handmade.vrm").string();
  saveRoadmap(handmade, path);
  const Roadmap loaded = loadRoadmap(path);
  EXPECT_FALSE(loaded.regions()[3].shape.has_value());
  expectSameRoadmap(loaded, handmade);
}

TEST_F(RoadmapFileTest, ReadsFromAPipe) {
  const std::string fifo = (dir_ / "whole.fifo").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    std::ofstream out(fifo, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes_.data()),
              static_cast<std::streamsize>(bytes_.size()));
  });
  std::string error;
  std::size_t regions = 0;
  try {
    regions = loadRoadmap(fifo).regionCount();
  } catch (const InputError& e) {
    error = e.what();
  }
  writer.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(regions, roadmap_.regionCount());
}

TEST_F(RoadmapFileTest, WrongMagicAndNewerVersion) {
  Bytes b = bytes_;
  b[0] = 'X';
  expectLoadError(variant("magic.vrm", b), "wrong magic");
  expectLoadError(variant("empty.vrm", {}), "wrong magic");
  b = bytes_;
  putLe(b, 8, 9, 4);
  expectLoadError(variant("newer.vrm", b), "newer version 9, this build reads up to 8");
}

TEST_F(RoadmapFileTest, EveryTruncationThrows) {
  test::expectEveryTruncationFails(bytes_, (dir_ / "truncated.vrm").string(), 400);
}

// Every byte matters, the grid blocks' too: a load without the grids still checks their
// checksums.
TEST_F(RoadmapFileTest, EveryFlippedByteThrows) {
  const std::string path = (dir_ / "flip.vrm").string();
  for (std::size_t at = 0; at < bytes_.size(); at += 1 + bytes_.size() / 500) {
    Bytes b = bytes_;
    b[at] ^= 0x5A;
    writeBytes(path, b);
    EXPECT_THROW(loadRoadmap(path), InputError) << "byte " << at;
    EXPECT_THROW(loadRoadmap(path, nullptr, withoutVoxels()), InputError) << "byte " << at;
  }
  Bytes b = bytes_;
  b[b.size() - 1] ^= 0x01;
  expectLoadError(variant("last.vrm", b), "checksum mismatch in the grids section");
}

// Version 5 is version 6 without the build record: such a file loads to the same roadmap, with
// the graph options and the bridge count not recorded.
TEST_F(RoadmapFileTest, VersionFiveLoadsWithoutTheBuildRecord) {
  SectionedFile f(bytes_);
  putLe(f.head, 8, 5, 4);
  f.head.resize(f.head.size() - 16);
  const std::string path = variant("v5.vrm", f.assemble());
  for (const bool keep : {true, false}) {
    RoadmapLoadOptions options;
    options.keep_voxels = keep;
    std::uint32_t version = 0;
    const Roadmap loaded = loadRoadmap(path, &version, options);
    EXPECT_EQ(version, 5u);
    EXPECT_FALSE(loaded.graphOptions().has_value());
    EXPECT_FALSE(loaded.bridgeRegions().has_value());
    ASSERT_EQ(loaded.regionCount(), roadmap_.regionCount());
    EXPECT_EQ(loaded.edges().size(), roadmap_.edges().size());
  }
}

// Version 6 is version 7 without contact edges: its graph option byte is reserved (0), its
// graph options load with contact_edges false, and a contact edge (radius 0) in it is an error.
TEST_F(RoadmapFileTest, VersionSixHasNoContactEdges) {
  ASSERT_TRUE(roadmap_.graphOptions().has_value());
  EXPECT_TRUE(roadmap_.graphOptions()->contact_edges);
  const std::vector<RegionEdgeRecord> edges = roadmap_.edges();
  ASSERT_TRUE(std::any_of(edges.begin(), edges.end(),
                          [](const RegionEdgeRecord& e) { return e.edge.isContact(); }));
  const auto asVersionSix = [](const Bytes& bytes, std::uint8_t bits) {
    SectionedFile f(bytes);
    const std::size_t record = f.head.size() - 16;
    putLe(f.head, 8, 6, 4);
    f.head[record + 1] = bits;
    return f.assemble();
  };
  EXPECT_EQ(SectionedFile(bytes_).head[SectionedFile(bytes_).head.size() - 15], 1);
  expectLoadError(variant("v6_contacts.vrm", asVersionSix(bytes_, 0)),
                  "is a contact edge (radius 0), but the graph has none");
  expectLoadError(variant("v6_bit.vrm", asVersionSix(bytes_, 1)),
                  "reserved build record bytes must be 0");
  // The same roadmap without its contact edges, saved (bit 0 clear) and marked version 6.
  RoadmapContent content = roadmap_.content();
  content.graph->contact_edges = false;
  content.edges.erase(std::remove_if(content.edges.begin(), content.edges.end(),
                                     [](const RegionEdgeRecord& e) { return e.edge.isContact(); }),
                      content.edges.end());
  const std::string v7 = variant("no_contacts.vrm", {});
  saveRoadmap(Roadmap(content), v7);
  const Bytes no_contacts = readBytes(v7);
  EXPECT_EQ(SectionedFile(no_contacts).head[SectionedFile(no_contacts).head.size() - 15], 0);
  std::uint32_t version = 0;
  const Roadmap loaded = loadRoadmap(variant("v6.vrm", asVersionSix(no_contacts, 0)), &version);
  EXPECT_EQ(version, 6u);
  ASSERT_TRUE(loaded.graphOptions().has_value());
  EXPECT_FALSE(loaded.graphOptions()->contact_edges);
  EXPECT_EQ(loaded.edges().size(), content.edges.size());
}

// Version 8 cuts each axis into equal cores (TileLayout); a tiled cover of a file before it
// had cubes of tile_voxels, which the loaded roadmap says (cubicTiles), so that `update` does
// not reuse its tiles, and which its file says when it is saved again. One tile, or sides that
// are multiples of the cubes', is the same layout in every version.
TEST_F(RoadmapFileTest, VersionsBeforeEightHadCubicTiles) {
  const auto asVersion = [](const Bytes& bytes, std::uint32_t version) {
    SectionedFile f(bytes);
    putLe(f.head, 8, version, 4);
    return f.assemble();
  };
  ASSERT_EQ(roadmap_.cover()->tile_voxels, roadmap_.frame().dims().maxCoeff());
  EXPECT_FALSE(loadRoadmap(variant("v7_one_tile.vrm", asVersion(bytes_, 7))).cubicTiles());
  ASSERT_EQ(roadmap_.frame().dims(), Vec3i(16, 11, 9));
  RoadmapContent content = roadmap_.content();
  content.cover->tile_voxels = 8;
  const std::string tiled = variant("tiled.vrm", {});
  saveRoadmap(Roadmap(content), tiled);
  const Bytes v8 = readBytes(tiled);
  std::uint32_t version = 0;
  EXPECT_FALSE(loadRoadmap(tiled, &version).cubicTiles());
  EXPECT_EQ(version, 8u);
  for (const bool keep : {true, false}) {
    RoadmapLoadOptions options;
    options.keep_voxels = keep;
    const Roadmap v7 = loadRoadmap(variant("v7_tiled.vrm", asVersion(v8, 7)), &version, options);
    EXPECT_EQ(version, 7u);
    EXPECT_TRUE(v7.cubicTiles());
    EXPECT_TRUE(v7.content().cubic_tiles);
    EXPECT_TRUE(Roadmap(v7).cubicTiles());
    if (!keep) continue;  // a lean roadmap cannot be saved
    // Saved again (version 8), it is still a roadmap of cubic tiles.
    const std::string again = variant("v7_saved.vrm", {});
    saveRoadmap(v7, again);
    EXPECT_TRUE(loadRoadmap(again, &version).cubicTiles());
    EXPECT_EQ(version, 8u);
    const Bytes saved = readBytes(again);
    SectionedFile f(saved);
    EXPECT_EQ(f.head[f.head.size() - 14], 1);
    EXPECT_TRUE(loadRoadmapContent(again).cubic_tiles);
  }
  // Cubes of 11 on 16 x 11 x 9 are not the equal cores either (16 = 8 + 8, not 11 + 5).
  content.cover->tile_voxels = 11;
  saveRoadmap(Roadmap(content), tiled);
  const Bytes eleven = readBytes(tiled);
  EXPECT_EQ(SectionedFile(eleven).head[SectionedFile(eleven).head.size() - 14], 0);
  EXPECT_TRUE(loadRoadmap(variant("v7_11.vrm", asVersion(eleven, 7))).cubicTiles());
}

// The build record's fields are checked: its flags, its reserved bytes, a radius or a count
// that is not recorded, an invalid radius, more bridges than regions.
TEST_F(RoadmapFileTest, CorruptBuildRecord) {
  const SectionedFile file(bytes_);
  const std::size_t record = file.head.size() - 16;
  const auto withRecord = [&](const std::string& name, auto&& change) {
    SectionedFile f = file;
    change(f.head);
    return variant(name, f.assemble());
  };
  expectLoadError(withRecord("flags.vrm", [&](Bytes& h) { h[record] = 4; }),
                  "build record flags must be below 4, got 4");
  expectLoadError(withRecord("reserved.vrm", [&](Bytes& h) { h[record + 3] = 1; }),
                  "reserved build record bytes must be 0");
  expectLoadError(withRecord("layout.vrm", [&](Bytes& h) { h[record + 2] = 2; }),
                  "tile layout must be 0 (equal cores) or 1 (cubes), got 2");
  expectLoadError(withRecord("cubes.vrm", [&](Bytes& h) { h[record + 2] = 1; }),
                  "tile layout 1 (cubes), but cubes of 16 voxels are the equal cores of this map");
  expectLoadError(withRecord("radius.vrm",
                             [&](Bytes& h) {
                               h[record] = 2;  // bridges only
                               h[record + 1] = 0;
                             }),
                  "graph options not recorded but min_overlap_radius_m is 2e-06");
  expectLoadError(withRecord("bits.vrm",
                             [&](Bytes& h) {
                               h[record] = 2;  // bridges only, contact edges still set
                             }),
                  "graph options not recorded but their bits are 1");
  expectLoadError(withRecord("unknown_bit.vrm", [&](Bytes& h) { h[record + 1] = 3; }),
                  "graph option bits must be below 2, got 3");
  expectLoadError(withRecord("count.vrm",
                             [&](Bytes& h) {
                               h[record] = 1;  // graph options only
                             }),
                  "bridge count not recorded but it is 3");
  expectLoadError(withRecord("negative.vrm",
                             [&](Bytes& h) {
                               const double r = -1.0;
                               std::uint64_t bits = 0;
                               std::memcpy(&bits, &r, 8);
                               putLe(h, record + 4, bits, 8);
                             }),
                  "invalid graph options: GraphOptions.min_overlap_radius_m must be finite");
  expectLoadError(withRecord("bridges.vrm", [&](Bytes& h) { putLe(h, record + 12, 71, 4); }),
                  "the header records 71 bridge regions of 70 regions");
}

// loadRoadmapContent gives the parts loadRoadmap makes its roadmap of, with the same checks.
TEST_F(RoadmapFileTest, ContentLoadIsTheLoadsParts) {
  std::uint32_t version = 0;
  const RoadmapContent content = loadRoadmapContent(good_, &version);
  EXPECT_EQ(version, kRoadmapFormatVersion);
  expectSameRoadmap(Roadmap(content), roadmap_);
  Bytes b = bytes_;
  b[b.size() / 2] ^= 0x5A;
  const std::string flipped = variant("flipped.vrm", b);
  EXPECT_THROW((void)loadRoadmapContent(flipped), InputError);
  SectionedFile f(bytes_);
  putLe(f.head, f.head.size() - 4, 71, 4);  // 71 bridges of 70 regions
  test::expectInputErrorWith(
      [&] { (void)loadRoadmapContent(variant("bridges.vrm", f.assemble())); },
      "the header records 71 bridge regions of 70 regions");
}

// The occupancy runs, written word by word, on the patterns at the words' edges: all free, all
// occupied, a first voxel occupied, maps of exactly 64 and 128 voxels, alternating voxels,
// runs that end on a word's last bit.
TEST(RoadmapFileOccupancy, RunsRoundTripOnEveryPattern) {
  const std::string dir = test::tempDir().string();
  const std::vector<std::pair<Vec3i, std::function<bool(std::size_t)>>> cases = {
      {Vec3i(7, 5, 3), [](std::size_t) { return false; }},
      {Vec3i(7, 5, 3), [](std::size_t) { return true; }},
      {Vec3i(8, 8, 1), [](std::size_t i) { return i == 0; }},
      {Vec3i(8, 8, 2), [](std::size_t i) { return i % 2 == 1; }},
      {Vec3i(8, 8, 2), [](std::size_t i) { return i == 63 || i == 64 || i == 127; }},
      {Vec3i(9, 9, 3), [](std::size_t i) { return (i / 64) % 2 == 0; }},
      {Vec3i(10, 10, 10), [](std::size_t i) { return (i * 2654435761u) % 7 < 3; }},
  };
  int n = 0;
  for (const auto& [dims, occupied] : cases) {
    SCOPED_TRACE(n);
    OccupancyGrid g(dims.x(), dims.y(), dims.z(), 0.1);
    for (std::size_t i = 0; i < g.size(); ++i)
      g.set(i, occupied(i) ? kOccupied : kFree);
    RoadmapContent content;
    content.setMapFrom(g);
    const std::string path = dir + "/occupancy" + std::to_string(n++) + ".vrm";
    saveRoadmap(Roadmap(content), path);
    EXPECT_EQ(loadRoadmap(path).occupancyBits(), content.occupancy_bits);
  }
}

TEST_F(RoadmapFileTest, CorruptSectionTable) {
  const SectionedFile file(bytes_);
  ASSERT_GE(file.sections.size(), 4u);
  {
    SectionedFile f = file;
    std::swap(f.sections[1], f.sections[2]);
    expectLoadError(variant("order.vrm", f.assemble()),
                    "section 1 has kind 3, expected 2 (regions)");
  }
  {
    Bytes b = file.assemble();
    const std::size_t entry = file.head.size() + 4 + 40;  // the regions section
    putLe(b, entry + 24, std::uint64_t{1} << 50, 8);      // decoded length
    putLe(b, file.head.size() + 4 + 40 * file.sections.size(),
          file_codec::fnv1a64(b.data(), file.head.size() + 4 + 40 * file.sections.size()), 8);
    expectLoadError(variant("claims.vrm", b), "claims 1125899906842624 decoded bytes");
  }
  {
    // The file as written (its regions deflated), claiming 500 times its stored length: the
    // data does not back it.
    Bytes b = bytes_;
    const std::size_t table = file.head.size() + 4;
    ASSERT_EQ(b[table + 40 + 1], 1) << "the regions section is deflated";
    const std::uint64_t stored = getLe(b, table + 40 + 16, 8);
    putLe(b, table + 40 + 24, 500 * stored, 8);
    const std::size_t end = table + 40 * file.sections.size();
    putLe(b, end, file_codec::fnv1a64(b.data(), end), 8);
    expectLoadError(variant("inflate.vrm", b),
                    "does not inflate to its " + std::to_string(500 * stored) + " bytes");
  }
  {
    Bytes b = file.assemble();
    b.push_back(0);
    expectLoadError(variant("stray.vrm", b), "1 unexpected bytes after the last section");
  }
  {
    SectionedFile f = file;
    f.sections.pop_back();
    expectLoadError(variant("blocks.vrm", f.assemble()), "grids for", false);
  }
}

// A deflated section, inflated in one call (short claims) or into a growing buffer (claims
// above 16 MiB and 8 times the stored bytes): the same stream decodes the same way, and a
// stream that ends early, holds more, or is followed by stray bytes is an error either way.
TEST_F(RoadmapFileTest, DeflatedSectionsInBothWaysOfInflating) {
  const auto deflated = [](const Bytes& raw) {
    uLongf size = compressBound(static_cast<uLong>(raw.size()));
    Bytes out(size);
    EXPECT_EQ(compress2(out.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 6), Z_OK);
    out.resize(size);
    return out;
  };
  const SectionedFile file(bytes_);
  const Bytes regions = file.sections[1].decoded;
  Bytes padded = regions;
  padded.resize(regions.size() + (std::size_t{20} << 20), 0);  // 20 MiB of zeros
  const std::string padding_error =
      std::to_string(std::size_t{20} << 20) + " bytes after the last region";
  int n = 0;
  for (const Bytes* raw : std::vector<const Bytes*>{&regions, &padded}) {
    SCOPED_TRACE(raw == &regions ? "one call" : "growing");
    // The path of the file with the regions section deflated as `stored`, claiming `claimed`.
    const auto load = [&](const Bytes& stored, std::uint64_t claimed) {
      SectionedFile f = file;
      f.sections[1].deflated = stored;
      f.sections[1].claimed = claimed;
      return variant("deflated" + std::to_string(n++) + ".vrm", f.assemble());
    };
    const Bytes stored = deflated(*raw);
    if (raw == &padded) {
      ASSERT_GT(raw->size(), std::size_t{16} << 20);
      ASSERT_GT(raw->size() / 8, stored.size()) << "the claim takes the growing buffer";
      expectLoadError(load(stored, raw->size()), padding_error);
    } else {
      expectSameRoadmap(loadRoadmap(load(stored, raw->size())), roadmap_);
    }
    const std::string inflate_error = "does not inflate to its ";
    expectLoadError(load(stored, raw->size() + 1), inflate_error);
    expectLoadError(load(stored, raw->size() - 1), inflate_error);
    Bytes stray = stored;
    stray.insert(stray.end(), {7, 7, 7});
    expectLoadError(load(stray, raw->size()), "the stream ends 3 bytes before its stored bytes");
    Bytes cut(stored.begin(), stored.end() - 6);
    expectLoadError(load(cut, raw->size()), inflate_error);
  }
}

// Corruptions behind valid checksums reach the structural checks of each section.
TEST_F(RoadmapFileTest, CorruptSectionContents) {
  const SectionedFile file(bytes_);
  {
    SectionedFile f = file;
    f.sections[0].decoded.back() += 1;  // the last occupancy run
    expectLoadError(variant("runs.vrm", f.assemble()), "occupancy runs exceed the map size");
  }
  {
    SectionedFile f = file;
    f.sections[1].decoded[0] = 0x7F;  // region 0's box starts at x = 127 (the map has 16)
    expectLoadError(variant("box.vrm", f.assemble()), "region box is 127, more than 15");
  }
  {
    SectionedFile f = file;
    f.sections[1].items += 1;
    expectLoadError(variant("count.vrm", f.assemble()), "of the regions section");
  }
  {
    SectionedFile f = file;
    f.sections[2].decoded[1] = 0x7F;  // edge 0 ends in region u + 127 (there are 70)
    expectLoadError(variant("edge.vrm", f.assemble()), "edge endpoint is 127, more than 70");
  }
  {
    SectionedFile f = file;
    f.sections[3].decoded[0] = 2;  // region 0's grid kind
    expectLoadError(variant("grid.vrm", f.assemble()), "region 0 has grid kind 2", false);
  }
}

// RoadmapLoadOptions::after_occupancy sees the map and the occupancy before anything else is
// read: a file whose regions are corrupt still reaches it, and what it throws ends the load.
TEST_F(RoadmapFileTest, AfterOccupancyComesBeforeTheRegions) {
  SectionedFile f{bytes_};
  f.sections[1].decoded[0] = 0x7F;
  const std::string path = variant("late_error.vrm", f.assemble());
  RoadmapLoadOptions options;
  int calls = 0;
  options.after_occupancy = [&](const MapInfo& map, const std::vector<std::uint64_t>& bits) {
    ++calls;
    EXPECT_EQ(map.frame, roadmap_.frame());
    EXPECT_EQ(bits, roadmap_.occupancyBits());
    throwInputError("the start is occupied");
  };
  test::expectInputErrorWith([&] { (void)loadRoadmap(path, nullptr, options); },
                             "the start is occupied");
  EXPECT_EQ(calls, 1);
  options.after_occupancy = [&](const MapInfo&, const std::vector<std::uint64_t>&) { ++calls; };
  test::expectInputErrorWith([&] { (void)loadRoadmap(path, nullptr, options); }, "region box");
  EXPECT_EQ(calls, 2);
}

// A region holding a voxel that the occupancy marks occupied: refused when the grids are read.
TEST_F(RoadmapFileTest, RegionOnAnOccupiedVoxel) {
  RoadmapContent bad = roadmap_.content();
  const std::uint32_t v = bad.regions[0].voxels.front();
  bad.occupancy_bits[v / 64] |= std::uint64_t{1} << (v % 64);
  const std::string path = (dir_ / "occupied.vrm").string();
  saveRoadmap(Roadmap(std::move(bad)), path);
  expectLoadError(path, "region 0 contains occupied voxel " + std::to_string(v), false);
}

// A roadmap of no regions (a map without free space) has no grid block; both ways of loading
// read it.
TEST_F(RoadmapFileTest, AnEmptyRoadmapLoadsBothWays) {
  OccupancyGrid solid(5, 4, 3, 0.2, Vec3::Zero());
  for (std::size_t i = 0; i < solid.size(); ++i)
    solid.set(i, kOccupied);
  const Roadmap empty = buildRoadmap(solid, RoadmapOptions{});
  ASSERT_EQ(empty.regionCount(), 0u);
  const std::string path = (dir_ / "empty.vrm").string();
  saveRoadmap(empty, path);
  EXPECT_EQ(SectionedFile(readBytes(path)).sections.size(), 3u);
  for (const RoadmapLoadOptions& options : {RoadmapLoadOptions{}, withoutVoxels()}) {
    const Roadmap loaded = loadRoadmap(path, nullptr, options);
    EXPECT_EQ(loaded.regionCount(), 0u);
    EXPECT_EQ(loaded.occupancyBits(), empty.occupancyBits());
    EXPECT_TRUE(loaded.canFindGrids());
  }
}

// More regions than a grid block holds: a lean load finds every voxel's grids in the right
// block, as the eager load does.
TEST_F(RoadmapFileTest, ManyGridBlocksAnswerAsTheEagerLoad) {
  const OccupancyGrid grid = test::graphTestMap(5, 40, 36, 12, 0.1);
  RoadmapContent rm;
  rm.setMapFrom(grid);
  rm.regions = test::graphTestRegions(grid, 5, 9000);
  const Roadmap many(std::move(rm));
  const std::string path = (dir_ / "many.vrm").string();
  saveRoadmap(many, path);
  EXPECT_GE(SectionedFile(readBytes(path)).sections.size(), 3u + 3u);
  // Sections deflated on several threads: the same bytes.
  const Bytes one_thread = readBytes(path);
  for (const int threads : {2, 3, 0}) {
    const std::string other = (dir_ / ("many_" + std::to_string(threads) + ".vrm")).string();
    saveRoadmap(many, other, threads);
    EXPECT_EQ(readBytes(other), one_thread) << threads << " threads";
  }
  test::expectInputErrorWith(
      [&] { saveRoadmap(many, path, -1); },
      "saveRoadmap: threads must be >= 0 (0: every hardware thread), got -1");
  const Roadmap full = loadRoadmap(path);
  const Roadmap lean = loadRoadmap(path, nullptr, withoutVoxels());
  // Every 11th voxel (each lean answer decodes blocks): all blocks are visited.
  for (std::size_t v = 0; v < grid.size(); v += 11)
    ASSERT_EQ(lean.regionsHolding(v), full.regionsHolding(v)) << v;
}

// More regions and edges than a chunk of the writer holds (1,024 regions, 16,384 edges), and
// more grid chunks than a wave of one thread (4): the sections, encoded in chunks on threads,
// read back exactly and do not depend on the threads.
TEST_F(RoadmapFileTest, SectionsInManyChunksRoundTripExactly) {
  const OccupancyGrid grid = test::graphTestMap(5, 40, 36, 12, 0.1);
  RoadmapContent rm;
  rm.setMapFrom(grid);
  rm.graph = GraphOptions{};
  rm.regions = test::graphTestRegions(grid, 5, 5000);
  rm.edges = confirmedEdges(grid, rm.regions, *rm.graph);
  ASSERT_GT(rm.edges.size(), 3u * 16384u);
  const Roadmap many(std::move(rm));
  const std::string path = (dir_ / "chunks.vrm").string();
  saveRoadmap(many, path, 1);
  const Bytes one_thread = readBytes(path);
  for (const int threads : {2, 3}) {
    const std::string other = (dir_ / ("chunks_" + std::to_string(threads) + ".vrm")).string();
    saveRoadmap(many, other, threads);
    EXPECT_EQ(readBytes(other), one_thread) << threads << " threads";
  }
  expectSameRoadmap(loadRoadmap(path), many);
}

// A 2D map's regions are prisms; they are stored by their shapes too and come back exactly.
TEST_F(RoadmapFileTest, The2DMapRoundTrips) {
  OccupancyGrid plan(12, 9, 1, 0.1, Vec3(1.0, 2.0, 0.5));
  plan.set({5, 4, 0}, kOccupied);
  plan.set({8, 2, 0}, kOccupied);
  plan.markPlanar();
  const Roadmap flat = buildRoadmap(plan, RoadmapOptions{});
  const std::string path = (dir_ / "plan.vrm").string();
  saveRoadmap(flat, path);
  const Roadmap loaded = loadRoadmap(path);
  EXPECT_TRUE(loaded.isPlanar());
  expectSameRoadmap(loaded, flat);
}

TEST_F(RoadmapFileTest, UnwritablePathThrows) {
  test::expectInputErrorWith(
      [&] { saveRoadmap(roadmap_, (dir_ / "no_such_dir" / "x.vrm").string()); },
      "cannot open for writing");
}

}  // namespace
}  // namespace voxroad
