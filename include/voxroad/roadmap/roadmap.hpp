/// @file
/// Roadmap: everything a query needs after the build: the map's metadata and occupancy, the
/// regions, the region graph and the derived voxel index and component labels. Saved and loaded
/// by roadmap_file.hpp (format: docs/roadmap-format.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/cover/cover.hpp"
#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/decomp/region.hpp"
#include "voxroad/error.hpp"
#include "voxroad/graph/region_graph.hpp"
#include "voxroad/graph/region_locator.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/robot_body.hpp"
#include "voxroad/grid/unknown_policy.hpp"

namespace voxroad {

/// Metadata of the map a roadmap was built on.
struct MapInfo {
  VoxelFrame frame;  ///< where the map lies: voxels per axis, voxel edge, corner
  /// The body the occupancy was inflated for before the decomposition (grid/robot_body.hpp).
  RobotBody robot;
  /// False for a version 1-2 roadmap file built with a radius: those inflated by voxel centre
  /// distance, which does not keep the sphere clear of the obstacles (docs/robot.md).
  bool robot_clearance_exact = true;
  std::string source;  ///< where the map came from (file name, generator)
  UnknownPolicy unknown_policy = UnknownPolicy::kOccupied;  ///< what unknown source cells became
};

/// The parts a roadmap is made of: what the builder produces and the file holds. The index and
/// the component labels are not among them: Roadmap derives them.
struct RoadmapContent {
  MapInfo map;
  /// Occupancy of the (inflated) map the regions were grown on, one bit per voxel: bit
  /// `linear % 64` of word `linear / 64`, 1 = occupied, bits past the last voxel 0
  /// (packOccupancy).
  std::vector<std::uint64_t> occupancy_bits;
  DecompositionOptions decomposition;  ///< options the regions were grown with
  /// The cover options that chose the regions (their `decomposition` equals the one above;
  /// `threads` is not recorded). Empty for a roadmap read from a version-1 file or assembled
  /// by hand.
  std::optional<CoverOptions> cover;
  /// The graph options the edges were confirmed with (`threads` is not recorded). Empty for a
  /// roadmap read from a file before version 6 or assembled by hand.
  std::optional<GraphOptions> graph;
  /// How many regions, at the end of `regions`, are bridges of the connectivity repair
  /// (build_roadmap.hpp); the ones before them come from the cover. Empty when not recorded,
  /// as for `graph`.
  std::optional<std::size_t> bridge_regions;
  /// Region i is vertex i of the graph. Either every region has its convex grid
  /// (Region::voxels) or none has (a roadmap loaded without its grids).
  std::vector<Region> regions;
  /// The graph's edges, sorted by (u, v), u < v < regions.size(), no duplicates.
  std::vector<RegionEdgeRecord> edges;
  /// The program that wrote the file the roadmap was loaded from ("voxroad 0.2.0"); empty for
  /// a roadmap built in memory or read from a version 1-2 file.
  std::string writer;
  /// True for a roadmap whose cover was tiled by a file version before 8 (and saved since):
  /// its cores were cubes of CoverOptions::tile_voxels from the map's corner (the last along an
  /// axis shorter), which are not the equal cores of TileLayout on this map, so `update` does
  /// not reuse its tiles.
  bool cubic_tiles = false;

  /// Sets `map.frame` and `occupancy_bits` from a grid (source, policy and body are left as
  /// they are).
  void setMapFrom(const OccupancyGrid& grid);
};

namespace detail {
struct RoadmapAccess;
class LazyGrids;
}  // namespace detail

/// A built roadmap: the map's metadata and occupancy, the regions, the region graph, and what is
/// derived from them: the voxel -> region index and the graph's component labels.
///
/// Invariants, established by the constructor and kept because nothing changes afterwards: the
/// graph has one vertex per region and the content's edges; the index (when the regions have
/// their grids) and the component labels match the regions and the graph. On a 2D map
/// (frame().isPlanar()) every region is a prism over the layer: its rows are vertical or the
/// bottom and top faces. To change a roadmap,
/// take its content(), change that and construct a new one.
///
/// Copying copies everything; moving is free (the Boost graph, which has no move constructor,
/// is held by pointer).
class Roadmap {
 public:
  /// Checks the content, builds the graph and the component labels (the voxel index is built on
  /// first use, index()).
  /// @throws InputError naming the first inconsistency: an empty map, occupancy bits of the wrong
  /// size, a region box outside the map, a region of a 2D map that is not a prism, some regions
  /// with grids and some without, edges out of range or out of order, more bridge regions than
  /// regions.
  explicit Roadmap(RoadmapContent content);
  /// The checks of the constructor, without building anything.
  /// @throws InputError as the constructor does.
  static void checkContent(const RoadmapContent& content);
  Roadmap(const Roadmap& other);
  Roadmap& operator=(const Roadmap& other);
  Roadmap(Roadmap&&) noexcept;
  Roadmap& operator=(Roadmap&&) noexcept;
  ~Roadmap();

