// voxroad's own PCD and PLY parsers against PCL's: the same points, in the same order, from
// every encoding PCL writes and from the shared clouds; and the malformed files PCL's parsers
// corrupt their heap on, or would allocate for, refused with a message.
#include "io/point_cloud_files.hpp"

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using io_detail::readPcdPoints;
using io_detail::readPlyPoints;

/// The points PCL reads, x y z per point in file order (float32 fields only).
std::vector<Vec3> pclPoints(const std::string& path, bool ply) {
  pcl::PCLPointCloud2 cloud;
  const int status = ply ? pcl::io::loadPLYFile(path, cloud) : pcl::io::loadPCDFile(path, cloud);
  EXPECT_GE(status, 0) << path;
  std::uint32_t offset[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    const char* name = a == 0 ? "x" : a == 1 ? "y" : "z";
    for (const pcl::PCLPointField& f : cloud.fields) {
      if (f.name == name) offset[a] = f.offset;
    }
  }
  std::vector<Vec3> out;
  for (std::uint32_t r = 0; r < cloud.height; ++r) {
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const std::uint8_t* p = cloud.data.data() + r * cloud.row_step + c * cloud.point_step;
      Vec3 v;
      for (int a = 0; a < 3; ++a) {
        float f = 0.0f;
        std::memcpy(&f, p + offset[a], sizeof f);
        v[a] = f;
      }
      out.push_back(v);
    }
  }
  return out;
}

/// Equal as numbers, NaN equal to NaN.
void expectSamePoints(const std::vector<Vec3>& got, const std::vector<Vec3>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      if (std::isnan(want[i][a])) {
        EXPECT_TRUE(std::isnan(got[i][a])) << "point " << i;
      } else {
        EXPECT_EQ(got[i][a], want[i][a]) << "point " << i << " axis " << a;
      }
    }
  }
}

/// An organised cloud with colour, NaNs, an infinity and values of every magnitude.
pcl::PointCloud<pcl::PointXYZRGB> colourCloud() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coord(-50.0f, 50.0f);
  pcl::PointCloud<pcl::PointXYZRGB> cloud(37, 11);
  for (pcl::PointXYZRGB& p : cloud) {
    p.x = coord(rng);
    p.y = coord(rng) * 1e-3f;
    p.z = coord(rng) * 1e3f;
    p.r = static_cast<std::uint8_t>(rng());
    p.g = static_cast<std::uint8_t>(rng());
    p.b = static_cast<std::uint8_t>(rng());
  }
  cloud.at(3, 2).x = std::numeric_limits<float>::quiet_NaN();
  cloud.at(5, 7).z = std::numeric_limits<float>::infinity();
  cloud.is_dense = false;
  return cloud;
}

/// Writes `cloud` in the three PCD encodings with PCL and expects the same points from both.
template <typename Point>
void expectSameAsPclInEveryPcdEncoding(const std::filesystem::path& dir,
                                       const pcl::PointCloud<Point>& cloud) {
  const std::string pcd[3] = {(dir / "a.pcd").string(), (dir / "b.pcd").string(),
                              (dir / "c.pcd").string()};
  ASSERT_EQ(pcl::io::savePCDFileASCII(pcd[0], cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(pcd[1], cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(pcd[2], cloud), 0);
  for (const std::string& path : pcd) {
    SCOPED_TRACE(path);
    expectSamePoints(readPcdPoints(path), pclPoints(path, false));
  }
}

TEST(PointCloudFiles, SamePointsAsPclInEveryEncoding) {
  const std::filesystem::path dir = test::tempDir();
  const pcl::PointCloud<pcl::PointXYZRGB> cloud = colourCloud();
  expectSameAsPclInEveryPcdEncoding(dir, cloud);
  const std::string ply[2] = {(dir / "a.ply").string(), (dir / "b.ply").string()};
  ASSERT_EQ(pcl::io::savePLYFileASCII(ply[0], cloud), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(ply[1], cloud), 0);
  for (const std::string& path : ply) {
    SCOPED_TRACE(path);
    expectSamePoints(readPlyPoints(path), pclPoints(path, true));
  }
}

std::string le32(std::uint32_t v);

/// `bytes` as LZF literal runs (valid LZF that does not compress).
std::string lzfLiterals(const std::string& bytes) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 32) {
    const std::string run = bytes.substr(i, 32);
    out += static_cast<char>(run.size() - 1);
    out += run;
  }
  return out;
}

