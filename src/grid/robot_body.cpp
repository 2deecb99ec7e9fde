#include "voxroad/grid/robot_body.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

#include "dilation.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

// Squared voxel distances of the transform are exact integers in a float below 2^24, so a
// radius is compared exactly while (radius / resolution)^2 stays below that.
constexpr double kMaxRadiusVoxels = 4096.0;

void requirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throwInputError("RobotBody.", field, ": must be > 0 and finite, got ", value);
  }
}

/// `size` in voxels less the tolerance: the body of that size blocks an obstacle whose box gap
/// (in whole voxels) to the reference voxel is below the result.
double reachVoxels(double size_m, double resolution_m) {
  return (size_m - kBodyToleranceM) / resolution_m;
}

/// The largest index offset |d| along one axis at which a box of half-extent `reach` voxels
/// still overlaps an obstacle: the gap max(0, |d| - 1) must be < reach, so |d| <= ceil(reach)
/// (0 when reach <= 0). Capped at `limit`, past which a window covers the whole axis anyway.
std::size_t windowVoxels(double reach, std::size_t limit) {
  if (!(reach > 0.0)) return 0;
  if (reach >= static_cast<double>(limit)) return limit;
  return static_cast<std::size_t>(std::ceil(reach));
}

/// The grid with one layer of occupied voxels around it: "outside the map counts as occupied"
/// becomes an ordinary obstacle, and the nearest outside box of any voxel is in that layer.
OccupancyGrid padded(const OccupancyGrid& grid) {
  const double res = grid.resolutionM();
  // The corner does not matter to the inflation; the origin keeps it inside the world limits.
  OccupancyGrid out(grid.nx() + 2, grid.ny() + 2, grid.nz() + 2, res, Vec3::Zero());
  std::fill(out.cells().begin(), out.cells().end(), kOccupied);
  const auto nx = static_cast<std::size_t>(grid.nx());
  for (int z = 0; z < grid.nz(); ++z) {
    for (int y = 0; y < grid.ny(); ++y) {
      std::memcpy(out.cells().data() + out.linearIndex(1, y + 1, z + 1),
                  grid.cells().data() + grid.linearIndex(0, y, z), nx);
    }
  }
  return out;
}

/// Writes into `out` (the shape of the unpadded grid) the cells for which blocked(padded
/// linear index, unpadded linear index) is true as occupied, the others as free.
template <typename Blocked>
void cropInto(const OccupancyGrid& pad, OccupancyGrid& out, Blocked blocked) {
  std::uint8_t* cells = out.cells().data();
  std::size_t linear = 0;
  for (int z = 0; z < out.nz(); ++z) {
    for (int y = 0; y < out.ny(); ++y) {
      std::size_t p = pad.linearIndex(1, y + 1, z + 1);
      for (int x = 0; x < out.nx(); ++x, ++linear, ++p) {
        cells[linear] = blocked(p, linear) ? kOccupied : kFree;
      }
    }
  }
}

/// Sphere (and, with along_z false, the horizontal disc of a cylinder): the squared box gap of
/// voxel a to obstacle o is sum_axis max(0, |a - o| - 1)^2 = min over the 27 voxels o + e
/// (e in {-1, 0, 1}^3) of |a - (o + e)|^2, so it is the squared distance transform of the
/// obstacles dilated by one voxel (in the transform's axes).
std::vector<float> squaredBoxGaps(OccupancyGrid pad, bool along_z, int threads) {
  const detail::AxisWindow one{1, 1};
  detail::dilate(pad, {one, one, along_z ? one : detail::AxisWindow{}});
  return detail::squaredDistanceTransformVoxels(pad, threads, along_z);
}

