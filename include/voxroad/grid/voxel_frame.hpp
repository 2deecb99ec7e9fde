/// @file
/// VoxelFrame: where a voxel map lies in the world (voxels per axis, voxel edge, corner), and
/// the point <-> voxel arithmetic every stage shares. Conventions as in occupancy_grid.hpp:
/// voxel (i, j, k) spans `[corner + i * res, corner + (i + 1) * res)` per axis and has linear
/// index `i + nx * (j + ny * k)`.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>

namespace voxroad {

using Vec3 = Eigen::Vector3d;
using Vec3i = Eigen::Vector3i;

/// Integer voxel coordinates.
struct Voxel {
  int x = 0;
  int y = 0;
  int z = 0;
  friend bool operator==(const Voxel& a, const Voxel& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend bool operator!=(const Voxel& a, const Voxel& b) { return !(a == b); }
};

/// The voxel across face `face` (0 to 5: -x, +x, -y, +y, -z, +z) of `v`.
inline Voxel faceNeighbour(const Voxel& v, int face) {
  Voxel n = v;
  (face / 2 == 0 ? n.x : face / 2 == 1 ? n.y : n.z) += face % 2 == 0 ? -1 : 1;
  return n;
}

/// Inclusive integer voxel box [lo, hi].
struct VoxelBox {
  Voxel lo;
  Voxel hi;
  bool contains(const Voxel& v) const {
    return v.x >= lo.x && v.y >= lo.y && v.z >= lo.z && v.x <= hi.x && v.y <= hi.y && v.z <= hi.z;
  }
  bool overlaps(const VoxelBox& o) const {
    return lo.x <= o.hi.x && o.lo.x <= hi.x && lo.y <= o.hi.y && o.lo.y <= hi.y && lo.z <= o.hi.z &&
           o.lo.z <= hi.z;
  }
};

/// Range of voxel sizes (metres): geometric tolerances (1e-9 m) are far below the smallest and
/// plane offsets stay exact enough for the largest.
inline constexpr double kMinResolutionM = 1e-3;
inline constexpr double kMaxResolutionM = 1e3;
/// Largest world coordinate (metres) of a map box: offsets of region planes up to this size keep
/// a rounding error below the geometric tolerance.
inline constexpr double kMaxWorldCoordinateM = 1e5;

/// The geometry of a voxel map, without its cells (value type). A default-constructed frame
/// has no voxels.
///
/// A frame may be a **2D map** (isPlanar; made with asPlanar, of one layer): a floor plan read
/// for a ground robot (`--2d`). z is then not a degree of freedom: a robot body is its footprint
/// on the floor (grid/robot_body.hpp), regions are prisms over the layer, and a point is given
/// by x and y (planeZM is its z). A map that merely has one layer is not one. docs/2d.md.
class VoxelFrame {
 public:
  VoxelFrame() = default;
  /// @throws InputError, before any allocation, if a dimension is not positive, the resolution
  /// is outside [kMinResolutionM, kMaxResolutionM], the corner is not finite, the map box
  /// reaches farther than kMaxWorldCoordinateM from the origin or the map has 2^31 voxels or
  /// more. Messages start with `context` (for example "OccupancyGrid").
  VoxelFrame(const Vec3i& dims, double resolution_m, const Vec3& corner_m,
             const char* context = "VoxelFrame");

  const Vec3i& dims() const { return dims_; }
  double resolutionM() const { return resolution_m_; }
  const Vec3& cornerM() const { return corner_m_; }
  /// Upper corner of the map box.
  Vec3 maxCornerM() const { return corner_m_ + resolution_m_ * dims_.cast<double>(); }
  /// True for a 2D map (see the class comment).
  bool isPlanar() const { return planar_; }
  /// This frame as a 2D map. @throws InputError unless it has one layer.
  VoxelFrame asPlanar() const;
  /// The height of the middle of the bottom layer, where a 2D map's points lie.
  double planeZM() const { return corner_m_.z() + 0.5 * resolution_m_; }
  /// The point (x, y) of a 2D map: (x, y, planeZM()).
  Vec3 pointOnPlane(double x_m, double y_m) const { return Vec3(x_m, y_m, planeZM()); }
  /// Number of voxels.
  std::size_t voxelCount() const {
    return static_cast<std::size_t>(dims_.x()) * static_cast<std::size_t>(dims_.y()) *
           static_cast<std::size_t>(dims_.z());
  }

