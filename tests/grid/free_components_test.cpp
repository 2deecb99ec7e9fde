// 6-connected free components against a brute-force BFS on random maps (fixed seeds).
#include "voxroad/grid/free_components.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <string>

#include "test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

// Scattered voxels only, no blocks.
OccupancyGrid randomMap(std::uint64_t seed, int nx, int ny, int nz, double fill) {
  return test::randomMap(seed, nx, ny, nz, fill, {0.1, Vec3::Zero(), 0, 1});
}

// BFS from each unlabelled free voxel in linear order: the same numbering rule.
FreeComponents bruteForce(const OccupancyGrid& g) {
  FreeComponents out;
  out.label.assign(g.size(), -1);
  static const int kOffsets[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.at(i) != kFree || out.label[i] >= 0) continue;
    const int label = out.count++;
    out.voxel_count.push_back(0);
    std::deque<std::size_t> queue{i};
    out.label[i] = label;
    while (!queue.empty()) {
      const Voxel v = g.voxelOfIndex(queue.front());
      queue.pop_front();
      ++out.voxel_count.back();
      for (const auto& o : kOffsets) {
        const Voxel n{v.x + o[0], v.y + o[1], v.z + o[2]};
        if (!g.isFree(n)) continue;
        const std::size_t ni = g.linearIndex(n);
        if (out.label[ni] >= 0) continue;
        out.label[ni] = label;
        queue.push_back(ni);
      }
    }
  }
  return out;
}

void expectSame(const OccupancyGrid& g) {
  const FreeComponents fast = labelFreeComponents(g);
  const FreeComponents ref = bruteForce(g);
  ASSERT_EQ(fast.count, ref.count);
  EXPECT_EQ(fast.voxel_count, ref.voxel_count);
  EXPECT_EQ(fast.label, ref.label);
  EXPECT_EQ(countFreeComponents(g), ref.count);
  // The components of every free voxel, asked in reverse order: the ids follow the components'
  // first runs, i.e. their first voxels, as the labels do.
  std::vector<std::size_t> free;
  for (std::size_t v = g.size(); v-- > 0;) {
    if (g.at(v) == kFree) free.push_back(v);
  }
  const FreeComponentsOfVoxels of = freeComponentsOf(g, free);
  EXPECT_EQ(of.count, ref.count);
  ASSERT_EQ(of.component.size(), free.size());
  for (std::size_t i = 0; i < free.size(); ++i)
    ASSERT_EQ(of.component[i], ref.label[free[i]]) << "voxel " << free[i];
  // Of a few voxels: the ids among those asked about.
  if (free.size() >= 2) {
    const std::vector<std::size_t> two{free.front(), free.back()};
    const FreeComponentsOfVoxels some = freeComponentsOf(g, two);
    const bool same = ref.label[two[0]] == ref.label[two[1]];
    EXPECT_EQ(some.component, (std::vector<int>{same ? 0 : 1, 0}));
  }
}

TEST(FreeComponents, MatchesBruteForceOnRandomMaps) {
  const double fills[] = {0.0, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0};
  std::uint64_t seed = 1;
  for (double fill : fills) {
    for (int rep = 0; rep < 6; ++rep, ++seed) {
      SCOPED_TRACE(testing::Message() << "fill " << fill << " seed " << seed);
      expectSame(randomMap(seed, 7 + rep, 5 + rep % 3, 4 + rep % 4, fill));
    }
  }
}

TEST(FreeComponents, ComponentsOfVoxelsRefusesOccupiedOrOutsideVoxels) {
  OccupancyGrid g(4, 3, 2, 0.1);
  g.set(Voxel{1, 1, 1}, kOccupied);
  test::expectInputErrorWith(
      [&] {
        (void)freeComponentsOf(g, {0, g.linearIndex(Voxel{1, 1, 1})});
      },
      "voxel 17 is not a free voxel of the 24-voxel map");
  test::expectInputErrorWith([&] { (void)freeComponentsOf(g, {24}); }, "voxel 24 is not a free");
}

