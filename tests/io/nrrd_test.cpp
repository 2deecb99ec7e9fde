#include "voxroad/io/nrrd.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <random>
#include <string>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

using test::readBytes;
using test::writeBytes;

OccupancyGrid randomGrid(int nx, int ny, int nz, double res, const Vec3& corner,
                         std::uint32_t seed) {
  OccupancyGrid g(nx, ny, nz, res, corner);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.set(i, rng() % 3 == 0 ? 1 : 0);
  }
  return g;
}

/// Header of a small valid 4 x 3 x 2 map; `fields` replaces the field lines after the magic.
const std::string kFields =
    "type: uint8\n"
    "dimension: 3\n"
    "sizes: 4 3 2\n"
    "space directions: (0.5,0,0) (0,0.5,0) (0,0,0.5)\n"
    "space origin: (0.25,0.25,0.25)\n"
    "encoding: raw\n";
const std::string kData(24, '\0');

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the header";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

/// Splits a written NRRD file into header (with the blank line) and data.
std::pair<std::string, std::string> splitNrrd(const std::string& bytes) {
  const std::size_t end = bytes.find("\n\n");
  EXPECT_NE(end, std::string::npos);
  return {bytes.substr(0, end + 2), bytes.substr(end + 2)};
}

/// Expects readNrrd to throw an InputError naming the file and every given fragment.
void expectReadError(const fs::path& file, std::initializer_list<std::string> fragments) {
  test::expectInputError(
      file, [](const std::string& p) { (void)readNrrd(p); }, fragments);
}

void expectSameGrid(const OccupancyGrid& a, const OccupancyGrid& b) {
  EXPECT_EQ(a.dims(), b.dims());
  EXPECT_EQ(a.resolutionM(), b.resolutionM());
  EXPECT_EQ(a.cornerM(), b.cornerM());
  EXPECT_EQ(a.cells(), b.cells());
}

TEST(Nrrd, RoundTripRaw) {
  const fs::path dir = test::tempDir();
  const OccupancyGrid g = randomGrid(13, 7, 5, 0.25, Vec3(-1.5, 2.25, 0.75), 1);
  writeNrrd(g, (dir / "a.nrrd").string(), NrrdEncoding::kRaw);
  expectSameGrid(readNrrd((dir / "a.nrrd").string()), g);
  const std::string bytes = readBytes(dir / "a.nrrd");
  EXPECT_EQ(bytes.rfind("NRRD0004\n", 0), 0u);
  EXPECT_NE(bytes.find("encoding: raw\n"), std::string::npos);
  EXPECT_EQ(splitNrrd(bytes).second.size(), g.size());
}

TEST(Nrrd, RoundTripGzip) {
  const fs::path dir = test::tempDir();
  const OccupancyGrid g = randomGrid(40, 33, 17, 0.3, Vec3::Zero(), 2);
  writeNrrd(g, (dir / "a.nrrd").string(), NrrdEncoding::kGzip);
  expectSameGrid(readNrrd((dir / "a.nrrd").string()), g);
  const std::string bytes = readBytes(dir / "a.nrrd");
  EXPECT_NE(bytes.find("encoding: gzip\n"), std::string::npos);
  const std::string data = splitNrrd(bytes).second;
  ASSERT_GE(data.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(data[0]), 0x1f);  // gzip magic
  EXPECT_EQ(static_cast<unsigned char>(data[1]), 0x8b);
  EXPECT_LT(data.size(), g.size());
}

TEST(Nrrd, RoundTripKeepsArbitraryCornerClose) {
  const fs::path dir = test::tempDir();
  const OccupancyGrid g = randomGrid(5, 6, 7, 0.3, Vec3(0.1, -0.7, 12.345), 3);
  writeNrrd(g, (dir / "a.nrrd").string());
  const OccupancyGrid r = readNrrd((dir / "a.nrrd").string());
  EXPECT_EQ(r.resolutionM(), 0.3);
  EXPECT_LT((r.cornerM() - g.cornerM()).norm(), 1e-12);
  EXPECT_EQ(r.cells(), g.cells());
}

