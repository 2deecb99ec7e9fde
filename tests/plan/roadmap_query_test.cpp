// Roadmap queries: validity of every path (exact and sampled re-checks), waypoints in their
// regions, refinement never longer than the witness path and within tolerance of a brute-force
// optimum, and the failure statuses.
#include "voxroad/plan/roadmap_query.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "plan/plan_test_util.hpp"
#include "plan/refinement.hpp"
#include "test_util.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad {
namespace {

Roadmap buildOn(const OccupancyGrid& g, double robot_radius_m = 0.0) {
  RoadmapOptions options;
  options.robot = RobotBody::sphere(robot_radius_m);
  RoadmapStats stats;
  Roadmap rm = buildRoadmap(g, options, &stats);
  EXPECT_EQ(stats.status, RoadmapStatus::kOk);
  return rm;
}

// Two rooms joined through a window in a wall, plus a third room sealed off by a second wall.
OccupancyGrid roomsMap() {
  OccupancyGrid g(30, 12, 8, 0.25, Vec3(-2.0, 1.0, 0.5));
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 12; ++y) {
      g.set(Voxel{10, y, z}, kOccupied);
      g.set(Voxel{20, y, z}, kOccupied);
    }
  for (int z = 3; z < 5; ++z)
    for (int y = 8; y < 10; ++y)
      g.set(Voxel{10, y, z}, kFree);
  // A pillar in the first room.
  for (int z = 0; z < 8; ++z)
    for (int y = 3; y < 6; ++y)
      for (int x = 4; x < 6; ++x)
        g.set(Voxel{x, y, z}, kOccupied);
  return g;
}

void expectValidPath(const Roadmap& rm, const PlanResult& r, const Vec3& start, const Vec3& goal) {
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  ASSERT_GE(r.waypoints.size(), 2U);
  ASSERT_EQ(r.regions.size() + 1, r.waypoints.size());
  EXPECT_EQ(r.waypoints.front(), start);
  EXPECT_EQ(r.waypoints.back(), goal);
  for (std::size_t k = 0; k + 1 < r.waypoints.size(); ++k) {
    if (r.regions[k] < 0) continue;
    const HPolytope& p = rm.regions()[static_cast<std::size_t>(r.regions[k])].polytope;
    EXPECT_TRUE(p.contains(r.waypoints[k])) << k;
    EXPECT_TRUE(p.contains(r.waypoints[k + 1])) << k;
  }
  test::expectPathFree(rm, r.waypoints);
  double length = 0.0;
  for (std::size_t k = 0; k + 1 < r.waypoints.size(); ++k)
    length += (r.waypoints[k + 1] - r.waypoints[k]).norm();
  EXPECT_NEAR(length, r.length_m, 1e-9);
  EXPECT_LE(r.length_m, r.unrefined_length_m + 1e-12);
  EXPECT_GE(r.length_m, (goal - start).norm() - 1e-12);
  for (std::size_t k = 0; k + 1 < r.waypoints.size() && start != goal; ++k)
    EXPECT_GT((r.waypoints[k + 1] - r.waypoints[k]).norm(), 1e-9) << "repeated waypoint " << k;
  // The path inside the regions: every segment in its region but a joining one (-1 at an end).
  const std::vector<Vec3>& w = r.region_path;
  ASSERT_GE(w.size(), 2U);
  ASSERT_EQ(r.region_path_regions.size() + 1, w.size());
  EXPECT_EQ(w.front(), start);
  EXPECT_EQ(w.back(), goal);
  double region_length = 0.0;
  for (std::size_t k = 0; k + 1 < w.size(); ++k) {
    region_length += (w[k + 1] - w[k]).norm();
    const int id = r.region_path_regions[k];
    if (id < 0) {
      EXPECT_TRUE(k == 0 || k + 2 == w.size()) << "segment " << k << " in no region";
      continue;
    }
    const HPolytope& p = rm.regions()[static_cast<std::size_t>(id)].polytope;
    EXPECT_TRUE(p.contains(w[k]) && p.contains(w[k + 1])) << k;
  }
  test::expectPathFree(rm, w);
  EXPECT_NEAR(region_length, r.region_path_length_m, 1e-9);
  EXPECT_LE(r.length_m, r.region_path_length_m + 1e-12);
  EXPECT_LE(r.region_path_length_m, r.unrefined_length_m + 1e-12);
}

TEST(RoadmapQuery, PathsAreValidAndRefined) {
  const Roadmap rm = buildOn(roomsMap());
  const RoadmapQuery query(rm);
  const Vec3 start(-1.5, 2.5, 1.0);  // room 1, behind the pillar
  const Vec3 goal(3.0, 2.0, 2.0);    // room 2
  const PlanResult r = query.plan(start, goal, PlannerOptions{});
  expectValidPath(rm, r, start, goal);
  EXPECT_LT(r.length_m, r.unrefined_length_m);  // the witness path is not the shortest here
  // The path passes the window (x in [0.5, 0.75], y in [3, 3.5], z in [1.25, 1.75]).
  bool through_window = false;
  for (const Vec3& p : r.waypoints)
    through_window |= p.x() >= 0.5 - 1e-9 && p.x() <= 0.75 + 1e-9 && p.y() >= 3.0 - 1e-9 &&
                      p.y() <= 3.5 + 1e-9 && p.z() >= 1.25 - 1e-9 && p.z() <= 1.75 + 1e-9;
  EXPECT_TRUE(through_window);
}

TEST(RoadmapQuery, RandomQueriesOnRandomMaps) {
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const OccupancyGrid g = test::graphTestMap(seed, 16, 12, 8, 0.08);
    const Roadmap rm = buildOn(g);
    const RoadmapQuery query(rm);
    std::mt19937_64 rng(seed + 11);
    int solved = 0;
    int unreachable = 0;
    for (int i = 0; i < 40; ++i) {
      const Vec3 a = test::randomFreeCentre(rm, rng);
      const Vec3 b = test::randomFreeCentre(rm, rng);
      PlannerOptions options;
      options.exact_transition_search = i % 3 == 1;
      options.choose_direction = i % 3 != 2;
      const PlanResult r = query.plan(a, b, options);
      if (r.status == PlanStatus::kUnreachable) {
        ++unreachable;
        // Proof from the components: no region of a shares a component with one of b.
        for (const int ra : rm.locate(a))
          for (const int rb : rm.locate(b))
            EXPECT_NE(rm.componentOf(ra), rm.componentOf(rb));
        continue;
      }
      expectValidPath(rm, r, a, b);
      ++solved;
    }
    EXPECT_GT(solved, 20) << "seed " << seed << ", unreachable " << unreachable;
  }
}