TEST(FreeComponents, DegenerateShapes) {
  expectSame(randomMap(11, 1, 1, 1, 0.0));
  expectSame(randomMap(12, 1, 1, 1, 1.0));
  expectSame(randomMap(13, 40, 1, 1, 0.4));
  expectSame(randomMap(14, 1, 30, 1, 0.4));
  expectSame(randomMap(15, 1, 1, 30, 0.4));
  expectSame(randomMap(16, 9, 1, 9, 0.45));
}

// Components joined only along y or z, and a U shape whose arms meet late in scan order.
TEST(FreeComponents, LateMergesAndOccupiedLabels) {
  OccupancyGrid g(5, 5, 3, 1.0);
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, kOccupied);
  for (int y = 0; y < 5; ++y)
    g.set(Voxel{0, y, 0}, kFree);
  for (int y = 0; y < 5; ++y)
    g.set(Voxel{4, y, 0}, kFree);
  for (int x = 0; x < 5; ++x)
    g.set(Voxel{x, 4, 0}, kFree);
  g.set(Voxel{2, 2, 2}, kFree);
  const FreeComponents c = labelFreeComponents(g);
  ASSERT_EQ(c.count, 2);
  EXPECT_EQ(c.voxel_count[0], 13);
  EXPECT_EQ(c.voxel_count[1], 1);
  EXPECT_EQ(c.label[g.linearIndex(Voxel{4, 0, 0})], 0);
  EXPECT_EQ(c.label[g.linearIndex(Voxel{2, 2, 2})], 1);
  EXPECT_EQ(c.label[g.linearIndex(Voxel{2, 2, 0})], -1);
  expectSame(g);
}

// The fill from every free voxel counts the voxels of its component (labels as reference).
void expectFillsMatchLabels(const OccupancyGrid& g) {
  const FreeComponents ref = bruteForce(g);
  const std::vector<std::uint64_t> bits = packOccupancy(g);
  ASSERT_EQ(bits.size(), (g.size() + 63) / 64);
  for (std::size_t i = 0; i < g.size(); ++i) {
    ASSERT_EQ(((bits[i / 64] >> (i % 64)) & 1U) != 0, g.at(i) != kFree) << "voxel " << i;
    if (g.at(i) != kFree) continue;
    ASSERT_EQ(connectedFreeVoxels(g.dims(), bits, i),
              ref.voxel_count[static_cast<std::size_t>(ref.label[i])])
        << "start voxel " << i;
  }
}

TEST(ConnectedFreeVoxels, MatchesComponentSizesFromEveryVoxel) {
  const double fills[] = {0.0, 0.25, 0.4, 0.55, 0.7};
  std::uint64_t seed = 100;
  for (double fill : fills) {
    for (int rep = 0; rep < 4; ++rep, ++seed) {
      SCOPED_TRACE(testing::Message() << "fill " << fill << " seed " << seed);
      expectFillsMatchLabels(randomMap(seed, 6 + rep, 5 + rep % 3, 4 + rep % 2, fill));
    }
  }
  expectFillsMatchLabels(randomMap(121, 70, 1, 1, 0.3));  // runs across word boundaries
  expectFillsMatchLabels(randomMap(122, 1, 20, 20, 0.4));
}

TEST(ConnectedFreeVoxels, RejectsBadInput) {
  OccupancyGrid g(4, 3, 2, 1.0);
  g.set(Voxel{1, 1, 1}, kOccupied);
  const std::vector<std::uint64_t> bits = packOccupancy(g);
  EXPECT_EQ(connectedFreeVoxels(g.dims(), bits, 0), 23);
  const auto message = [&](const Vec3i& dims, const std::vector<std::uint64_t>& b,
                           std::size_t start) {
    try {
      connectedFreeVoxels(dims, b, start);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(g.dims(), bits, g.linearIndex(Voxel{1, 1, 1})).find("is occupied"),
            std::string::npos);
  EXPECT_NE(message(g.dims(), bits, 24).find("outside the map of 24 voxels"), std::string::npos);
  EXPECT_NE(message(Vec3i(4, 3, 0), bits, 0).find("dims must be positive"), std::string::npos);
  EXPECT_NE(message(Vec3i(40, 3, 2), bits, 0).find("occupancy words for 240 voxels"),
            std::string::npos);
}

}  // namespace
}  // namespace voxroad
