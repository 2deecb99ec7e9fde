// Corridors of planned paths: exactly the regions within k hops of the path (checked against a
// breadth-first search over the roadmap's edge list), exactly the roadmap edges among them,
// each path segment inside its corridor region, and the start and goal regions.
#include "voxroad/plan/region_corridor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "plan/plan_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

// Graph distance of every region from the nearest of `sources` (-1: not reached), from the
// edge list alone.
std::vector<int> bruteHops(const Roadmap& rm, const std::set<int>& sources) {
  std::vector<int> hop(rm.regionCount(), -1);
  for (const int s : sources)
    hop[static_cast<std::size_t>(s)] = 0;
  const std::vector<RegionEdgeRecord> edges = rm.edges();
  for (bool changed = true; changed;) {
    changed = false;
    for (const RegionEdgeRecord& e : edges) {
      const int hu = hop[e.u], hv = hop[e.v];
      if (hu >= 0 && (hv < 0 || hv > hu + 1)) {
        hop[e.v] = hu + 1;
        changed = true;
      }
      if (hv >= 0 && (hu < 0 || hu > hv + 1)) {
        hop[e.u] = hv + 1;
        changed = true;
      }
    }
  }
  return hop;
}

void expectCorridorOf(const Roadmap& rm, const PlanResult& r, int k) {
  const RegionCorridor c = corridorOfPlan(rm, r, k);
  // The corridor is of the path inside the regions.
  const std::vector<int>& regions = r.region_path_regions;
  const std::vector<Vec3>& points = r.region_path;
  std::set<int> path;
  for (const int id : regions)
    if (id >= 0) path.insert(id);
  const std::vector<int> hop = bruteHops(rm, path);
  std::vector<int> expected;
  for (std::size_t id = 0; id < hop.size(); ++id)
    if (hop[id] >= 0 && hop[id] <= k) expected.push_back(static_cast<int>(id));
  ASSERT_EQ(c.regions, expected) << "k = " << k;
  ASSERT_EQ(c.hops.size(), c.regions.size());
  for (std::size_t i = 0; i < c.regions.size(); ++i) {
    EXPECT_EQ(c.hops[i], hop[static_cast<std::size_t>(c.regions[i])]);
    EXPECT_EQ(c.localIndexOf(c.regions[i]), static_cast<int>(i));
  }
  std::vector<std::array<int, 2>> edges;
  for (const RegionEdgeRecord& e : rm.edges()) {
    const int u = c.localIndexOf(static_cast<int>(e.u));
    const int v = c.localIndexOf(static_cast<int>(e.v));
    if (u >= 0 && v >= 0) edges.push_back({u, v});
  }
  EXPECT_EQ(c.edges, edges);
  const std::vector<std::array<int, 2>> directed = c.directedEdges();
  ASSERT_EQ(directed.size(), 2 * edges.size());
  EXPECT_TRUE(std::is_sorted(directed.begin(), directed.end()));
  for (const auto& e : directed) {
    EXPECT_TRUE(std::binary_search(edges.begin(), edges.end(),
                                   std::array<int, 2>{std::min(e[0], e[1]), std::max(e[0], e[1])}));
  }
  // Each path segment lies in its region, which is in the corridor.
  for (std::size_t s = 0; s < regions.size(); ++s) {
    if (regions[s] < 0) continue;
    const int local = c.localIndexOf(regions[s]);
    ASSERT_GE(local, 0);
    const HPolytope& p = rm.region(regions[s]).polytope;
    EXPECT_TRUE(p.contains(points[s], 1e-7));
    EXPECT_TRUE(p.contains(points[s + 1], 1e-7));
  }
  // The ends: the path's own, or the joining segment's end in a region.
  const std::size_t w = points.size();
  EXPECT_EQ(c.start_m, points[regions.front() >= 0 ? 0 : 1]);
  EXPECT_EQ(c.goal_m, points[regions.back() >= 0 ? w - 1 : w - 2]);
  for (const auto& [ends, point] :
       {std::pair{&c.start_regions, c.start_m}, std::pair{&c.goal_regions, c.goal_m}}) {
    for (const int local : *ends)
      EXPECT_TRUE(
          rm.region(c.regions[static_cast<std::size_t>(local)]).polytope.contains(point, 1e-7));
  }
  const int first = regions.front() >= 0 ? regions.front() : regions[1];
  const int last = regions.back() >= 0 ? regions.back() : regions[regions.size() - 2];
  EXPECT_NE(std::find(c.start_regions.begin(), c.start_regions.end(), c.localIndexOf(first)),
            c.start_regions.end());
  EXPECT_NE(std::find(c.goal_regions.begin(), c.goal_regions.end(), c.localIndexOf(last)),
            c.goal_regions.end());
}