// The straightening keeps the path in the regions as region_path (the path of straighten =
// false), drops some of its waypoints and nothing else, and never makes it longer; a free
// start -> goal segment is the whole path. Every segment is free (expectValidPath).
TEST(RoadmapQuery, StraighteningDropsWaypointsWhereTheExactCheckAllows) {
  int shortened = 0;
  int straight = 0;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const Roadmap rm = buildOn(test::graphTestMap(seed, 16, 12, 8, 0.08));
    const RoadmapQuery query(rm);
    const SegmentChecker checker(rm);
    std::mt19937_64 rng(seed + 17);
    for (int i = 0; i < 40; ++i) {
      const Vec3 a = test::randomFreeCentre(rm, rng);
      const Vec3 b = test::randomFreeCentre(rm, rng);
      PlannerOptions in_regions;
      in_regions.straighten = false;
      const PlanResult inside = query.plan(a, b, in_regions);
      const PlanResult r = query.plan(a, b, PlannerOptions{});
      ASSERT_EQ(r.status, inside.status);
      if (r.status != PlanStatus::kSolved) continue;
      expectValidPath(rm, r, a, b);
      EXPECT_EQ(r.region_path, inside.waypoints);
      EXPECT_EQ(r.region_path_regions, inside.regions);
      EXPECT_EQ(inside.region_path, inside.waypoints);
      EXPECT_EQ(inside.length_m, inside.region_path_length_m);
      EXPECT_LE(r.length_m, inside.length_m + 1e-12);
      // A subsequence of the path in the regions.
      std::size_t k = 0;
      for (const Vec3& p : r.waypoints) {
        while (k < inside.waypoints.size() && inside.waypoints[k] != p)
          ++k;
        ASSERT_LT(k, inside.waypoints.size()) << "a waypoint not of the path in the regions";
      }
      if (checker.segmentIsFree(a, b)) {
        EXPECT_EQ(r.waypoints.size(), 2U);
        EXPECT_NEAR(r.length_m, (b - a).norm(), 1e-12);
        straight += inside.waypoints.size() > 2 ? 1 : 0;
      }
      shortened += r.length_m < inside.length_m - 1e-9 ? 1 : 0;
    }
  }
  EXPECT_GT(shortened, 10);
  EXPECT_GT(straight, 0);
}

// An extruded floor plan (floor and ceiling occupied) with pillars of random heights, a beam at
// x in [2, 2.25] m, y < 3 m, z in [0.75, 1.75] m (a way under it, over it or round its end) and a
// wall whose only opening is a window at z in [1.5, 2.0] m: 0.25 m voxels.
OccupancyGrid extrudedMap() {
  OccupancyGrid g(32, 16, 10, 0.25);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      g.set(Voxel{x, y, 0}, kOccupied);
      g.set(Voxel{x, y, 9}, kOccupied);
    }
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> px(1, 14), py(1, 14), pz(2, 8);
  for (int k = 0; k < 12; ++k) {
    const int x = px(rng), y = py(rng), top = pz(rng);
    for (int z = 1; z < top; ++z)
      g.set(Voxel{x, y, z}, kOccupied);
  }
  for (int z = 3; z < 7; ++z)
    for (int y = 0; y < 12; ++y)
      g.set(Voxel{8, y, z}, kOccupied);
  for (int z = 1; z < 9; ++z)
    for (int y = 0; y < 16; ++y)
      if (!(z >= 6 && z < 8 && y >= 6 && y < 10)) g.set(Voxel{16, y, z}, kOccupied);
  return g;
}

// With a height band every waypoint stays in it and the paths stay valid (without it, some go
// under or over the beam); an end outside the band, a band below the only opening and bad
// bands are reported.
TEST(RoadmapQuery, HeightBandKeepsPathsInIt) {
  const Roadmap rm = buildOn(extrudedMap());
  const RoadmapQuery free_query(rm);
  QueryEngineOptions band_options;
  band_options.height_band_m = std::array<double, 2>{1.0, 1.25};
  const RoadmapQuery band_query(rm, band_options);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(0.1, 3.9), y(0.1, 3.9);
  int solved = 0;
  int left_band = 0;
  int not_covered = 0;
  for (int i = 0; i < 40; ++i) {
    const Vec3 a(x(rng), y(rng), 1.125);
    const Vec3 b(x(rng), y(rng), 1.125);
    if (!band_query.checker().pointIsFree(a) || !band_query.checker().pointIsFree(b)) continue;
    const PlanResult r = band_query.plan(a, b, {});
    const PlanResult unbanded = free_query.plan(a, b, {});
    ASSERT_EQ(unbanded.status, PlanStatus::kSolved) << unbanded.message;
    if (r.status != PlanStatus::kSolved) {
      // All points lie west of the wall: only an end that joins no region inside the band.
      EXPECT_TRUE(r.status == PlanStatus::kStartNotCovered ||
                  r.status == PlanStatus::kGoalNotCovered)
          << r.message;
      ++not_covered;
      continue;
    }
    ++solved;
    expectValidPath(rm, r, a, b);
    for (const Vec3& w : r.waypoints) {
      EXPECT_GE(w.z(), 1.0 - 1e-9);
      EXPECT_LE(w.z(), 1.25 + 1e-9);
    }
    for (const Vec3& w : r.region_path)
      EXPECT_TRUE(w.z() >= 1.0 - 1e-9 && w.z() <= 1.25 + 1e-9) << w.transpose();
    for (const Vec3& w : unbanded.waypoints)
      left_band += w.z() < 1.0 - 1e-9 || w.z() > 1.25 + 1e-9 ? 1 : 0;
  }
  EXPECT_GT(solved, 15);
  EXPECT_LE(not_covered, 2);
  EXPECT_GT(left_band, 0) << "without the band some paths leave it";
  // A free point of the band in no region joins a region inside the band (its join without the
  // band leaves it: z 1.2506).
  const Vec3 uncovered(0.673, 0.828, 1.125);
  ASSERT_TRUE(rm.locate(uncovered).empty());
  const PlanResult joined = band_query.plan(uncovered, Vec3(3.0, 3.0, 1.125), {});
  ASSERT_EQ(joined.status, PlanStatus::kSolved) << joined.message;
  for (const Vec3& w : joined.waypoints)
    EXPECT_TRUE(w.z() >= 1.0 - 1e-9 && w.z() <= 1.25 + 1e-9) << w.transpose();

  // Across the wall: through the window above the band only.
  const Vec3 west(1.0, 2.0, 1.125), east(7.0, 2.0, 1.125);
  ASSERT_EQ(free_query.plan(west, east, {}).status, PlanStatus::kSolved);
  const PlanResult blocked = band_query.plan(west, east, {});
  EXPECT_EQ(blocked.status, PlanStatus::kUnreachable);
  EXPECT_NE(blocked.message.find("inside the height band z in [1, 1.25] m"), std::string::npos)
      << blocked.message;
  const PlanResult high = band_query.plan(Vec3(1.0, 2.0, 1.75), east, {});
  EXPECT_EQ(high.status, PlanStatus::kStartNotCovered);
  EXPECT_EQ(high.message, "start is outside the height band z in [1, 1.25] m");
  EXPECT_EQ(endFailureMessage(rm, high, Vec3(1.0, 2.0, 1.75), east),
            "start (1, 2, 1.75) is outside the height band z in [1, 1.25] m");

  const auto bandError = [&](double lo, double hi, const std::string& fragment) {
    QueryEngineOptions o;
    o.height_band_m = std::array<double, 2>{lo, hi};
    test::expectInputErrorWith([&] { const RoadmapQuery q(rm, o); }, fragment);
  };
  bandError(1.5, 1.0, "expected finite z_lo < z_hi, got [1.5, 1]");
  bandError(std::nan(""), 1.0, "expected finite z_lo < z_hi");
  bandError(3.0, 4.0, "misses the map's z range [0, 2.5] m");
  OccupancyGrid plane = test::graphTestMap(2, 20, 20, 1, 0.1);
  plane.markPlanar();
  const Roadmap flat = buildOn(plane);
  QueryEngineOptions o;
  o.height_band_m = std::array<double, 2>{0.0, 0.5};
  test::expectInputErrorWith([&] { const RoadmapQuery q(flat, o); }, "the roadmap is 2D");
}