// Padding fields "_" keep their bytes in the compressed layout, as the unpacked size counts
// them (pypcd writes them so). PCL never writes "_" compressed, and 1.13 reads such a file
// inconsistently: it checks the size with the padding, then unpacks without it.
TEST(PointCloudFiles, CompressedPaddingFieldsKeepTheirBytes) {
  const float values[2][3] = {{1.5f, -2.0f, 3.25f}, {4.0f, 5.5f, -6.0f}};
  std::string columns;
  for (int a = 0; a < 3; ++a) {
    for (const auto& point : values)
      columns += std::string(reinterpret_cast<const char*>(&point[a]), 4);
    if (a == 0) columns += std::string(2 * 4, '\x7f');  // the "_" column after x
  }
  const std::string packed = lzfLiterals(columns);
  const std::string path = (test::tempDir() / "padded.pcd").string();
  std::ofstream(path, std::ios::binary)
      << "VERSION 0.7\nFIELDS x _ y z\nSIZE 4 1 4 4\nTYPE F U F F\nCOUNT 1 4 1 1\nWIDTH 2\n"
         "HEIGHT 1\nPOINTS 2\nDATA binary_compressed\n"
      << le32(static_cast<std::uint32_t>(packed.size()))
      << le32(static_cast<std::uint32_t>(columns.size())) << packed;
  const std::vector<Vec3> points = readPcdPoints(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0], Vec3(1.5, -2.0, 3.25));
  EXPECT_EQ(points[1], Vec3(4.0, 5.5, -6.0));
}

// PointXYZRGBNormal, whose in-memory layout has padding, in every PCD encoding.
TEST(PointCloudFiles, SamePointsAsPclForAPaddedPointType) {
  const std::filesystem::path dir = test::tempDir();
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  for (const pcl::PointXYZRGB& p : colourCloud()) {
    pcl::PointXYZRGBNormal q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.rgb = p.rgb;
    q.normal_x = 1.0f;
    q.curvature = 0.5f;
    cloud.push_back(q);
  }
  cloud.is_dense = false;
  expectSameAsPclInEveryPcdEncoding(dir, cloud);
}

// Older headers: POINTS without WIDTH (PCD 0.5 / 0.6).
TEST(PointCloudFiles, PointsWithoutWidth) {
  const std::string path = (test::tempDir() / "v6.pcd").string();
  std::ofstream(path) << "VERSION .6\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\n"
                         "DATA ascii\n1 2 3\n4 5 6\n";
  const std::vector<Vec3> points = readPcdPoints(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1], Vec3(4.0, 5.0, 6.0));
}

