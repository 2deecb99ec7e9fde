// The roadmap builder's contract on small maps: full grid coverage, safe regions, exact edges
// (brute force), graph components equal to free-space components, determinism.
#include <gtest/gtest.h>

#include <set>
#include <utility>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "test_util.hpp"
#include "voxroad/cover/cover.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad {
namespace {

using EdgeSet = std::set<std::pair<int, int>>;

EdgeSet edgesOf(const RegionGraph& g) {
  EdgeSet out;
  for (auto [it, end] = boost::edges(g); it != end; ++it) {
    const int u = static_cast<int>(boost::source(*it, g));
    const int v = static_cast<int>(boost::target(*it, g));
    out.insert({std::min(u, v), std::max(u, v)});
  }
  return out;
}

// Free pockets separated by walls, joined only through 1-voxel holes, plus sealed cavities.
OccupancyGrid pocketMap() {
  OccupancyGrid g(24, 14, 10, 0.2, Vec3(0.5, -1.0, 0.0));
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 14; ++y) {
      g.set(Voxel{8, y, z}, kOccupied);   // wall with one hole: one component
      g.set(Voxel{16, y, z}, kOccupied);  // wall without hole: a second component
    }
  g.set(Voxel{8, 7, 5}, kFree);
  // A sealed 2 x 2 x 2 cavity inside a solid block on the right.
  for (int z = 2; z < 8; ++z)
    for (int y = 2; y < 8; ++y)
      for (int x = 18; x < 22; ++x)
        g.set(Voxel{x, y, z}, kOccupied);
  for (int z = 4; z < 6; ++z)
    for (int y = 4; y < 6; ++y)
      for (int x = 19; x < 21; ++x)
        g.set(Voxel{x, y, z}, kFree);
  // A thin diagonal passage of single voxels (face-connected staircase) in the left part.
  return g;
}

void expectContract(const OccupancyGrid& g, const Roadmap& rm, const RoadmapStats& s) {
  EXPECT_EQ(s.status, RoadmapStatus::kOk);
  ASSERT_TRUE(rm.cover().has_value()) << "the roadmap records its cover options";
  EXPECT_EQ(rm.cover()->decomposition.max_expansions, rm.decomposition().max_expansions);
  EXPECT_DOUBLE_EQ(s.grid_coverage, 1.0);
  const FreeComponents free = labelFreeComponents(g);
  EXPECT_EQ(s.free_components, free.count);
  EXPECT_EQ(s.graph_components, free.count);
  EXPECT_EQ(rm.componentCount(), free.count);
  // Brute force: edges are exactly the pairs of polytopes that intersect with interior or touch.
  EdgeSet brute;
  for (std::size_t a = 0; a < rm.regions().size(); ++a) {
    for (std::size_t b = a + 1; b < rm.regions().size(); ++b) {
      if (test::regionsJoined(rm.regions()[a], rm.regions()[b])) {
        brute.insert({static_cast<int>(a), static_cast<int>(b)});
      }
    }
  }
  EXPECT_EQ(edgesOf(rm.graph()), brute);
  for (auto [it, end] = boost::edges(rm.graph()); it != end; ++it) {
    const auto& e = rm.graph()[*it];
    const HPolytope& a = rm.regions()[boost::source(*it, rm.graph())].polytope;
    const HPolytope& b = rm.regions()[boost::target(*it, rm.graph())].polytope;
    EXPECT_TRUE(e.witness_m.allFinite());
    EXPECT_TRUE(a.contains(e.witness_m));
    EXPECT_TRUE(b.contains(e.witness_m));
    // A contact edge (radius 0) joins polytopes that touch without overlapping.
    EXPECT_EQ(e.isContact(), !a.intersects(b).has_value());
  }
  for (const Region& r : rm.regions())
    EXPECT_EQ(countPenetrations(g, r), 0);
  // Free voxels of one free component are in regions of one graph component, and vice versa.
  std::vector<int> graph_of_free(static_cast<std::size_t>(free.count), -1);
  for (std::size_t v = 0; v < g.size(); ++v) {
    if (g.at(v) != kFree) continue;
    const auto at = rm.index().regionsAt(v);
    ASSERT_FALSE(at.empty());
    int& seen = graph_of_free[static_cast<std::size_t>(free.label[v])];
    for (std::uint32_t r : at) {
      const int c = rm.componentOf(static_cast<int>(r));
      if (seen < 0) seen = c;
      EXPECT_EQ(seen, c) << "free component " << free.label[v] << " split in the graph";
    }
  }
  EXPECT_EQ(std::set<int>(graph_of_free.begin(), graph_of_free.end()).size(),
            static_cast<std::size_t>(free.count));
}

