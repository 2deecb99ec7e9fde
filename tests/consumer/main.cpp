// The whole pipeline through the installed package (tests/consumer/CMakeLists.txt): write a map
// and read it back with readMap, build a roadmap for a sphere robot, save and load it, plan, export
// for Drake. The README's "Using the library from CMake" shows this program's linking.
#include <iostream>
#include <string>

#include "voxroad/export/drake.hpp"
#include "voxroad/io/nrrd.hpp"
#include "voxroad/io/read_map.hpp"
#include "voxroad/plan/roadmap_query.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  // Two rooms of 2 x 1 x 1 m (0.1 m voxels) joined by a doorway.
  voxroad::OccupancyGrid grid(40, 10, 10, 0.1);
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 10; ++y)
      if (y < 3 || y > 7 || z > 7) grid.set(voxroad::Voxel{20, y, z}, voxroad::kOccupied);
  voxroad::writeNrrd(grid, dir + "/rooms.nrrd");
  const voxroad::OccupancyGrid map = voxroad::readMap(dir + "/rooms.nrrd");

  voxroad::RoadmapOptions options;
  options.robot = voxroad::RobotBody::sphere(0.1);
  voxroad::RoadmapStats stats;
  const voxroad::Roadmap built = voxroad::buildRoadmap(map, options, &stats);
  voxroad::saveRoadmap(built, dir + "/rooms.vrm");
  const voxroad::Roadmap roadmap = voxroad::loadRoadmap(dir + "/rooms.vrm");

  const voxroad::PlanResult path =
      voxroad::planPath(roadmap, voxroad::Vec3(0.5, 0.5, 0.5), voxroad::Vec3(3.5, 0.5, 0.5), {});
  voxroad::writeDrake(roadmap, dir + "/rooms.yaml");

  const bool ok = stats.status == voxroad::RoadmapStatus::kOk &&
                  path.status == voxroad::PlanStatus::kSolved && path.length_m >= 3.0 - 1e-9 &&
                  roadmap.regions().size() == built.regions().size();
  std::cout << "voxroad consumer: " << roadmap.regions().size() << " regions, path "
            << path.length_m << " m through " << path.regions.size()
            << " regions: " << (ok ? "ok" : "FAILED") << "\n";
  return ok ? 0 : 1;
}
