// Prints, for each map and sphere radius, the roadmap's regions, the free volume the body
// costs and the smallest polytope-obstacle distance the independent exact check finds (it must
// be >= the radius): the table of docs/robot.md.
//
//   voxroad_clearance_report [--radii 0.05,0.1,...] [--resolution R] MAP...
//
// MAP: an NRRD file or a map_server floor-plan yaml (extruded 2.5 m, resampled to --resolution
// when given). Exits 1 if any roadmap breaks the contract.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "clearance/clearance_check.hpp"
#include "voxroad/error.hpp"
#include "voxroad/io/floorplan.hpp"
#include "voxroad/io/nrrd.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace {

using voxroad::OccupancyGrid;

std::vector<double> parseList(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    out.push_back(std::stod(item));
  return out;
}

OccupancyGrid readMap(const std::string& path, double resolution_m) {
  if (std::filesystem::path(path).extension() == ".nrrd") return voxroad::readNrrd(path);
  voxroad::FloorplanOptions options;
  options.resolution_m = resolution_m;
  return voxroad::readFloorplan(path, options);
}

int run(int argc, char** argv) {
  std::vector<double> radii = {0.05, 0.1, 0.15, 0.2, 0.3};
  double resolution_m = 0.0;
  std::vector<std::string> maps;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--radii" && i + 1 < argc) {
      radii = parseList(argv[++i]);
    } else if (arg == "--resolution" && i + 1 < argc) {
      resolution_m = std::stod(argv[++i]);
    } else {
      maps.push_back(arg);
    }
  }
  if (maps.empty()) {
    std::fprintf(stderr, "usage: %s [--radii R1,R2,...] [--resolution R] MAP...\n", argv[0]);
    return 2;
  }
  std::printf(
      "| map | voxel m | radius m | regions | free volume lost | min distance m | "
      "exact pairs | check s |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
  bool ok = true;
  for (const std::string& path : maps) {
    const OccupancyGrid map = readMap(path, resolution_m);
    const double free = static_cast<double>(map.countFree());
    for (double r : radii) {
      voxroad::RoadmapOptions options;
      options.robot = voxroad::RobotBody::sphere(r);
      const voxroad::Roadmap rm = voxroad::buildRoadmap(map, options);
      const double still_free = static_cast<double>(rm.occupancyGrid().countFree());
      const auto t0 = std::chrono::steady_clock::now();
      const voxroad::test::ClearanceReport report =
          voxroad::test::checkClearance(rm.regions(), map, options.robot);
      const double check_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ok = ok && report.violations == 0;
      std::printf("| %s | %g | %g | %zu | %.1f %% | %.4f%s | %zu | %.1f |\n",
                  std::filesystem::path(path).filename().c_str(), map.resolutionM(), r,
                  rm.regions().size(), 100.0 * (1.0 - still_free / free), report.min_clearance_m,
                  report.worst_region < 0 ? " (cap)" : "", report.exact_calls, check_s);
      std::fflush(stdout);
    }
  }
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const voxroad::InputError& e) {
    std::fprintf(stderr, "voxroad_clearance_report: %s\n", e.what());
    return 2;
  }
}
