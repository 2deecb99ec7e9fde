// How messages name a roadmap's points, map box and robot body: shared by the library's query
// messages and the front ends (the tool, the Python module).
#pragma once

#include <cstdio>
#include <string>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// "(x, y, z)", or "(x, y)" for a point at the height of a 2D roadmap's layer.
inline std::string pointText(const MapInfo& map, const Vec3& p) {
  char buf[96];
  if (map.frame.isPlanar() && p.z() == map.frame.planeZM()) {
    std::snprintf(buf, sizeof buf, "(%g, %g)", p.x(), p.y());
  } else {
    std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p.x(), p.y(), p.z());
  }
  return buf;
}

/// The map's box for messages: "(x0, y0, z0) - (x1, y1, z1)", in 2D "(x0, y0) - (x1, y1)".
inline std::string mapBoxText(const MapInfo& map) {
  const Vec3 lo = map.frame.cornerM(), hi = map.frame.maxCornerM();
  char buf[192];
  if (map.frame.isPlanar()) {
    std::snprintf(buf, sizeof buf, "(%g, %g) - (%g, %g), layer z %g - %g", lo.x(), lo.y(), hi.x(),
                  hi.y(), lo.z(), hi.z());
  } else {
    std::snprintf(buf, sizeof buf, "(%g, %g, %g) - (%g, %g, %g)", lo.x(), lo.y(), lo.z(), hi.x(),
                  hi.y(), hi.z());
  }
  return buf;
}

/// "" for a point robot, else " or within reach of the robot body (sphere, radius 0.2 m)":
/// appended to "... is in an occupied voxel" when the occupancy was inflated for a body.
inline std::string robotReachNote(const MapInfo& map) {
  if (map.robot.isPoint()) return "";
  return " or within reach of the robot body (" + map.robot.describe() + ") of one";
}

}  // namespace voxroad
