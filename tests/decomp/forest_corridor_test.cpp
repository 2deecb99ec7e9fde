// Safety of every corridor polytope on the ten shared forest maps with the shared paths
// (the benchmark inputs); skipped when ../shared/maps is absent.
#include <gtest/gtest.h>

#include <cstdio>

#include "test_util.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/decomp/safe_corridor.hpp"
#include "voxroad/io/nrrd.hpp"
#include "voxroad/io/path_csv.hpp"

namespace voxroad {
namespace {

class ForestCorridor : public ::testing::TestWithParam<int> {};

TEST_P(ForestCorridor, EveryPolytopeIsSafeInBothModes) {
  char name[32];
  std::snprintf(name, sizeof(name), "forest_%02d", GetParam());
  VOXROAD_REQUIRE_SHARED(map_file, std::string("forest/") + name + ".nrrd");
  VOXROAD_REQUIRE_SHARED(path_file, std::string("forest/paths/") + name + ".path.csv");
  const OccupancyGrid g = readNrrd(map_file);
  const std::vector<Vec3> path = readPathCsv(path_file);
  for (ExpansionMode mode : {ExpansionMode::kLegacy, ExpansionMode::kShapeAware}) {
    SCOPED_TRACE(toString(mode));
    CorridorOptions options;
    options.decomposition.mode = mode;
    ConvexGridScratch scratch;
    const SafeCorridor corridor = buildSafeCorridor(g, path, options, scratch);
    EXPECT_GE(corridor.regions.size(), 20u);
    for (const Region& r : corridor.regions) {
      EXPECT_EQ(countPenetrations(g, r), 0);
      EXPECT_TRUE(regionInsideOwnGrid(g, r));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Maps, ForestCorridor, ::testing::Range(0, 10));

}  // namespace
}  // namespace voxroad