TEST(RegionCorridor, RegionsWithinKHopsAndTheirEdges) {
  int checked = 0;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const OccupancyGrid g = test::graphTestMap(seed, 16, 12, 8, 0.08);
    RoadmapStats stats;
    const Roadmap rm = buildRoadmap(g, RoadmapOptions{}, &stats);
    ASSERT_EQ(stats.status, RoadmapStatus::kOk);
    const RoadmapQuery query(rm);
    std::mt19937_64 rng(seed + 5);
    for (int i = 0; i < 12; ++i) {
      const PlanResult r =
          query.plan(test::randomFreeCentre(rm, rng), test::randomFreeCentre(rm, rng), {});
      if (r.status != PlanStatus::kSolved) continue;
      for (int k = 0; k <= 3; ++k)
        expectCorridorOf(rm, r, k);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

// The centres of the free voxels of `rm` that lie in no polytope, in voxel order.
std::vector<Vec3> uncoveredFreeCentres(const Roadmap& rm) {
  const OccupancyGrid occ = rm.occupancyGrid();
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < occ.size(); ++i) {
    if (occ.at(i) != kFree) continue;
    const Vec3 p = occ.centreOf(occ.voxelOfIndex(i));
    if (rm.locate(p).empty()) out.push_back(p);
  }
  return out;
}

// A start in no polytope, joined to a region by a segment: the corridor's start is that
// segment's end, which its start regions hold.
TEST(RegionCorridor, JoinedEndsConnectWhereTheSegmentEntersARegion) {
  int joined = 0;
  for (std::uint64_t seed = 0; seed < 4 && joined < 10; ++seed) {
    const Roadmap rm = buildRoadmap(test::graphTestMap(seed, 16, 12, 8, 0.08), RoadmapOptions{});
    const RoadmapQuery query(rm);
    std::mt19937_64 rng(seed + 3);
    for (const Vec3& p : uncoveredFreeCentres(rm)) {
      if (joined >= 10) break;
      const PlanResult r = query.plan(p, test::randomFreeCentre(rm, rng), {});
      if (r.status != PlanStatus::kSolved || r.region_path_regions.size() < 3) continue;
      ASSERT_EQ(r.region_path_regions.front(), -1);
      for (int k = 0; k <= 1; ++k)
        expectCorridorOf(rm, r, k);
      const RegionCorridor c = corridorOfPlan(rm, r, 0);
      EXPECT_FALSE(c.start_regions.empty());
      EXPECT_EQ(c.start_m, r.region_path[1]);
      ++joined;
    }
  }
  EXPECT_GE(joined, 10);
}

// An end on the point where the other end's joining segment enters its region: the empty
// segment in that region is kept, so the corridor has it (and holds the end).
TEST(RegionCorridor, AnEndOnTheOtherEndsJoiningPointKeepsItsRegion) {
  int checked = 0;
  for (std::uint64_t seed = 0; seed < 4 && checked < 8; ++seed) {
    const Roadmap rm = buildRoadmap(test::graphTestMap(seed, 16, 12, 8, 0.08), RoadmapOptions{});
    const RoadmapQuery query(rm);
    std::mt19937_64 rng(seed + 5);
    for (const Vec3& p : uncoveredFreeCentres(rm)) {
      if (checked >= 8) break;
      const PlanResult first = query.plan(p, test::randomFreeCentre(rm, rng), {});
      if (first.status != PlanStatus::kSolved) continue;
      const Vec3 joint = first.region_path[1];
      for (const bool reversed : {false, true}) {
        const PlanResult r = reversed ? query.plan(joint, p, {}) : query.plan(p, joint, {});
        ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
        const RegionCorridor c = corridorOfPlan(rm, r, 0);
        EXPECT_FALSE(c.regions.empty());
        EXPECT_FALSE((reversed ? c.start_regions : c.goal_regions).empty());
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 8);
}

TEST(RegionCorridor, GrowsWithHopsAndSkipsJoiningSegments) {
  const OccupancyGrid g = test::graphTestMap(7, 14, 10, 6, 0.1);
  const Roadmap rm = buildRoadmap(g, RoadmapOptions{});
  ASSERT_GT(rm.regionCount(), 3U);
  const RegionCorridor none = corridorAround(rm, {-1}, 2);
  EXPECT_TRUE(none.regions.empty());
  EXPECT_TRUE(none.edges.empty());
  std::vector<int> previous;
  for (int k = 0; k <= 4; ++k) {
    const RegionCorridor c = corridorAround(rm, {-1, 0, 0, -1}, k);
    EXPECT_TRUE(
        std::includes(c.regions.begin(), c.regions.end(), previous.begin(), previous.end()));
    EXPECT_EQ(c.regions.front(), 0);
    previous = c.regions;
  }
}

TEST(RegionCorridor, BadArguments) {
  const Roadmap rm = buildRoadmap(test::graphTestMap(1, 10, 8, 6, 0.05), RoadmapOptions{});
  test::expectInputErrorWith([&] { (void)corridorAround(rm, {0}, -1); },
                             "corridor hops: must be >= 0, got -1");
  test::expectInputErrorWith([&] { (void)corridorAround(rm, {1 << 20}, 1); },
                             "corridor: region 1048576 is not in the roadmap");
  PlanResult unsolved;
  unsolved.status = PlanStatus::kUnreachable;
  test::expectInputErrorWith([&] { (void)corridorOfPlan(rm, unsolved, 1); },
                             "corridor: the plan has no path (goal unreachable)");
}

}  // namespace
}  // namespace voxroad