OccupancyGrid inflateSphere(const OccupancyGrid& grid, double radius_m, int threads) {
  const double reach = reachVoxels(radius_m, grid.resolutionM());
  if (!(reach > 0.0)) return grid;
  const OccupancyGrid pad = padded(grid);
  const std::vector<float> gap_sq = squaredBoxGaps(pad, true, threads);
  const double limit_sq = reach * reach;
  OccupancyGrid out = grid;
  cropInto(pad, out, [&](std::size_t p, std::size_t linear) {
    return grid.cells()[linear] != kFree || static_cast<double>(gap_sq[p]) < limit_sq;
  });
  return out;
}

/// The box, or on a 2D map its footprint (no window along z).
OccupancyGrid inflateBox(const OccupancyGrid& grid, const Vec3& half_extents_m) {
  OccupancyGrid pad = padded(grid);
  const Vec3i dims = pad.dims();
  std::array<detail::AxisWindow, 3> windows;
  const int axes = grid.frame().isPlanar() ? 2 : 3;
  for (int axis = 0; axis < axes; ++axis) {
    const std::size_t k = windowVoxels(reachVoxels(half_extents_m[axis], grid.resolutionM()),
                                       static_cast<std::size_t>(dims[axis]));
    windows[static_cast<std::size_t>(axis)] = {k, k};
  }
  detail::dilate(pad, windows);
  OccupancyGrid out = grid;
  cropInto(pad, out, [&](std::size_t p, std::size_t) { return pad.cells()[p] != kFree; });
  return out;
}

/// A cylinder standing on reference point p spans z in [p_z, p_z + h]: it meets obstacle
/// layer k_o from voxel layer k_a when 0 <= k_o - k_a and the gap (k_o - k_a - 1) voxels is
/// below h, so the obstacles are first dilated downwards, then treated as discs in each slice.
OccupancyGrid inflateCylinder(const OccupancyGrid& grid, double radius_m, double height_m,
                              int threads) {
  OccupancyGrid column = padded(grid);
  const std::size_t kz = windowVoxels(reachVoxels(height_m, grid.resolutionM()),
                                      static_cast<std::size_t>(column.nz()));
  detail::dilate(column, {detail::AxisWindow{}, detail::AxisWindow{}, detail::AxisWindow{0, kz}});
  const double reach = reachVoxels(radius_m, grid.resolutionM());
  std::vector<float> gap_sq;
  if (reach > 0.0) gap_sq = squaredBoxGaps(column, false, threads);
  const double limit_sq = reach * reach;
  OccupancyGrid out = grid;
  cropInto(column, out, [&](std::size_t p, std::size_t) {
    return column.cells()[p] != kFree ||
           (!gap_sq.empty() && static_cast<double>(gap_sq[p]) < limit_sq);
  });
  return out;
}

}  // namespace

const char* toString(RobotShape shape) {
  switch (shape) {
    case RobotShape::kPoint:
      return "point";
    case RobotShape::kSphere:
      return "sphere";
    case RobotShape::kBox:
      return "box";
    case RobotShape::kCylinder:
      return "cylinder";
  }
  return "unknown";
}

RobotBody RobotBody::sphere(double radius_m) {
  if (!(radius_m >= 0.0) || !std::isfinite(radius_m)) {
    throwInputError("RobotBody.radius_m: must be >= 0 and finite, got ", radius_m);
  }
  if (radius_m == 0.0) return point();
  RobotBody body;
  body.shape = RobotShape::kSphere;
  body.radius_m = radius_m;
  return body;
}

RobotBody RobotBody::box(const Vec3& half_extents_m) {
  RobotBody body;
  body.shape = RobotShape::kBox;
  body.half_extents_m = half_extents_m;
  body.validate();
  return body;
}

RobotBody RobotBody::cylinder(double radius_m, double height_m) {
  RobotBody body;
  body.shape = RobotShape::kCylinder;
  body.radius_m = radius_m;
  body.height_m = height_m;
  body.validate();
  return body;
}

