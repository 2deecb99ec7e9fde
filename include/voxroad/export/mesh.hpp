/// @file
/// Triangle meshes of the region polytopes and their PLY and OBJ writers. Formats:
/// docs/exports.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "voxroad/geometry/hpolytope.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Distance (metres) within which a polytope vertex counts as lying on a row's plane, and below
/// which a face vertex counts as collinear with its neighbours (and is dropped). Above the
/// rounding error of HPolytope::vertices() for map coordinates of up to 1e4 m.
inline constexpr double kMeshPlaneToleranceM = 10.0 * kGeometryTolerance;

/// A closed triangle mesh of one convex polytope.
struct PolytopeMesh {
  std::vector<Eigen::Vector3d> vertices_m;  ///< the polytope vertices used by the triangles
  /// Vertex indices, counter-clockwise seen from outside (right-hand normal points outwards).
  std::vector<std::array<int, 3>> triangles;
};

/// Boundary mesh of a bounded polytope: vertices from HPolytope::vertices(); one planar face per
/// row that touches the polytope in a facet (rows whose plane repeats an earlier row's, or that
/// hold fewer than three non-collinear vertices, give none), its vertices ordered by angle
/// around the face centroid, counter-clockwise about the row's outward normal, with collinear
/// vertices dropped, triangulated as a fan. Every edge of the result is shared by exactly two
/// triangles (once in each direction). Empty for an empty polytope. Requires a bounded polytope
/// (assertion in HPolytope::vertices()).
PolytopeMesh polytopeMesh(const HPolytope& polytope);

/// Options of writePly.
struct PlyOptions {
  bool binary = true;  ///< binary_little_endian 1.0 (default) or ascii 1.0
};

/// Writes all region polytopes (Region::polytope) as one PLY mesh: per region, its own
/// vertices (double x, y, z in world metres; uchar red, green, blue = regionColour; int region =
/// region id) and triangles (list uchar int vertex_indices, counter-clockwise seen from
/// outside), regions in id order.
/// @throws InputError naming the path if it cannot be written.
void writePly(const Roadmap& roadmap, const std::string& path, const PlyOptions& options = {});

/// Options of writeObj.
struct ObjOptions {
  /// Also write the material library next to the OBJ (the OBJ path with its extension replaced
  /// by ".mtl"), one material per region named like the region with Kd = regionColour, and
  /// reference it with `mtllib` / `usemtl`.
  bool write_mtl = true;
};

/// Path of the material library writeObj writes for `obj_path` (extension replaced by ".mtl").
std::string objMaterialPath(const std::string& obj_path);

/// Writes all region polytopes as one Wavefront OBJ: per region an object `o region_NNNNN`
/// (regionName), its vertices (`v x y z`, world metres, full precision) and triangles (`f a b c`,
/// 1-based, counter-clockwise seen from outside), regions in id order; with options.write_mtl
/// also the .mtl file (objMaterialPath).
/// @throws InputError naming the path (of the OBJ or the MTL) if it cannot be written.
void writeObj(const Roadmap& roadmap, const std::string& path, const ObjOptions& options = {});

}  // namespace voxroad
