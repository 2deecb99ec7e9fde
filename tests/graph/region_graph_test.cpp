// Region graph properties against brute force on small random maps (fixed seeds): edge <=>
// exact polytope intersection or contact, witnesses inside both polytopes, the voxel index, point
// location (including points on voxel faces, edges and corners), components and thread
// independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <ostream>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "graph/region_edges.hpp"
#include "voxroad/error.hpp"
#include "voxroad/graph/region_graph.hpp"
#include "voxroad/graph/region_locator.hpp"

namespace voxroad {
namespace {

using test::graphTestMap;
using test::graphTestRegions;
using test::TestRng;

struct EdgeRecord {
  int u;
  int v;
  RegionEdge e;
};

std::vector<EdgeRecord> edgeList(const RegionGraph& g) {
  std::vector<EdgeRecord> out;
  for (auto [it, end] = boost::edges(g); it != end; ++it) {
    int u = static_cast<int>(boost::source(*it, g));
    int v = static_cast<int>(boost::target(*it, g));
    if (u > v) std::swap(u, v);
    out.push_back({u, v, g[*it]});
  }
  return out;
}

bool shareVoxel(const Region& a, const Region& b) {
  for (const std::uint32_t v : a.voxels) {
    if (b.voxels.contains(v)) return true;
  }
  return false;
}

// A voxel of a and a voxel of b on the two sides of a voxel face.
bool faceNeighbours(const OccupancyGrid& grid, const Region& a, const Region& b) {
  for (const std::uint32_t v : a.voxels) {
    const Voxel at = grid.voxelOfIndex(v);
    for (int face = 0; face < 6; ++face) {
      const Voxel next = faceNeighbour(at, face);
      if (grid.frame().inside(next) &&
          b.voxels.contains(static_cast<std::uint32_t>(grid.linearIndex(next)))) {
        return true;
      }
    }
  }
  return false;
}

// The ball (centre, radius) lies inside the polytope to tol.
bool ballInside(const HPolytope& p, const Eigen::Vector3d& centre, double radius, double tol) {
  for (int i = 0; i < p.rows(); ++i) {
    if (p.A().row(i).dot(centre) + radius > p.b()[i] + tol) return false;
  }
  return true;
}

std::vector<int> bruteLocate(const std::vector<Region>& regions, const Vec3& p) {
  std::vector<int> out;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    if (regions[i].polytope.contains(p)) out.push_back(static_cast<int>(i));
  }
  return out;
}

struct MapCase {
  std::uint64_t seed;
  int nx, ny, nz;
  double fill;
  int regions;
  friend std::ostream& operator<<(std::ostream& os, const MapCase& c) {
    return os << "seed " << c.seed << ", " << c.nx << "x" << c.ny << "x" << c.nz << ", fill "
              << c.fill << ", " << c.regions << " regions";
  }
};

class RegionGraphTest : public ::testing::TestWithParam<MapCase> {
 protected:
  void SetUp() override {
    const MapCase& c = GetParam();
    grid_ = graphTestMap(c.seed, c.nx, c.ny, c.nz, c.fill);
    regions_ = graphTestRegions(grid_, c.seed, c.regions);
    ASSERT_GT(regions_.size(), 10u);
  }
  // Random points, lattice points and every region's vertices, against bruteLocate.
  void expectLocatorMatchesBruteForce(const RegionLocator& locator) const;
  OccupancyGrid grid_;
  std::vector<Region> regions_;
};

TEST_P(RegionGraphTest, EdgesEqualBruteForceIntersections) {
  GraphStats stats;
  const RegionGraph graph = buildRegionGraph(grid_, regions_, GraphOptions{}, &stats);
  ASSERT_EQ(boost::num_vertices(graph), regions_.size());
  for (std::size_t i = 0; i < regions_.size(); ++i)
    EXPECT_EQ(graph[i].region, static_cast<int>(i));

  const std::vector<EdgeRecord> edges = edgeList(graph);
  std::set<std::pair<int, int>> got, got_contacts;
  for (const EdgeRecord& r : edges) {
    got.insert({r.u, r.v});
    if (r.e.isContact()) got_contacts.insert({r.u, r.v});
  }
  EXPECT_EQ(got.size(), edges.size()) << "duplicate edges";

  std::set<std::pair<int, int>> expected, contacts;
  std::int64_t sharing = 0, face_only = 0;
  const int n = static_cast<int>(regions_.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const bool share = shareVoxel(regions_[a], regions_[b]);
      const bool faces = !share && faceNeighbours(grid_, regions_[a], regions_[b]);
      sharing += share ? 1 : 0;
      face_only += faces ? 1 : 0;
      if (regions_[a].polytope.intersects(regions_[b].polytope)) {
        expected.insert({a, b});
        // Completeness of the candidate set: intersecting polytopes share a grid voxel.
        EXPECT_TRUE(share) << "regions " << a << " and " << b
                           << " intersect without sharing a voxel";
      } else if (regions_[a].polytope.touches(regions_[b].polytope)) {
        expected.insert({a, b});
        contacts.insert({a, b});
        // ... and touching ones share one or hold the two voxels of a face.
        EXPECT_TRUE(share || faces)
            << "regions " << a << " and " << b << " touch without a voxel or a face between voxels";
      }
    }
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(got_contacts, contacts);
  EXPECT_FALSE(contacts.empty()) << "no contact edge tested";
  EXPECT_EQ(stats.candidate_pairs, sharing);
  EXPECT_EQ(stats.contact_candidates, face_only);
  EXPECT_EQ(stats.confirmed_edges, static_cast<std::int64_t>(expected.size()));
  EXPECT_EQ(stats.contact_edges, static_cast<std::int64_t>(contacts.size()));
  EXPECT_EQ(stats.rejected_pairs, sharing + face_only - static_cast<std::int64_t>(expected.size()));
  EXPECT_GT(stats.graph_ms, 0.0);
}

TEST_P(RegionGraphTest, WithoutContactEdgesOnlyOverlapsAreEdges) {
  GraphOptions options;
  options.contact_edges = false;
  GraphStats stats;
  const RegionGraph graph = buildRegionGraph(grid_, regions_, options, &stats);
  std::set<std::pair<int, int>> got, expected;
  for (const EdgeRecord& r : edgeList(graph))
    got.insert({r.u, r.v});
  const int n = static_cast<int>(regions_.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (regions_[a].polytope.intersects(regions_[b].polytope)) expected.insert({a, b});
    }
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(stats.contact_candidates, 0);
  EXPECT_EQ(stats.contact_edges, 0);
}

TEST_P(RegionGraphTest, EdgesAreSortedWithValidWitnesses) {
  const RegionGraph graph = buildRegionGraph(grid_, regions_);
  const std::vector<EdgeRecord> edges = edgeList(graph);
  ASSERT_FALSE(edges.empty());
  for (std::size_t i = 1; i < edges.size(); ++i) {
    EXPECT_LT(std::make_pair(edges[i - 1].u, edges[i - 1].v),
              std::make_pair(edges[i].u, edges[i].v));
  }
  for (const EdgeRecord& r : edges) {
    const Region& a = regions_[static_cast<std::size_t>(r.u)];
    const Region& b = regions_[static_cast<std::size_t>(r.v)];
    EXPECT_TRUE(r.e.witness_m.allFinite());  // contains() is true for NaN coordinates
    EXPECT_TRUE(a.polytope.contains(r.e.witness_m));
    EXPECT_TRUE(b.polytope.contains(r.e.witness_m));
    EXPECT_DOUBLE_EQ(r.e.length_m, (a.interior_point_m - b.interior_point_m).norm());
    if (r.e.isContact()) {
      EXPECT_FALSE(a.polytope.intersects(b.polytope));
      EXPECT_TRUE(a.polytope.touches(b.polytope));
      continue;
    }
    EXPECT_GT(r.e.overlap_radius_m, kGeometryTolerance);
    EXPECT_TRUE(ballInside(a.polytope, r.e.witness_m, r.e.overlap_radius_m, 1e-9));
    EXPECT_TRUE(ballInside(b.polytope, r.e.witness_m, r.e.overlap_radius_m, 1e-9));
  }
}

TEST_P(RegionGraphTest, LargerMinimumOverlapDropsThinEdges) {
  GraphOptions options;
  options.min_overlap_radius_m = 0.1;
  const RegionGraph graph = buildRegionGraph(grid_, regions_, options);
  const std::size_t all = boost::num_edges(buildRegionGraph(grid_, regions_));
  EXPECT_LE(boost::num_edges(graph), all);
  for (const EdgeRecord& r : edgeList(graph)) {
    if (r.e.isContact()) {
      EXPECT_TRUE(regions_[static_cast<std::size_t>(r.u)].polytope.touches(
          regions_[static_cast<std::size_t>(r.v)].polytope, 0.1));
    } else {
      EXPECT_GT(r.e.overlap_radius_m, 0.1);
    }
  }
}

// Every voxel's ids equal the regions (ascending) whose voxel list holds it.
void expectIndexMatchesBruteForce(const VoxelRegionIndex& index, const std::vector<Region>& regions,
                                  std::size_t voxels) {
  std::size_t total = 0;
  for (const Region& r : regions)
    total += r.voxels.size();
  EXPECT_EQ(index.entries(), total);
  EXPECT_EQ(index.gridVoxels(), voxels);
  for (std::size_t v = 0; v < voxels; ++v) {
    std::vector<std::uint32_t> expected;
    for (std::size_t i = 0; i < regions.size(); ++i) {
      if (std::binary_search(regions[i].voxels.begin(), regions[i].voxels.end(),
                             static_cast<std::uint32_t>(v))) {
        expected.push_back(static_cast<std::uint32_t>(i));
      }
    }
    const auto span = index.regionsAt(v);
    ASSERT_EQ(std::vector<std::uint32_t>(span.begin(), span.end()), expected) << "voxel " << v;
  }
}

TEST_P(RegionGraphTest, IndexMatchesBruteForce) {
  const VoxelRegionIndex index(regions_, grid_.size());
  expectIndexMatchesBruteForce(index, regions_, grid_.size());
}

// With the index, and without it (the box scan of a roadmap loaded without its grids).
TEST_P(RegionGraphTest, LocateMatchesBruteForce) {
  const VoxelRegionIndex index(regions_, grid_.size());
  for (const VoxelRegionIndex* with : {&index, static_cast<const VoxelRegionIndex*>(nullptr)}) {
    SCOPED_TRACE(with ? "index" : "boxes");
    expectLocatorMatchesBruteForce(RegionLocator(grid_.frame(), regions_, with));
  }
}

void RegionGraphTest::expectLocatorMatchesBruteForce(const RegionLocator& locator) const {
  TestRng rng{GetParam().seed + 17};
  const Vec3 lo = grid_.cornerM() - Vec3::Constant(0.3);
  const Vec3 span = grid_.maxCornerM() - grid_.cornerM() + Vec3::Constant(0.6);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p = lo + Vec3(rng.unit() * span.x(), rng.unit() * span.y(), rng.unit() * span.z());
    const std::vector<int> expected = bruteLocate(regions_, p);
    hits += expected.empty() ? 0 : 1;
    ASSERT_EQ(locator.locate(p), expected) << p.transpose();
  }
  EXPECT_GT(hits, 100);
  // Lattice points: voxel corners, edge midpoints and face centres, where a point touches up to
  // eight voxels; plus points just inside and outside a voxel face.
  int lattice_hits = 0;
  for (int z = 0; z <= grid_.nz(); ++z) {
    for (int y = 0; y <= grid_.ny(); ++y) {
      for (int x = 0; x <= grid_.nx(); ++x) {
        const Vec3 c = grid_.minCornerOf(Voxel{x, y, z});
        const double h = 0.5 * grid_.resolutionM();
        const Vec3 probes[] = {c,
                               c + Vec3(h, 0, 0),
                               c + Vec3(0, h, h),
                               c + Vec3(h, h, 0),
                               c + Vec3(h, 0, h),
                               c + Vec3(5e-10, h, h),
                               c + Vec3(-5e-10, h, h)};
        for (const Vec3& p : probes) {
          const std::vector<int> expected = bruteLocate(regions_, p);
          lattice_hits += expected.empty() ? 0 : 1;
          ASSERT_EQ(locator.locate(p), expected) << p.transpose();
        }
      }
    }
  }
  EXPECT_GT(lattice_hits, 100);
  // Every region's vertices are on its boundary and must be found.
  for (std::size_t i = 0; i < regions_.size(); ++i) {
    for (const Eigen::Vector3d& v : regions_[i].polytope.vertices()) {
      const std::vector<int> found = locator.locate(v);
      EXPECT_TRUE(std::binary_search(found.begin(), found.end(), static_cast<int>(i)));
      ASSERT_EQ(found, bruteLocate(regions_, v));
    }
  }
}