// On a 2D roadmap every waypoint lies at the layer's height, and a start or goal elsewhere in
// the layer is taken there.
TEST(RoadmapQuery, PathsOfA2DRoadmapStayOnItsLayer) {
  OccupancyGrid plan = test::graphTestMap(2, 40, 30, 1, 0.12);
  plan.markPlanar();
  const Roadmap rm = buildOn(plan);
  ASSERT_TRUE(rm.isPlanar());
  const RoadmapQuery query(rm);
  std::mt19937_64 rng(17);
  const double z = rm.frame().planeZM();
  int solved = 0;
  for (int i = 0; i < 40; ++i) {
    const Vec3 a = test::randomFreeCentre(rm, rng);
    const Vec3 b = test::randomFreeCentre(rm, rng);
    const PlanResult r = query.plan(a, b, PlannerOptions{});
    if (r.status == PlanStatus::kUnreachable) continue;
    expectValidPath(rm, r, a, b);
    for (const Vec3& w : r.waypoints)
      EXPECT_EQ(w.z(), z);
    const double quarter = 0.25 * rm.frame().resolutionM();
    const PlanResult off = query.plan(a + Vec3(0, 0, quarter), b - Vec3(0, 0, quarter), {});
    ASSERT_EQ(off.status, PlanStatus::kSolved);
    EXPECT_EQ(off.waypoints, r.waypoints);
    ++solved;
  }
  EXPECT_GT(solved, 20);
}

// The engine keeps its search arrays between queries: a query must not depend on the ones
// before it, nor on queries running at the same time on other threads.
TEST(RoadmapQuery, ReusedAndConcurrentQueriesMatchFreshOnes) {
  const Roadmap rm = buildOn(test::graphTestMap(4, 18, 12, 8, 0.1));
  std::mt19937_64 rng(5);
  std::vector<std::pair<Vec3, Vec3>> pairs;
  for (int i = 0; i < 24; ++i)
    pairs.emplace_back(test::randomFreeCentre(rm, rng), test::randomFreeCentre(rm, rng));
  std::vector<PlanResult> fresh;
  for (const auto& [a, b] : pairs)
    fresh.push_back(RoadmapQuery(rm).plan(a, b, PlannerOptions{}));
  const RoadmapQuery shared(rm);
  std::vector<PlanResult> reused(pairs.size()), threaded(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    // Before each one, a query told to stop at its first poll leaves its state behind.
    int polls = 0;
    (void)shared.plan(pairs[(i + 7) % pairs.size()].first, pairs[(i + 7) % pairs.size()].second,
                      PlannerOptions{}, [&] { return ++polls > 0; });
    reused[i] = shared.plan(pairs[i].first, pairs[i].second, PlannerOptions{});
  }
  {
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < 3; ++t) {
      threads.emplace_back([&, t] {
        for (std::size_t i = t; i < pairs.size(); i += 3)
          threaded[i] = shared.plan(pairs[i].first, pairs[i].second, PlannerOptions{});
      });
    }
    for (std::thread& thread : threads)
      thread.join();
  }
  int solved = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    SCOPED_TRACE(testing::Message() << "pair " << i);
    EXPECT_EQ(reused[i].status, fresh[i].status);
    EXPECT_EQ(threaded[i].status, fresh[i].status);
    EXPECT_EQ(reused[i].waypoints, fresh[i].waypoints);
    EXPECT_EQ(threaded[i].waypoints, fresh[i].waypoints);
    EXPECT_EQ(threaded[i].regions, fresh[i].regions);
    solved += fresh[i].status == PlanStatus::kSolved ? 1 : 0;
  }
  EXPECT_GT(solved, 12);
}

TEST(RoadmapQuery, SearchRunsFromTheObstructedEnd) {
  // The goal sits in a cup whose wall faces the start and whose opening faces away. From the
  // start the search would flood the open space in front of the wall; from the goal it leaves
  // the cup and runs in the open. Both directions give valid paths of similar length.
  OccupancyGrid g(48, 28, 4, 0.5, Vec3(0.0, 0.0, 0.0));
  for (int z = 0; z < 4; ++z) {
    for (int y = 6; y <= 21; ++y)
      g.set(Voxel{34, y, z}, kOccupied);
    for (int x = 34; x <= 42; ++x) {
      g.set(Voxel{x, 6, z}, kOccupied);
      g.set(Voxel{x, 21, z}, kOccupied);
    }
  }
  const Roadmap rm = buildOn(g);
  const RoadmapQuery query(rm);
  const Vec3 start(1.25, 7.25, 1.0);
  const Vec3 goal(18.75, 6.75, 1.0);
  PlannerOptions forward_only;
  forward_only.choose_direction = false;
  const PlanResult fwd = query.plan(start, goal, forward_only);
  const PlanResult chosen = query.plan(start, goal, PlannerOptions{});
  expectValidPath(rm, fwd, start, goal);
  expectValidPath(rm, chosen, start, goal);
  EXPECT_LT(chosen.search_expansions, fwd.search_expansions);
  EXPECT_NEAR(chosen.length_m, fwd.length_m, 0.02 * fwd.length_m);
  // From the goal's side the roles swap: the search already runs from the cup.
  const PlanResult back = query.plan(goal, start, forward_only);
  expectValidPath(rm, back, goal, start);
  EXPECT_LE(back.search_expansions, fwd.search_expansions);
}

TEST(RoadmapQuery, VisiblePairsGetTheStraightSegment) {
  // When the straight segment lies in the union of the regions the query returns it (the walk
  // along it through the regions), so its length is the distance, without a search.
  int visible = 0;
  int straight = 0;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const Roadmap rm = buildOn(test::graphTestMap(seed, 16, 12, 8, 0.05));
    const RoadmapQuery query(rm);
    std::mt19937_64 rng(seed + 29);
    for (int i = 0; i < 200; ++i) {
      const Vec3 a = test::randomFreeCentre(rm, rng);
      const Vec3 b = test::randomFreeCentre(rm, rng);
      if (rm.locate(a).empty() || rm.locate(b).empty() || !query.checker().segmentIsFree(a, b))
        continue;
      const PlanResult r = query.plan(a, b, PlannerOptions{});
      expectValidPath(rm, r, a, b);
      ++visible;
      straight += r.length_m <= (b - a).norm() + 1e-9 ? 1 : 0;
    }
  }
  ASSERT_GT(visible, 50);
  // Measured: 316 / 354 (the others cross a chamfered corner outside every polytope); without
  // the walk, search and refinement found the straight segment on 172 / 354.
  EXPECT_GE(straight, static_cast<int>(0.85 * visible)) << straight << "/" << visible;
}

