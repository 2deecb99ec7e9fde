/// @file
/// Region: one convex free-space polytope grown from a seed voxel, with its convex grid.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/voxel_runs.hpp"

namespace voxroad {

/// The integers a region's raw polytope is made of: the chamfers the convex-grid expansion put
/// on the edges of the region's box. With the box and the map's frame, rawPolytopeOf
/// (decomp/convex_grid.hpp) rebuilds Region::polytope_raw bit for bit, so a roadmap file stores
/// a polytope as a few small integers (docs/roadmap-format.md).
struct RegionShape {
  /// The chamfer of one box edge, between the edge's two faces (in the expansion's face order
  /// -y, +x, +y, -x, +z, -z; the edges and their faces are listed in docs/roadmap-format.md).
  struct Chamfer {
    /// 0: no chamfer. Else the plane drops `slope` voxels along the steep face's axis per
    /// voxel along the other face's axis.
    std::int32_t slope = 0;
    std::uint8_t steep = 0;    ///< which of the edge's two faces is the steep one (0 or 1)
    std::uint8_t creator = 0;  ///< which of them grew the layer that made the chamfer (0 or 1)
    /// The voxel the plane passes by: its coordinates along the two faces' axes.
    std::array<std::int32_t, 2> anchor{};

    bool operator==(const Chamfer& o) const {
      return slope == o.slope && steep == o.steep && creator == o.creator && anchor == o.anchor;
    }
  };
  std::array<Chamfer, 12> chamfers{};  ///< per box edge; all slope 0 for a box

  bool operator==(const RegionShape& o) const { return chamfers == o.chamfers; }
  /// Rows of the raw polytope: one per chamfer, then the six box faces.
  int rows() const;
};

/// The output of one convex-grid expansion (convex_grid.md, Part A.5).
struct Region {
  Voxel seed;        ///< seed voxel
  VoxelRuns voxels;  ///< the convex grid: linear voxel indices, as runs
  VoxelBox box;      ///< integer bounding box of the convex grid
  /// Polytope rows as produced by the expansion, in metres with unit normals: one row per
  /// chamfered bounding-box edge (in edge order 0..11), then the six box faces in face order.
  HPolytope polytope_raw;
  HPolytope polytope;  ///< polytope_raw without redundant rows (same set)
  /// What polytope_raw was made of (rawPolytopeOf(frame, box, *shape) == polytope_raw). Set by
  /// the expansion and the connectivity repair; empty for a region read from a roadmap file of
  /// version 4 or older, whose rows are stored as numbers.
  std::optional<RegionShape> shape;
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

/// The region's interior point and inscribed radius (Region::interior_point_m,
/// inscribed_radius_m) for `polytope` on a map of `frame`: the Chebyshev ball. On a 2D map
/// (VoxelFrame::isPlanar) the polytope is a prism over the layer and the ball is the polygon's
/// largest disc, not limited by the layer's thickness; its centre is at VoxelFrame::planeZM.
ChebyshevBall interiorBall(const HPolytope& polytope, const VoxelFrame& frame);

/// World-metre axis box of a voxel box (closed).
AlignedBox worldBox(const OccupancyGrid& grid, const VoxelBox& box);

/// World-metre box of a single voxel.
AlignedBox voxelWorldBox(const OccupancyGrid& grid, const Voxel& v);

/// The grid voxels whose centre the raw polytope contains: those v of region.voxels for which
/// region.polytope_raw contains the centre of grid.voxelOfIndex(v) (the test of
/// HPolytope::contains, tolerance kGeometryTolerance, evaluated per voxel step of the grid box).
VoxelRuns gridCentresInside(const OccupancyGrid& grid, const Region& region);

}  // namespace voxroad
