#include "voxroad/decomp/region.hpp"

#include "voxroad/error.hpp"

namespace voxroad {

AlignedBox worldBox(const OccupancyGrid& grid, const VoxelBox& box) {
  AlignedBox out;
  out.lo = grid.minCornerOf(box.lo);
  out.hi = grid.minCornerOf(Voxel{box.hi.x + 1, box.hi.y + 1, box.hi.z + 1});
  return out;
}

AlignedBox voxelWorldBox(const OccupancyGrid& grid, const Voxel& v) {
  return worldBox(grid, VoxelBox{v, v});
}

std::vector<std::uint64_t> gridCentresInside(const OccupancyGrid& grid, const Region& region) {
  std::vector<std::uint64_t> bits((region.voxels.size() + 63) / 64, 0);
  // The rows expressed per voxel step, so that the loop over the grid needs no coordinate
  // conversion to metres.
  const HPolytope& p = region.polytope_raw;
  const int rows = p.rows();
  const VoxelBox& box = region.box;
  const Vec3 lo_centre = grid.centreOf(box.lo);
  const double res = grid.resolutionM();
  constexpr int kMaxRows = 32;
  VOXROAD_ASSERT(rows <= kMaxRows, "gridCentresInside: unexpected polytope size");
  double slack[kMaxRows], step[3][kMaxRows];
  for (int r = 0; r < rows; ++r) {
    slack[r] = p.b()[r] + kGeometryTolerance - p.A().row(r).dot(lo_centre);
    for (int a = 0; a < 3; ++a)
      step[a][r] = p.A()(r, a) * res;
  }
  const std::size_t nx = static_cast<std::size_t>(grid.nx());
  const std::size_t plane = nx * static_cast<std::size_t>(grid.ny());
  for (std::size_t i = 0; i < region.voxels.size(); ++i) {
    const std::uint32_t v = region.voxels[i];
    const int dz = static_cast<int>(v / plane) - box.lo.z;
    const int dy = static_cast<int>((v % plane) / nx) - box.lo.y;
    const int dx = static_cast<int>(v % nx) - box.lo.x;
    bool inside = true;
    for (int r = 0; r < rows && inside; ++r) {
      inside = dx * step[0][r] + dy * step[1][r] + dz * step[2][r] <= slack[r];
    }
    if (inside) bits[i / 64] |= std::uint64_t{1} << (i % 64);
  }
  return bits;
}

}  // namespace voxroad
