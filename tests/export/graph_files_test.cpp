// GraphML and DOT export: read back with boost::read_graphml / read_graphviz, node and edge
// counts and attribute values match the region graph.
#include <gtest/gtest.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/graphml.hpp>
#include <boost/graph/graphviz.hpp>
#include <boost/property_map/dynamic_property_map.hpp>
#include <fstream>
#include <map>
#include <sstream>

#include "export/export_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/graph_files.hpp"

namespace voxroad {
namespace {

struct ReadVertex {
  std::string node_id;
  int region = -1;
  std::string name, interior_point_m, inscribed_radius_m;
};
struct ReadEdge {
  std::string witness_m, overlap_radius_m, length_m;
};
using ReadGraph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, ReadVertex, ReadEdge>;

boost::dynamic_properties readProperties(ReadGraph& g) {
  boost::dynamic_properties dp(boost::ignore_other_properties);
  dp.property("node_id", boost::get(&ReadVertex::node_id, g));
  dp.property("region", boost::get(&ReadVertex::region, g));
  dp.property("name", boost::get(&ReadVertex::name, g));
  dp.property("interior_point_m", boost::get(&ReadVertex::interior_point_m, g));
  dp.property("inscribed_radius_m", boost::get(&ReadVertex::inscribed_radius_m, g));
  dp.property("witness_m", boost::get(&ReadEdge::witness_m, g));
  dp.property("overlap_radius_m", boost::get(&ReadEdge::overlap_radius_m, g));
  dp.property("length_m", boost::get(&ReadEdge::length_m, g));
  return dp;
}

Eigen::Vector3d parsePoint(const std::string& text) {
  std::istringstream in(text);
  Eigen::Vector3d p = Eigen::Vector3d::Constant(std::nan(""));
  in >> p.x() >> p.y() >> p.z();
  return p;
}

// Same vertex and edge sets and attribute values as the roadmap graph.
void expectSameGraph(const Roadmap& rm, const ReadGraph& g, bool ids_from_node_id) {
  ASSERT_EQ(boost::num_vertices(g), rm.regions().size());
  ASSERT_EQ(boost::num_edges(g), boost::num_edges(rm.graph()));
  std::vector<int> region_of(boost::num_vertices(g), -1);
  for (std::size_t v = 0; v < boost::num_vertices(g); ++v) {
    const ReadVertex& rv = g[v];
    const int id = ids_from_node_id ? std::stoi(rv.node_id) : static_cast<int>(v);
    ASSERT_GE(id, 0);
    ASSERT_LT(static_cast<std::size_t>(id), rm.regions().size());
    region_of[v] = id;
    EXPECT_EQ(rv.region, id);
    EXPECT_EQ(rv.name, regionName(static_cast<std::size_t>(id), rm.regions().size()));
    const Region& r = rm.regions()[static_cast<std::size_t>(id)];
    EXPECT_EQ(parsePoint(rv.interior_point_m), r.interior_point_m);
    EXPECT_EQ(std::stod(rv.inscribed_radius_m), r.inscribed_radius_m);
  }
  std::map<std::pair<int, int>, const RegionEdge*> want;
  for (auto [it, end] = boost::edges(rm.graph()); it != end; ++it) {
    const int u = static_cast<int>(boost::source(*it, rm.graph()));
    const int v = static_cast<int>(boost::target(*it, rm.graph()));
    want[{std::min(u, v), std::max(u, v)}] = &rm.graph()[*it];
  }
  for (auto [it, end] = boost::edges(g); it != end; ++it) {
    const int u = region_of[boost::source(*it, g)];
    const int v = region_of[boost::target(*it, g)];
    const auto found = want.find({std::min(u, v), std::max(u, v)});
    ASSERT_NE(found, want.end()) << "unexpected edge " << u << "-" << v;
    EXPECT_EQ(parsePoint(g[*it].witness_m), found->second->witness_m);
    EXPECT_EQ(std::stod(g[*it].overlap_radius_m), found->second->overlap_radius_m);
    EXPECT_EQ(std::stod(g[*it].length_m), found->second->length_m);
    want.erase(found);
  }
  EXPECT_TRUE(want.empty()) << want.size() << " edges missing";
}

TEST(GraphFilesExport, GraphmlReadsBackWithBoost) {
  const Roadmap& rm = test::smallExportRoadmap();
  ASSERT_GT(boost::num_edges(rm.graph()), 0U);
  const std::string path = (test::tempDir() / "graph.graphml").string();
  writeGraphml(rm, path);
  const std::string text = test::readBytes(path);
  EXPECT_NE(text.find("edgedefault=\"undirected\""), std::string::npos);
  EXPECT_NE(text.find("attr.name=\"region\" attr.type=\"int\""), std::string::npos);
  ReadGraph g;
  boost::dynamic_properties dp = readProperties(g);
  std::ifstream in(path);
  boost::read_graphml(in, g, dp);
  expectSameGraph(rm, g, false);
}

TEST(GraphFilesExport, DotReadsBackWithBoost) {
  const Roadmap& rm = test::smallExportRoadmap();
  const std::string path = (test::tempDir() / "graph.dot").string();
  writeDot(rm, path);
  const std::string text = test::readBytes(path);
  EXPECT_EQ(text.rfind("graph ", 0), 0U) << "not an undirected graph: " << text.substr(0, 40);
  EXPECT_EQ(text.find("->"), std::string::npos);
  ReadGraph g;
  boost::dynamic_properties dp = readProperties(g);
  ASSERT_TRUE(boost::read_graphviz(text, g, dp, "node_id"));
  expectSameGraph(rm, g, true);
}

TEST(GraphFilesExport, UnwritablePathsThrowNamingThePath) {
  const auto dir = test::tempDir();
  for (const std::string ext : {".graphml", ".dot"}) {
    const std::string bad = (dir / "missing" / ("graph" + ext)).string();
    try {
      if (ext == ".dot")
        writeDot(test::smallExportRoadmap(), bad);
      else
        writeGraphml(test::smallExportRoadmap(), bad);
      FAIL() << "expected InputError for " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace voxroad
