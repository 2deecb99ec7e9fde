#include "voxroad/io/pointcloud_reader.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

/// Three finite points (away from voxel boundaries at 0.5 m) and two non-finite ones.
pcl::PointCloud<pcl::PointXYZ> smallCloud() {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(0.1f, 0.1f, 0.1f));
  cloud.push_back(pcl::PointXYZ(kNaN, 0.0f, 0.0f));
  cloud.push_back(pcl::PointXYZ(1.2f, 0.3f, 0.1f));
  cloud.push_back(pcl::PointXYZ(0.0f, kInf, 0.0f));
  cloud.push_back(pcl::PointXYZ(0.9f, 0.9f, 0.9f));
  cloud.is_dense = false;
  return cloud;
}

PointCloudOptions halfMetre() {
  PointCloudOptions options;
  options.resolution_m = 0.5;
  return options;
}

/// Checks the grid of smallCloud() at 0.5 m without padding or crop.
void expectSmallCloudGrid(const OccupancyGrid& grid) {
  ASSERT_EQ(grid.dims(), Vec3i(3, 2, 2));
  EXPECT_NEAR(grid.cornerM().x(), 0.1, 1e-6);
  EXPECT_NEAR(grid.cornerM().y(), 0.1, 1e-6);
  EXPECT_NEAR(grid.cornerM().z(), 0.1, 1e-6);
  EXPECT_EQ(grid.countOccupied(), 3u);
  EXPECT_TRUE(grid.isOccupied(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{1, 1, 1}));
}

void expectError(const std::string& path, const PointCloudOptions& options,
                 const std::vector<std::string>& fragments) {
  try {
    (void)readPointCloud(path, options);
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    for (const std::string& f : fragments) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "'" << e.what() << "' lacks '" << f << "'";
    }
  }
}

