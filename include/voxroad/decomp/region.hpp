/// @file
/// Region: one convex free-space polytope grown from a seed voxel, with its convex grid.
#pragma once

#include <cstdint>
#include <vector>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// The output of one convex-grid expansion (convex_grid.md, Part A.5).
struct Region {
  Voxel seed;                         ///< seed voxel
  std::vector<std::uint32_t> voxels;  ///< the convex grid: sorted linear voxel indices
  VoxelBox box;                       ///< integer bounding box of the convex grid
  /// Polytope rows as produced by the expansion, in metres with unit normals: one row per
  /// chamfered bounding-box edge (in edge order 0..11), then the six box faces in face order.
  HPolytope polytope_raw;
  HPolytope polytope;  ///< polytope_raw without redundant rows (same set)
  /// Chebyshev centre of the polytope (strictly inside; interiorBall)
  Vec3 interior_point_m;
  /// Radius of the largest ball inside the polytope (on a 2D map, disc; interiorBall)
  double inscribed_radius_m = 0.0;

  int rawConstraints() const { return polytope_raw.rows(); }
  int irredundantConstraints() const { return polytope.rows(); }
};

/// True if row `row` of `polytope` is vertical (a_z = 0): a wall of a 2D region's prism.
inline bool isVerticalRow(const HPolytope& polytope, int row) {
  return polytope.A()(row, 2) == 0.0;
}

/// True if every row is vertical or horizontal (a = (0, 0, +-1)): a prism, as every region of a
/// 2D map is (the expansion makes such rows exactly, and a file stores them exactly).
bool isPrism(const HPolytope& polytope);

/// The region's interior point and inscribed radius (Region::interior_point_m,
/// inscribed_radius_m) for `polytope` on a map of `frame`: the Chebyshev ball. On a 2D map
/// (VoxelFrame::isPlanar) the polytope is a prism over the layer and the ball is the polygon's
/// largest disc, not limited by the layer's thickness; its centre is at VoxelFrame::planeZM.
ChebyshevBall interiorBall(const HPolytope& polytope, const VoxelFrame& frame);

/// World-metre axis box of a voxel box (closed).
AlignedBox worldBox(const OccupancyGrid& grid, const VoxelBox& box);

/// World-metre box of a single voxel.
AlignedBox voxelWorldBox(const OccupancyGrid& grid, const Voxel& v);

/// Which grid voxels' centres the raw polytope contains: bit i % 64 of word i / 64 is set when
/// region.polytope_raw contains the centre of grid.voxelOfIndex(region.voxels[i]) (the test of
/// HPolytope::contains, tolerance kGeometryTolerance, evaluated per voxel step of the grid box).
std::vector<std::uint64_t> gridCentresInside(const OccupancyGrid& grid, const Region& region);

}  // namespace voxroad
