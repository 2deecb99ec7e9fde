/// @file
/// The region graph as GraphML and Graphviz DOT, written with boost::write_graphml and
/// boost::write_graphviz_dp. Attributes: docs/exports.md.
#pragma once

#include <string>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Options of writeGraphml (none yet; the struct keeps the writers' signatures uniform).
struct GraphmlOptions {};

/// Writes the region graph as undirected GraphML, node `nI` being region I (ordered). Node
/// attributes: `region` (int), `name` (regionName), `interior_point_m` ("x y z"),
/// `inscribed_radius_m`; edge attributes: `witness_m` ("x y z"), `overlap_radius_m`,
/// `length_m`. Real values are written as round-trip decimal text and declared
/// attr.type="string" (boost's dynamic_properties would print attr.type="double" values with
/// only six significant digits).
/// @throws InputError naming the path if it cannot be written.
void writeGraphml(const Roadmap& roadmap, const std::string& path,
                  const GraphmlOptions& options = {});

/// Options of writeDot (none yet; kept so that all writers share one signature).
struct DotOptions {};

/// Writes the region graph as an undirected Graphviz graph: node id = region id, with the same
/// node and edge attributes as writeGraphml (values quoted where DOT needs it).
/// @throws InputError naming the path if it cannot be written.
void writeDot(const Roadmap& roadmap, const std::string& path, const DotOptions& options = {});

}  // namespace voxroad