TEST(PointCloudFiles, SamePointsAsPclOnTheSharedClouds) {
  for (const char* name : {"pointclouds/room_scan1.pcd", "pointclouds/office1.pcd"}) {
    VOXROAD_REQUIRE_SHARED(path, name);
    expectSamePoints(readPcdPoints(path), pclPoints(path, false));
  }
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  const std::string path = (test::tempDir() / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string le32(std::uint32_t v) {
  std::string out(4, '\0');
  for (int k = 0; k < 4; ++k)
    out[static_cast<std::size_t>(k)] = static_cast<char>((v >> (8 * k)) & 0xff);
  return out;
}

std::string be32(float f) {
  std::uint32_t v = 0;
  std::memcpy(&v, &f, sizeof v);
  std::string out(4, '\0');
  for (int k = 0; k < 4; ++k)
    out[static_cast<std::size_t>(k)] = static_cast<char>((v >> (8 * (3 - k))) & 0xff);
  return out;
}

// What PCL does not write: a big-endian PLY, elements before the vertices, lists to skip.
TEST(PointCloudFiles, PlyBigEndianWithFacesFirst) {
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment faces first\nelement face 2\n"
      "property list uchar int vertex_indices\nelement vertex 2\nproperty uchar intensity\n"
      "property float z\nproperty float y\nproperty float x\nend_header\n";
  ply += std::string("\x03", 1) + std::string(12, '\0');  // a face of three indices
  ply += std::string("\x00", 1);                          // a face of none
  ply += "\x07" + be32(3.0f) + be32(2.0f) + be32(1.0f);
  ply += "\x09" + be32(-0.5f) + be32(0.25f) + be32(1e6f);
  const std::vector<Vec3> points = readPlyPoints(writeFile("be.ply", ply));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0], Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(points[1], Vec3(1e6, 0.25, -0.5));
  const std::string ascii =
      "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty double x\r\nproperty double y\r\n"
      "property double z\r\nproperty list uchar int ring\r\nend_header\r\n1 2 3 2 7 8\r\n"
      "4 5 nan 0\r\n";
  const std::vector<Vec3> text = readPlyPoints(writeFile("crlf.ply", ascii));
  ASSERT_EQ(text.size(), 2u);
  EXPECT_EQ(text[0], Vec3(1.0, 2.0, 3.0));
  EXPECT_TRUE(std::isnan(text[1].z()));
}

void expectRefused(const std::string& name, const std::string& bytes, const std::string& what,
                   bool ply = false) {
  const std::string path = writeFile(name, bytes);
  test::expectInputErrorWith([&] { (void)(ply ? readPlyPoints(path) : readPcdPoints(path)); },
                             what);
}

const char* const kHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "POINTS 2\n";

// Each refused before anything the size of the declared data is allocated.
TEST(PointCloudFiles, MalformedFilesAreRefusedWithAMessage) {
  expectRefused("no_data.pcd", kHeader, "no DATA line");
  expectRefused("sizes.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                "3 FIELDS but 2 SIZE and 3 TYPE entries");
  expectRefused("size3.pcd", "FIELDS x y z\nSIZE 4 3 4\n", "line 2: SIZE entry '3' is not valid");
  expectRefused("points.pcd",
                "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 3\nDATA ascii\n",
                "POINTS 3 is not WIDTH x HEIGHT = 2");
  expectRefused("int_x.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE I F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                "field 'x' is TYPE I SIZE 4 COUNT 1");
  expectRefused("short_line.pcd", std::string(kHeader) + "DATA ascii\n1 2 3\n4 5      \n",
                "line 11: 2 values, expected 3");
  expectRefused("word.pcd", std::string(kHeader) + "DATA ascii\n1 2 3\n4 five 6\n",
                "line 11: 'five' is not a number");
  expectRefused("binary_short.pcd", std::string(kHeader) + "DATA binary\n" + std::string(20, '\0'),
                "declares 2 points, more than");
  const std::string compressed = std::string(kHeader) + "DATA binary_compressed\n";
  expectRefused("lzf_size.pcd", compressed + le32(4) + le32(25) + "abcd",
                "unpacks to 25 bytes, not the 2 x 12 bytes");
  expectRefused("lzf_packed.pcd", compressed + le32(400) + le32(24) + "abcd",
                "declares 400 bytes; the file has 4");
  expectRefused("lzf_ratio.pcd",
                std::string("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100\n") +
                    "DATA binary_compressed\n" + le32(2) + le32(1200) + "ab",
                "declares 1200 bytes from 2 (LZF expands at most 88 times)");
  // A back reference to before the start, and a literal run past the end of the output.
  expectRefused("lzf_back.pcd", compressed + le32(2) + le32(24) + "\x20\x05", "corrupt (LZF)");
  expectRefused("lzf_long.pcd", compressed + le32(2) + le32(24) + "\x1f" + "a", "corrupt (LZF)");
  // A header that fits 64 bytes but declares 4 billion points.
  expectRefused("huge.pcd",
                "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967295\nDATA binary\n" +
                    std::string(24, '\0'),
                "declares 4294967295 points");

  expectRefused("no_ply.ply", "plx\n", "not a PLY file", true);
  expectRefused("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "no end_header", true);
  expectRefused("no_x.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nend_header\n1\n",
                "no vertex property 'x'", true);
  expectRefused("uchar_x.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar x\nproperty float y\n"
                "property float z\nend_header\n1 2 3\n",
                "vertex property 'x' must be a float or a double", true);
  expectRefused("huge.ply",
                "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n" +
                    std::string(24, '\0'),
                "declares 100000000 vertices, more than", true);
  expectRefused("list.ply",
                "ply\nformat binary_little_endian 1.0\nelement face 1\n"
                "property list uint int idx\nelement vertex 1\nproperty float x\n"
                "property float y\nproperty float z\nend_header\n" +
                    le32(1000000) + std::string(12, '\0'),
                "a list of 1e+06 items does not fit", true);
  // A signed list count below zero.
  expectRefused("negative_list.ply",
                "ply\nformat binary_little_endian 1.0\nelement face 1\n"
                "property list char int idx\nelement vertex 1\nproperty float x\n"
                "property float y\nproperty float z\nend_header\n\xff" +
                    std::string(12, '\0'),
                "a list of -1 items", true);
  expectRefused("short.ply",
                "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n1 2 3 4 5      \n",
                "the data ends early", true);
}

}  // namespace
}  // namespace voxroad
