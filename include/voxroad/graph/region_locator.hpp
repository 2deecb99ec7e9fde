/// @file
/// Point location: which regions' polytopes contain a world point. The one place that answers
/// it, for the roadmap, the query, reachability and the OMPL checkers.
#pragma once

#include <vector>

#include "voxroad/decomp/region.hpp"
#include "voxroad/graph/region_graph.hpp"
#include "voxroad/grid/voxel_frame.hpp"

namespace voxroad {

/// The regions whose boxes meet each cell of 8 x 8 x 8 voxels of the map (CSR): the candidates of
/// point location when the regions' grids, and so the voxel index, are not at hand. Memory: one
/// offset per cell and one id per (region, cell) pair; a region whose box meets more than
/// kMaxCellsPerRegion cells (none that the expansion grows) is kept in a list tested by every
/// query instead.
class RegionBoxIndex {
 public:
  RegionBoxIndex() = default;
  /// @param frame the map the regions were grown on; every box must lie in it (assertion).
  RegionBoxIndex(const VoxelFrame& frame, const std::vector<Region>& regions);

  /// Ids (ascending) of the regions whose box overlaps `box` (voxels of the map).
  std::vector<int> overlapping(const VoxelBox& box, const std::vector<Region>& regions) const;

 private:
  static constexpr int kCellShift = 3;
  static constexpr std::int64_t kMaxCellsPerRegion = 64;
  Vec3i cells_ = Vec3i::Zero();
  std::vector<std::uint32_t> offsets_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint32_t> large_;  ///< regions of more than kMaxCellsPerRegion cells
};

/// Point location over a set of regions grown on one map. Holds references to the regions and
/// the index, which must outlive it; cheap to make (a few words), so make one where needed.
class RegionLocator {
 public:
  /// @param frame the map the regions were grown on (non-empty).
  /// @param index the voxel index of `regions` on that map, or nullptr: then every region's box
  ///   is tested instead (same answers), for roadmaps loaded without their convex grids:
  ///   through `boxes` when given (the box index of `regions`), else one by one (O(regions)).
  RegionLocator(const VoxelFrame& frame, const std::vector<Region>& regions,
                const VoxelRegionIndex* index, const RegionBoxIndex* boxes = nullptr);

  /// Ids (ascending) of the regions whose polytope contains p_world to within tol metres.
  /// Looks at the voxel of p_world and, when p_world is within tol of that voxel's boundary,
  /// at the neighbouring voxels it touches (VoxelFrame::voxelsNear), so points on voxel faces,
  /// edges and corners find the regions of every adjacent voxel. Points outside the map give no
  /// regions unless they are within tol of it. Requires 0 <= tol < resolution / 4 (assertion).
  [[nodiscard]] std::vector<int> locate(const Vec3& p_world, double tol = kGeometryTolerance) const;

  /// Ids (ascending) of the regions whose convex grid holds one of the voxels locate() looks at
  /// (without an index: whose box meets them): a superset of locate()'s result, for callers
  /// with their own containment test.
  [[nodiscard]] std::vector<int> candidates(const Vec3& p_world,
                                            double tol = kGeometryTolerance) const;

  /// Ids (ascending) of the regions whose convex grid holds voxel `linear` (< voxel count).
  /// Requires an index (assertion).
  VoxelRegionIndex::Span regionsAt(std::size_t linear) const;

  const VoxelFrame& frame() const { return frame_; }

 private:
  VoxelFrame frame_;
  const std::vector<Region>& regions_;
  const VoxelRegionIndex* index_;
  const RegionBoxIndex* boxes_;
};

}  // namespace voxroad