TEST(PointCloudReader, PcdAllEncodingsExactVoxels) {
  const std::filesystem::path dir = test::tempDir();
  const pcl::PointCloud<pcl::PointXYZ> cloud = smallCloud();
  const std::string ascii = (dir / "a.pcd").string();
  const std::string binary = (dir / "b.pcd").string();
  const std::string compressed = (dir / "c.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileASCII(ascii, cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(binary, cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(compressed, cloud), 0);
  for (const std::string& path : {ascii, binary, compressed}) {
    SCOPED_TRACE(path);
    PointCloudStats stats;
    const OccupancyGrid grid = readPointCloud(path, halfMetre(), &stats);
    expectSmallCloudGrid(grid);
    EXPECT_EQ(stats.points_read, 5u);
    EXPECT_EQ(stats.points_non_finite, 2u);
    EXPECT_EQ(stats.points_cropped, 0u);
    EXPECT_EQ(stats.points_used, 3u);
    EXPECT_EQ(stats.occupied_voxels, 3u);
  }
}

TEST(PointCloudReader, PlyBinaryAndAscii) {
  const std::filesystem::path dir = test::tempDir();
  const pcl::PointCloud<pcl::PointXYZ> cloud = smallCloud();
  const std::string binary = (dir / "b.ply").string();
  const std::string ascii = (dir / "a.PLY").string();
  ASSERT_EQ(pcl::io::savePLYFileBinary(binary, cloud), 0);
  ASSERT_EQ(pcl::io::savePLYFileASCII(ascii, cloud), 0);
  for (const std::string& path : {binary, ascii}) {
    SCOPED_TRACE(path);
    PointCloudStats stats;
    const OccupancyGrid grid = readPointCloud(path, halfMetre(), &stats);
    expectSmallCloudGrid(grid);
    EXPECT_EQ(stats.points_used, 3u);
    EXPECT_EQ(stats.points_read, 5u);  // PCL's PLY writer keeps the invalid points
    EXPECT_EQ(stats.points_non_finite, 2u);
  }
}

TEST(PointCloudReader, OrganisedCloudWithNaNs) {
  pcl::PointCloud<pcl::PointXYZ> cloud(3, 2);  // width 3, height 2
  for (auto& p : cloud)
    p = pcl::PointXYZ(kNaN, kNaN, kNaN);
  cloud.at(0, 0) = pcl::PointXYZ(0.25f, 0.25f, 0.25f);
  cloud.at(2, 1) = pcl::PointXYZ(1.25f, 0.25f, 0.25f);
  cloud.is_dense = false;
  const std::string path = (test::tempDir() / "organised.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, cloud), 0);
  PointCloudStats stats;
  const OccupancyGrid grid = readPointCloud(path, halfMetre(), &stats);
  EXPECT_EQ(stats.points_read, 6u);
  EXPECT_EQ(stats.points_non_finite, 4u);
  ASSERT_EQ(grid.dims(), Vec3i(3, 1, 1));
  EXPECT_TRUE(grid.isOccupied(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isFree(Voxel{1, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 0, 0}));
}

TEST(PointCloudReader, PaddingAddsFreeMargin) {
  const std::string path = (test::tempDir() / "c.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, smallCloud()), 0);
  PointCloudOptions options = halfMetre();
  options.padding_m = 0.5;
  const OccupancyGrid grid = readPointCloud(path, options);
  // Box x [-0.4, 1.7], y and z [-0.4, 1.4].
  ASSERT_EQ(grid.dims(), Vec3i(5, 4, 4));
  EXPECT_NEAR(grid.cornerM().x(), -0.4, 1e-6);
  EXPECT_EQ(grid.countOccupied(), 3u);
  EXPECT_TRUE(grid.isOccupied(Voxel{1, 1, 1}));
  EXPECT_TRUE(grid.isOccupied(Voxel{3, 1, 1}));
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 2, 2}));
  for (int j = 0; j < 4; ++j) {
    for (int k = 0; k < 4; ++k)
      EXPECT_TRUE(grid.isFree(Voxel{0, j, k}));
  }
}

TEST(PointCloudReader, CropDropsPointsBeforeTheBox) {
  const std::string path = (test::tempDir() / "c.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, smallCloud()), 0);
  PointCloudOptions options = halfMetre();
  options.crop_m = AlignedBox{Vec3(0.0, 0.0, 0.0), Vec3(1.0, 1.0, 1.0)};
  PointCloudStats stats;
  const OccupancyGrid grid = readPointCloud(path, options, &stats);
  EXPECT_EQ(stats.points_cropped, 1u);
  EXPECT_EQ(stats.points_used, 2u);
  // Box [0.1, 0.9]^3 at 0.5 m.
  ASSERT_EQ(grid.dims(), Vec3i(2, 2, 2));
  EXPECT_EQ(grid.countOccupied(), 2u);
  EXPECT_TRUE(grid.isOccupied(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{1, 1, 1}));
}

TEST(PointCloudReader, SinglePointAndFloat64Fields) {
  const std::filesystem::path dir = test::tempDir();
  const std::string path = (dir / "double.pcd").string();
  std::ofstream(path) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\n"
                         "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n"
                         "DATA ascii\n1.05 2.05 3.05\n2.3 2.05 3.05\n";
  const OccupancyGrid grid = readPointCloud(path, halfMetre());
  ASSERT_EQ(grid.dims(), Vec3i(3, 1, 1));  // x [1.05, 2.3] needs 3 voxels
  EXPECT_NEAR(grid.cornerM().x(), 1.05, 1e-12);
  EXPECT_TRUE(grid.isOccupied(Voxel{0, 0, 0}));
  EXPECT_TRUE(grid.isFree(Voxel{1, 0, 0}));
  EXPECT_TRUE(grid.isOccupied(Voxel{2, 0, 0}));
}

TEST(PointCloudReader, ErrorsNameTheFileOrOption) {
  const std::filesystem::path dir = test::tempDir();
  const std::string missing = (dir / "missing.pcd").string();
  expectError(missing, halfMetre(), {missing, "not found"});

  const std::string text = (dir / "garbage.pcd").string();
  std::ofstream(text) << "hello, not a point cloud\n";
  expectError(text, halfMetre(), {text, "line 1: unknown PCD header entry 'hello,'"});

  const std::string good = (dir / "good.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinary(good, smallCloud()), 0);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string truncated = (dir / "truncated.pcd").string();
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 5);
  expectError(truncated, halfMetre(), {truncated, "declares 5 points", "219 bytes"});

  const std::string bad_ply = (dir / "garbage.ply").string();
  std::ofstream(bad_ply) << "ply\nformat nonsense\n";
  expectError(bad_ply, halfMetre(), {bad_ply, "line 2: the format must be ascii"});

  const std::string empty = (dir / "empty.pcd").string();
  std::ofstream{empty};
  expectError(empty, halfMetre(), {empty, "empty"});

  const std::string other = (dir / "cloud.xyz").string();
  std::ofstream(other) << "0 0 0\n";
  expectError(other, halfMetre(), {other, "unsupported extension", ".xyz"});

  pcl::PointCloud<pcl::PointXYZ> nan_only;
  nan_only.push_back(pcl::PointXYZ(kNaN, kNaN, kNaN));
  nan_only.push_back(pcl::PointXYZ(kNaN, 1.0f, kNaN));
  nan_only.is_dense = false;
  const std::string all_nan = (dir / "nan.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinary(all_nan, nan_only), 0);
  expectError(all_nan, halfMetre(), {all_nan, "no point left", "2 non-finite"});

  const std::string no_z = (dir / "no_z.pcd").string();
  std::ofstream(no_z) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y intensity\nSIZE 4 4 4\n"
                         "TYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                         "POINTS 1\nDATA ascii\n1 2 3\n";
  expectError(no_z, halfMetre(), {no_z, "no field 'z'"});

  // A header that declares far more points than the file holds is refused before PCL
  // allocates for them.
  const std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH 100000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 100000000\n";
  const std::string huge_ascii = (dir / "huge_ascii.pcd").string();
  std::ofstream(huge_ascii) << header << "DATA ascii\n1 2 3\n";
  expectError(huge_ascii, halfMetre(), {huge_ascii, "declares 100000000 points"});
  const std::string huge_binary = (dir / "huge_binary.pcd").string();
  std::ofstream(huge_binary, std::ios::binary) << header << "DATA binary\n"
                                               << std::string(12, '\0');
  expectError(huge_binary, halfMetre(), {huge_binary, "declares 100000000 points"});

  expectError(good, PointCloudOptions{}, {"PointCloudOptions.resolution_m", "required"});
  PointCloudOptions negative_padding = halfMetre();
  negative_padding.padding_m = -1.0;
  expectError(good, negative_padding, {"PointCloudOptions.padding_m"});
  PointCloudOptions outside = halfMetre();
  outside.crop_m = AlignedBox{Vec3(5, 5, 5), Vec3(6, 6, 6)};
  expectError(good, outside, {good, "no point left", "3 outside crop_m"});
}

// ---- Shared real clouds (skipped when ../shared/maps is absent) ----

TEST(PointCloudShared, RoomScan1) {
  VOXROAD_REQUIRE_SHARED(path, "pointclouds/room_scan1.pcd");
  PointCloudOptions options;
  options.resolution_m = 0.1;
  PointCloudStats stats;
  const OccupancyGrid grid = readPointCloud(path, options, &stats);
  EXPECT_GT(stats.points_read, 100000u);  // 112 k points
  EXPECT_EQ(stats.points_used, stats.points_read - stats.points_non_finite);
  const Vec3 extent = grid.maxCornerM() - grid.cornerM();  // about 29 x 14 x 3 m
  EXPECT_NEAR(extent.x(), 29.0, 1.0);
  EXPECT_NEAR(extent.y(), 14.0, 1.0);
  EXPECT_NEAR(extent.z(), 3.0, 0.5);
  EXPECT_EQ(grid.countOccupied(), stats.occupied_voxels);
  EXPECT_GT(stats.occupied_voxels, 5000u);
  EXPECT_LT(stats.occupied_voxels, grid.size() / 4);
}

TEST(PointCloudShared, Office1OrganisedWithNaNs) {
  VOXROAD_REQUIRE_SHARED(path, "pointclouds/office1.pcd");
  PointCloudOptions options;
  options.resolution_m = 0.05;
  PointCloudStats stats;
  const OccupancyGrid grid = readPointCloud(path, options, &stats);
  EXPECT_EQ(stats.points_read, 640u * 480u);
  EXPECT_GT(stats.points_non_finite, 0u);
  EXPECT_LT(stats.points_non_finite, stats.points_read / 2);
  EXPECT_EQ(stats.points_used, stats.points_read - stats.points_non_finite);
  EXPECT_GT(grid.countOccupied(), 1000u);
}

// A grid above max_voxels is refused before it is allocated, with the limit in the message.
TEST(PointCloudReader, MaxVoxelsRefusedBeforeAllocation) {
  const std::string path = std::string(VOXROAD_TESTS_DIR) + "/apps/post_in_box.pcd";
  PointCloudOptions o;
  o.resolution_m = 0.5;
  const OccupancyGrid fits = readPointCloud(path, o);
  o.max_voxels = fits.size() - 1;
  test::expectInputErrorWith([&] { (void)readPointCloud(path, o); },
                             "more than the limit of " + std::to_string(fits.size() - 1) +
                                 " (PointCloudOptions::max_voxels, --max-voxels)");
  o.max_voxels = fits.size();
  EXPECT_EQ(readPointCloud(path, o).size(), fits.size());
}

}  // namespace
}  // namespace voxroad