TEST(Nrrd, WriterNormalisesCellValues) {
  const fs::path dir = test::tempDir();
  OccupancyGrid g(3, 1, 1, 1.0);
  g.cells() = {0, 7, 255};
  writeNrrd(g, (dir / "a.nrrd").string());
  EXPECT_EQ(splitNrrd(readBytes(dir / "a.nrrd")).second, std::string("\0\1\1", 3));
}

TEST(Nrrd, ReadsSharedForestMap) {
  VOXROAD_REQUIRE_SHARED(path, "forest/forest_00.nrrd");
  const OccupancyGrid g = readNrrd(path);
  EXPECT_EQ(g.nx(), 167);
  EXPECT_EQ(g.ny(), 40);
  EXPECT_EQ(g.nz(), 40);
  EXPECT_EQ(g.resolutionM(), 0.3);
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  const double fraction = static_cast<double>(g.countOccupied()) / static_cast<double>(g.size());
  EXPECT_NEAR(fraction, 0.0473, 0.001);
  EXPECT_TRUE(g.isFree(g.voxelOf(Vec3(3.0, 6.0, 6.0))));
  EXPECT_TRUE(g.isFree(g.voxelOf(Vec3(47.0, 6.0, 6.0))));
}

TEST(Nrrd, AcceptsHeaderVariants) {
  const fs::path dir = test::tempDir();
  std::string data(24, '\0');
  data[0] = 1;
  data[5] = 2;  // any non-zero value is occupied
  data[23] = static_cast<char>(255);
  const std::string header =
      "NRRD0001\r\n"
      "# a comment\r\n"
      "content: test map\r\n"
      "type: unsigned char\r\n"
      "dimension: 3\r\n"
      "sizes: 4 3 2\r\n"
      "endian: big\r\n"
      "spacings: 0.5 0.5 0.5\r\n"
      "kinds: domain domain domain\r\n"
      "some unknown field: whatever\r\n"
      "author:=somebody: with colons\r\n"
      "encoding: raw\r\n"
      "\r\n";
  const OccupancyGrid g = readNrrd(writeBytes(dir / "v.nrrd", header + data).string());
  EXPECT_EQ(g.dims(), Vec3i(4, 3, 2));
  EXPECT_EQ(g.resolutionM(), 0.5);
  EXPECT_EQ(g.cornerM(), Vec3::Constant(-0.25));  // no origin: voxel 0 centred at 0
  EXPECT_EQ(g.countOccupied(), 3u);
  EXPECT_EQ(g.at(5), kOccupied);
  EXPECT_EQ(g.at(23), kOccupied);

  const std::string uchar = replaceOnce("NRRD0005\n" + kFields + "\n", "uint8", "uchar");
  EXPECT_EQ(readNrrd(writeBytes(dir / "u.nrrd", uchar + kData).string()).countOccupied(), 0u);
}

TEST(Nrrd, AcceptsGzAliasAndMultiMemberGzip) {
  const fs::path dir = test::tempDir();
  const OccupancyGrid a = randomGrid(4, 3, 1, 0.5, Vec3::Zero(), 4);
  const OccupancyGrid b = randomGrid(4, 3, 1, 0.5, Vec3::Zero(), 5);
  writeNrrd(a, (dir / "a.nrrd").string(), NrrdEncoding::kGzip);
  writeNrrd(b, (dir / "b.nrrd").string(), NrrdEncoding::kGzip);
  const std::string header = replaceOnce(
      replaceOnce(splitNrrd(readBytes(dir / "a.nrrd")).first, "sizes: 4 3 1", "sizes: 4 3 2"),
      "encoding: gzip", "encoding: gz");
  const std::string data =
      splitNrrd(readBytes(dir / "a.nrrd")).second + splitNrrd(readBytes(dir / "b.nrrd")).second;
  const OccupancyGrid g = readNrrd(writeBytes(dir / "ab.nrrd", header + data).string());
  ASSERT_EQ(g.size(), 24u);
  EXPECT_TRUE(std::equal(a.cells().begin(), a.cells().end(), g.cells().begin()));
  EXPECT_TRUE(std::equal(b.cells().begin(), b.cells().end(), g.cells().begin() + 12));
}

TEST(Nrrd, ErrorMissingFile) {
  expectReadError(test::tempDir() / "does_not_exist.nrrd", {"cannot open"});
}

