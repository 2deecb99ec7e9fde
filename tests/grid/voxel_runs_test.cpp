// VoxelRuns against a sorted list of the same indices on random sets (fixed seeds).
#include "voxroad/grid/voxel_runs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace voxroad {
namespace {

// Sorted distinct indices below `range`, clustered into runs (each index kept with p_keep).
std::vector<std::uint32_t> randomSorted(std::uint64_t seed, std::uint32_t range, double p_keep) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution keep(p_keep);
  std::vector<std::uint32_t> out;
  bool on = false;
  for (std::uint32_t v = 0; v < range; ++v) {
    if (keep(rng)) on = !on;
    if (on) out.push_back(v);
  }
  return out;
}

void expectMatches(const VoxelRuns& runs, const std::vector<std::uint32_t>& sorted,
                   std::uint32_t range) {
  ASSERT_EQ(runs.size(), sorted.size());
  EXPECT_EQ(runs.empty(), sorted.empty());
  EXPECT_EQ(runs.toVector(), sorted);
  EXPECT_EQ(std::vector<std::uint32_t>(runs.begin(), runs.end()), sorted);
  if (!sorted.empty()) {
    EXPECT_EQ(runs.front(), sorted.front());
    EXPECT_EQ(runs.back(), sorted.back());
  }
  // Maximal runs: none starts where the one before ends, and none is empty.
  for (std::size_t i = 0; i < runs.runs().size(); ++i) {
    EXPECT_GT(runs.runs()[i].count, 0u);
    if (i > 0) {
      EXPECT_GT(runs.runs()[i].first, runs.runs()[i - 1].end());
    }
  }
  for (std::uint64_t v = 0; v <= range + 1; ++v) {
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), v);
    EXPECT_EQ(runs.contains(v), it != sorted.end() && *it == v) << v;
    const VoxelRuns::const_iterator at = runs.lowerBound(v);
    if (it == sorted.end()) {
      EXPECT_TRUE(at == runs.end()) << v;
    } else {
      ASSERT_TRUE(at != runs.end()) << v;
      EXPECT_EQ(*at, *it) << v;
    }
  }
}

TEST(VoxelRuns, MatchesASortedList) {
  const double keeps[] = {0.02, 0.2, 0.5, 0.9};
  std::uint64_t seed = 1;
  for (const double p : keeps) {
    for (int rep = 0; rep < 4; ++rep, ++seed) {
      SCOPED_TRACE(testing::Message() << "p " << p << " seed " << seed);
      const std::vector<std::uint32_t> sorted = randomSorted(seed, 300, p);
      expectMatches(VoxelRuns::fromSorted(sorted), sorted, 300);
    }
  }
  expectMatches(VoxelRuns(), {}, 10);
}

// Row parts: every index from `from` on once, in order, each part inside one row and as long as
// the run allows there; stopping ends the walk.
TEST(VoxelRuns, RowPartsSplitRunsAtRowEnds) {
  const std::vector<std::uint32_t> sorted = randomSorted(7, 400, 0.05);
  const VoxelRuns runs = VoxelRuns::fromSorted(sorted);
  for (const std::uint64_t row : {1u, 7u, 16u, 50u, 1000u}) {
    for (const std::uint64_t from : {0u, 3u, 101u, 399u, 500u}) {
      SCOPED_TRACE(testing::Message() << "row " << row << " from " << from);
      std::vector<std::uint32_t> seen;
      runs.forEachRowPart(
          row,
          [&](std::uint32_t first, std::uint32_t count) {
            EXPECT_GT(count, 0u);
            EXPECT_EQ(first / row, (first + count - 1) / row);  // one row
            const bool longest = (first + count) % row == 0 || !runs.contains(first + count);
            EXPECT_TRUE(longest) << first;
            for (std::uint32_t k = 0; k < count; ++k)
              seen.push_back(first + k);
            return true;
          },
          from);
      std::vector<std::uint32_t> expected;
      for (const std::uint32_t v : sorted) {
        if (v >= from) expected.push_back(v);
      }
      EXPECT_EQ(seen, expected);
    }
  }
  int parts = 0;
  runs.forEachRowPart(7, [&](std::uint32_t, std::uint32_t) { return ++parts < 3; });
  EXPECT_EQ(parts, 3);
}

// Runs appended piece by piece, touching ones included, make the same set as its indices.
TEST(VoxelRuns, AppendedRunsMergeWhenTheyTouch) {
  VoxelRuns runs;
  runs.appendRun(3, 2);  // 3 4
  runs.appendRun(5, 3);  // 5 6 7: extends the run
  runs.appendRun(9, 0);  // nothing
  runs.push_back(9);
  runs.push_back(10);
  runs.appendRun(20, 1);
  EXPECT_EQ(runs.runs().size(), 3u);
  EXPECT_EQ(runs, (VoxelRuns{3, 4, 5, 6, 7, 9, 10, 20}));
  EXPECT_NE(runs, (VoxelRuns{3, 4, 5, 6, 7, 9, 10, 21}));
  expectMatches(runs, {3, 4, 5, 6, 7, 9, 10, 20}, 25);
  // The largest indices.
  VoxelRuns top;
  top.appendRun(0xFFFFFFF0u, 16);
  EXPECT_EQ(top.back(), 0xFFFFFFFFu);
  EXPECT_TRUE(top.contains(0xFFFFFFFFu));
  EXPECT_FALSE(top.contains(std::uint64_t{1} << 32));
}

TEST(VoxelRunsDeathTest, RejectsIndicesOutOfOrder) {
  VoxelRuns runs{5, 6};
  EXPECT_DEATH(runs.push_back(6), "increasing order");
  EXPECT_DEATH(runs.appendRun(2, 1), "increasing order");
}

}  // namespace
}  // namespace voxroad