  bool inside(const Voxel& v) const {
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims_.x() && v.y < dims_.y() &&
           v.z < dims_.z();
  }
  /// Linear index of an inside voxel.
  std::size_t linearIndex(const Voxel& v) const {
    return static_cast<std::size_t>(v.x) +
           static_cast<std::size_t>(dims_.x()) *
               (static_cast<std::size_t>(v.y) +
                static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(v.z));
  }
  /// The voxel of linear index `linear` (< voxelCount()).
  Voxel voxelOfIndex(std::size_t linear) const {
    const auto nx = static_cast<std::size_t>(dims_.x());
    const auto ny = static_cast<std::size_t>(dims_.y());
    return {static_cast<int>(linear % nx), static_cast<int>((linear / nx) % ny),
            static_cast<int>(linear / (nx * ny))};
  }

  /// p_world in voxel units: (p_world - corner) / resolution. Voxel (i, j, k) is [i, i + 1) x
  /// [j, j + 1) x [k, k + 1) there.
  Vec3 toVoxelUnits(const Vec3& p_world) const { return (p_world - corner_m_) / resolution_m_; }

  /// The voxel holding p_world, or nullopt if p_world is outside the map box (or not finite).
  std::optional<Voxel> voxelAt(const Vec3& p_world) const {
    const Vec3 q = toVoxelUnits(p_world);
    for (int axis = 0; axis < 3; ++axis) {
      if (!(q[axis] >= 0.0 && q[axis] < dims_[axis])) return std::nullopt;
    }
    return Voxel{static_cast<int>(q.x()), static_cast<int>(q.y()), static_cast<int>(q.z())};
  }
  /// Linear index of the voxel holding p_world, or nullopt if p_world is outside the map box.
  std::optional<std::size_t> linearAt(const Vec3& p_world) const {
    const std::optional<Voxel> v = voxelAt(p_world);
    if (!v) return std::nullopt;
    return linearIndex(*v);
  }

  /// World position of a voxel's minimum corner.
  Vec3 minCornerOf(const Voxel& v) const { return corner_m_ + resolution_m_ * Vec3(v.x, v.y, v.z); }
  /// World position of a voxel's maximum corner.
  Vec3 maxCornerOf(const Voxel& v) const {
    return corner_m_ + resolution_m_ * Vec3(v.x + 1.0, v.y + 1.0, v.z + 1.0);
  }
  /// World position of a voxel's centre.
  Vec3 centreOf(const Voxel& v) const {
    return corner_m_ + resolution_m_ * Vec3(v.x + 0.5, v.y + 0.5, v.z + 0.5);
  }

  /// The voxels of the map whose closed box lies within `tol_m` of p_world per axis (with twice
  /// tol_m, to absorb the rounding of p_world - corner), as one box: the voxel of p_world and,
  /// when p_world is that close to its faces, the neighbours across them. nullopt when no voxel
  /// is that close or p_world is not finite.
  std::optional<VoxelBox> voxelsNear(const Vec3& p_world, double tol_m) const;

  friend bool operator==(const VoxelFrame& a, const VoxelFrame& b) {
    return a.dims_ == b.dims_ && a.resolution_m_ == b.resolution_m_ && a.corner_m_ == b.corner_m_ &&
           a.planar_ == b.planar_;
  }
  friend bool operator!=(const VoxelFrame& a, const VoxelFrame& b) { return !(a == b); }

 private:
  Vec3i dims_ = Vec3i::Zero();
  double resolution_m_ = 1.0;
  Vec3 corner_m_ = Vec3::Zero();
  bool planar_ = false;
};

}  // namespace voxroad
