// Rule tests on small hand-made grids: the expected layers, chamfers and polytopes are worked
// out by hand from the expansion rules (docs/convex-grid.md) and asserted exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr double kRes = 0.5;

OccupancyGrid emptyGrid(int n) {
  return OccupancyGrid(n, n, n, kRes, Vec3(1.0, -2.0, 0.25));
}

DecompositionOptions optionsFor(ExpansionMode mode, int n) {
  DecompositionOptions o;
  o.mode = mode;
  o.max_expansions = n;
  return o;
}

// Finds the row of `poly` whose normal equals `n` (normalised), or -1.
int rowWithNormal(const HPolytope& poly, const Vec3& n) {
  const Vec3 u = n.normalized();
  for (int r = 0; r < poly.rows(); ++r) {
    if ((poly.A().row(r).transpose() - u).norm() < 1e-12) return r;
  }
  return -1;
}

// World coordinate of the corner (voxel-corner units) c along one axis.
double cornerCoord(const OccupancyGrid& g, int axis, double c) {
  return g.cornerM()[axis] + c * g.resolutionM();
}

class BothModes : public ::testing::TestWithParam<ExpansionMode> {};

TEST_P(BothModes, FreeSpaceGivesTheFullCubeOfThirteenVoxels) {
  const OccupancyGrid g = emptyGrid(21);
  const Voxel s{10, 10, 10};
  ExpansionStats stats;
  ConvexGridScratch scratch;
  const Region r = growRegion(g, s, optionsFor(GetParam(), 36), scratch, &stats);
  EXPECT_EQ(r.voxels.size(), 13u * 13u * 13u);
  EXPECT_EQ(r.box.lo, (Voxel{4, 4, 4}));
  EXPECT_EQ(r.box.hi, (Voxel{16, 16, 16}));
  EXPECT_EQ(r.rawConstraints(), 6);
  EXPECT_EQ(r.irredundantConstraints(), 6);
  EXPECT_EQ(stats[AttemptOutcome::kAccepted], 36);
  EXPECT_NEAR(r.polytope.volume(), std::pow(13 * kRes, 3), 1e-9);
  EXPECT_NEAR(r.inscribed_radius_m, 6.5 * kRes, 1e-9);
  EXPECT_TRUE(r.polytope.contains(g.centreOf(s)));
}

TEST_P(BothModes, ZeroExpansionsGiveTheSeedVoxel) {
  const OccupancyGrid g = emptyGrid(5);
  const Region r = growRegion(g, Voxel{2, 1, 3}, optionsFor(GetParam(), 0));
  ASSERT_EQ(r.voxels.size(), 1u);
  EXPECT_EQ(r.voxels.front(), g.linearIndex(2, 1, 3));
  EXPECT_NEAR(r.polytope.volume(), std::pow(kRes, 3), 1e-12);
}

TEST_P(BothModes, MapBoundaryStopsGrowthButBoundaryVoxelsJoin) {
  // Part A.4: every in-map voxel may join, on both sides of every axis.
  const OccupancyGrid g = emptyGrid(5);
  const Region r = growRegion(g, Voxel{0, 4, 2}, optionsFor(GetParam(), 36));
  EXPECT_EQ(r.box.lo, (Voxel{0, 0, 0}));
  EXPECT_EQ(r.box.hi, (Voxel{4, 4, 4}));
  EXPECT_EQ(r.voxels.size(), 125u);
}

TEST_P(BothModes, SandwichedSeedGrowsOnlyInItsSlab) {
  // Occupied planes at z = 9 and z = 11: the seed at z = 10 is sandwiched along z. The +z and -z
  // faces never find a 2D seed (rule 3.2) and the grid is a 13 x 13 x 1 slab without chamfers.
  OccupancyGrid g = emptyGrid(21);
  for (int y = 0; y < 21; ++y) {
    for (int x = 0; x < 21; ++x) {
      g.set(Voxel{x, y, 9}, kOccupied);
      g.set(Voxel{x, y, 11}, kOccupied);
    }
  }
  ExpansionStats stats;
  ConvexGridScratch scratch;
  const Region r = growRegion(g, Voxel{10, 10, 10}, optionsFor(GetParam(), 36), scratch, &stats);
  EXPECT_EQ(r.box.lo, (Voxel{4, 4, 10}));
  EXPECT_EQ(r.box.hi, (Voxel{16, 16, 10}));
  EXPECT_EQ(r.voxels.size(), 169u);
  EXPECT_EQ(r.rawConstraints(), 6);
  EXPECT_EQ(stats[AttemptOutcome::kNoSeed], 12);  // 6 attempts each of +z and -z
  EXPECT_EQ(stats[AttemptOutcome::kAccepted], 24);
  EXPECT_EQ(countPenetrations(g, r), 0);
}