TEST_P(RegionGraphTest, TwoThreadsGiveTheSameGraph) {
  GraphOptions two;
  two.threads = 2;
  GraphOptions many;
  many.threads = 7;
  const std::vector<EdgeRecord> one_edges = edgeList(buildRegionGraph(grid_, regions_));
  for (const GraphOptions& options : {two, many}) {
    GraphStats stats;
    const std::vector<EdgeRecord> edges =
        edgeList(buildRegionGraph(grid_, regions_, options, &stats));
    ASSERT_EQ(edges.size(), one_edges.size());
    for (std::size_t i = 0; i < edges.size(); ++i) {
      EXPECT_EQ(edges[i].u, one_edges[i].u);
      EXPECT_EQ(edges[i].v, one_edges[i].v);
      EXPECT_EQ(edges[i].e.witness_m, one_edges[i].e.witness_m);
      EXPECT_EQ(edges[i].e.overlap_radius_m, one_edges[i].e.overlap_radius_m);
      EXPECT_EQ(edges[i].e.length_m, one_edges[i].e.length_m);
    }
  }
}

TEST_P(RegionGraphTest, ComponentsMatchUnionFind) {
  const RegionGraph graph = buildRegionGraph(grid_, regions_);
  const ComponentLabels labels = connectedComponents(graph);
  const std::size_t n = regions_.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const EdgeRecord& r : edgeList(graph)) {
    parent[find(static_cast<std::size_t>(r.u))] = find(static_cast<std::size_t>(r.v));
  }
  std::set<std::size_t> roots;
  for (std::size_t i = 0; i < n; ++i)
    roots.insert(find(i));
  ASSERT_EQ(labels.component.size(), n);
  EXPECT_EQ(labels.count, static_cast<int>(roots.size()));
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Numbered in order of first region.
    if (labels.component[i] == next) ++next;
    EXPECT_LT(labels.component[i], next);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_EQ(labels.component[i] == labels.component[j], find(i) == find(j));
    }
  }
}

