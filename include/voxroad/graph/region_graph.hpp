/// @file
/// The region graph: one vertex per region, one edge per pair of regions whose polytopes
/// intersect with interior or, with contact edges, share a patch of a facet plane; plus the
/// voxel -> region index that point location (region_locator.hpp) and the connectivity bridges
/// use.
///
/// Candidate pairs are the pairs of regions whose convex grids share a voxel, found by a sweep
/// over the regions' boxes and a bit test of their voxels (not through the index). This set
/// is complete: every polytope lies in the union of its own convex grid's closed voxel boxes
/// (the safety contract of growRegion), so two polytopes whose intersection contains a ball
/// also have convex grids sharing a voxel. Voxel sharing is not sufficient (benchmarks.md §2:
/// 2-13 % of the voxel-sharing pairs do not intersect), so every candidate is confirmed exactly
/// with HPolytope::intersects, which also gives the edge's witness point.
///
/// Contact candidates are those rejected pairs and the pairs whose grids share no voxel but
/// hold the two voxels of a voxel face (boxes overlapping or one voxel apart). The set is
/// complete for the same reason: a disc of a shared plane lies in voxel boxes of both grids, so
/// it crosses a voxel both hold or lies on a face between a voxel of each. Each is confirmed
/// with HPolytope::touches.
#pragma once

#include <Eigen/Core>
#include <boost/graph/adjacency_list.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "voxroad/decomp/region.hpp"
#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Compressed (CSR) map from a voxel's linear index to the ids of the regions whose convex grid
/// contains it, sorted ascending. Memory: one offset per map voxel plus one id per (region,
/// voxel) pair; offsets are 32-bit unless the total number of pairs needs 64 bits.
class VoxelRegionIndex {
 public:
  /// A read-only view of the region ids of one voxel (ascending).
  struct Span {
    const std::uint32_t* data = nullptr;
    std::size_t count = 0;
    const std::uint32_t* begin() const { return data; }
    const std::uint32_t* end() const { return data + count; }
    std::size_t size() const { return count; }
    bool empty() const { return count == 0; }
    std::uint32_t operator[](std::size_t i) const { return data[i]; }
  };

  VoxelRegionIndex();
  /// Builds the index of `regions` on a map of `grid_voxels` voxels. Every region voxel must be
  /// below grid_voxels and the number of regions must fit 32 bits (assertions: both hold for
  /// regions produced by growRegion on that map).
  VoxelRegionIndex(const std::vector<Region>& regions, std::size_t grid_voxels);

  /// Adds regions[first_new ..] (ids first_new, ...) to the index of regions[0 .. first_new).
  /// Cheaper than a new index when few voxels are added (a few regions added to many): one pass
  /// that moves the existing lists, instead of reading every region again.
  void append(const std::vector<Region>& regions, std::size_t first_new);

  /// Region ids (ascending) whose convex grid contains voxel `linear` (< gridVoxels()).
  Span regionsAt(std::size_t linear) const;

  /// Number of map voxels the index was built for.
  std::size_t gridVoxels() const { return grid_voxels_; }
  /// Total number of (region, voxel) pairs.
  std::size_t entries() const;
  /// Bytes used by the index arrays.
  std::size_t memoryBytes() const;

  VoxelRegionIndex(const VoxelRegionIndex& other);
  VoxelRegionIndex& operator=(const VoxelRegionIndex& other);
  VoxelRegionIndex(VoxelRegionIndex&&) noexcept;
  VoxelRegionIndex& operator=(VoxelRegionIndex&&) noexcept;
  ~VoxelRegionIndex();

 private:
  struct Arrays;  // the CSR arrays, in huge pages (src/graph/region_graph.cpp)
  std::size_t grid_voxels_ = 0;
  bool wide_ = false;  ///< 64-bit offsets in use instead of 32-bit ones
  std::unique_ptr<Arrays> arrays_;
};

