/// @file
/// Roadmap: everything a query needs after the build — the map's metadata and occupancy, the
/// regions, the region graph and the derived voxel index and component labels. Saved and loaded
/// by roadmap_file.hpp (format: docs/roadmap-format.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/cover/cover.hpp"
#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/decomp/region.hpp"
#include "voxroad/error.hpp"
#include "voxroad/graph/region_graph.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/robot_body.hpp"
#include "voxroad/grid/unknown_policy.hpp"

namespace voxroad {

/// Metadata of the map a roadmap was built on.
struct MapInfo {
  Vec3i dims = Vec3i::Zero();    ///< voxels per axis
  double resolution_m = 1.0;     ///< voxel edge (metres)
  Vec3 corner_m = Vec3::Zero();  ///< world position of voxel (0, 0, 0)'s minimum corner
  /// The body the occupancy was inflated for before the decomposition (grid/robot_body.hpp).
  RobotBody robot;
  /// False for a version 1-2 roadmap file built with a radius: those inflated by voxel centre
  /// distance, which does not keep the sphere clear of the obstacles (docs/robot.md).
  bool robot_clearance_exact = true;
  std::string source;  ///< where the map came from (file name, generator)
  UnknownPolicy unknown_policy = UnknownPolicy::kOccupied;  ///< what unknown source cells became

  /// Number of voxels of the map.
  std::size_t voxelCount() const {
    return static_cast<std::size_t>(dims.x()) * static_cast<std::size_t>(dims.y()) *
           static_cast<std::size_t>(dims.z());
  }
};

/// A built roadmap.
///
/// `occupancy_bits` holds the occupancy of the (inflated) map the regions were grown on, one bit
/// per voxel in the layout of packOccupancy (bit `linear % 64` of word `linear / 64`, 1 =
/// occupied; bits past the last voxel are 0). Queries use it to tell "the point is in an obstacle"
/// apart from "the point is free but covered by no region", and to count the free voxels reachable
/// from a component.
///
/// `index` and the component labels are derived from `regions` and `graph`; call
/// rebuildIndex() after changing either (loadRoadmap does it). A roadmap loaded without its
/// grids (RoadmapLoadOptions::keep_voxels = false) has `has_grids` false: no Region::voxels, no
/// index (rebuildIndex() refuses it), and locate() tests every region's box instead.
///
/// Moving a Roadmap copies its graph (Boost's adjacency_list has a copy but no move
/// constructor): keep one where it was built or loaded, and share it by reference or pointer.
struct Roadmap {
  MapInfo map;
  DecompositionOptions decomposition;  ///< options the regions were grown with
  /// The cover options that chose the regions (their `decomposition` equals the one above;
  /// `threads` is not recorded). Empty for a roadmap read from a version-1 file or assembled
  /// by hand.
  std::optional<CoverOptions> cover;
  std::vector<Region> regions;
  RegionGraph graph;
  std::vector<std::uint64_t> occupancy_bits;
  VoxelRegionIndex index;
  ComponentLabels components;
  bool has_grids = true;  ///< false: loaded without Region::voxels and index (see above)
  /// The program that wrote the file this roadmap was loaded from ("voxroad 0.2.0"); empty for
  /// a roadmap built in memory or read from a version 1-2 file.
  std::string writer;

  /// Sets `map` geometry and `occupancy_bits` from a grid (source, policy and inflation are
  /// left as they are).
  void setMapFrom(const OccupancyGrid& grid) {
    map.dims = grid.dims();
    map.resolution_m = grid.resolutionM();
    map.corner_m = grid.cornerM();
    occupancy_bits = voxroad::packOccupancy(grid);
  }

  /// Rebuilds the voxel index and the component labels from `regions` and `graph`.
  /// @throws InputError if the roadmap has no grids (`has_grids` false).
  void rebuildIndex() {
    if (!has_grids) {
      throwInputError(
          "Roadmap::rebuildIndex: the roadmap was loaded without its grids "
          "(RoadmapLoadOptions::keep_voxels = false); load it with them to build the index");
    }
    VOXROAD_ASSERT(boost::num_vertices(graph) == regions.size(), "graph and regions disagree");
    index = VoxelRegionIndex(regions, map.voxelCount());
    components = connectedComponents(graph);
  }

  /// True if voxel `linear` (< map.voxelCount()) is occupied.
  bool isOccupied(std::size_t linear) const {
    VOXROAD_ASSERT(linear < map.voxelCount(), "voxel index outside the map");
    return (occupancy_bits[linear / 64] >> (linear % 64)) & 1U;
  }

  /// Linear index of the voxel holding p_world, or nullopt if p_world is outside the map.
  std::optional<std::size_t> voxelAt(const Vec3& p_world) const {
    const Vec3 q = (p_world - map.corner_m) / map.resolution_m;
    for (int axis = 0; axis < 3; ++axis) {
      if (!(q[axis] >= 0.0 && q[axis] < map.dims[axis])) return std::nullopt;
    }
    const auto x = static_cast<std::size_t>(q.x());
    const auto y = static_cast<std::size_t>(q.y());
    const auto z = static_cast<std::size_t>(q.z());
    const auto nx = static_cast<std::size_t>(map.dims.x());
    const auto ny = static_cast<std::size_t>(map.dims.y());
    return x + nx * (y + ny * z);
  }

  /// True if p_world is outside the map or in an occupied voxel.
  bool isOccupiedAt(const Vec3& p_world) const {
    const std::optional<std::size_t> v = voxelAt(p_world);
    return !v || isOccupied(*v);
  }

  /// The occupancy as a grid.
  OccupancyGrid occupancyGrid() const {
    OccupancyGrid grid(map.dims.x(), map.dims.y(), map.dims.z(), map.resolution_m, map.corner_m);
    for (std::size_t i = 0; i < grid.size(); ++i)
      grid.set(i, isOccupied(i) ? kOccupied : kFree);
    return grid;
  }

  /// Ids (ascending) of the regions whose polytope contains p_world to within tol metres.
  /// Requires rebuildIndex() to be current; without grids (`has_grids` false) every region's box
  /// is tested against the voxels the index would be asked for, O(regions), same answers.
  std::vector<int> locate(const Vec3& p_world, double tol = kGeometryTolerance) const {
    if (!has_grids) return locateInBoxes(p_world, tol);
    return RegionLocator(map.dims, map.resolution_m, map.corner_m, regions, index)
        .locate(p_world, tol);
  }

  /// Component id of a region (requires rebuildIndex() to be current).
  int componentOf(int region) const {
    VOXROAD_ASSERT(region >= 0 && static_cast<std::size_t>(region) < components.component.size(),
                   "region id out of range");
    return components.component[static_cast<std::size_t>(region)];
  }

  /// Number of connected components of the region graph.
  int componentCount() const { return components.count; }

 private:
  // locate() without the index: the regions whose box meets the voxels RegionLocator would look
  // at (a polytope lies in its grid, so in its box), then the same polytope test.
  std::vector<int> locateInBoxes(const Vec3& p_world, double tol) const {
    VOXROAD_ASSERT(tol >= 0.0 && tol < map.resolution_m / 4, "locate tolerance out of range");
    std::vector<int> ids;
    const std::optional<VoxelBox> near =
        voxelsNear(map.dims, map.resolution_m, map.corner_m, p_world, tol);
    if (!near) return ids;
    for (std::size_t r = 0; r < regions.size(); ++r) {
      if (regions[r].box.overlaps(*near) && regions[r].polytope.contains(p_world, tol)) {
        ids.push_back(static_cast<int>(r));
      }
    }
    return ids;
  }
};

}  // namespace voxroad
