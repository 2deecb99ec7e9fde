#include "voxroad/export/graph_files.hpp"

#include <boost/graph/graphml.hpp>
#include <boost/graph/graphviz.hpp>
#include <boost/property_map/dynamic_property_map.hpp>
#include <boost/property_map/function_property_map.hpp>

#include "output_file.hpp"
#include "voxroad/export/common.hpp"

namespace voxroad {
namespace {

using Vertex = boost::graph_traits<RegionGraph>::vertex_descriptor;
using Edge = boost::graph_traits<RegionGraph>::edge_descriptor;

std::string pointText(const Eigen::Vector3d& p) {
  return formatNumber(p.x()) + ' ' + formatNumber(p.y()) + ' ' + formatNumber(p.z());
}

// The attributes shared by both formats. The maps hold references to `roadmap`.
boost::dynamic_properties graphProperties(const Roadmap& roadmap) {
  const RegionGraph& g = roadmap.graph();
  const std::vector<Region>& regions = roadmap.regions();
  const std::size_t n = regions.size();
  boost::dynamic_properties dp;
  dp.property("region", boost::make_function_property_map<Vertex>(
                            [](Vertex v) { return static_cast<int>(v); }));
  dp.property("name", boost::make_function_property_map<Vertex>(
                          [n](Vertex v) { return regionName(v, n); }));
  dp.property("interior_point_m", boost::make_function_property_map<Vertex>([&regions](Vertex v) {
                return pointText(regions[v].interior_point_m);
              }));
  dp.property("inscribed_radius_m", boost::make_function_property_map<Vertex>([&regions](Vertex v) {
                return formatNumber(regions[v].inscribed_radius_m);
              }));
  dp.property("witness_m", boost::make_function_property_map<Edge>(
                               [&g](const Edge& e) { return pointText(g[e].witness_m); }));
  dp.property("overlap_radius_m", boost::make_function_property_map<Edge>([&g](const Edge& e) {
                return formatNumber(g[e].overlap_radius_m);
              }));
  dp.property("length_m", boost::make_function_property_map<Edge>(
                              [&g](const Edge& e) { return formatNumber(g[e].length_m); }));
  return dp;
}

}  // namespace

void writeGraphml(const Roadmap& roadmap, const std::string& path, const GraphmlOptions&) {
  VOXROAD_ASSERT(boost::num_vertices(roadmap.graph()) == roadmap.regions().size(),
                 "graph and regions disagree");
  const boost::dynamic_properties dp = graphProperties(roadmap);
  detail::OutputFile file(path);
  boost::write_graphml(file.stream(), roadmap.graph(),
                       boost::get(boost::vertex_index, roadmap.graph()), dp, true);
  file.close();
}

void writeDot(const Roadmap& roadmap, const std::string& path, const DotOptions& /*options*/) {
  VOXROAD_ASSERT(boost::num_vertices(roadmap.graph()) == roadmap.regions().size(),
                 "graph and regions disagree");
  boost::dynamic_properties dp = graphProperties(roadmap);
  dp.property("node_id", boost::make_function_property_map<Vertex>(
                             [](Vertex v) { return static_cast<int>(v); }));
  detail::OutputFile file(path);
  boost::write_graphviz_dp(file.stream(), roadmap.graph(), dp, "node_id");
  file.close();
}

}  // namespace voxroad
