/// @file
/// The product's main job: map -> inflated map -> cover -> exact region graph -> Roadmap, with
/// the connectivity contract enforced: two covered points are connected in the graph exactly
/// when they are connected in free space (6-connectivity of free voxels).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "voxroad/cover/cover.hpp"
#include "voxroad/graph/region_graph.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Options of buildRoadmap.
struct RoadmapOptions {
  /// The robot's body: obstacles are inflated for it before anything else, so that the body
  /// placed at any point of any region clears every occupied voxel and stays in the map
  /// (grid/robot_body.hpp). Default: a point, the map is used as it is.
  RobotBody robot;
  CoverOptions cover;  ///< seeding and decomposition
  GraphOptions graph;  ///< exact edge confirmation
  /// Text recorded in the roadmap (file name, generator).
  std::string source;
  /// What the map reader made of unknown cells of the source map (recorded in the roadmap).
  UnknownPolicy unknown_policy = UnknownPolicy::kOccupied;
  /// Free components (6-connected, after the inflation) with less volume than this (m^3)
  /// become occupied before the cover: the specks a SLAM map leaves inside walls and clutter,
  /// which no robot reaches and which each cost regions and a graph component. The roadmap
  /// records them as occupied. 0 (default): every component is kept. For 3D maps; a 2D map
  /// (VoxelFrame::isPlanar) takes min_free_component_m2 instead.
  double min_free_component_m3 = 0.0;
  /// The same for a 2D map, by area (m^2): its one layer's thickness does not count.
  double min_free_component_m2 = 0.0;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// Outcome of buildRoadmap.
enum class RoadmapStatus {
  kOk,                 ///< graph components equal free-space components
  kComponentMismatch,  ///< bridge rounds exhausted with some free component still split
  kNoFreeSpace,        ///< the (inflated) map has no free voxel
};
const char* toString(RoadmapStatus status);

/// Summary of a build (like Ceres' Summary).
struct RoadmapStats {
  RoadmapStatus status = RoadmapStatus::kNoFreeSpace;
  CoverStats cover;                      ///< of the cover (before bridges)
  GraphStats graph;                      ///< of the final graph
  int regions = 0;                       ///< final regions, bridges included
  int bridge_regions = 0;                ///< regions added to join split components
  int bridge_rounds = 0;                 ///< repair passes run (0 when nothing was split)
  std::int64_t edges = 0;                ///< final edges
  int graph_components = 0;              ///< components of the final region graph
  int free_components = 0;               ///< 6-connected components of free voxels (after dropping)
  int dropped_free_components = 0;       ///< below RoadmapOptions::min_free_component_m3 (m2)
  std::int64_t dropped_free_voxels = 0;  ///< their voxels, made occupied
  double grid_coverage = 0.0;            ///< final, bridges included
  double centre_coverage = 0.0;          ///< final, bridges included
  double inflate_ms = 0.0;  ///< obstacle inflation (and dropping small free components)
  double cover_ms = 0.0;    ///< coverFreeSpace
  double graph_ms = 0.0;    ///< exact edges of the cover's regions and the final Boost graph
  double bridge_ms = 0.0;   ///< bridges, their edges and the components after them
  double total_ms = 0.0;    ///< whole call
};

/// The stages of buildRoadmap, in the order they run.
enum class BuildStage {
  kInflate,  ///< obstacle inflation for the body (and dropping small free components)
  kCover,    ///< coverFreeSpace
  kGraph,    ///< exact edges of the cover's regions
  kBridges,  ///< bridges where free space is connected but the graph is not, and their edges
};

/// "inflate", "cover", "graph", "bridges".
const char* toString(BuildStage stage);

/// Progress of buildRoadmap: called with fraction 0 when a stage starts and 1 when it ends, and
/// in between with the fraction of the cover done. Called on the calling thread.
using BuildProgress = std::function<void(BuildStage stage, double fraction)>;

/// Builds a roadmap of `map` (obstacles inflated for options.robot first). Region ids:
/// the cover's regions in Z-order (Morton code) of their grid boxes, then the bridges. Nearby
/// regions get nearby ids, so the per-region arrays of the graph build and of the queries are
/// read with locality (BC1: graph 11.2 -> 6.0 s, bridges 4.5 -> 3.0 s; docs/benchmarks.md §2).
/// @param progress optional callback: the stage running and the fraction of it done.
/// @param cover_tiles optional: covers the tiles of a tiled cover elsewhere (coverFreeSpace), as
/// a distributed build does; the roadmap is the same.
/// @throws InputError if the options are invalid, or the minimum free component size is given
/// for the other kind of map (min_free_component_m3 for a 2D map, m2 for a 3D one).
[[nodiscard]] Roadmap buildRoadmap(const OccupancyGrid& map, const RoadmapOptions& options,
                                   RoadmapStats* stats = nullptr,
                                   const BuildProgress& progress = {},
                                   const TileCoverer& cover_tiles = {});
/// buildRoadmap of a map the build may consume: its memory is given back once the obstacles are
/// inflated (a point robot's grid is the map itself), so a large map is not held twice.
[[nodiscard]] Roadmap buildRoadmap(OccupancyGrid&& map, const RoadmapOptions& options,
                                   RoadmapStats* stats = nullptr,
                                   const BuildProgress& progress = {},
                                   const TileCoverer& cover_tiles = {});

/// What updateRoadmap took from the old roadmap and what it made again.
struct UpdateStats {
  /// Why the old roadmap could not be used, so that everything was built again (its cover or
  /// graph options differ, it records no bridge count, its map's frame differs, ...); empty when
  /// its tiles were compared.
  std::string full_rebuild_reason;
  int tiles = 0;  ///< tiles of the cover (CoverOptions::tile_voxels; 1: untiled)
  /// Tiles covered again (ascending): those whose window's occupancy changed. Every tile on a
  /// full rebuild.
  std::vector<int> rebuilt_tiles;
  int regions_reused = 0;         ///< cover regions taken from the old roadmap
  std::int64_t edges_reused = 0;  ///< edges between them taken from it
};

/// The roadmap buildRoadmap(map, options) builds, made from `old` (a roadmap of an earlier
/// version of the map, with its grids) where the map did not change: a tile of the cover whose
/// window (core and halo, TileLayout) has the same occupancy after the inflation keeps its
/// regions, and an edge between two kept regions is kept; the other tiles are covered again,
/// their edges confirmed, and the bridges, which depend on the whole map, are made again. The
/// result is the one buildRoadmap gives, field for field (saveRoadmap writes the same bytes).
/// Needs `old` to record its cover and graph options (equal to `options`' but for the threads)
/// and its bridge count (a file of version 6 on), a tiled cover in TileLayout's equal cores (not
/// RoadmapContent::cubic_tiles), to be written by this version of voxroad (or
/// built in memory), on the same frame, with its regions in the order a build makes; else it
/// builds everything, and says why in `update`. `stats` is as buildRoadmap's, except for
/// stats->cover: its grown candidates and pruned regions are those of the rebuilt tiles, and its
/// coverage figures and curve (which the full cover computes in its own order) are not set;
/// stats->grid_coverage and centre_coverage, of the final roadmap, are.
/// @throws InputError as buildRoadmap does, or if `old` has no grids (loaded without them).
[[nodiscard]] Roadmap updateRoadmap(const Roadmap& old, const OccupancyGrid& map,
                                    const RoadmapOptions& options, RoadmapStats* stats = nullptr,
                                    UpdateStats* update = nullptr,
                                    const BuildProgress& progress = {});

/// updateRoadmap from the parts of the old roadmap (loadRoadmapContent), which it takes over:
/// no copy of its regions, and no graph or index of it is built. Its grids must be valid (in the
/// map, inside their boxes, on free voxels), as loadRoadmapContent and buildRoadmap give them;
/// a grid voxel outside the map is an assertion failure.
/// @throws InputError as above, or if `old` is not a valid content (Roadmap::checkContent).
[[nodiscard]] Roadmap updateRoadmap(RoadmapContent old, const OccupancyGrid& map,
                                    const RoadmapOptions& options, RoadmapStats* stats = nullptr,
                                    UpdateStats* update = nullptr,
                                    const BuildProgress& progress = {});

/// Fraction of free voxel centres of `grid` that lie in the polytope of at least one region
/// whose convex grid holds the voxel, on `threads` threads (the result does not depend on it).
double centreCoverage(const OccupancyGrid& grid, const std::vector<Region>& regions,
                      int threads = 1);

/// Fraction of free voxels of `grid` that lie in at least one region's convex grid, on
/// `threads` threads (the result does not depend on it).
double gridCoverage(const OccupancyGrid& grid, const std::vector<Region>& regions, int threads = 1);

}  // namespace voxroad
