#include "voxroad/decomp/region.hpp"

#include <algorithm>

#include "voxroad/error.hpp"

namespace voxroad {

int RegionShape::rows() const {
  int n = 6;
  for (const Chamfer& c : chamfers)
    n += c.slope > 0 ? 1 : 0;
  return n;
}

ChebyshevBall interiorBall(const HPolytope& polytope, const VoxelFrame& frame) {
  if (!frame.isPlanar()) return polytope.chebyshevCentre();
  // The vertical rows, between a floor and a ceiling far enough apart that no disc inside the
  // map reaches them.
  const Vec3 extent = frame.maxCornerM() - frame.cornerM();
  const double half_height = extent.x() + extent.y();
  HPolytope prism;
  for (int r = 0; r < polytope.rows(); ++r) {
    if (isVerticalRow(polytope, r))
      prism.addHalfspace(polytope.A().row(r).transpose(), polytope.b()[r]);
  }
  prism.addHalfspace(Vec3::UnitZ(), frame.planeZM() + half_height);
  prism.addHalfspace(-Vec3::UnitZ(), half_height - frame.planeZM());
  ChebyshevBall ball = prism.chebyshevCentre();
  ball.centre.z() = frame.planeZM();
  return ball;
}

AlignedBox worldBox(const OccupancyGrid& grid, const VoxelBox& box) {
  AlignedBox out;
  out.lo = grid.minCornerOf(box.lo);
  out.hi = grid.minCornerOf(Voxel{box.hi.x + 1, box.hi.y + 1, box.hi.z + 1});
  return out;
}

AlignedBox voxelWorldBox(const OccupancyGrid& grid, const Voxel& v) {
  return worldBox(grid, VoxelBox{v, v});
}

VoxelRuns gridCentresInside(const OccupancyGrid& grid, const Region& region) {
  // The rows expressed per voxel step, so that the loop over the grid needs no coordinate
  // conversion to metres.
  const HPolytope& p = region.polytope_raw;
  const int rows = p.rows();
  const VoxelBox& box = region.box;
  const Vec3 lo_centre = grid.centreOf(box.lo);
  const double res = grid.resolutionM();
  const int extent[3] = {box.hi.x - box.lo.x, box.hi.y - box.lo.y, box.hi.z - box.lo.z};
  constexpr int kMaxRows = 32;
  VOXROAD_ASSERT(rows <= kMaxRows, "gridCentresInside: unexpected polytope size");
  // Only rows that some centre of the box can violate are tested per voxel: the box faces and
  // most chamfers hold at every corner centre of the box, with a margin far above the rounding
  // of the three-term sums, so they hold at every centre in it.
  constexpr double kMargin = 1e-9;
  double slack[kMaxRows], step[3][kMaxRows];
  int active = 0;
  for (int r = 0; r < rows; ++r) {
    double row_slack = p.b()[r] + kGeometryTolerance - p.A().row(r).dot(lo_centre);
    double corner_max = 0.0;
    for (int a = 0; a < 3; ++a) {
      step[a][active] = p.A()(r, a) * res;
      corner_max += std::max(0.0, extent[a] * step[a][active]);
    }
    if (corner_max + kMargin > row_slack) slack[active++] = row_slack;
  }
  if (active == 0) return region.voxels;
  VoxelRuns inside_runs;
  // Coordinates are decoded once per run part in a map row.
  region.voxels.forEachRowPart(grid.nx(), [&](std::uint32_t first, std::uint32_t count) {
    const Voxel at = grid.voxelOfIndex(first);
    const int dy = at.y - box.lo.y, dz = at.z - box.lo.z;
    for (std::uint32_t k = 0; k < count; ++k) {
      const int dx = at.x - box.lo.x + static_cast<int>(k);
      bool inside = true;
      for (int r = 0; r < active && inside; ++r) {
        inside = dx * step[0][r] + dy * step[1][r] + dz * step[2][r] <= slack[r];
      }
      if (inside) inside_runs.push_back(first + k);
    }
    return true;
  });
  return inside_runs;
}

}  // namespace voxroad