TEST(RoadmapQuery, UnreachableAndBadEnds) {
  const Roadmap rm = buildOn(roomsMap());
  const PlannerOptions o;
  const Vec3 room1(-1.5, 2.5, 1.0);
  const Vec3 sealed(4.5, 2.0, 1.0);  // x voxel 26, behind the second wall
  EXPECT_EQ(planPath(rm, room1, sealed, o).status, PlanStatus::kUnreachable);
  EXPECT_EQ(planPath(rm, sealed, room1, o).status, PlanStatus::kUnreachable);
  EXPECT_EQ(planPath(rm, Vec3(-2.5, 2.0, 1.0), room1, o).status, PlanStatus::kStartOutside);
  EXPECT_EQ(planPath(rm, room1, Vec3(0.0, 2.0, 99.0), o).status, PlanStatus::kGoalOutside);
  const Vec3 wall(0.625, 2.0, 1.0);  // x voxel 10: the wall
  EXPECT_EQ(planPath(rm, wall, room1, o).status, PlanStatus::kStartOccupied);
  EXPECT_EQ(planPath(rm, room1, wall, o).status, PlanStatus::kGoalOccupied);
  const Vec3 pillar(-0.75, 2.0, 1.0);  // x voxel 5, y voxel 4
  EXPECT_EQ(planPath(rm, room1, pillar, o).status, PlanStatus::kGoalOccupied);
  // Same region: a straight segment.
  const PlanResult same = planPath(rm, room1, room1 + Vec3(0.1, 0.0, 0.0), o);
  expectValidPath(rm, same, room1, room1 + Vec3(0.1, 0.0, 0.0));
  EXPECT_NEAR(same.length_m, 0.1, 1e-12);
  PlannerOptions bad;
  bad.time_limit_s = 0.0;
  EXPECT_THROW(planPath(rm, room1, room1, bad), InputError);
  bad = PlannerOptions{};
  bad.refine_tolerance_m = -1.0;
  EXPECT_THROW(bad.validate(), InputError);
  bad = PlannerOptions{};
  bad.alternatives = -1;
  EXPECT_THROW(bad.validate(), InputError);
  bad = PlannerOptions{};
  bad.heuristic_weight = 0.9;
  test::expectInputErrorWith([&] { bad.validate(); },
                             "heuristic_weight: expected a finite value >= 1, got 0.9");
  bad = PlannerOptions{};
  bad.short_search_expansions = -1;
  test::expectInputErrorWith([&] { bad.validate(); },
                             "short_search_expansions: expected >= 0, got -1");
}

// A short first search also tries the other direction: with no bound on "short", every query
// is the query with one alternative; with 0, the query without any; the default does one or the
// other by the first search's expansions.
TEST(RoadmapQuery, ShortSearchesTryTheOtherDirection) {
  const OccupancyGrid map = test::graphTestMap(5, 24, 16, 8, 0.1);
  const Roadmap rm = buildOn(map);
  const RoadmapQuery query(rm);
  PlannerOptions always, never, one;
  always.short_search_expansions = 1 << 30;
  never.short_search_expansions = 0;
  one.alternatives = 1;
  one.short_search_expansions = 0;
  std::mt19937_64 rng(23);
  int differ = 0, compared = 0;
  for (int i = 0; i < 40; ++i) {
    const Vec3 a = test::randomFreeCentre(rm, rng);
    const Vec3 b = test::randomFreeCentre(rm, rng);
    const PlanResult r_always = query.plan(a, b, always);
    const PlanResult r_one = query.plan(a, b, one);
    const PlanResult r_never = query.plan(a, b, never);
    const PlanResult r_default = query.plan(a, b, PlannerOptions{});
    ASSERT_EQ(r_always.status, r_one.status);
    if (r_always.status != PlanStatus::kSolved) continue;
    ++compared;
    EXPECT_EQ(r_always.waypoints, r_one.waypoints) << "query " << i;
    // The better sequence in the regions (the straightening of either may then differ).
    EXPECT_LE(r_always.region_path_length_m, r_never.region_path_length_m + 1e-12) << "query " << i;
    differ += r_always.waypoints != r_never.waypoints ? 1 : 0;
    const bool short_search = r_never.search_expansions <= PlannerOptions{}.short_search_expansions;
    EXPECT_EQ(r_default.waypoints, short_search ? r_one.waypoints : r_never.waypoints)
        << "query " << i;
  }
  EXPECT_GT(compared, 20);
  EXPECT_GT(differ, 0) << "the other direction never gave another path";
}

// A roadmap loaded without its grids plans exactly as the whole one: the grid blocks it keeps
// answer the ends that lie in no polytope, and the box index the candidates. A roadmap made
// without any grids is refused.
TEST(RoadmapQuery, PlansAlikeWithoutTheGrids) {
  const OccupancyGrid map = test::graphTestMap(3, 22, 18, 9, 0.12);
  const Roadmap rm = buildOn(map);
  const std::string path = (test::tempDir() / "random.vrm").string();
  saveRoadmap(rm, path);
  const Roadmap full = loadRoadmap(path);
  RoadmapLoadOptions lean_options;
  lean_options.keep_voxels = false;
  const Roadmap lean = loadRoadmap(path, nullptr, lean_options);
  ASSERT_FALSE(lean.hasGrids());
  ASSERT_TRUE(lean.canFindGrids());
  // Every voxel's grid holders, and the free voxel centres no polytope contains.
  std::vector<Vec3> ends;
  std::vector<Vec3> uncovered;
  for (std::size_t v = 0; v < map.size(); ++v) {
    if (map.at(v) != kFree) continue;
    ASSERT_EQ(lean.regionsHolding(v), full.regionsHolding(v)) << v;
    const Vec3 c = map.centreOf(map.voxelOfIndex(v));
    ends.push_back(c);
    if (full.locate(c).empty()) uncovered.push_back(c);
  }
  ASSERT_FALSE(uncovered.empty());
  const RoadmapQuery eager(full);
  const RoadmapQuery lazy(lean);
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, ends.size() - 1);
  std::vector<std::pair<Vec3, Vec3>> pairs;
  for (const Vec3& u : uncovered)
    pairs.emplace_back(u, ends[pick(rng)]);
  for (int i = 0; i < 200; ++i)
    pairs.emplace_back(ends[pick(rng)], ends[pick(rng)]);
  int solved = 0;
  for (const auto& [s, g] : pairs) {
    const PlanResult a = eager.plan(s, g, {});
    const PlanResult b = lazy.plan(s, g, {});
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.waypoints, b.waypoints);
    EXPECT_EQ(a.regions, b.regions);
    EXPECT_EQ(a.length_m, b.length_m);
    solved += a.status == PlanStatus::kSolved ? 1 : 0;
  }
  EXPECT_GT(solved, static_cast<int>(pairs.size()) / 2);

  RoadmapContent bare = rm.content();
  for (Region& r : bare.regions)
    r.voxels.clear();
  const Roadmap without(std::move(bare));
  EXPECT_FALSE(without.canFindGrids());
  test::expectInputErrorWith([&] { RoadmapQuery query(without); }, "keeps no grid blocks");
}

