/// @file
/// A self-contained HTML page with an interactive 3D view of a roadmap: occupied voxels,
/// semi-transparent region polytopes and an optional path, drawn by the three.js viewer of
/// tools/html_viewer embedded in the page. Layout: docs/exports.md.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Options of writeHtml.
struct HtmlOptions {
  /// Optional path drawn as a polyline (world metres) on top of everything, its start marked
  /// green and its goal red.
  std::vector<Eigen::Vector3d> path_m;
  /// With a path: the page opens showing only the regions it passes through
  /// (regionsAlongPath); a checkbox switches between those and all regions.
  bool path_regions_only = false;
  /// Page title; empty: "voxroad roadmap of <map source>".
  std::string title;
  double region_opacity = 0.35;  ///< opacity of the region meshes (0..1; 1 = opaque)
  bool region_edges = true;      ///< outline each region's polytope edges
  /// Initial height (world metres) above which voxels and regions are cut away (a slider on
  /// the page changes it), e.g. to look into a floor plan below its ceiling; unset: no cut.
  std::optional<double> clip_z_m;
  bool show_voxels = true;  ///< include the occupied voxels
  /// Most boxes to draw for the occupied voxels. Only exposed voxels (occupied, with a free
  /// face neighbour in the map) are drawn, merged into runs along x, one box per run; when
  /// there are more runs, every n-th one is kept so that at most this many remain, and the
  /// page says so.
  std::size_t max_boxes = 200000;
};

/// True if this build embeds the viewer bundle (tools/html_viewer/dist/viewer.min.js was
/// present at configure time); writeHtml throws otherwise.
bool htmlViewerAvailable();

/// Writes one HTML page that loads nothing from the network: the minified viewer script and
/// the roadmap data (JSON in a `<script type="application/json" id="voxroad-data">` element:
/// map dims, resolution and corner; the exposed occupied voxels as runs along x (capped); each
/// region's id, regionColour and polytopeMesh; the path) are both embedded. The page shows a 3D
/// view (drag to orbit, scroll to zoom, right-drag to pan) with checkboxes to toggle the regions,
/// the voxels and the path (and, with a path, to show only the regions along it), and a slider
/// for the cut height (clip_z_m).
/// @throws InputError if region_opacity is outside [0, 1], max_boxes is 0 while show_voxels
/// is set, a path point or clip_z_m is not finite, or the build has no viewer bundle
/// (htmlViewerAvailable()); or naming the path if the file cannot be written.
void writeHtml(const Roadmap& roadmap, const std::string& path, const HtmlOptions& options = {});

}  // namespace voxroad
