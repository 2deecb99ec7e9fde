// Query points of the commands that read a roadmap (X Y Z, or X Y on a 2D roadmap), and how
// those commands load it.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "roadmap/roadmap_text.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {

/// What the point options say in --help.
inline constexpr const char* kPointHelp = "X Y Z (m); X Y on a 2D roadmap";

/// The point given to `what` (2 or 3 numbers, as CLI11 checked): X Y on a 2D roadmap lies at
/// its layer's height. @throws InputError naming `what` for X Y on a 3D roadmap.
inline Vec3 pointOf(const MapInfo& map, const std::vector<double>& v, const std::string& what) {
  if (v.size() == 3) return Vec3(v[0], v[1], v[2]);
  VOXROAD_ASSERT(v.size() == 2, "a point option takes 2 or 3 numbers");
  if (!map.frame.isPlanar()) {
    throwInputError(what, ": the roadmap is 3D (", map.frame.dims().z(),
                    " layers): give X Y Z, not X Y");
  }
  return map.frame.pointOnPlane(v[0], v[1]);
}
inline Vec3 pointOf(const Roadmap& rm, const std::vector<double>& v, const std::string& what) {
  return pointOf(rm.map(), v, what);
}

inline std::string pointText(const Roadmap& rm, const Vec3& p) {
  return pointText(rm.map(), p);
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

inline std::string mapBoxText(const Roadmap& rm) {
  return mapBoxText(rm.map());
}

/// The voxel of query point `p` given to `what`. @throws InputError when it is outside the map
/// or occupied (by `occupancy_bits`, RoadmapContent's layout).
inline std::size_t queryVoxel(const MapInfo& map, const std::vector<std::uint64_t>& occupancy_bits,
                              const Vec3& p, const std::string& what) {
  const std::optional<std::size_t> voxel = map.frame.linearAt(p);
  if (!voxel) {
    throwInputError(what, " ", pointText(map, p), " is outside the map ", mapBoxText(map));
  }
  if ((occupancy_bits[*voxel / 64] >> (*voxel % 64)) & 1U) {
    throwInputError(what, " ", pointText(map, p), " is in an occupied voxel", robotReachNote(map));
  }
  return *voxel;
}
inline std::size_t queryVoxel(const Roadmap& rm, const Vec3& p, const std::string& what) {
  return queryVoxel(rm.map(), rm.occupancyBits(), p, what);
}

/// The points given to options (name, numbers) of a query command.
using QueryPoints = std::vector<std::pair<std::string, std::vector<double>>>;

/// Options that load a roadmap without its grids and check each of `points` (unless empty: an
/// option not given) as soon as the occupancy is read, before the rest of the file: outside the
/// map or occupied is an InputError. `points` must outlive the load.
inline RoadmapLoadOptions leanLoad(const QueryPoints& points) {
  RoadmapLoadOptions lean;
  lean.keep_voxels = false;
  lean.after_occupancy = [&points](const MapInfo& map, const std::vector<std::uint64_t>& bits) {
    for (const auto& [what, numbers] : points) {
      if (!numbers.empty()) queryVoxel(map, bits, pointOf(map, numbers, what), what);
    }
  };
  return lean;
}

/// A roadmap for the queries that may need a grid (`plan`, `reachable`): leanLoad(points); the
/// query decodes a grid from the file's grid blocks when it needs one
/// (Roadmap::regionsHolding). A file of version 4 or older has no such blocks and is then loaded
/// with its grids.
inline Roadmap loadForQueries(const std::string& path, const QueryPoints& points) {
  RoadmapLoadOptions options = leanLoad(points);
  options.keep_voxels = roadmapFileVersion(path) < 5;
  return loadRoadmap(path, nullptr, options);
}

}  // namespace voxroad::cli