TEST(RoadmapQuery, InflatedMapStatuses) {
  // With a robot radius the inflated occupancy rules: a point next to the wall is occupied.
  const Roadmap rm = buildOn(roomsMap(), 0.3);
  const Vec3 near_wall(0.3, 2.0, 1.0);  // 0.2 m from the wall's face at x = 0.5
  EXPECT_EQ(planPath(rm, near_wall, Vec3(-1.5, 2.5, 1.0), {}).status, PlanStatus::kStartOccupied);
}

double length(const Vec3& s, const std::vector<Vec3>& w, const Vec3& g) {
  double l = 0.0;
  Vec3 p = s;
  for (const Vec3& x : w) {
    l += (x - p).norm();
    p = x;
  }
  return l + (g - p).norm();
}

TEST(RoadmapQuery, UncoveredEndsJoinAtTheRegionBoundary) {
  // Free voxel centres inside no polytope (chamfered corners) are joined by a free segment
  // that stops where it enters the region, not at the region's interior point.
  int joined = 0;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const OccupancyGrid g = test::graphTestMap(seed, 16, 12, 8, 0.08);
    const Roadmap rm = buildOn(g);
    const RoadmapQuery query(rm);
    const OccupancyGrid occ = rm.occupancyGrid();
    std::mt19937_64 rng(seed + 3);
    for (std::size_t i = 0; i < occ.size() && joined < 40; ++i) {
      if (occ.at(i) != kFree) continue;
      const Voxel v = occ.voxelOfIndex(i);
      const Vec3 p = occ.cornerM() + occ.resolutionM() * Vec3(v.x + 0.5, v.y + 0.5, v.z + 0.5);
      if (!rm.locate(p).empty()) continue;
      const Vec3 goal = test::randomFreeCentre(rm, rng);
      const PlanResult r = query.plan(p, goal, PlannerOptions{});
      if (r.status == PlanStatus::kUnreachable) continue;
      expectValidPath(rm, r, p, goal);
      const std::vector<int>& regions = r.region_path_regions;
      ASSERT_GE(regions.size(), 2U);
      EXPECT_EQ(regions.front(), -1);
      const Region& region = rm.regions()[static_cast<std::size_t>(regions[1])];
      EXPECT_TRUE(region.polytope.contains(r.region_path[1]));
      EXPECT_LE((r.region_path[1] - p).norm(), (region.interior_point_m - p).norm() + 1e-12);
      ++joined;
    }
  }
  EXPECT_GT(joined, 10);
}

// Every simple region sequence of up to max_depth regions from a region containing s to one
// containing g, each refined: the best length (a brute-force optimum over those sequences).
double bruteForceSequenceLength(const Roadmap& rm, const Vec3& s, const Vec3& g,
                                std::size_t max_depth) {
  const std::size_t n = rm.regions().size();
  std::vector<std::vector<std::pair<int, Vec3>>> adjacency(n);
  for (auto [it, end] = boost::edges(rm.graph()); it != end; ++it) {
    const auto u = static_cast<int>(boost::source(*it, rm.graph()));
    const auto v = static_cast<int>(boost::target(*it, rm.graph()));
    adjacency[static_cast<std::size_t>(u)].emplace_back(v, rm.graph()[*it].witness_m);
    adjacency[static_cast<std::size_t>(v)].emplace_back(u, rm.graph()[*it].witness_m);
  }
  const std::vector<int> goal_regions = rm.locate(g);
  PlannerOptions o;
  o.refine_tolerance_m = 1e-8;
  o.refine_max_sweeps = 400;
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> sequence;
  std::vector<Vec3> witnesses;
  std::vector<char> used(n, 0);
  std::function<void(int)> visit = [&](int r) {
    if (std::find(goal_regions.begin(), goal_regions.end(), r) != goal_regions.end()) {
      std::vector<Vec3> w = witnesses;
      refineWaypoints(rm.regions(), sequence, s, g, w, o);
      best = std::min(best, length(s, w, g));
    }
    if (sequence.size() >= max_depth) return;
    for (const auto& [next, witness] : adjacency[static_cast<std::size_t>(r)]) {
      if (used[static_cast<std::size_t>(next)]) continue;
      used[static_cast<std::size_t>(next)] = 1;
      sequence.push_back(next);
      witnesses.push_back(witness);
      visit(next);
      sequence.pop_back();
      witnesses.pop_back();
      used[static_cast<std::size_t>(next)] = 0;
    }
  };
  for (const int r : rm.locate(s)) {
    used[static_cast<std::size_t>(r)] = 1;
    sequence = {r};
    witnesses.clear();
    visit(r);
    used[static_cast<std::size_t>(r)] = 0;
  }
  return best;
}

TEST(RoadmapQuery, SequenceSearchNearBruteForceOnSmallRoadmaps) {
  // Small maps (about 30 regions) where every sequence of up to 5 regions can be refined: the
  // search with one alternative (pulled transitions, backward search, shortcuts) must find a
  // path within 1 mm of the best of them on most queries, never far above it, and clearly more
  // often than the plain witness search; the default (no alternative) nearly as often.
  // The search itself is judged with plain A* (heuristic weight 1); the default weighted
  // search is checked separately against its own measured bounds.
  int queries = 0;
  int near_one = 0;
  int near_unweighted = 0;
  int near_default = 0;
  int near_plain = 0;
  double worst_ratio = 0.0;
  double worst_unweighted_ratio = 0.0;
  double worst_default_ratio = 0.0;
  PlannerOptions one;
  one.alternatives = 1;
  one.heuristic_weight = 1.0;
  PlannerOptions unweighted;
  unweighted.heuristic_weight = 1.0;
  unweighted.short_search_expansions = 0;
  PlannerOptions plain;
  plain.pull_transitions = false;
  plain.alternatives = 0;
  plain.short_search_expansions = 0;
  plain.heuristic_weight = 1.0;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const OccupancyGrid g = test::graphTestMap(seed + 40, 10, 8, 4, 0.1);
    const Roadmap rm = buildOn(g);
    if (rm.regions().size() > 40) continue;
    const RoadmapQuery query(rm);
    std::mt19937_64 rng(seed + 17);
    for (int i = 0; i < 12; ++i) {
      const Vec3 a = test::randomFreeCentre(rm, rng);
      const Vec3 b = test::randomFreeCentre(rm, rng);
      if (rm.locate(a).empty() || rm.locate(b).empty()) continue;
      const PlanResult r = query.plan(a, b, one);
      if (r.status != PlanStatus::kSolved) continue;
      const double brute = bruteForceSequenceLength(rm, a, b, 5);
      if (!std::isfinite(brute)) continue;
      ++queries;
      near_one += r.length_m <= brute + 1e-3 ? 1 : 0;
      near_plain += query.plan(a, b, plain).length_m <= brute + 1e-3 ? 1 : 0;
      worst_ratio = std::max(worst_ratio, r.length_m / brute);
      const double unweighted_length = query.plan(a, b, unweighted).length_m;
      near_unweighted += unweighted_length <= brute + 1e-3 ? 1 : 0;
      worst_unweighted_ratio = std::max(worst_unweighted_ratio, unweighted_length / brute);
      const double default_length = query.plan(a, b, PlannerOptions{}).length_m;
      near_default += default_length <= brute + 1e-3 ? 1 : 0;
      worst_default_ratio = std::max(worst_default_ratio, default_length / brute);
    }
  }
  ASSERT_GT(queries, 30);
  // Measured with contact edges (weight 1): one alternative 63 / 72 within 1 mm, worst 2.2 %
  // above; the witness search without alternatives (straight-line walk and shortcuts
  // included): 55 / 72; no alternative: 60 / 72, worst 2.4 % above. The default (weight 1.05,
  // no alternative but the other direction after a short search): 63 / 72 within 1 mm, worst
  // 2.2 % above (61 without the short-search rule). Without contact edges, whose sequences the
  // brute force also gains: 65, 55, 63 (worst 2.7 %) and 63 (worst 1.6 %).
  EXPECT_GE(near_one, static_cast<int>(0.85 * queries)) << near_one << "/" << queries;
  EXPECT_LE(worst_ratio, 1.025);
  EXPECT_GT(near_one, near_plain + queries / 10) << "plain " << near_plain << "/" << queries;
  EXPECT_GE(near_unweighted, static_cast<int>(0.8 * queries)) << near_unweighted << "/" << queries;
  EXPECT_GT(near_unweighted, near_plain) << "plain " << near_plain << "/" << queries;
  EXPECT_LE(worst_unweighted_ratio, 1.05);
  EXPECT_GE(near_default, static_cast<int>(0.8 * queries)) << near_default << "/" << queries;
  EXPECT_GT(near_default, near_plain) << "plain " << near_plain << "/" << queries;
  EXPECT_LE(worst_default_ratio, 1.05);
}