TEST(BuildRoadmap, PocketsAndOneVoxelHoleKeepTheConnectivityContract) {
  const OccupancyGrid g = pocketMap();
  RoadmapStats s;
  RoadmapOptions options;
  options.cover.threads = 1;
  const Roadmap rm = buildRoadmap(g, options, &s);
  EXPECT_EQ(labelFreeComponents(g).count, 3);
  expectContract(g, rm, s);
}

// Bridges get their edges like the cover's regions, contact edges included: a cover region
// side by side with a bridge on a face is joined to it (maps that still need a bridge with
// contact edges, found by a scan of the random test maps).
TEST(BuildRoadmap, BridgesGetTheirContactEdges) {
  struct Case {
    std::uint64_t seed;
    double fill;
    int tile_voxels;
  };
  int contacts_of_bridges = 0;
  for (const Case& c : {Case{5, 0.3, 0}, Case{13, 0.3, 6}, Case{35, 0.2, 6}}) {
    const OccupancyGrid g = test::graphTestMap(c.seed, 20, 16, 8, c.fill);
    RoadmapOptions options;
    options.cover.tile_voxels = c.tile_voxels;
    RoadmapStats s;
    const Roadmap rm = buildRoadmap(g, options, &s);
    ASSERT_GT(s.bridge_regions, 0) << "seed " << c.seed;
    EdgeSet brute;
    const std::size_t first_bridge = rm.regionCount() - static_cast<std::size_t>(s.bridge_regions);
    for (std::size_t a = 0; a < rm.regionCount(); ++a) {
      for (std::size_t b = a + 1; b < rm.regionCount(); ++b) {
        if (!test::regionsJoined(rm.regions()[a], rm.regions()[b])) continue;
        brute.insert({static_cast<int>(a), static_cast<int>(b)});
        if (b >= first_bridge && !rm.regions()[a].polytope.intersects(rm.regions()[b].polytope)) {
          ++contacts_of_bridges;
        }
      }
    }
    EXPECT_EQ(edgesOf(rm.graph()), brute) << "seed " << c.seed;
  }
  EXPECT_GT(contacts_of_bridges, 0) << "no bridge touched a region on a face";
}

TEST(BuildRoadmap, RandomMapsKeepTheConnectivityContract) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    const OccupancyGrid g = test::graphTestMap(seed, 20, 16, 12, 0.12 + 0.04 * seed);
    RoadmapStats s;
    RoadmapOptions options;
    options.cover.threads = 1;
    const Roadmap rm = buildRoadmap(g, options, &s);
    expectContract(g, rm, s);
  }
}

// The centre coverage against a voxel at a time: the free voxels whose centre some polytope of
// a grid holding the voxel contains, on 1 to 3 threads (it decides most voxels of a grid row by
// the ends of the row's interval inside the polytope); and the grid coverage of the same pass.
TEST(BuildRoadmap, CentreCoverageIsTheCentresInsideTheirGridsPolytopes) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    const OccupancyGrid g = test::graphTestMap(seed, 24, 16, 12, 0.08 + 0.04 * seed);
    RoadmapStats s;
    const Roadmap rm = buildRoadmap(g, RoadmapOptions{}, &s);
    std::vector<char> inside(g.size(), 0);
    for (const Region& r : rm.regions()) {
      for (const std::uint32_t v : r.voxels)
        inside[v] |= r.polytope.contains(g.frame().centreOf(g.voxelOfIndex(v))) ? 1 : 0;
    }
    std::size_t free = 0, covered = 0;
    for (std::size_t v = 0; v < g.size(); ++v) {
      if (g.at(v) != kFree) continue;
      ++free;
      covered += inside[v] ? 1 : 0;
    }
    ASSERT_LT(covered, free) << "no centre is cut off: the test would not see a wrong interval";
    const double expected = static_cast<double>(covered) / static_cast<double>(free);
    EXPECT_EQ(s.centre_coverage, expected);
    for (const int threads : {1, 2, 3})
      EXPECT_EQ(centreCoverage(g, rm.regions(), threads), expected) << threads << " threads";
    // The grid coverage, counted in the same pass: of every other region (so that some free
    // voxels are in no grid and a wrong count shows), against a voxel at a time.
    std::vector<Region> half;
    for (std::size_t i = 0; i < rm.regionCount(); i += 2)
      half.push_back(rm.regions()[i]);
    std::vector<char> in_half(g.size(), 0);
    for (const Region& r : half) {
      for (const std::uint32_t v : r.voxels)
        in_half[v] = 1;
    }
    std::size_t in_grid = 0;
    for (std::size_t v = 0; v < g.size(); ++v)
      in_grid += g.at(v) == kFree && in_half[v] ? 1 : 0;
    ASSERT_LT(in_grid, free) << "the half leaves free voxels out";
    EXPECT_EQ(s.grid_coverage, 1.0);
    for (const int threads : {1, 2, 3}) {
      EXPECT_EQ(gridCoverage(g, half, threads),
                static_cast<double>(in_grid) / static_cast<double>(free))
          << threads << " threads";
    }
    // Region by region, where no other polytope hides a centre counted wrongly.
    for (std::size_t i = 0; i < rm.regionCount(); ++i) {
      const Region& r = rm.regions()[i];
      std::size_t own = 0;
      for (const std::uint32_t v : r.voxels)
        own += r.polytope.contains(g.frame().centreOf(g.voxelOfIndex(v))) ? 1 : 0;
      ASSERT_EQ(centreCoverage(g, {r}, 1), static_cast<double>(own) / static_cast<double>(free))
          << "region " << i;
    }
  }
}