TEST(Nrrd, ErrorBadMagic) {
  const fs::path dir = test::tempDir();
  expectReadError(writeBytes(dir / "m.nrrd", "NRRD0009\n" + kFields + "\n" + kData), {"magic"});
  expectReadError(writeBytes(dir / "e.nrrd", ""), {"magic"});
  expectReadError(writeBytes(dir / "p.nrrd", "P5\n4 3\n255\n"), {"magic", "P5"});
}

TEST(Nrrd, ErrorMissingRequiredFields) {
  const fs::path dir = test::tempDir();
  const auto without = [&](const std::string& line) {
    return "NRRD0004\n" + replaceOnce(kFields, line, "") + "\n" + kData;
  };
  expectReadError(writeBytes(dir / "s.nrrd", without("sizes: 4 3 2\n")), {"'sizes'", "missing"});
  expectReadError(writeBytes(dir / "t.nrrd", without("type: uint8\n")), {"'type'", "missing"});
  expectReadError(writeBytes(dir / "d.nrrd", without("dimension: 3\n")),
                  {"'dimension'", "missing"});
  expectReadError(writeBytes(dir / "e.nrrd", without("encoding: raw\n")),
                  {"'encoding'", "missing"});
  expectReadError(
      writeBytes(dir / "r.nrrd", without("space directions: (0.5,0,0) (0,0.5,0) (0,0,0.5)\n")),
      {"'space directions'", "spacings"});
}

TEST(Nrrd, ErrorWrongDimension) {
  const fs::path dir = test::tempDir();
  const std::string h = replaceOnce(kFields, "dimension: 3", "dimension: 2");
  expectReadError(writeBytes(dir / "d.nrrd", "NRRD0004\n" + h + "\n" + kData),
                  {"'dimension'", "2"});
}

TEST(Nrrd, ErrorBadSizes) {
  const fs::path dir = test::tempDir();
  for (const char* sizes : {"4 3", "4 3 0", "4 x 2", "4 3 2 1", "-4 3 2", "99999 99999 9"}) {
    const std::string h = replaceOnce(kFields, "sizes: 4 3 2", std::string("sizes: ") + sizes);
    expectReadError(writeBytes(dir / "s.nrrd", "NRRD0004\n" + h + "\n" + kData), {"'sizes'"});
  }
}

TEST(Nrrd, ErrorUnsupportedType) {
  const fs::path dir = test::tempDir();
  for (const char* type : {"float", "int16", "signed char", "uint16"}) {
    const std::string h = replaceOnce(kFields, "type: uint8", std::string("type: ") + type);
    expectReadError(writeBytes(dir / "t.nrrd", "NRRD0004\n" + h + "\n" + kData), {"'type'", type});
  }
}

TEST(Nrrd, ErrorUnsupportedEncoding) {
  const fs::path dir = test::tempDir();
  for (const char* encoding : {"bzip2", "ascii", "hex", "text"}) {
    const std::string h =
        replaceOnce(kFields, "encoding: raw", std::string("encoding: ") + encoding);
    expectReadError(writeBytes(dir / "e.nrrd", "NRRD0004\n" + h + "\n" + kData),
                    {"'encoding'", encoding});
  }
}

TEST(Nrrd, ErrorNonAxisAlignedDirections) {
  const fs::path dir = test::tempDir();
  for (const char* dirs : {"(0.5,0.1,0) (0,0.5,0) (0,0,0.5)", "(0,0.5,0) (0.5,0,0) (0,0,0.5)",
                           "(0.5,0,0) (0,0.5,0) none", "(0.5,0,0) (0,0.5,0)",
                           "(0.5,0,0) (0,0.5) (0,0,0.5)", "(-0.5,0,0) (0,0.5,0) (0,0,0.5)"}) {
    const std::string h = replaceOnce(kFields, "(0.5,0,0) (0,0.5,0) (0,0,0.5)", dirs);
    expectReadError(writeBytes(dir / "d.nrrd", "NRRD0004\n" + h + "\n" + kData),
                    {"'space directions'"});
  }
  const std::string h =
      replaceOnce(kFields, "(0.5,0,0) (0,0.5,0) (0,0,0.5)", "(0.5,0,0) (0,0.5,0.2) (0,0,0.5)");
  expectReadError(writeBytes(dir / "a.nrrd", "NRRD0004\n" + h + "\n" + kData),
                  {"'space directions'", "axis-aligned"});
}