// ---- refinement against known and brute-force optima on hand-made box regions ----------------

std::vector<Region> boxRegions(const std::vector<AlignedBox>& boxes) {
  std::vector<Region> rm;
  for (const AlignedBox& b : boxes) {
    Region r;
    r.polytope = HPolytope::fromBox(b);
    r.polytope_raw = r.polytope;
    r.interior_point_m = 0.5 * (b.lo + b.hi);
    rm.push_back(r);
  }
  return rm;
}

TEST(Refinement, CornerOptimumOfTwoBoxes) {
  const std::vector<Region> rm =
      boxRegions({{Vec3(0, 0, 0), Vec3(1, 1, 1)}, {Vec3(0.5, 0, 0), Vec3(1, 2, 1)}});
  const Vec3 s(0.0, 0.5, 0.5);
  const Vec3 g(0.75, 1.9, 0.5);
  std::vector<Vec3> w = {Vec3(0.75, 0.5, 0.5)};
  const double before = length(s, w, g);
  refineWaypoints(rm, {0, 1}, s, g, w, PlannerOptions{});
  const double optimum = (Vec3(0.5, 1, 0.5) - s).norm() + (g - Vec3(0.5, 1, 0.5)).norm();
  EXPECT_LE(length(s, w, g), before);
  EXPECT_NEAR(length(s, w, g), optimum, 1e-6);
  EXPECT_NEAR((w[0] - Vec3(0.5, 1, 0.5)).norm(), 0.0, 1e-3);
}

// The least length of s -> x -> g over x in both regions: a 41^3 grid over [0, 3] x [0, 2] x
// [0, 2] and the intersection's vertices (the optimum is often one).
double bruteForceOneWaypoint(const std::vector<Region>& rm, const Vec3& s, const Vec3& g) {
  const int n = 40;
  const Vec3 lo(0, 0, 0);
  const Vec3 hi(3, 2, 2);
  double brute = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int l = 0; l <= n; ++l) {
        const Vec3 x = lo + (hi - lo).cwiseProduct(Vec3(i, j, l) / n);
        if (rm[0].polytope.contains(x) && rm[1].polytope.contains(x))
          brute = std::min(brute, length(s, {x}, g));
      }
  HPolytope both = rm[0].polytope;
  for (int i = 0; i < rm[1].polytope.rows(); ++i)
    both.addHalfspace(rm[1].polytope.A().row(i).transpose(), rm[1].polytope.b()[i]);
  for (const Vec3& v : both.vertices())
    brute = std::min(brute, length(s, {v}, g));
  return brute;
}

// The one waypoint between s (in region 0) and g (in region 1), refined from the regions'
// witness to a tolerance of 1e-9 m; none when the regions do not meet.
std::optional<Vec3> refinedOneWaypoint(const std::vector<Region>& rm, const Vec3& s,
                                       const Vec3& g) {
  const auto witness = rm[0].polytope.intersects(rm[1].polytope);
  if (!witness) return std::nullopt;
  std::vector<Vec3> w = {witness->point};
  PlannerOptions o;
  o.refine_tolerance_m = 1e-9;
  refineWaypoints(rm, {0, 1}, s, g, w, o);
  return w[0];
}

TEST(Refinement, OneWaypointMatchesBruteForce) {
  // Two boxes, each cut by two random oblique planes, and random ends: the single waypoint's
  // subproblem is solved exactly, so the refined length is never above any feasible sample of
  // the intersection and within the grid's error of the best one.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  int bent = 0;  // trials whose optimum is not the straight segment
  for (int trial = 0; trial < 120; ++trial) {
    std::vector<Region> rm = boxRegions({{Vec3(0, 0, 0), Vec3(2, 1 + u(rng), 1 + u(rng))},
                                         {Vec3(1 + 0.5 * u(rng), 0, 0), Vec3(3, 2, 1 + u(rng))}});
    const Vec3 keep(1.6, 0.5, 0.5);  // inside both boxes; every cut keeps it
    for (Region& r : rm) {
      for (int cut = 0; cut < 2; ++cut) {
        const Vec3 n = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
        r.polytope.addHalfspace(n, n.dot(keep) + 0.1 + 0.4 * u(rng));
      }
      // Every fourth trial: 25 rows that touch nothing (the box is within 4 m of `keep`), so
      // the pair has more rows than the solver keeps on the stack.
      for (int loose = 0; trial % 4 == 0 && loose < 25; ++loose) {
        const Vec3 n = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
        r.polytope.addHalfspace(n, n.dot(keep) + 4.0 + u(rng));
      }
    }
    // Ends: random points of the two regions away from their intersection.
    Vec3 s(0, 0, 0);
    Vec3 g(0, 0, 0);
    for (int tries = 0; tries < 100 && !rm[0].polytope.contains(s); ++tries)
      s = Vec3(0.1 + 0.8 * u(rng), u(rng), u(rng));
    for (int tries = 0; tries < 100 && !rm[1].polytope.contains(g); ++tries)
      g = Vec3(2.1 + 0.8 * u(rng), 1.2 + 0.8 * u(rng), u(rng));
    if (!rm[0].polytope.contains(s) || !rm[1].polytope.contains(g)) continue;
    const std::optional<Vec3> x = refinedOneWaypoint(rm, s, g);
    ASSERT_TRUE(x.has_value());
    ASSERT_TRUE(rm[0].polytope.contains(*x) && rm[1].polytope.contains(*x));
    const double refined = length(s, {*x}, g);
    const double brute = bruteForceOneWaypoint(rm, s, g);
    ASSERT_TRUE(std::isfinite(brute));
    EXPECT_LE(refined, brute + 1e-9) << "trial " << trial;
    // f is 2-Lipschitz and the grid's half diagonal is 0.052; a thin corner of the intersection
    // can be farther from its nearest grid point, hence the margin.
    EXPECT_GE(refined, brute - 0.25) << "trial " << trial;
    ++checked;
    bent += refined > (g - s).norm() + 1e-6 ? 1 : 0;
  }
  EXPECT_GE(checked, 40);
  EXPECT_GE(bent, 10);
}

