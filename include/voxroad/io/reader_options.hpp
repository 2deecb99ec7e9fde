/// @file
/// Options of the optional map readers (OctoMap, point clouds, meshes). They live apart from
/// the readers, which are optional targets, so that readMap (read_map.hpp) can pass them on in
/// every build.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/unknown_policy.hpp"

namespace voxroad {

/// Options of readOctomap.
struct OctomapOptions {
  /// Treatment of space that no leaf of the tree covers (unknown space).
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// Map box in world metres. Unset: the bounding box of the tree's leaves (every known leaf,
  /// free or occupied, with its full extent). With the tree's resolution the box is widened
  /// outwards to the tree's voxel boundaries; space of the box outside the tree is unknown.
  std::optional<AlignedBox> crop_m;
  /// Voxel size of the grid. 0: the tree's resolution (each grid voxel is one tree voxel,
  /// exact). Other values resample conservatively: a voxel is occupied if it overlaps an
  /// occupied tree voxel, else unknown (per `unknown`) if it overlaps an unknown one, else free;
  /// the grid's corner is then the box's lower corner.
  double resolution_m = 0.0;
  /// Largest grid (voxels) to allocate, checked before the allocation: a far stray point or
  /// a tiny resolution can ask for billions (> 0).
  std::uint64_t max_voxels = 500'000'000;
};

/// Options of readPointCloud.
struct PointCloudOptions {
  /// Voxel size in metres; required (must be positive and finite, the default 0 is rejected).
  double resolution_m = 0.0;
  /// Points outside this box (closed, world metres) are dropped before the map box is computed.
  std::optional<AlignedBox> crop_m;
  /// Free margin added on every side of the points' bounding box (metres, >= 0).
  double padding_m = 0.0;
  /// Largest grid (voxels) to allocate, checked before the allocation: a far stray point or
  /// a tiny resolution can ask for billions (> 0).
  std::uint64_t max_voxels = 500'000'000;
  /// Called with one line when points were dropped for a NaN or infinite coordinate, with the
  /// counts. Empty: no warnings.
  std::function<void(const std::string&)> on_warning;
};

/// Options of readMesh.
struct MeshOptions {
  /// Voxel size in metres; required (must be positive and finite, the default 0 is rejected).
  double resolution_m = 0.0;
  /// Crop box (closed, world metres, after unit scale and up-axis conversion). Triangles that do
  /// not touch it are dropped (e.g. stray geometry far from a building); the map box is clipped
  /// to it.
  std::optional<AlignedBox> crop_m;
  /// Also occupy the inside of closed parts: free space is flood-filled (6-connected) from the
  /// free voxels of the grid boundary; free voxels it does not reach become occupied.
  bool fill_closed = false;
  /// Free margin added on every side of the map box (metres, >= 0).
  double padding_m = 0.0;
  /// Largest grid (voxels) to allocate, checked before the allocation: a far stray point or
  /// a tiny resolution can ask for billions (> 0).
  std::uint64_t max_voxels = 500'000'000;
  /// Called with one line when the mesh has faces that are not voxelised (points, lines,
  /// triangles with a non-finite corner), with the counts. Empty: no warnings.
  std::function<void(const std::string&)> on_warning;
};

}  // namespace voxroad