TEST(BuildRoadmap, RobotRadiusInflatesFirstAndThreadsDoNotChangeTheOutput) {
  const OccupancyGrid g = test::graphTestMap(9, 22, 18, 12, 0.04);
  RoadmapOptions one;
  one.robot = RobotBody::sphere(0.25);
  one.cover.threads = 1;
  RoadmapOptions two = one;
  two.cover.threads = 2;
  two.graph.threads = 2;
  RoadmapStats s1, s2;
  const Roadmap a = buildRoadmap(g, one, &s1);
  const Roadmap b = buildRoadmap(g, two, &s2);
  ASSERT_EQ(a.regions().size(), b.regions().size());
  for (std::size_t i = 0; i < a.regions().size(); ++i) {
    EXPECT_EQ(a.regions()[i].voxels, b.regions()[i].voxels);
    EXPECT_EQ(a.regions()[i].polytope.b(), b.regions()[i].polytope.b());
  }
  EXPECT_EQ(edgesOf(a.graph()), edgesOf(b.graph()));
  EXPECT_EQ(a.map().robot, RobotBody::sphere(0.25));
  // Inflation made more voxels occupied than the input had.
  std::size_t occupied = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    occupied += a.isOccupied(i) ? 1 : 0;
  EXPECT_GT(occupied, g.countOccupied());
}

// A map handed over to the build (moved for a point robot, freed after inflating for a sphere)
// gives the file of the same map lent to it, and is left empty.
TEST(BuildRoadmap, AMapGivenUpBuildsTheSameFile) {
  const auto dir = test::tempDir();
  const OccupancyGrid g = test::graphTestMap(4, 20, 16, 10, 0.05);
  for (const RobotBody& robot : {RobotBody{}, RobotBody::sphere(0.2)}) {
    RoadmapOptions options;
    options.robot = robot;
    OccupancyGrid given = g;
    const Roadmap lent_to = buildRoadmap(g, options);
    const Roadmap from_given = buildRoadmap(std::move(given), options);
    EXPECT_EQ(given.size(), 0u);
    const auto a = dir / "lent.vrm", b = dir / "given.vrm";
    saveRoadmap(lent_to, a.string());
    saveRoadmap(from_given, b.string());
    EXPECT_EQ(test::readBytes(a), test::readBytes(b)) << "point robot: " << robot.isPoint();
  }
}

// The roadmap keeps the cover's regions, reordered along a Z-order curve of their boxes:
// consecutive ids are much closer in space than in the cover's selection order.
TEST(BuildRoadmap, RegionsAreTheCoversInSpatialOrder) {
  const OccupancyGrid g = test::graphTestMap(3, 40, 30, 12, 0.06);
  RoadmapOptions options;
  options.cover.threads = 1;
  RoadmapStats s;
  const Roadmap rm = buildRoadmap(g, options, &s);
  const std::vector<Region> cover = coverFreeSpace(g, options.cover);
  ASSERT_GT(cover.size(), 50u);
  ASSERT_EQ(static_cast<std::size_t>(s.cover.regions), cover.size());
  std::multiset<std::vector<std::uint32_t>> from_cover, in_roadmap;
  for (std::size_t i = 0; i < cover.size(); ++i) {
    from_cover.insert(cover[i].voxels.toVector());
    in_roadmap.insert(rm.regions()[i].voxels.toVector());
  }
  EXPECT_EQ(in_roadmap, from_cover);
  const auto meanStep = [](const std::vector<Region>& regions, std::size_t n) {
    double sum = 0.0;
    for (std::size_t i = 1; i < n; ++i) {
      const VoxelBox& a = regions[i - 1].box;
      const VoxelBox& b = regions[i].box;
      sum += Vec3(a.lo.x + a.hi.x - b.lo.x - b.hi.x, a.lo.y + a.hi.y - b.lo.y - b.hi.y,
                  a.lo.z + a.hi.z - b.lo.z - b.hi.z)
                 .norm();
    }
    return sum / static_cast<double>(n - 1);
  };
  EXPECT_LT(meanStep(rm.regions(), cover.size()), 0.5 * meanStep(cover, cover.size()));
}

