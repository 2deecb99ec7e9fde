// Roadmap's invariants: what its constructor derives, what it refuses, and that copies, moves
// and content() keep every answer.
#include "voxroad/roadmap/roadmap.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "roadmap/roadmap_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad {
namespace {

RoadmapContent randomContent() {
  const OccupancyGrid grid = test::graphTestMap(3, 14, 10, 8, 0.1);
  RoadmapContent content;
  content.setMapFrom(grid);
  content.regions = test::graphTestRegions(grid, 3, 40);
  content.edges = confirmedEdges(grid, content.regions);
  return content;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> endsOf(
    const std::vector<RegionEdgeRecord>& e) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (const RegionEdgeRecord& r : e)
    out.emplace_back(r.u, r.v);
  return out;
}

// The constructor derives the graph, the index and the labels from the content alone.
TEST(Roadmap, ConstructorDerivesGraphIndexAndComponents) {
  const RoadmapContent content = randomContent();
  ASSERT_GT(content.edges.size(), 10U);
  const Roadmap rm{RoadmapContent(content)};
  ASSERT_EQ(boost::num_vertices(rm.graph()), content.regions.size());
  EXPECT_EQ(rm.edgeCount(), content.edges.size());
  EXPECT_EQ(endsOf(rm.edges()), endsOf(content.edges));
  EXPECT_TRUE(rm.hasGrids());
  // Index: every region voxel lists its region.
  for (std::size_t r = 0; r < content.regions.size(); ++r) {
    for (std::uint32_t v : content.regions[r].voxels) {
      const VoxelRegionIndex::Span ids = rm.index().regionsAt(v);
      EXPECT_TRUE(std::find(ids.begin(), ids.end(), r) != ids.end());
    }
  }
  // Components: the labels of the graph, and equal labels exactly along edges' closures.
  const ComponentLabels expected = connectedComponents(content.regions.size(), content.edges);
  EXPECT_EQ(rm.components().component, expected.component);
  EXPECT_EQ(rm.componentCount(), expected.count);
  for (const RegionEdgeRecord& e : content.edges)
    EXPECT_EQ(rm.componentOf(static_cast<int>(e.u)), rm.componentOf(static_cast<int>(e.v)));
}

TEST(Roadmap, CopiesMovesAndContentAnswerAlike) {
  const Roadmap original{randomContent()};
  Roadmap copy = original;
  const Roadmap moved = std::move(copy);
  const Roadmap rebuilt{original.content()};
  for (const Roadmap* other : {&moved, &rebuilt}) {
    EXPECT_EQ(other->regionCount(), original.regionCount());
    EXPECT_EQ(endsOf(other->edges()), endsOf(original.edges()));
    EXPECT_EQ(other->components().component, original.components().component);
    EXPECT_EQ(other->occupancyBits(), original.occupancyBits());
    EXPECT_EQ(other->index().entries(), original.index().entries());
    for (const Region& r : original.regions()) {
      EXPECT_EQ(other->locate(r.interior_point_m), original.locate(r.interior_point_m));
    }
  }
}

TEST(Roadmap, RefusesInconsistentContent) {
  const RoadmapContent good = randomContent();
  {
    RoadmapContent c = good;
    c.occupancy_bits.pop_back();
    test::expectInputErrorWith([&] { Roadmap{std::move(c)}; }, "occupancy words");
  }
  {
    RoadmapContent c = good;
    c.regions[5].box.hi.x = c.map.frame.dims().x();
    test::expectInputErrorWith([&] { Roadmap{std::move(c)}; }, "box of region 5 leaves the map");
  }
  {
    RoadmapContent c = good;
    c.regions[2].voxels.clear();
    test::expectInputErrorWith([&] { Roadmap{std::move(c)}; }, "regions have their convex grid");
  }
  {
    RoadmapContent c = good;
    std::swap(c.edges[0], c.edges[1]);
    test::expectInputErrorWith([&] { Roadmap{std::move(c)}; }, "edge 1 is out of order");
  }
  {
    RoadmapContent c = good;
    c.edges.back().v = static_cast<std::uint32_t>(c.regions.size());
    test::expectInputErrorWith([&] { Roadmap{std::move(c)}; }, "need u < v < region count");
  }
  {
    RoadmapContent c = good;
    std::swap(c.edges[0].u, c.edges[0].v);
    test::expectInputErrorWith([&] { Roadmap{std::move(c)}; }, "edge 0 has endpoints");
  }
  test::expectInputErrorWith([] { Roadmap{RoadmapContent{}}; }, "the map has no voxels");
}

// A 2D map's regions are prisms over its layer; a row that tilts into z is refused.
TEST(Roadmap, RegionsOfA2DMapArePrisms) {
  OccupancyGrid plan = test::graphTestMap(5, 20, 16, 1, 0.15);
  plan.markPlanar();
  const Roadmap built = buildRoadmap(plan, RoadmapOptions{});
  ASSERT_TRUE(built.isPlanar());
  ASSERT_GE(built.regions().size(), 2U);
  for (const Region& r : built.regions())
    EXPECT_DOUBLE_EQ(r.interior_point_m.z(), plan.frame().planeZM());
  RoadmapContent c = built.content();
  const Vec3 p = c.regions[1].interior_point_m;
  c.regions[1].polytope.addHalfspace(Vec3(1.0, 0.0, 1.0), Vec3(1.0, 0.0, 1.0).dot(p) + 1.0);
  test::expectInputErrorWith([&] { Roadmap{std::move(c)}; },
                             "region 1 of a 2D map is not a prism over its layer");
}

// Without grids (as loaded with keep_voxels = false) there is no index, and locate() scans the
// boxes to the same answers.
TEST(Roadmap, WithoutGridsLocatesAlike) {
  const RoadmapContent content = randomContent();
  RoadmapContent lean = content;
  for (Region& r : lean.regions)
    r.voxels.clear();
  const Roadmap full{RoadmapContent(content)};
  const Roadmap without{std::move(lean)};
  EXPECT_FALSE(without.hasGrids());
  EXPECT_EQ(without.components().component, full.components().component);
  const VoxelFrame& f = full.frame();
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = f.cornerM() + f.resolutionM() * Vec3((i * 7) % (4 * f.dims().x()) / 4.0,
                                                        (i * 11) % (4 * f.dims().y()) / 4.0,
                                                        (i * 13) % (4 * f.dims().z()) / 4.0);
    ASSERT_EQ(without.locate(p), full.locate(p)) << p.transpose();
  }
}

// The builder's roadmap satisfies the same invariants as one constructed from its content.
TEST(Roadmap, BuiltEqualsConstructedFromItsContent) {
  const OccupancyGrid grid = test::graphTestMap(9, 12, 12, 6, 0.08);
  const Roadmap built = buildRoadmap(grid, RoadmapOptions{});
  const Roadmap rebuilt{built.content()};
  EXPECT_EQ(rebuilt.components().component, built.components().component);
  EXPECT_EQ(rebuilt.index().entries(), built.index().entries());
  for (std::size_t v = 0; v < built.frame().voxelCount(); ++v) {
    const VoxelRegionIndex::Span a = built.index().regionsAt(v);
    const VoxelRegionIndex::Span b = rebuilt.index().regionsAt(v);
    ASSERT_EQ(std::vector<std::uint32_t>(a.begin(), a.end()),
              std::vector<std::uint32_t>(b.begin(), b.end()));
  }
}

}  // namespace
}  // namespace voxroad