TEST(Nrrd, ErrorUnequalSpacing) {
  const fs::path dir = test::tempDir();
  const std::string h =
      replaceOnce(kFields, "(0.5,0,0) (0,0.5,0) (0,0,0.5)", "(0.5,0,0) (0,0.5,0) (0,0,0.25)");
  expectReadError(writeBytes(dir / "d.nrrd", "NRRD0004\n" + h + "\n" + kData),
                  {"'space directions'", "differ"});
  const std::string s = replaceOnce(kFields, "space directions: (0.5,0,0) (0,0.5,0) (0,0,0.5)",
                                    "spacings: 0.5 0.25 0.5");
  expectReadError(writeBytes(dir / "s.nrrd", "NRRD0004\n" + s + "\n" + kData),
                  {"'spacings'", "differ"});
  const std::string both = "NRRD0004\nspacings: 0.5 0.5 0.5\n" + kFields + "\n" + kData;
  expectReadError(writeBytes(dir / "b.nrrd", both), {"'spacings'", "space directions"});
}

TEST(Nrrd, ErrorBadOrigin) {
  const fs::path dir = test::tempDir();
  const std::string h = replaceOnce(kFields, "(0.25,0.25,0.25)", "(0.25,0.25)");
  expectReadError(writeBytes(dir / "o.nrrd", "NRRD0004\n" + h + "\n" + kData), {"'space origin'"});
}

// Tiny files that declare huge grids are refused before the grid is allocated (the process's
// peak memory stays small), and so is geometry that would lose precision or break the solver.
TEST(Nrrd, HugeDeclaredGridsAreRefusedBeforeAllocation) {
  const fs::path dir = test::tempDir();
  const std::string huge = replaceOnce(kFields, "sizes: 4 3 2", "sizes: 1000 1000 1000");
  expectReadError(writeBytes(dir / "raw.nrrd", "NRRD0004\n" + huge + "\n" + kData),
                  {"'data'", "truncated", "expected 1000000000", "got 24"});
  const std::string gz = replaceOnce(huge, "encoding: raw", "encoding: gzip");
  expectReadError(writeBytes(dir / "gz.nrrd", "NRRD0004\n" + gz + "\n" + kData),
                  {"'data'", "1000000000 voxels", "24 bytes of gzip data", "1032 times"});
}

TEST(Nrrd, DegenerateGeometryIsAnInputError) {
  const fs::path dir = test::tempDir();
  const std::string big_voxels = replaceOnce(
      kFields, "space directions: (0.5,0,0) (0,0.5,0) (0,0,0.5)", "spacings: 1e20 1e20 1e20");
  expectReadError(writeBytes(dir / "r.nrrd", "NRRD0004\n" + big_voxels + "\n" + kData),
                  {"resolution_m must be between 0.001 and 1000 m", "1e+20"});
  const std::string far = replaceOnce(kFields, "(0.25,0.25,0.25)", "(1e308,0,0)");
  expectReadError(writeBytes(dir / "o.nrrd", "NRRD0004\n" + far + "\n" + kData),
                  {"world coordinates must stay within 100000 m", "move the map's origin"});
}

TEST(Nrrd, ErrorTruncatedRaw) {
  const fs::path dir = test::tempDir();
  expectReadError(writeBytes(dir / "t.nrrd", "NRRD0004\n" + kFields + "\n" + kData.substr(1)),
                  {"'data'", "truncated", "expected 24", "got 23"});
  expectReadError(writeBytes(dir / "z.nrrd", "NRRD0004\n" + kFields + "\n"),
                  {"'data'", "truncated", "expected 24", "got 0"});
}

TEST(Nrrd, ErrorExtraRawData) {
  const fs::path dir = test::tempDir();
  expectReadError(writeBytes(dir / "x.nrrd", "NRRD0004\n" + kFields + "\n" + kData + "extra"),
                  {"'data'", "extra", "expected 24", "got 29"});
}

class NrrdGzipErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::tempDir();
    writeNrrd(randomGrid(20, 10, 6, 0.3, Vec3::Zero(), 9), (dir_ / "g.nrrd").string(),
              NrrdEncoding::kGzip);
    std::tie(header_, data_) = splitNrrd(readBytes(dir_ / "g.nrrd"));
  }
  fs::path dir_;
  std::string header_, data_;
};