TEST_P(RegionGraphTest, EdgeListFunctionsAgreeWithTheGraph) {
  // Components from the edge list equal those of the Boost graph, and appending the edges of
  // the last regions to the edge list of the others gives the full edge list.
  const VoxelRegionIndex index(regions_, grid_.size());
  const std::vector<RegionEdgeRecord> all = confirmedEdges(grid_, regions_);
  const ComponentLabels from_graph = connectedComponents(makeRegionGraph(regions_.size(), all));
  const ComponentLabels from_edges = connectedComponents(regions_.size(), all);
  EXPECT_EQ(from_edges.count, from_graph.count);
  EXPECT_EQ(from_edges.component, from_graph.component);

  const std::size_t first_new = regions_.size() - 5;
  std::vector<RegionEdgeRecord> edges;
  for (const RegionEdgeRecord& e : all) {
    if (e.v < first_new) edges.push_back(e);
  }
  GraphStats stats;
  appendEdgesOf(grid_.frame(), regions_, index, first_new, GraphOptions{}, edges, &stats);
  ASSERT_EQ(edges.size(), all.size());
  const auto new_edges = std::count_if(all.begin(), all.end(),
                                       [&](const RegionEdgeRecord& e) { return e.v >= first_new; });
  EXPECT_EQ(stats.confirmed_edges, new_edges);
  EXPECT_EQ(stats.candidate_pairs + stats.contact_candidates,
            stats.confirmed_edges + stats.rejected_pairs);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(edges[i].u, all[i].u);
    EXPECT_EQ(edges[i].v, all[i].v);
    EXPECT_EQ(edges[i].edge.witness_m, all[i].edge.witness_m);
  }
}

