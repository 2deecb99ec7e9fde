/// @file
/// 2D floor plans in the ROS map_server format (a yaml file naming a PGM or PNG image),
/// extruded to a 3D occupancy grid (a building storey with floor and ceiling).
///
/// Classification of a pixel follows map_server: the colour channels are averaged (alpha
/// excluded), `p = (maxval - value) / maxval` (`value / maxval` with `negate`), and the cell is
/// occupied if `p > occupied_thresh`, free if `p < free_thresh`, and unknown otherwise.
/// Image row 0 is the top of the plan (maximum y), so rows are flipped: pixel (column c, row r)
/// becomes voxel column (c, height - 1 - r).
#pragma once

#include <functional>
#include <string>

#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/grid/unknown_policy.hpp"

namespace voxroad {

/// Options of readFloorplan.
struct FloorplanOptions {
  /// Read the plan as a 2D map (VoxelFrame::isPlanar): one layer of cells, one cell thick,
  /// holding the plan, for ground robots. height_m, floor and ceiling are then not used.
  bool planar = false;
  /// Height of the extruded storey in metres; the grid has ceil(height_m / resolution) layers.
  double height_m = 2.5;
  /// Make the bottom layer (z voxel 0) occupied everywhere.
  bool floor = true;
  /// Make the top layer (z voxel nz - 1) occupied everywhere.
  bool ceiling = true;
  /// Cell size in metres. For a bare image (no yaml) it is the image's pixel size (0, "not
  /// given", is an error). For a yaml, 0 keeps the yaml's `resolution`; any other value
  /// resamples the plan to it, conservatively: a cell is occupied if any plan pixel it
  /// overlaps is occupied (unknown pixels count per `unknown`) or if it reaches beyond the
  /// plan, so no occupied pixel is lost (e.g. 0.06 m for a 0.03 m plan too large to extrude).
  double resolution_m = 0.0;
  /// What unknown cells become.
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// Called with a warning when the reader works around a problem: a yaml whose absolute
  /// `image` path does not exist (a map saved on another machine) is read from the file of the
  /// same name next to the yaml, if there is one. Empty: no warnings.
  std::function<void(const std::string&)> on_warning;

  /// @throws InputError if height_m is not positive and finite, resolution_m is negative or not
  /// finite, or unknown is not a listed policy.
  void validate() const;
};

/// Reads a ROS map_server floor plan and extrudes it to a 3D grid.
///
/// `path` is either a map_server yaml file or a bare `.pgm` / `.png` image.
///
/// The yaml is read with yaml-cpp, as map_server reads it: any YAML whose top level maps keys to
/// values (quoted or not, lists in flow `[ ]` or block `- ` form, comments anywhere). Fields
/// used:
/// - `image` (required): the image file, relative to the yaml's folder unless absolute;
/// - `resolution` (required): metres per pixel, positive;
/// - `origin`: `[x, y, yaw]`, the world position of the lower-left corner of the image
///   (default `[0, 0, 0]`). Four numbers are accepted and the fourth is ignored (the
///   `upo_lab/robbi_1.yaml` plan has `[0,0, 0.0, 0.0]`); a non-zero yaw is rejected, as voxroad
///   grids are axis-aligned;
/// - `negate` (0 / 1 / true / false, default 0), `occupied_thresh` (default 0.65),
///   `free_thresh` (default 0.196), both in [0, 1] with free_thresh <= occupied_thresh;
/// - `mode`: `trinary` (default), `scale` or `raw`. `trinary` and `scale` classify with the
///   thresholds as above; `scale` also makes fully transparent pixels (alpha 0) unknown, and
///   its intermediate "probability" values are unknown here since the grid is binary. `raw`
///   takes the averaged pixel value v (0..255, after `255 - v` if `negate`) as an occupancy
///   percentage, as map_server does: v in 0..100 is classified with the thresholds applied to
///   v / 100 (with the usual thresholds 0 is free and 100 occupied), and v > 100 (map_saver
///   writes 255) is unknown.
/// Other fields are ignored, whatever their value. A field given twice, or a used field whose
/// value is a mapping, is an error naming its line.
///
/// A bare image uses options.resolution_m, origin (0, 0, 0), negate 0, thresholds 0.65 / 0.196
/// and trinary mode.
///
/// Images are recognised by their content: PGM `P5` (binary) or `P2` (ASCII) with maxval
/// 1..255 and `#` comments anywhere in the header (bytes after the raster are ignored), or PNG
/// (grey, grey + alpha, RGB, RGBA or palette; 16-bit channels are reduced to 8 bits; no gamma
/// correction). RGB pixels are the plain average of R, G and B, as in map_server (the
/// `aws_small_warehouse` plan is an RGB PNG).
///
/// The grid: nx = image width, ny = image height, nz = ceil(height_m / resolution) layers of
/// the plan's resolution, corner (origin_x, origin_y, 0). Layer 0 is occupied if options.floor,
/// layer nz - 1 if options.ceiling; every other layer holds the plan (occupied cells occupied,
/// free cells free, unknown cells per options.unknown). With options.planar, nz = 1 and the one
/// layer holds the plan.
///
/// @throws InputError naming the file (and for the yaml the line and field) when a file is
/// missing or unreadable, the yaml is malformed or lacks a required field, a number is
/// malformed, the resolution is not positive, the origin has a non-zero yaw or the wrong number
/// of values, the image has a bad signature, zero or too large sizes, 16-bit PGM samples, a
/// pixel above maxval or truncated pixel data, a bare image comes without
/// options.resolution_m, the height leaves no layer between floor and ceiling, or the grid
/// would exceed 2^31 - 1 voxels. Never returns a partial map.
[[nodiscard]] OccupancyGrid readFloorplan(const std::string& path,
                                          const FloorplanOptions& options = {});

}  // namespace voxroad