TEST_F(NrrdGzipErrors, TruncatedStream) {
  expectReadError(writeBytes(dir_ / "half.nrrd", header_ + data_.substr(0, data_.size() / 2)),
                  {"'data'", "truncated"});
  // Only the CRC / length trailer missing: all cells decoded, but the stream is incomplete.
  expectReadError(writeBytes(dir_ / "trailer.nrrd", header_ + data_.substr(0, data_.size() - 4)),
                  {"'data'", "truncated"});
  expectReadError(writeBytes(dir_ / "none.nrrd", header_), {"'data'", "truncated"});
}

TEST_F(NrrdGzipErrors, CorruptStream) {
  std::string bad = data_;
  for (std::size_t i = 12; i < bad.size() - 8; i += 7) {
    bad[i] = static_cast<char>(~bad[i]);
  }
  expectReadError(writeBytes(dir_ / "flip.nrrd", header_ + bad), {"'data'", "corrupt"});
  expectReadError(writeBytes(dir_ / "text.nrrd", header_ + std::string(1200, 'x')),
                  {"'data'", "corrupt"});
  // A wrong checksum is corruption too.
  std::string crc = data_;
  crc[crc.size() - 6] = static_cast<char>(~crc[crc.size() - 6]);
  expectReadError(writeBytes(dir_ / "crc.nrrd", header_ + crc), {"'data'", "corrupt"});
}

TEST_F(NrrdGzipErrors, WrongDecompressedSize) {
  const std::string smaller = replaceOnce(header_, "sizes: 20 10 6", "sizes: 20 10 5");
  expectReadError(writeBytes(dir_ / "more.nrrd", smaller + data_),
                  {"'data'", "extra", "expected 1000", "got 1200"});
  const std::string larger = replaceOnce(header_, "sizes: 20 10 6", "sizes: 20 10 7");
  expectReadError(writeBytes(dir_ / "less.nrrd", larger + data_),
                  {"'data'", "truncated", "expected 1400", "got 1200"});
}

TEST_F(NrrdGzipErrors, TrailingJunkAfterStream) {
  expectReadError(writeBytes(dir_ / "junk.nrrd", header_ + data_ + "junk!"),
                  {"'data'", "extra", "5 bytes"});
}

TEST(Nrrd, ErrorDetachedDataFile) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "d.raw", kData);
  const std::string h = "NRRD0004\n" + kFields + "data file: d.raw\n";
  expectReadError(writeBytes(dir / "d.nhdr", h), {"'data file'", "detached"});
  expectReadError(writeBytes(dir / "d2.nhdr", h + "\n"), {"'data file'", "detached"});
  expectReadError(writeBytes(dir / "d3.nhdr", "NRRD0004\n" + kFields + "datafile: d.raw\n\n"),
                  {"'datafile'", "detached"});
}

TEST(Nrrd, ErrorMissingBlankLine) {
  const fs::path dir = test::tempDir();
  expectReadError(writeBytes(dir / "b.nrrd", "NRRD0004\n" + kFields + kData),
                  {"'header'", "blank line"});
  expectReadError(writeBytes(dir / "eof.nrrd", "NRRD0004\n" + kFields), {"'header'", "blank line"});
}

TEST(Nrrd, ErrorMalformedHeaderLine) {
  const fs::path dir = test::tempDir();
  expectReadError(writeBytes(dir / "l.nrrd", "NRRD0004\nthis is not a field\n" + kFields + "\n"),
                  {"'header'", "line 2"});
}

TEST(Nrrd, ErrorNonZeroByteSkip) {
  const fs::path dir = test::tempDir();
  expectReadError(writeBytes(dir / "s.nrrd", "NRRD0004\nbyte skip: 4\n" + kFields + "\n" + kData),
                  {"'byte skip'"});
}

TEST(Nrrd, WriteErrorNamesFile) {
  const fs::path bad = test::tempDir() / "no_such_dir" / "x.nrrd";
  try {
    writeNrrd(OccupancyGrid(2, 2, 2, 1.0), bad.string());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace voxroad
