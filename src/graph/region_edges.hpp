// Internal: the edge list behind the region graph, for the builder (connectivity bridges) and
// Roadmap (the graph built once, in place).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "voxroad/graph/region_graph.hpp"

namespace voxroad {

/// Adds to `edges` (sorted by (u, v), the edges among regions [0, first_new)) the confirmed
/// edges of regions first_new.. (candidates from `index`, which covers all of `regions`),
/// keeping the list sorted; stats counts the new candidates. `frame` is the map's.
void appendEdgesOf(const VoxelFrame& frame, const std::vector<Region>& regions,
                   const VoxelRegionIndex& index, std::size_t first_new,
                   const GraphOptions& options, std::vector<RegionEdgeRecord>& edges,
                   GraphStats* stats = nullptr);

/// The same with the regions holding a voxel given by `regions_at` (ascending ids; only the
/// voxels of the new regions are asked and, with options.contact_edges, their face neighbours).
void appendEdgesOf(const VoxelFrame& frame, const std::vector<Region>& regions,
                   const std::function<VoxelRegionIndex::Span(std::size_t)>& regions_at,
                   std::size_t first_new, const GraphOptions& options,
                   std::vector<RegionEdgeRecord>& edges, GraphStats* stats = nullptr);

/// The confirmed edges (confirmedEdges) of the pairs of `regions` with at least one end flagged
/// in `fresh` (one flag per region), sorted by (u, v): the edges an update of some regions
/// adds to the edges among the others. `stats` counts these pairs only.
std::vector<RegionEdgeRecord> confirmedEdgesTouching(const OccupancyGrid& grid,
                                                     const std::vector<Region>& regions,
                                                     const std::vector<std::uint8_t>& fresh,
                                                     const GraphOptions& options,
                                                     GraphStats* stats = nullptr);

/// The region graph with `region_count` vertices and these edges, added in their order.
RegionGraph makeRegionGraph(std::size_t region_count, const std::vector<RegionEdgeRecord>& edges);

/// Replaces the content of `graph` by makeRegionGraph(region_count, edges), in place. Boost's
/// adjacency_list has no move assignment: `graph = makeRegionGraph(...)` copies the whole graph.
void assignRegionGraph(std::size_t region_count, const std::vector<RegionEdgeRecord>& edges,
                       RegionGraph& graph);

}  // namespace voxroad
