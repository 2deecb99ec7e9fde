// Query points of the commands that read a roadmap (X Y Z, or X Y on a 2D roadmap), and how
// those commands load it.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "voxroad/error.hpp"
#include "voxroad/roadmap/roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {

/// A roadmap for queries (`plan`, `reachable`): without its grids, which a query decodes from
/// the file's grid blocks when it needs one (Roadmap::regionsHolding); a file of version 4 or
/// older has no such blocks and is loaded with its grids.
inline Roadmap loadForQueries(const std::string& path) {
  RoadmapLoadOptions lean;
  lean.keep_voxels = false;
  std::uint32_t version = 0;
  Roadmap rm = loadRoadmap(path, &version, lean);
  if (rm.canFindGrids()) return rm;
  return loadRoadmap(path);
}

/// What the point options say in --help.
inline constexpr const char* kPointHelp = "X Y Z (m); X Y on a 2D roadmap";

/// The point given to `what` (2 or 3 numbers, as CLI11 checked): X Y on a 2D roadmap lies at
/// its layer's height. @throws InputError naming `what` for X Y on a 3D roadmap.
inline Vec3 pointOf(const Roadmap& rm, const std::vector<double>& v, const std::string& what) {
  if (v.size() == 3) return Vec3(v[0], v[1], v[2]);
  VOXROAD_ASSERT(v.size() == 2, "a point option takes 2 or 3 numbers");
  if (!rm.isPlanar()) {
    throwInputError(what, ": the roadmap is 3D (", rm.frame().dims().z(),
                    " layers): give X Y Z, not X Y");
  }
  return rm.frame().pointOnPlane(v[0], v[1]);
}

/// "(x, y, z)", or "(x, y)" for a point at the height of a 2D roadmap's layer.
inline std::string pointText(const Roadmap& rm, const Vec3& p) {
  char buf[96];
  if (rm.isPlanar() && p.z() == rm.frame().planeZM()) {
    std::snprintf(buf, sizeof buf, "(%g, %g)", p.x(), p.y());
  } else {
    std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p.x(), p.y(), p.z());
  }
  return buf;
}

/// "x y z" with 6 decimals, or "x y" on a 2D roadmap: a waypoint line.
inline std::string coordinatesText(const Roadmap& rm, const Vec3& p) {
  char buf[96];
  if (rm.isPlanar()) {
    std::snprintf(buf, sizeof buf, "%.6f %.6f", p.x(), p.y());
  } else {
    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f", p.x(), p.y(), p.z());
  }
  return buf;
}

/// The map's box for messages: "(x0, y0, z0) - (x1, y1, z1)", in 2D "(x0, y0) - (x1, y1)".
inline std::string mapBoxText(const Roadmap& rm) {
  const Vec3 lo = rm.frame().cornerM(), hi = rm.frame().maxCornerM();
  char buf[192];
  if (rm.isPlanar()) {
    std::snprintf(buf, sizeof buf, "(%g, %g) - (%g, %g), layer z %g - %g", lo.x(), lo.y(), hi.x(),
                  hi.y(), lo.z(), hi.z());
  } else {
    std::snprintf(buf, sizeof buf, "(%g, %g, %g) - (%g, %g, %g)", lo.x(), lo.y(), lo.z(), hi.x(),
                  hi.y(), hi.z());
  }
  return buf;
}

}  // namespace voxroad::cli