TEST(BuildRoadmap, InvalidOptionsNameTheField) {
  RoadmapOptions o;
  o.robot.shape = RobotShape::kSphere;
  o.robot.radius_m = -1.0;
  try {
    o.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("RobotBody.radius_m"), std::string::npos);
  }
}

// Free components below min_free_component_m3 become occupied before the cover; the rest of
// the roadmap is what the map without them gives.
TEST(BuildRoadmap, SmallFreeComponentsCanBeDropped) {
  // A 10 x 8 x 6 room of 0.1 m voxels with a closed wall at x = 6; behind it a 1-voxel pocket
  // (x = 8, sealed) and a 2 x 2 x 2 pocket: three free components.
  OccupancyGrid g(10, 8, 6, 0.1);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Voxel v = g.voxelOfIndex(i);
    if (v.x >= 6) g.set(i, kOccupied);
  }
  g.set(Voxel{8, 1, 1}, kFree);
  for (const Voxel& v : {Voxel{7, 4, 2}, Voxel{8, 4, 2}, Voxel{7, 5, 2}, Voxel{8, 5, 2},
                         Voxel{7, 4, 3}, Voxel{8, 4, 3}, Voxel{7, 5, 3}, Voxel{8, 5, 3}})
    g.set(v, kFree);
  RoadmapStats kept;
  const Roadmap all = buildRoadmap(g, RoadmapOptions{}, &kept);
  EXPECT_EQ(kept.free_components, 3);
  EXPECT_EQ(kept.dropped_free_components, 0);

  RoadmapOptions o;
  o.min_free_component_m3 = 0.005;  // 8 voxels of 0.001 m^3 stay, 1 goes
  RoadmapStats dropped;
  const Roadmap rm = buildRoadmap(g, o, &dropped);
  EXPECT_EQ(dropped.status, RoadmapStatus::kOk);
  EXPECT_EQ(dropped.free_components, 2);
  EXPECT_EQ(dropped.dropped_free_components, 1);
  EXPECT_EQ(dropped.dropped_free_voxels, 1);
  EXPECT_TRUE(rm.isOccupied(g.linearIndex(Voxel{8, 1, 1})));
  EXPECT_TRUE(rm.locate(g.centreOf(Voxel{8, 1, 1})).empty());
  EXPECT_FALSE(rm.locate(g.centreOf(Voxel{7, 4, 2})).empty());
  // The same roadmap as for the map with the pocket filled in.
  OccupancyGrid filled = g;
  filled.set(Voxel{8, 1, 1}, kOccupied);
  const Roadmap expected = buildRoadmap(filled, RoadmapOptions{});
  ASSERT_EQ(rm.regionCount(), expected.regionCount());
  for (std::size_t r = 0; r < rm.regionCount(); ++r)
    EXPECT_EQ(rm.regions()[r].voxels, expected.regions()[r].voxels);

  o.min_free_component_m3 = -1.0;
  test::expectInputErrorWith([&] { o.validate(); }, "RoadmapOptions.min_free_component_m3");
  RoadmapOptions area;
  area.min_free_component_m2 = 0.01;
  test::expectInputErrorWith([&] { (void)buildRoadmap(g, area); },
                             "min_free_component_m2 is for 2D maps");
}

// On a 2D map the size of a free component is its area.
TEST(BuildRoadmap, SmallFreeComponentsOfA2DMapAreMeasuredByArea) {
  OccupancyGrid plan(10, 8, 1, 0.1);
  for (int y = 0; y < 8; ++y)
    for (int x = 6; x < 10; ++x)
      plan.set(Voxel{x, y, 0}, kOccupied);
  plan.set(Voxel{8, 1, 0}, kFree);  // one cell, 0.01 m^2
  for (const Voxel& v : {Voxel{7, 4, 0}, Voxel{8, 4, 0}, Voxel{7, 5, 0}, Voxel{8, 5, 0}})
    plan.set(v, kFree);  // four cells, 0.04 m^2
  plan.markPlanar();
  RoadmapOptions o;
  o.min_free_component_m2 = 0.02;
  RoadmapStats stats;
  const Roadmap rm = buildRoadmap(plan, o, &stats);
  EXPECT_EQ(stats.dropped_free_components, 1);
  EXPECT_EQ(stats.dropped_free_voxels, 1);
  EXPECT_EQ(stats.free_components, 2);
  EXPECT_TRUE(rm.isOccupied(plan.linearIndex(Voxel{8, 1, 0})));
  RoadmapOptions volume;
  volume.min_free_component_m3 = 0.001;
  test::expectInputErrorWith([&] { (void)buildRoadmap(plan, volume); },
                             "min_free_component_m3 is for 3D maps");
}

}  // namespace
}  // namespace voxroad