TEST_P(RegionGraphTest, AssignReplacesAGraphInPlace) {
  // assignRegionGraph over a graph that already holds other vertices and edges leaves exactly
  // the graph makeRegionGraph builds: same vertices, same edges in the same order.
  const std::vector<RegionEdgeRecord> all = confirmedEdges(grid_, regions_);
  ASSERT_FALSE(all.empty());
  const RegionGraph expected = makeRegionGraph(regions_.size(), all);
  const auto extra = static_cast<std::uint32_t>(regions_.size() + 3);
  RegionGraph graph = makeRegionGraph(regions_.size() + 7, {{1, extra, {}}});
  assignRegionGraph(regions_.size(), all, graph);
  ASSERT_EQ(boost::num_vertices(graph), regions_.size());
  ASSERT_EQ(boost::num_edges(graph), all.size());
  for (std::size_t i = 0; i < regions_.size(); ++i) {
    EXPECT_EQ(graph[i].region, static_cast<int>(i));
    EXPECT_EQ(boost::out_degree(i, graph), boost::out_degree(i, expected));
  }
  std::size_t k = 0;
  for (auto [it, end] = boost::edges(graph); it != end; ++it, ++k) {
    EXPECT_EQ(boost::source(*it, graph), all[k].u);
    EXPECT_EQ(boost::target(*it, graph), all[k].v);
    EXPECT_EQ(graph[*it].witness_m, all[k].edge.witness_m);
  }
}

