// Cross-checks the grid stages against the shared reference paths of the forest benchmark.
#include <gtest/gtest.h>

#include <cstdio>

#include "test_util.hpp"
#include "voxroad/grid/distance_transform.hpp"
#include "voxroad/grid/voxel_astar.hpp"
#include "voxroad/io/nrrd.hpp"
#include "voxroad/io/path_csv.hpp"

namespace voxroad {
namespace {

/// Length of a reference CSV path between its voxel centres: the first and last rows are the
/// real start and goal, the others the voxel centres of the A* path.
double referenceVoxelLengthM(const OccupancyGrid& grid, const std::vector<Vec3>& reference) {
  double length = 0.0;
  for (std::size_t i = 1; i + 1 < reference.size(); ++i) {
    const Voxel v = grid.voxelOf(reference[i]);
    EXPECT_LT((grid.centreOf(v) - reference[i]).norm(), 1e-9);
    EXPECT_TRUE(grid.isFree(v)) << "reference voxel " << i << " is occupied";
    if (i > 1) length += (reference[i] - reference[i - 1]).norm();
  }
  return length;
}

class ForestReference : public ::testing::TestWithParam<int> {};

TEST_P(ForestReference, AStarMatchesReferenceLength) {
  char name[64];
  std::snprintf(name, sizeof(name), "forest/forest_%02d.nrrd", GetParam());
  VOXROAD_REQUIRE_SHARED(map_path, name);
  std::snprintf(name, sizeof(name), "forest/paths/forest_%02d.path.csv", GetParam());
  VOXROAD_REQUIRE_SHARED(csv_path, name);
  std::snprintf(name, sizeof(name), "forest/paths/forest_%02d.raw.path.csv", GetParam());
  VOXROAD_REQUIRE_SHARED(raw_csv_path, name);

  const OccupancyGrid raw = readNrrd(map_path);
  const OccupancyGrid inflated = inflateVoxels26(raw, 1);
  const Vec3 start_m(3.0, 6.0, 6.0), goal_m(47.0, 6.0, 6.0);
  for (const auto& [grid, csv] : {std::pair{&inflated, csv_path}, std::pair{&raw, raw_csv_path}}) {
    const std::optional<VoxelPath> path =
        voxelAStar(*grid, grid->voxelOf(start_m), grid->voxelOf(goal_m));
    ASSERT_TRUE(path.has_value()) << csv;
    // Only the length is compared: the optimum is unique, but the reference breaks ties
    // between equal-length paths differently (the voxel sequences differ by a few voxels).
    EXPECT_NEAR(path->length_m, referenceVoxelLengthM(*grid, readPathCsv(csv)), 1e-9) << csv;
  }
}

INSTANTIATE_TEST_SUITE_P(SharedMaps, ForestReference, ::testing::Range(0, 10));

}  // namespace
}  // namespace voxroad
