#include "voxroad/grid/voxel_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {

VoxelFrame VoxelFrame::asPlanar() const {
  if (dims_.z() != 1) {
    throwInputError("VoxelFrame: a 2D map has one layer, this one has ", dims_.z());
  }
  VoxelFrame out = *this;
  out.planar_ = true;
  return out;
}

VoxelFrame::VoxelFrame(const Vec3i& dims, double resolution_m, const Vec3& corner_m,
                       const char* context)
    : dims_(dims), resolution_m_(resolution_m), corner_m_(corner_m) {
  if (dims.x() <= 0 || dims.y() <= 0 || dims.z() <= 0) {
    throwInputError(context, ": dimensions must be positive, got ", dims.x(), " x ", dims.y(),
                    " x ", dims.z());
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throwInputError(context, ": resolution_m must be positive and finite, got ", resolution_m);
  }
  if (resolution_m < kMinResolutionM || resolution_m > kMaxResolutionM) {
    throwInputError(context, ": resolution_m must be between ", kMinResolutionM, " and ",
                    kMaxResolutionM, " m, got ", resolution_m);
  }
  if (!corner_m.allFinite()) throwInputError(context, ": corner_m must be finite");
  const Vec3 far_m = corner_m + resolution_m * Vec3(dims.x(), dims.y(), dims.z());
  const double reach_m = std::max(corner_m.cwiseAbs().maxCoeff(), far_m.cwiseAbs().maxCoeff());
  if (reach_m > kMaxWorldCoordinateM) {
    throwInputError(context, ": the map box from (", corner_m.x(), ", ", corner_m.y(), ", ",
                    corner_m.z(), ") to (", far_m.x(), ", ", far_m.y(), ", ", far_m.z(),
                    ") m reaches ", reach_m,
                    " m from the origin; world coordinates must stay within ", kMaxWorldCoordinateM,
                    " m so that region planes keep their precision (move the map's origin)");
  }
  const double total = static_cast<double>(dims.x()) * dims.y() * dims.z();
  if (total > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throwInputError(context, ": ", dims.x(), " x ", dims.y(), " x ", dims.z(),
                    " voxels exceed the supported maximum of 2^31 - 1");
  }
}

std::optional<VoxelBox> VoxelFrame::voxelsNear(const Vec3& p_world, double tol_m) const {
  if (!p_world.allFinite()) return std::nullopt;
  const double near = 2.0 * tol_m;
  int lo[3], hi[3];
  for (int axis = 0; axis < 3; ++axis) {
    const double q = (p_world[axis] - corner_m_[axis]) / resolution_m_;
    if (!(q > -1.0 && q < dims_[axis] + 1.0)) return std::nullopt;
    const double f = std::floor(q);
    const double frac_m = (q - f) * resolution_m_;
    lo[axis] = std::max(static_cast<int>(f) - (frac_m <= near ? 1 : 0), 0);
    hi[axis] =
        std::min(static_cast<int>(f) + (resolution_m_ - frac_m <= near ? 1 : 0), dims_[axis] - 1);
    if (lo[axis] > hi[axis]) return std::nullopt;
  }
  return VoxelBox{Voxel{lo[0], lo[1], lo[2]}, Voxel{hi[0], hi[1], hi[2]}};
}

}  // namespace voxroad
