// How the tool names a roadmap's robot body in messages.
#pragma once

#include <string>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::cli {

/// "" for a point robot, else " or within reach of the robot body (sphere, radius 0.2 m)":
/// appended to "... is in an occupied voxel" when the occupancy was inflated for a body.
inline std::string robotReachNote(const MapInfo& map) {
  if (map.robot.isPoint()) return "";
  return " or within reach of the robot body (" + map.robot.describe() + ") of one";
}

}  // namespace voxroad::cli
