/// @file
/// Triangle meshes (COLLADA `.dae`, Wavefront `.obj`, `.stl`) as dense occupancy grids.
///
/// Part of the optional target `voxroad::io_mesh` (built when assimp is found); this header does
/// not include any assimp header.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/io/reader_options.hpp"

namespace voxroad {

/// What readMesh found (optional out-parameter).
struct MeshStats {
  std::size_t triangles = 0;             ///< triangles of the scene (after triangulating polygons)
  std::size_t triangles_cropped = 0;     ///< dropped: not touching options.crop_m
  std::size_t lines_skipped = 0;         ///< line primitives (two-index faces), not voxelised
  std::size_t points_skipped = 0;        ///< point primitives (one-index faces), not voxelised
  std::size_t triangles_non_finite = 0;  ///< skipped: a corner with a NaN or infinite coordinate
  /// Metres per file unit: COLLADA `<unit meter>` (1 when absent), 1 for OBJ and STL.
  double unit_scale = 1.0;
  /// COLLADA `<up_axis>` ("X_UP", "Y_UP" or "Z_UP"; "Y_UP" when absent, the COLLADA default);
  /// "Z_UP" for OBJ and STL, which are taken as they are.
  std::string up_axis = "Z_UP";
};

/// Reads a triangle mesh with assimp and voxelises its surface into a grid whose z axis is up.
///
/// The format is chosen by the extension (`.dae`, `.obj`, `.stl`, any case). Polygons are
/// triangulated; points and lines are skipped (counted in MeshStats and, when there are any,
/// reported through MeshOptions::on_warning). Every node transform of the scene is applied.
/// COLLADA files are converted to metres by their `<unit meter>` and rotated from their
/// `<up_axis>` to z up (Y_UP: (x, y, z) -> (x, -z, y); X_UP: (x, y, z) -> (-y, -z, x)); OBJ and
/// STL coordinates are used as they are (metres, z up).
///
/// Voxelisation is exact (separating-axis triangle–box test, no sampling): a voxel is occupied
/// iff some kept triangle intersects it. Voxels are half-open as everywhere in voxroad (voxel i
/// spans [corner + i * res, corner + (i + 1) * res)); a triangle lying exactly on a boundary
/// between two voxels occupies only the upper one (the test box is shifted down by 1e-7 voxel).
///
/// The map box is the bounding box of the kept triangles, clipped to `crop_m`, grown by
/// `padding_m`; the grid's corner is its lower corner and it has floor(extent / res) + 1 voxels
/// per axis, so every point of a kept triangle inside the box lies in a voxel of the grid.
///
/// @param stats if not null, filled with the counts above.
/// @throws InputError naming the file when it has an unsupported extension, assimp cannot read
/// it (with assimp's error string, e.g. a missing file or a parse error), it has no triangle or
/// no triangle touches `crop_m`, or the grid would exceed 2^31 voxels; naming the option when
/// `resolution_m` is not positive and finite, `padding_m` is negative or not finite, or
/// `crop_m` is not a box with lo < hi and finite corners.
[[nodiscard]] OccupancyGrid readMesh(const std::string& path, const MeshOptions& options,
                                     MeshStats* stats = nullptr);

}  // namespace voxroad