TEST_P(BothModes, FlatWallStopsTheFaceWithoutChamfer) {
  OccupancyGrid g = emptyGrid(21);
  for (int z = 0; z < 21; ++z) {
    for (int y = 0; y < 21; ++y)
      g.set(Voxel{13, y, z}, kOccupied);
  }
  const Region r = growRegion(g, Voxel{10, 10, 10}, optionsFor(GetParam(), 36));
  EXPECT_EQ(r.box.hi.x, 12);
  EXPECT_EQ(r.box.lo.x, 4);
  EXPECT_EQ(r.rawConstraints(), 6);
  const int row = rowWithNormal(r.polytope, Vec3(1, 0, 0));
  ASSERT_GE(row, 0);
  EXPECT_NEAR(r.polytope.b()[row], cornerCoord(g, 0, 13), 1e-12);
  EXPECT_EQ(countPenetrations(g, r), 0);
}

INSTANTIATE_TEST_SUITE_P(Modes, BothModes,
                         ::testing::Values(ExpansionMode::kLegacy, ExpansionMode::kShapeAware),
                         [](const auto& info) { return std::string(toString(info.param)); });

// Corner pocket: one occupied voxel diagonal to the seed, at s + (1, 1, 0). Worked by hand with
// n = 3 (attempts -y, +x, +y):
//  0. -y: layer {s - y}; all edges keep slope 0, so faces +x, +z, -x, -z gain s - y laterally.
//  1. +x: the border {s, s - y} gives the layer {s + x, s + x - y}.
//  2. +y: the border {s, s + x} (lateral insertion from step 1) limits x to [sx, sx + 1]; the 2D
//     growth towards +x meets the occupied voxel, so the layer is {s + y} and the +x/+y edge
//     (edge 8) shrinks by d = 1: rule L1 creates a 45 degree chamfer, direction undetermined,
//     through the blocking voxel's corner (sx + 1, sy + 1) in voxel-corner units.
TEST(ConvexGridRules, CornerPocketLegacyCreatesFortyFiveDegreeChamfer) {
  OccupancyGrid g = emptyGrid(9);
  const Voxel s{4, 4, 4};
  g.set(Voxel{5, 5, 4}, kOccupied);
  const Region r = growRegion(g, s, optionsFor(ExpansionMode::kLegacy, 3));
  const std::vector<std::uint32_t> expected_voxels = {
      static_cast<std::uint32_t>(g.linearIndex(4, 3, 4)),
      static_cast<std::uint32_t>(g.linearIndex(5, 3, 4)),
      static_cast<std::uint32_t>(g.linearIndex(4, 4, 4)),
      static_cast<std::uint32_t>(g.linearIndex(5, 4, 4)),
      static_cast<std::uint32_t>(g.linearIndex(4, 5, 4))};
  EXPECT_EQ(r.voxels.toVector(), expected_voxels);
  EXPECT_EQ(r.box.lo, (Voxel{4, 3, 4}));
  EXPECT_EQ(r.box.hi, (Voxel{5, 5, 4}));
  ASSERT_EQ(r.rawConstraints(), 7);  // the chamfer first, then the six faces
  const Vec3 n = Vec3(1, 1, 0).normalized();
  EXPECT_NEAR((r.polytope_raw.A().row(0).transpose() - n).norm(), 0.0, 1e-12);
  const double offset = n.dot(Vec3(cornerCoord(g, 0, 5), cornerCoord(g, 1, 5), 0.0));
  EXPECT_NEAR(r.polytope_raw.b()[0], offset, 1e-12);
  // The box spans x in [4, 6], y in [3, 6] (voxel-corner units) and the chamfer is x + y <= 10:
  // the +y face keeps only the edge x = 4 (redundant), the +x face keeps y in [3, 4] (a facet).
  EXPECT_EQ(r.irredundantConstraints(), 6);
  EXPECT_GE(rowWithNormal(r.polytope, Vec3(1, 0, 0)), 0);
  EXPECT_LT(rowWithNormal(r.polytope, Vec3(0, 1, 0)), 0);
  EXPECT_EQ(countPenetrations(g, r), 0);
  EXPECT_TRUE(regionInsideOwnGrid(g, r));
  // The chamfer touches the occupied voxel in an edge: the exact test must not count it.
  EXPECT_FALSE(r.polytope.intersectsBoxInterior(voxelWorldBox(g, Voxel{5, 5, 4})));
}