// Rows (unit normal, offset) through the origin, and ends a = x + u, c = x + v for unit u, v:
// the negative gradient of |x - a| + |x - c| at x = 0 is u + v.
std::vector<Eigen::Vector4d> rowsThroughOrigin(const std::vector<Vec3>& normals) {
  std::vector<Eigen::Vector4d> rows;
  for (const Vec3& n : normals) {
    const Vec3 unit = n.normalized();
    rows.emplace_back(unit.x(), unit.y(), unit.z(), 0.0);
  }
  return rows;
}

bool optimalAtOrigin(const std::vector<Eigen::Vector4d>& rows, const Vec3& u, const Vec3& v) {
  return isSubproblemOptimal(rows.data(), static_cast<int>(rows.size()), u.normalized(),
                             v.normalized(), Vec3::Zero());
}

TEST(Refinement, OptimalityTestOnDependentNormals) {
  // Two faces and the chamfer through their shared edge (the z axis): three normals in one
  // plane. The negative gradient inside their cone: optimal; outside it: not.
  const auto edge = rowsThroughOrigin({Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)});
  EXPECT_TRUE(optimalAtOrigin(edge, Vec3(1, 0, 0), Vec3(0, 1, 0)));
  EXPECT_TRUE(optimalAtOrigin(edge, Vec3(1, 0.2, 0), Vec3(1, 0.3, 0)));
  EXPECT_FALSE(optimalAtOrigin(edge, Vec3(1, -1, 0), Vec3(1, -0.5, 0)));
  EXPECT_FALSE(optimalAtOrigin(edge, Vec3(1, 0, 0), Vec3(0, 1, 1)));  // z is free on the edge
  // Just outside the cone (a multiplier of -2e-4) and just off the edge's plane (a residual of
  // 2e-4): not optimal either, the tolerances being 1e-9.
  EXPECT_FALSE(optimalAtOrigin(edge, Vec3(1, -1e-4, 0), Vec3(1, -1e-4, 0)));
  EXPECT_FALSE(optimalAtOrigin(edge, Vec3(1, 1, 1e-4), Vec3(1, 1, 1e-4)));
  // A vertex where five planes meet (a corner and two chamfers through it).
  const auto corner = rowsThroughOrigin(
      {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 0), Vec3(1, 1, 1)});
  EXPECT_TRUE(optimalAtOrigin(corner, Vec3(1, 1, 0), Vec3(0, 0.5, 1)));
  EXPECT_FALSE(optimalAtOrigin(corner, Vec3(-1, 0, 0), Vec3(0, 1, 0)));  // the cone: x, y, z >= 0
  // Seven distinct planes: beyond what the test looks at, so no certificate.
  const auto many = rowsThroughOrigin({Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 0),
                                       Vec3(1, 0, 1), Vec3(0, 1, 1), Vec3(1, 1, 1)});
  EXPECT_FALSE(optimalAtOrigin(many, Vec3(1, 1, 1), Vec3(1, 1, 1)));
  // Nearly dependent (determinant 7e-6, above the threshold of independence): the negative
  // gradient is in the cone of the first two; the three together give a negative multiplier.
  const auto near = rowsThroughOrigin({Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 1e-5)});
  EXPECT_TRUE(optimalAtOrigin(near, Vec3(1, 0, 0), Vec3(0, 1, 0)));
}

// The least length of s -> x -> g over x on the line o + t d inside both regions (golden-section
// search of the convex function over the line's piece); infinity when the line misses them.
double bestOnLine(const std::vector<Region>& rm, const Vec3& o, const Vec3& d, const Vec3& s,
                  const Vec3& g) {
  double lo = -10.0;
  double hi = 10.0;
  for (const Region& r : rm) {
    for (int i = 0; i < r.polytope.rows(); ++i) {
      const double nd = r.polytope.A().row(i).dot(d);
      const double slack = r.polytope.b()[i] - r.polytope.A().row(i).dot(o);
      if (std::abs(nd) < 1e-15) {
        if (slack < 0.0) return std::numeric_limits<double>::infinity();
      } else if (nd > 0.0) {
        hi = std::min(hi, slack / nd);
      } else {
        lo = std::max(lo, slack / nd);
      }
    }
  }
  if (!(lo <= hi)) return std::numeric_limits<double>::infinity();
  const auto cost = [&](double t) { return length(s, {Vec3(o + t * d)}, g); };
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double t1 = hi - ratio * (hi - lo);
    const double t2 = lo + ratio * (hi - lo);
    if (cost(t1) <= cost(t2)) {
      hi = t2;
    } else {
      lo = t1;
    }
  }
  return cost(0.5 * (lo + hi));
}