INSTANTIATE_TEST_SUITE_P(RandomMaps, RegionGraphTest,
                         ::testing::Values(MapCase{1, 14, 12, 10, 0.06, 80},
                                           MapCase{2, 18, 10, 8, 0.12, 90},
                                           MapCase{3, 12, 12, 12, 0.02, 60},
                                           MapCase{4, 20, 9, 7, 0.18, 120}));

// `count` regions whose voxels are random sorted sets (not grown regions): each starts below
// `start_below` and runs up to `end` in steps of 1 to `max_step` voxels.
std::vector<Region> randomVoxelSets(std::size_t count, std::size_t start_below, std::size_t end,
                                    int max_step, std::uint64_t seed) {
  TestRng rng{seed};
  std::vector<Region> regions(count);
  for (Region& r : regions) {
    const std::size_t first = rng.below(static_cast<int>(start_below));
    for (std::size_t v = first; v < end; v += 1 + rng.below(max_step))
      r.voxels.push_back(static_cast<std::uint32_t>(v));
  }
  return regions;
}

// The index is built block by block of 4096 voxels: voxel lists spanning many blocks, with
// gaps, block-boundary voxels and an empty tail.
TEST(VoxelRegionIndex, ManyBlocksMatchBruteForce) {
  const std::size_t voxels = 5 * 4096 + 123;
  std::vector<Region> regions = randomVoxelSets(60, voxels - 20000, voxels - 300, 40, 99);
  regions[0].voxels = {0, 4095, 4096, 8191, 8192, 12288};
  regions[1].voxels = {4095};
  const VoxelRegionIndex index(regions, voxels);
  expectIndexMatchesBruteForce(index, regions, voxels);
}

// Appending regions to an index gives the index of all regions: new regions on the first and
// the last voxel of the map, several on one voxel, an empty one, and an append of nothing.
TEST(VoxelRegionIndex, AppendEqualsANewIndex) {
  const std::size_t voxels = 3 * 4096 + 17;
  std::vector<Region> regions = randomVoxelSets(40, voxels - 2000, voxels, 30, 7);
  regions[35].voxels = {0, 1};
  regions[36].voxels = {static_cast<std::uint32_t>(voxels - 1)};
  regions[37].voxels = {500, 501};
  regions[38].voxels = {500};
  regions[39].voxels = {};
  const std::vector<Region> first(regions.begin(), regions.begin() + 35);
  VoxelRegionIndex index(first, voxels);
  index.append(first, first.size());  // nothing new
  expectIndexMatchesBruteForce(index, first, voxels);
  index.append(regions, first.size());
  expectIndexMatchesBruteForce(index, regions, voxels);
  // A second batch, one region holding every voxel: more entries than the room the index keeps
  // for appending, so the storage has to grow.
  const std::size_t second = regions.size();
  regions.push_back(Region{});
  for (std::uint32_t v = 0; v < voxels; ++v)
    regions.back().voxels.push_back(v);
  regions.push_back(Region{});
  regions.back().voxels = {2, 500, static_cast<std::uint32_t>(voxels - 1)};
  index.append(regions, second);
  expectIndexMatchesBruteForce(index, regions, voxels);
}

TEST(RegionGraph, EmptyRegionSetGivesEmptyGraph) {
  const OccupancyGrid grid(4, 4, 4, 0.5);
  GraphStats stats;
  const RegionGraph graph = buildRegionGraph(grid, {}, GraphOptions{}, &stats);
  EXPECT_EQ(boost::num_vertices(graph), 0u);
  EXPECT_EQ(stats.candidate_pairs, 0);
  EXPECT_EQ(connectedComponents(graph).count, 0);
}

TEST(GraphOptions, ValidateNamesTheField) {
  GraphOptions bad_threads;
  bad_threads.threads = 0;
  try {
    bad_threads.validate();
    FAIL() << "threads = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("GraphOptions.threads"), std::string::npos) << e.what();
  }
  GraphOptions bad_radius;
  bad_radius.min_overlap_radius_m = -1.0;
  try {
    bad_radius.validate();
    FAIL() << "negative radius accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_overlap_radius_m"), std::string::npos) << e.what();
  }
  const OccupancyGrid grid(4, 4, 4, 0.5);
  EXPECT_THROW(buildRegionGraph(grid, {}, bad_threads), InputError);
}

}  // namespace
}  // namespace voxroad