void RobotBody::validate() const {
  const bool uses_radius = shape == RobotShape::kSphere || shape == RobotShape::kCylinder;
  if (uses_radius) {
    requirePositive("radius_m", radius_m);
  } else if (radius_m != 0.0) {
    throwInputError("RobotBody.radius_m: must be 0 for a ", toString(shape), ", got ", radius_m);
  }
  if (shape == RobotShape::kBox) {
    requirePositive("half_extents_m.x", half_extents_m.x());
    requirePositive("half_extents_m.y", half_extents_m.y());
    requirePositive("half_extents_m.z", half_extents_m.z());
  } else if (half_extents_m != Vec3::Zero()) {
    throwInputError("RobotBody.half_extents_m: must be 0 for a ", toString(shape));
  }
  if (shape == RobotShape::kCylinder) {
    requirePositive("height_m", height_m);
  } else if (height_m != 0.0) {
    throwInputError("RobotBody.height_m: must be 0 for a ", toString(shape), ", got ", height_m);
  }
}

std::string RobotBody::describe() const {
  std::ostringstream out;
  out << toString(shape);
  switch (shape) {
    case RobotShape::kPoint:
      break;
    case RobotShape::kSphere:
      out << ", radius " << radius_m << " m";
      break;
    case RobotShape::kBox:
      out << ", half-extents " << half_extents_m.x() << " x " << half_extents_m.y() << " x "
          << half_extents_m.z() << " m";
      break;
    case RobotShape::kCylinder:
      out << ", radius " << radius_m << " m, height " << height_m << " m";
      break;
  }
  return out.str();
}

OccupancyGrid inflateForBody(const OccupancyGrid& grid, const RobotBody& body, int threads) {
  body.validate();
  if (threads < 1) throwInputError("inflateForBody: threads must be >= 1, got ", threads);
  if (body.isPoint() || grid.size() == 0) return grid;
  const double res = grid.resolutionM();
  const std::uint64_t padded_voxels = std::uint64_t(grid.nx() + std::uint64_t{2}) *
                                      (grid.ny() + std::uint64_t{2}) *
                                      (grid.nz() + std::uint64_t{2});
  if (padded_voxels > std::uint64_t{std::numeric_limits<std::int32_t>::max()}) {
    throwInputError("inflateForBody: the map of ", grid.nx(), " x ", grid.ny(), " x ", grid.nz(),
                    " voxels is too large to inflate: with one layer around it, it exceeds 2^31 "
                    "- 1 voxels");
  }
  constexpr int kMaxAxisVoxels = (1 << 20) - 2;  // the distance transform's limit, less the layer
  if (body.shape != RobotShape::kBox &&
      std::max({grid.nx(), grid.ny(), grid.nz()}) > kMaxAxisVoxels) {
    throwInputError("inflateForBody: the map has ", grid.nx(), " x ", grid.ny(), " x ", grid.nz(),
                    " voxels; a sphere or cylinder body supports at most ", kMaxAxisVoxels,
                    " per axis");
  }
  if (body.radius_m / res > kMaxRadiusVoxels) {
    throwInputError("RobotBody.radius_m: ", body.radius_m, " m is more than ", kMaxRadiusVoxels,
                    " voxels of ", res, " m");
  }
  const bool planar = grid.frame().isPlanar();
  switch (body.shape) {
    case RobotShape::kSphere:
      // On a 2D map the footprint of a sphere is the disc of a cylinder of no height.
      if (planar) return inflateCylinder(grid, body.radius_m, 0.0, threads);
      return inflateSphere(grid, body.radius_m, threads);
    case RobotShape::kBox:
      return inflateBox(grid, body.half_extents_m);
    case RobotShape::kCylinder:
      return inflateCylinder(grid, body.radius_m, planar ? 0.0 : body.height_m, threads);
    case RobotShape::kPoint:
      break;
  }
  return grid;
}

OccupancyGrid inflate(const OccupancyGrid& grid, double radius_m) {
  return inflateForBody(grid, RobotBody::sphere(radius_m));
}

}  // namespace voxroad
