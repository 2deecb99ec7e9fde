// OccupancyBits: the crops and free counts of every box agree with the grid, on maps whose rows
// cross word boundaries; bad bits and boxes are refused with the figures.
#include "voxroad/grid/occupancy_bits.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/grid/free_components.hpp"

namespace voxroad {
namespace {

OccupancyGrid randomMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  return test::randomMap(seed, nx, ny, nz, fill, {0.1, Vec3(1.0, -2.0, 0.5), 0, 1});
}

void expectCropsMatch(const OccupancyGrid& g, const VoxelBox& box) {
  const OccupancyBits bits(g);
  const OccupancyGrid crop = bits.crop(box);
  ASSERT_EQ(crop.dims(),
            Vec3i(box.hi.x - box.lo.x + 1, box.hi.y - box.lo.y + 1, box.hi.z - box.lo.z + 1));
  EXPECT_EQ(crop.cornerM(), g.frame().minCornerOf(box.lo));
  EXPECT_EQ(crop.resolutionM(), g.resolutionM());
  std::size_t free = 0;
  for (int z = 0; z < crop.nz(); ++z)
    for (int y = 0; y < crop.ny(); ++y)
      for (int x = 0; x < crop.nx(); ++x) {
        const std::uint8_t want = g.at(g.linearIndex(box.lo.x + x, box.lo.y + y, box.lo.z + z));
        ASSERT_EQ(crop.at(crop.linearIndex(x, y, z)), want) << x << " " << y << " " << z;
        free += want == kFree ? 1 : 0;
      }
  EXPECT_EQ(bits.countFree(box), free);
}

TEST(OccupancyBits, CropsAndCountsMatchTheGrid) {
  std::uint64_t seed = 300;
  for (const double fill : {0.0, 0.3, 0.7, 1.0}) {
    for (const Vec3i& d : {Vec3i(70, 3, 2), Vec3i(13, 11, 7), Vec3i(1, 1, 1), Vec3i(64, 2, 1)}) {
      SCOPED_TRACE(testing::Message() << "fill " << fill << " dims " << d.transpose());
      const OccupancyGrid g = randomMap(seed++, d.x(), d.y(), d.z(), fill);
      const Voxel last{d.x() - 1, d.y() - 1, d.z() - 1};
      expectCropsMatch(g, VoxelBox{Voxel{0, 0, 0}, last});
      expectCropsMatch(g, VoxelBox{Voxel{d.x() / 3, d.y() / 2, 0}, last});
      expectCropsMatch(
          g, VoxelBox{Voxel{d.x() / 2, 0, d.z() / 2}, Voxel{d.x() / 2, d.y() - 1, d.z() / 2}});
      EXPECT_EQ(OccupancyBits(g).words(), packOccupancy(g));
    }
  }
}

TEST(OccupancyBits, AFloorPlanCropStaysPlanar) {
  OccupancyGrid g = randomMap(9, 10, 8, 1, 0.4);
  g.markPlanar();
  const OccupancyGrid crop = OccupancyBits(g).crop(VoxelBox{Voxel{2, 2, 0}, Voxel{6, 5, 0}});
  EXPECT_TRUE(crop.frame().isPlanar());
}

TEST(OccupancyBits, RefusesBadBitsAndBoxes) {
  const OccupancyGrid g = randomMap(10, 10, 10, 1, 0.4);  // 100 voxels: two words
  test::expectInputErrorWith([&] { (void)OccupancyBits(g.frame(), std::vector<std::uint64_t>(3)); },
                             "3 words of bits for 100 voxels, which need 2");
  std::vector<std::uint64_t> words = packOccupancy(g);
  words[1] |= std::uint64_t{1} << 40;
  test::expectInputErrorWith([&] { (void)OccupancyBits(g.frame(), words); },
                             "a bit past the last of the 100 voxels is set");
  const OccupancyBits bits(g);
  test::expectInputErrorWith(
      [&] {
        (void)bits.crop(VoxelBox{Voxel{0, 0, 0}, Voxel{10, 9, 0}});
      },
      "[0, 0, 0] .. [10, 9, 0] is empty or not inside the 10 x 10 x 1 map");
  test::expectInputErrorWith(
      [&] {
        (void)bits.countFree(VoxelBox{Voxel{5, 0, 0}, Voxel{4, 9, 0}});
      },
      "is empty");
}

}  // namespace
}  // namespace voxroad