/// Vertex property: the id (index into the region vector) of the vertex's region.
struct RegionVertex {
  int region = -1;
};

/// Edge property of two intersecting regions: an overlap (a ball inside both polytopes) or a
/// contact (the polytopes do not overlap but share a patch of a facet plane, crossed there).
struct RegionEdge {
  Eigen::Vector3d witness_m = Eigen::Vector3d::Zero();  ///< a point inside both polytopes
  /// Radius of a ball around witness_m inside both polytopes; 0 for a contact edge, whose
  /// witness is the centre of a disc of the shared patch (HPolytope::touches).
  double overlap_radius_m = 0.0;
  double length_m = 0.0;  ///< distance between the two regions' interior points
  bool isContact() const { return overlap_radius_m == 0.0; }
};

/// Undirected region graph; vertex i is region i. Edges are stored sorted by (u, v), u < v, in
/// one vector (EdgeList vecS: one allocation for all edges instead of a list node per edge; the
/// graph is built once and never loses edges).
using RegionGraph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, RegionVertex, RegionEdge,
                          boost::no_property, boost::vecS>;

/// Options of buildRegionGraph.
struct GraphOptions {
  /// An edge needs a ball of radius > min_overlap_radius_m (metres) inside both polytopes.
  double min_overlap_radius_m = kGeometryTolerance;
  /// Contact edges: also join regions whose polytopes do not overlap but share a patch of a
  /// facet plane holding a disc of radius > min_overlap_radius_m (two boxes side by side, say).
  /// A path crosses there instead of going round (docs/planning.md, "Contact edges").
  bool contact_edges = true;
  /// Threads confirming candidate pairs (>= 1). The output does not depend on it.
  int threads = 1;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// Summary of one buildRegionGraph call.
struct GraphStats {
  std::int64_t candidate_pairs = 0;     ///< region pairs sharing at least one convex-grid voxel
  std::int64_t contact_candidates = 0;  ///< pairs with a face between voxels, none shared
  std::int64_t confirmed_edges = 0;     ///< candidates that are edges, contacts included
  std::int64_t contact_edges = 0;       ///< of which contact edges
  std::int64_t rejected_pairs = 0;      ///< candidates that are not edges
  double graph_ms = 0.0;                ///< total wall time of the call, index included
};

/// One confirmed edge between regions u < v.
struct RegionEdgeRecord {
  std::uint32_t u = 0;
  std::uint32_t v = 0;
  RegionEdge edge;
};

/// The edges of the region graph of `regions` on `grid`, sorted by (u, v) with u < v: what
/// buildRegionGraph puts into the graph, as the list a RoadmapContent takes.
/// @throws InputError if the options are invalid.
[[nodiscard]] std::vector<RegionEdgeRecord> confirmedEdges(const OccupancyGrid& grid,
                                                           const std::vector<Region>& regions,
                                                           const GraphOptions& options = {},
                                                           GraphStats* stats = nullptr);

/// Builds the region graph of `regions` (grown on `grid`).
/// @throws InputError if the options are invalid.
[[nodiscard]] RegionGraph buildRegionGraph(const OccupancyGrid& grid,
                                           const std::vector<Region>& regions,
                                           const GraphOptions& options = {},
                                           GraphStats* stats = nullptr);

/// Connected components of a region graph.
struct ComponentLabels {
  std::vector<int> component;  ///< component id per region, 0-based, in order of first region
  int count = 0;               ///< number of components
};

/// Connected components (boost::connected_components); component ids are numbered in the
/// order of their smallest region id.
[[nodiscard]] ComponentLabels connectedComponents(const RegionGraph& graph);

/// The same labels for the graph of `region_count` regions and these edges (union-find).
[[nodiscard]] ComponentLabels connectedComponents(std::size_t region_count,
                                                  const std::vector<RegionEdgeRecord>& edges);

}  // namespace voxroad