  const MapInfo& map() const { return map_; }
  const VoxelFrame& frame() const { return map_.frame; }
  /// A roadmap of a 2D map (VoxelFrame::isPlanar).
  bool isPlanar() const { return map_.frame.isPlanar(); }
  const DecompositionOptions& decomposition() const { return decomposition_; }
  const std::optional<CoverOptions>& cover() const { return cover_; }
  /// See RoadmapContent::graph.
  const std::optional<GraphOptions>& graphOptions() const { return graph_options_; }
  /// See RoadmapContent::bridge_regions.
  const std::optional<std::size_t>& bridgeRegions() const { return bridge_regions_; }
  const std::vector<Region>& regions() const { return regions_; }
  const Region& region(int id) const {
    VOXROAD_ASSERT(id >= 0 && static_cast<std::size_t>(id) < regions_.size(),
                   "region id out of range");
    return regions_[static_cast<std::size_t>(id)];
  }
  std::size_t regionCount() const { return regions_.size(); }
  const RegionGraph& graph() const { return *graph_; }
  std::size_t edgeCount() const { return boost::num_edges(*graph_); }
  /// The occupancy bits (see RoadmapContent::occupancy_bits).
  const std::vector<std::uint64_t>& occupancyBits() const { return occupancy_bits_; }
  const std::string& writer() const { return writer_; }
  /// RoadmapContent::cubic_tiles.
  bool cubicTiles() const { return cubic_tiles_; }

  /// False for a roadmap loaded without its grids (RoadmapLoadOptions::keep_voxels = false): no
  /// Region::voxels and no index; locate() then tests the regions whose box holds the point
  /// (through a box index).
  bool hasGrids() const { return has_grids_; }
  /// True if regionsHolding() can answer: the roadmap has its grids, or it was loaded without
  /// them and keeps the file's (compact) grid blocks to decode a grid when asked.
  bool canFindGrids() const { return has_grids_ || lazy_grids_ != nullptr; }
  /// Ids (ascending) of the regions whose convex grid holds voxel `linear` (< voxel count):
  /// through the index, or by decoding the grids of the regions whose box holds the voxel.
  /// @throws InputError if !canFindGrids(), or a kept grid block of the file does not decode.
  std::vector<int> regionsHolding(std::size_t linear) const;
  /// The voxel -> region index, built on the first call (from any thread; later calls return
  /// it): on large maps it holds several ids per free voxel (the nav2 warehouse: 721.7 M), so a
  /// roadmap that is built and saved never builds it. Requires hasGrids() (assertion).
  const VoxelRegionIndex& index() const;
  const ComponentLabels& components() const { return components_; }

  /// True if voxel `linear` (< frame().voxelCount()) is occupied.
  bool isOccupied(std::size_t linear) const {
    VOXROAD_ASSERT(linear < map_.frame.voxelCount(), "voxel index outside the map");
    return (occupancy_bits_[linear / 64] >> (linear % 64)) & 1U;
  }
  /// True if p_world is outside the map or in an occupied voxel.
  bool isOccupiedAt(const Vec3& p_world) const {
    const std::optional<std::size_t> v = map_.frame.linearAt(p_world);
    return !v || isOccupied(*v);
  }
  /// The occupancy as a grid.
  OccupancyGrid occupancyGrid() const;

  /// Point location over this roadmap's regions (valid while the roadmap lives).
  RegionLocator locator() const {
    return RegionLocator(map_.frame, regions_, has_grids_ ? &index() : nullptr, &box_index_);
  }
  /// Ids (ascending) of the regions whose polytope contains p_world to within tol metres
  /// (RegionLocator::locate).
  std::vector<int> locate(const Vec3& p_world, double tol = kGeometryTolerance) const {
    return locator().locate(p_world, tol);
  }

  /// Component id of a region.
  int componentOf(int region) const {
    VOXROAD_ASSERT(region >= 0 && static_cast<std::size_t>(region) < components_.component.size(),
                   "region id out of range");
    return components_.component[static_cast<std::size_t>(region)];
  }
  /// Number of connected components of the region graph.
  int componentCount() const { return components_.count; }

  /// The graph's edges, sorted by (u, v) with u < v.
  std::vector<RegionEdgeRecord> edges() const;
  /// A copy of the parts, to change and construct a new roadmap from.
  RoadmapContent content() const;

 private:
  friend struct detail::RoadmapAccess;
  struct Derived {};
  // Takes labels the caller derived from the same content (the builder has them).
  Roadmap(RoadmapContent content, ComponentLabels components, Derived);
  void adopt(RoadmapContent& content);

  MapInfo map_;
  std::vector<std::uint64_t> occupancy_bits_;
  DecompositionOptions decomposition_;
  std::optional<CoverOptions> cover_;
  std::optional<GraphOptions> graph_options_;
  std::optional<std::size_t> bridge_regions_;
  std::vector<Region> regions_;
  std::unique_ptr<RegionGraph> graph_;
  struct IndexOnce;                   // the index and the flag that built it once
  std::unique_ptr<IndexOnce> index_;  ///< with grids; its index built by index()
  RegionBoxIndex box_index_;          ///< built only without grids
  std::shared_ptr<const detail::LazyGrids> lazy_grids_;
  ComponentLabels components_;
  bool has_grids_ = true;
  std::string writer_;
  bool cubic_tiles_ = false;
};

}  // namespace voxroad