TEST(ConvexGridRules, CornerPocketShapeAwareRejectsNewCornerInFirstCycle) {
  // Same map: in shape-aware mode rule S2 soft-rejects step 2 (a new corner during the first
  // six attempts), so the grid keeps its first two layers and no chamfer.
  OccupancyGrid g = emptyGrid(9);
  g.set(Voxel{5, 5, 4}, kOccupied);
  ExpansionStats stats;
  ConvexGridScratch scratch;
  const Region r =
      growRegion(g, Voxel{4, 4, 4}, optionsFor(ExpansionMode::kShapeAware, 3), scratch, &stats);
  EXPECT_EQ(r.voxels.size(), 4u);
  EXPECT_EQ(r.box.hi, (Voxel{5, 4, 4}));
  EXPECT_EQ(r.rawConstraints(), 6);
  EXPECT_EQ(stats[AttemptOutcome::kSoftFirstCycle], 1);
  EXPECT_EQ(stats[AttemptOutcome::kAccepted], 2);
}

TEST(ConvexGridRules, StaircaseWallGivesChamferThroughInnerCorners) {
  // Free iff (x - 10) + (y - 10) <= 2 (all z): a 45 degree staircase. Its inscribed plane goes
  // through the staircase's inner corners x + y = 23 (voxel-corner units). The legacy expansion
  // must find exactly that chamfer and stay safe.
  OccupancyGrid g = emptyGrid(21);
  for (int z = 0; z < 21; ++z) {
    for (int y = 0; y < 21; ++y) {
      for (int x = 0; x < 21; ++x) {
        if ((x - 10) + (y - 10) > 2) g.set(Voxel{x, y, z}, kOccupied);
      }
    }
  }
  for (ExpansionMode mode : {ExpansionMode::kLegacy, ExpansionMode::kShapeAware}) {
    SCOPED_TRACE(toString(mode));
    const Region r = growRegion(g, Voxel{10, 10, 10}, optionsFor(mode, 36));
    EXPECT_EQ(countPenetrations(g, r), 0);
    EXPECT_TRUE(regionInsideOwnGrid(g, r));
    const int row = rowWithNormal(r.polytope_raw, Vec3(1, 1, 0));
    ASSERT_GE(row, 0) << "no 45 degree chamfer";
    const Vec3 n = Vec3(1, 1, 0).normalized();
    const double offset = n.dot(Vec3(cornerCoord(g, 0, 23), cornerCoord(g, 1, 0), 0.0));
    EXPECT_NEAR(r.polytope_raw.b()[row], offset, 1e-12);
  }
}

TEST(ConvexGridRules, InvalidSeedsAndOptionsAreReportedWithTheValue) {
  OccupancyGrid g = emptyGrid(5);
  g.set(Voxel{1, 1, 1}, kOccupied);
  try {
    (void)growRegion(g, Voxel{1, 1, 1});
    FAIL() << "occupied seed accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(1, 1, 1) is occupied"), std::string::npos) << e.what();
  }
  try {
    (void)growRegion(g, Voxel{5, 0, 0});
    FAIL() << "outside seed accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the map"), std::string::npos) << e.what();
  }
  DecompositionOptions bad;
  bad.max_expansions = -1;
  try {
    bad.validate();
    FAIL() << "negative max_expansions accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_expansions: must be >= 0, got -1"),
              std::string::npos);
  }
  EXPECT_THROW(parseExpansionMode("fancy"), InputError);
}

}  // namespace
}  // namespace voxroad