TEST(Refinement, OneWaypointOnDegenerateEdgesMatchesBruteForce) {
  // As convex-grid regions on a lattice often are: region 0's x face, region 1's y face and a
  // chamfer of region 1 through the line where the two faces meet, three normals in one
  // plane; the optimum lies on that line when the straight segment passes beside it. The
  // subproblem's optimality test then works on subsets of the active normals; it must accept
  // the optimum there and no other point. A random lattice chamfer in each region varies the
  // rest.
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<int> coin(0, 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Vec3> normals = {Vec3(1, 1, 0), Vec3(1, 0, 1),  Vec3(0, 1, 1),
                                     Vec3(1, 1, 1), Vec3(0, 1, -1), Vec3(1, 0, -1)};
  std::uniform_int_distribution<std::size_t> pick(0, normals.size() - 1);
  int checked = 0;
  int on_line = 0;  // trials whose refined waypoint lies on the line of the three planes
  for (int trial = 0; trial < 120; ++trial) {
    const double x_face = 2.0;  // region 0's x <= 2
    const double y_face = 0.5;  // region 1's y >= 0.5
    std::vector<Region> rm =
        boxRegions({{Vec3(0, 0, 0), Vec3(x_face, 1.5, 1 + 0.5 * coin(rng))},
                    {Vec3(1 + 0.5 * coin(rng), y_face, 0), Vec3(3, 2, 1.5 + 0.5 * coin(rng))}});
    const Vec3 apex = Vec3(-1, -1, 0).normalized();
    rm[1].polytope.addHalfspace(apex, apex.dot(Vec3(x_face, y_face, 0)));
    // A lattice chamfer away from the line: region 0's far corner, region 1's top.
    const Vec3 n0 = -normals[pick(rng)].normalized();
    rm[0].polytope.addHalfspace(n0, n0.dot(Vec3(0.5 * coin(rng), 0, 0)));
    const Vec3 n1 = normals[pick(rng)].normalized();
    rm[1].polytope.addHalfspace(n1, n1.dot(Vec3(3, 2, 1.5 + 0.5 * coin(rng))));
    Vec3 s(-1, 0, 0);
    Vec3 g(-1, 0, 0);
    for (int tries = 0; tries < 100 && !rm[0].polytope.contains(s); ++tries)
      s = Vec3(0.1 + 0.8 * u(rng), 0.3 * u(rng), u(rng));
    for (int tries = 0; tries < 100 && !rm[1].polytope.contains(g); ++tries)
      g = Vec3(2.1 + 0.8 * u(rng), 0.5 + 0.3 * u(rng), 1.5 * u(rng));
    if (!rm[0].polytope.contains(s) || !rm[1].polytope.contains(g)) continue;
    const std::optional<Vec3> x = refinedOneWaypoint(rm, s, g);
    if (!x) continue;
    ASSERT_TRUE(rm[0].polytope.contains(*x) && rm[1].polytope.contains(*x));
    const double refined = length(s, {*x}, g);
    // The line itself too, exactly: a grid misses its points, where the optimum often lies.
    const double brute = std::min(bruteForceOneWaypoint(rm, s, g),
                                  bestOnLine(rm, Vec3(x_face, y_face, 0), Vec3(0, 0, 1), s, g));
    ASSERT_TRUE(std::isfinite(brute));
    EXPECT_LE(refined, brute + 1e-9) << "trial " << trial;
    ++checked;
    on_line += std::abs(x->x() - x_face) < 1e-9 && std::abs(x->y() - y_face) < 1e-9 ? 1 : 0;
  }
  EXPECT_GE(checked, 100) << on_line;
  EXPECT_GE(on_line, 25) << checked;
}

TEST(Refinement, StraightCorridorInFewSweeps) {
  // Forty overlapping boxes along x, all containing the line from the start to the goal, and
  // zig-zag first waypoints: the optimum is the straight segment. Smoothing one waypoint at a
  // time would need hundreds of sweeps; the run straightening needs a few.
  std::vector<AlignedBox> boxes;
  for (int i = 0; i < 40; ++i)
    boxes.push_back({Vec3(i, 0, 0), Vec3(i + 1.5, 1, 1)});
  const std::vector<Region> rm = boxRegions(boxes);
  std::vector<int> sequence(boxes.size());
  for (std::size_t i = 0; i < sequence.size(); ++i)
    sequence[i] = static_cast<int>(i);
  std::vector<Vec3> w;
  for (int i = 0; i + 1 < 40; ++i)
    w.emplace_back(i + 1.25, i % 2 == 0 ? 0.05 : 0.95, i % 3 == 0 ? 0.1 : 0.9);
  const Vec3 s(0.1, 0.5, 0.5);
  const Vec3 g(40.4, 0.5, 0.5);
  const int sweeps = refineWaypoints(rm, sequence, s, g, w, PlannerOptions{});
  EXPECT_NEAR(length(s, w, g), (g - s).norm(), 1e-6);
  EXPECT_LE(sweeps, 4);
  for (std::size_t k = 0; k < w.size(); ++k) {
    EXPECT_TRUE(rm[k].polytope.contains(w[k]) && rm[k + 1].polytope.contains(w[k]))
        << "waypoint " << k;
  }
}

TEST(Refinement, ThreeRegionsWithinToleranceOfBruteForce) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    // An L-bend of three boxes, slightly randomised, each cut by one random oblique plane
    // that keeps the region's interior point.
    std::vector<AlignedBox> boxes = {{Vec3(0, 0, 0), Vec3(2, 1, 1)},
                                     {Vec3(1, 0, 0), Vec3(2, 3, 1)},
                                     {Vec3(1, 2, 0), Vec3(4, 3, 1)}};
    for (AlignedBox& b : boxes)
      b.hi.z() += 0.5 * u(rng);
    std::vector<Region> rm = boxRegions(boxes);
    for (Region& r : rm) {
      const Vec3 n = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
      const double keep = std::max(n.dot(Vec3(1.5, 0.5, 0.5)), n.dot(Vec3(1.5, 2.5, 0.5)));
      r.polytope.addHalfspace(n, keep + 0.2 + 0.3 * u(rng));
    }
    const Vec3 s(0.1, 0.1 + 0.8 * u(rng), 0.9 * u(rng));
    const Vec3 g(3.9, 2.1 + 0.8 * u(rng), 0.9 * u(rng));
    if (!rm[0].polytope.contains(s) || !rm[2].polytope.contains(g)) continue;
    // Feasible start: Chebyshev centres of the intersections.
    std::vector<Vec3> w;
    std::vector<HPolytope> q;
    for (int k = 0; k < 2; ++k) {
      const auto witness = rm[k].polytope.intersects(rm[k + 1].polytope);
      ASSERT_TRUE(witness.has_value());
      w.push_back(witness->point);
      HPolytope both = rm[k].polytope;
      for (int i = 0; i < rm[k + 1].polytope.rows(); ++i)
        both.addHalfspace(rm[k + 1].polytope.A().row(i).transpose(), rm[k + 1].polytope.b()[i]);
      q.push_back(both);
    }
    const double before = length(s, w, g);
    PlannerOptions o;
    o.refine_tolerance_m = 1e-7;
    refineWaypoints(rm, {0, 1, 2}, s, g, w, o);
    const double refined = length(s, w, g);
    EXPECT_LE(refined, before + 1e-12);
    EXPECT_TRUE(q[0].contains(w[0]) && q[1].contains(w[1]));
    // Brute force: a grid over each intersection's bounding box (vertices), all pairs.
    std::vector<std::vector<Vec3>> samples(2);
    const int n = 14;
    for (int k = 0; k < 2; ++k) {
      const auto verts = q[k].vertices();
      Vec3 lo = verts.front();
      Vec3 hi = verts.front();
      for (const Vec3& v : verts) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
          for (int l = 0; l <= n; ++l) {
            const Vec3 p = lo + (hi - lo).cwiseProduct(Vec3(i, j, l) / n);
            if (q[k].contains(p)) samples[k].push_back(p);
          }
      for (const Vec3& v : verts)
        samples[k].push_back(v);
    }
    double brute = 1e300;
    for (const Vec3& a : samples[0])
      for (const Vec3& b : samples[1])
        brute = std::min(brute, length(s, {a, b}, g));
    EXPECT_LE(refined, brute + 1e-6) << "trial " << trial;
    // The grid's optimum is within 2 * (half a grid diagonal) of the true one (f is
    // 2-Lipschitz in each waypoint); refined cannot be below the true optimum.
    EXPECT_GE(refined, brute - 0.5) << "trial " << trial;
  }
}

}  // namespace
}  // namespace voxroad
