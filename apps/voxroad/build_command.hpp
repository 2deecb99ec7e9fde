// `voxroad build` and `voxroad update` without their registration: the build's options and
// figures, shared by the tool (roadmap_commands.cpp) and the distributed build (voxroad_mpi).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "map_input.hpp"
#include "voxroad/cover/cover.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"

namespace voxroad::cli {

/// The cover options `build` and `bench cover` share.
struct CoverArgs {
  double robot_radius_m = 0.0;
  std::vector<double> robot_box_m;       // half-extents x y z
  std::vector<double> robot_cylinder_m;  // radius, height
  std::string mode = "shape_aware";
  int max_expansions = -1;
  bool no_centre_repair = false;
  int centre_repair_expansions = CoverOptions{}.centre_repair_expansions;
  double centre_goal = CoverOptions{}.centre_coverage_goal;
  int tile_voxels = 0;
  bool no_contact_edges = false;
};

/// Adds the robot body and cover options.
void addCoverOptions(CLI::App& app, CoverArgs& args);

/// The roadmap options of `args` on `threads` threads (0: all cores).
RoadmapOptions roadmapOptions(const CoverArgs& args, int threads);

/// The options of `build` and `update`.
struct BuildArgs {
  MapArgs map;
  std::string out;
  CoverArgs cover;
  int threads = 0;
  std::string json;
  double min_free_volume_m3 = 0.0;
  double min_free_area_m2 = 0.0;
};

/// Adds the map, output and build options.
void addBuildOptions(CLI::App& cmd, BuildArgs& args);

/// Fraction of the free volume the regions' polytopes cover, on a lattice (docs/benchmarks.md).
double volumeCoverage(const Roadmap& roadmap, int threads);

/// "nx x ny x nz voxels of R m", or for a 2D map "nx x ny cells of R m (2D)".
std::string mapSizeText(const VoxelFrame& frame);

/// The figures of `build --json`.
nlohmann::json statsJson(const RoadmapStats& s, const VoxelFrame& frame, double volume_coverage,
                         const RobotBody& robot, const std::vector<std::string>& map_warnings);

/// What a distributed build changes in `build`.
struct BuildHooks {
  /// Covers the tiles (buildRoadmap's cover_tiles); empty: this process does.
  TileCoverer cover_tiles;
  /// Lines printed after the figures ("ranks: ..."), from the build's figures.
  std::function<std::string(const RoadmapStats&)> summary;
  /// Adds its fields to the --json object.
  std::function<void(nlohmann::json&, const RoadmapStats&)> add_json;
};

/// `build`, or with `old_path` `update`: the map read and built (from the old roadmap's tiles
/// where its map did not change), the roadmap written, the figures printed.
void runBuild(const BuildArgs& args, const GlobalOptions& global, const std::string* old_path,
              const BuildHooks& hooks = {});

}  // namespace voxroad::cli
