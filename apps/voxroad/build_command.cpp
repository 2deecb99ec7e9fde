// `voxroad build` and `voxroad update`: options, figures and the run (build_command.hpp).
#include "build_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>

#include "internal/run_on_threads.hpp"
#include "json_output.hpp"
#include "number_checks.hpp"
#include "progress.hpp"
#include "stats_table.hpp"
#include "voxroad/error.hpp"
#include "voxroad/geometry/lattice_volume.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {

using nlohmann::json;

namespace {

// Finest lattice cell of the volume-coverage metric (docs/benchmarks.md §2) and the most cells
// it may use; a larger map gets a proportionally coarser lattice.
constexpr double kVolumeLatticeM = 0.05;
constexpr double kMaxVolumeLatticeCells = 1.5e9;

}  // namespace

double volumeCoverage(const Roadmap& roadmap, int threads) {
  const VoxelFrame& frame = roadmap.frame();
  const AlignedBox box{frame.cornerM(), frame.maxCornerM()};
  const Vec3 extent = box.hi - box.lo;
  double cell = std::min(kVolumeLatticeM, frame.resolutionM() / 2.0);
  const double cells = extent.prod() / (cell * cell * cell);
  if (cells > kMaxVolumeLatticeCells) cell *= std::cbrt(cells / kMaxVolumeLatticeCells);
  std::vector<const HPolytope*> polys;
  polys.reserve(roadmap.regions().size());
  for (const Region& r : roadmap.regions())
    polys.push_back(&r.polytope);
  const double covered = unionVolumeOnLattice(polys, box, cell, threads);
  // The free voxels from the roadmap's occupancy bits (no grid of a byte per voxel).
  std::size_t occupied = 0;
  for (const std::uint64_t word : roadmap.occupancyBits())
    occupied += static_cast<std::size_t>(__builtin_popcountll(word));
  const double res = frame.resolutionM();
  const double free_volume = static_cast<double>(frame.voxelCount() - occupied) * res * res * res;
  return free_volume > 0.0 ? covered / free_volume : 1.0;
}

std::string mapSizeText(const VoxelFrame& frame) {
  const Vec3i& d = frame.dims();
  if (frame.isPlanar()) {
    return format("%d x %d cells of %g m (2D)", d.x(), d.y(), frame.resolutionM());
  }
  return format("%d x %d x %d voxels of %g m", d.x(), d.y(), d.z(), frame.resolutionM());
}

namespace {

Vec3 toVec(const std::vector<double>& v) {
  return Vec3(v[0], v[1], v[2]);
}

}  // namespace

void addCoverOptions(CLI::App& app, CoverArgs& args) {
  CLI::Option* sphere =
      app.add_option("--robot-radius", args.robot_radius_m,
                     "Robot sphere radius (m): every region point keeps this distance from "
                     "every obstacle voxel box (docs/robot.md)")
          ->capture_default_str()
          ->check(nonNegative());
  CLI::Option* box = app.add_option("--robot-box", args.robot_box_m,
                                    "Robot box half-extents HX HY HZ (m), centred on the point")
                         ->expected(3)
                         ->check(positive())
                         ->excludes(sphere);
  app.add_option("--robot-cylinder", args.robot_cylinder_m,
                 "Vertical robot cylinder R H (m) standing on the point (ground robots)")
      ->expected(2)
      ->check(positive())
      ->excludes(sphere)
      ->excludes(box);
  app.add_option("--mode", args.mode, "legacy | shape_aware")->capture_default_str();
  app.add_option("--max-expansions,-n", args.max_expansions,
                 "Face attempts per region (default: the cover's)")
      ->check(nonNegative());
  CLI::Option* no_repair =
      app.add_flag("--no-centre-repair", args.no_centre_repair,
                   "Do not regrow the seeds whose centre their region cuts off (docs/cover.md)");
  app.add_option("--centre-repair-expansions", args.centre_repair_expansions,
                 "Face attempts of a centre repair region")
      ->capture_default_str()
      ->excludes(no_repair);
  app.add_option("--centre-goal", args.centre_goal,
                 "Fraction of the free voxel centres the selected regions must contain")
      ->capture_default_str();
  app.add_option(
         "--tile-voxels", args.tile_voxels,
         "Longest side of a tile's core in voxels (0: automatic: one tile up to 2^24 voxels, else "
         "256, or 384 on maps with a side of at most 128; docs/cover.md)")
      ->capture_default_str()
      ->check(nonNegative());
  app.add_flag("--no-contact-edges", args.no_contact_edges,
               "Join only regions that overlap, not those side by side on a shared facet patch "
               "(docs/planning.md, contact edges)");
}

RoadmapOptions roadmapOptions(const CoverArgs& args, int threads) {
  RoadmapOptions o;
  if (!args.robot_box_m.empty()) {
    o.robot = RobotBody::box(toVec(args.robot_box_m));
  } else if (!args.robot_cylinder_m.empty()) {
    o.robot = RobotBody::cylinder(args.robot_cylinder_m[0], args.robot_cylinder_m[1]);
  } else {
    o.robot = RobotBody::sphere(args.robot_radius_m);
  }
  o.cover.decomposition.mode = parseExpansionMode(args.mode);
  if (args.max_expansions >= 0) o.cover.decomposition.max_expansions = args.max_expansions;
  o.cover.centre_repair = !args.no_centre_repair;
  o.cover.centre_repair_expansions = args.centre_repair_expansions;
  o.cover.centre_coverage_goal = args.centre_goal;
  o.cover.tile_voxels = args.tile_voxels;
  o.cover.threads = resolveThreads(threads);
  o.graph.threads = o.cover.threads;
  o.graph.contact_edges = !args.no_contact_edges;
  return o;
}

namespace {

json robotJson(const RobotBody& robot) {
  json j = {{"shape", toString(robot.shape)}};
  if (robot.shape == RobotShape::kSphere || robot.shape == RobotShape::kCylinder) {
    j["radius_m"] = robot.radius_m;
  }
  if (robot.shape == RobotShape::kBox) {
    j["half_extents_m"] = {robot.half_extents_m.x(), robot.half_extents_m.y(),
                           robot.half_extents_m.z()};
  }
  if (robot.shape == RobotShape::kCylinder) j["height_m"] = robot.height_m;
  return j;
}

}  // namespace

json statsJson(const RoadmapStats& s, const VoxelFrame& frame, double volume_coverage,
               const RobotBody& robot, const std::vector<std::string>& map_warnings) {
  json regions_at;
  const auto& fractions = coverCurveFractions();
  for (std::size_t i = 0; i < fractions.size() && i < s.cover.regions_at_grid_coverage.size();
       ++i) {
    regions_at[std::to_string(static_cast<int>(std::lround(fractions[i] * 100)))] =
        s.cover.regions_at_grid_coverage[i];
  }
  return {{"status", toString(s.status)},
          {"regions", s.regions},
          {"cover_regions", s.cover.regions},
          {"bridge_regions", s.bridge_regions},
          {"edges", s.edges},
          {"contact_edges", s.graph.contact_edges},
          {"grid_coverage", s.grid_coverage},
          {"centre_coverage", s.centre_coverage},
          {"volume_coverage", volume_coverage},
          {"regions_at", regions_at},
          {"constraints_per_poly", s.cover.mean_raw_constraints},
          {"constraints_per_poly_irredundant", s.cover.mean_irredundant_constraints},
          {"graph_components", s.graph_components},
          {"free_components", s.free_components},
          {"dropped_free_components", s.dropped_free_components},
          {"dropped_free_voxels", s.dropped_free_voxels},
          {"inflate_ms", s.inflate_ms},
          {"cover_ms", s.cover_ms},
          {"graph_ms", s.graph_ms},
          {"bridge_ms", s.bridge_ms},
          {"total_ms", s.total_ms},
          {"peak_rss_mb", peakRssMb()},
          {"tiles", s.cover.tiles},
          {"tile_voxels", s.cover.tile_voxels},
          {"robot", robotJson(robot)},
          {"dims", {frame.dims().x(), frame.dims().y(), frame.dims().z()}},
          {"map_warnings", map_warnings},
          {"resolution_m", frame.resolutionM()}};
}

// The options `build` and `update` share.
void addBuildOptions(CLI::App& cmd, BuildArgs& args) {
  addMapOptions(cmd, args.map);
  cmd.add_option("-o,--output", args.out, "Roadmap file to write (.vrm)")->required();
  addCoverOptions(cmd, args.cover);
  cmd.add_option("--threads", args.threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(nonNegative());
  cmd.add_option("--json", args.json, "Write build statistics as JSON");
  cmd.add_option("--min-free-volume", args.min_free_volume_m3,
                 "Make free components smaller than this (m^3) occupied: the specks of SLAM "
                 "maps (default 0: keep all)")
      ->check(nonNegative());
  cmd.add_option("--min-free-area", args.min_free_area_m2,
                 "2D maps (--2d): the same by area (m^2; default 0: keep all)")
      ->check(nonNegative());
}

namespace {

// What `update` says it did: the tiles it covered again, or why it built everything.
std::string updateText(const UpdateStats& u) {
  if (!u.full_rebuild_reason.empty()) {
    return "update: built everything again: the old roadmap cannot be reused (" +
           u.full_rebuild_reason + "; `voxroad info` shows what it was built with)\n";
  }
  std::string tiles;
  for (std::size_t i = 0; i < u.rebuilt_tiles.size() && i < 20; ++i)
    tiles += (i ? ", " : " (") + std::to_string(u.rebuilt_tiles[i]);
  if (u.rebuilt_tiles.size() > 20) tiles += ", ...";
  if (!u.rebuilt_tiles.empty()) tiles += ")";
  return format("update: rebuilt %zu of %d tiles%s; reused %d regions and %lld edges\n",
                u.rebuilt_tiles.size(), u.tiles, tiles.c_str(), u.regions_reused,
                static_cast<long long>(u.edges_reused));
}

}  // namespace

void runBuild(const BuildArgs& args, const GlobalOptions& global, const std::string* old_path,
              const BuildHooks& hooks) {
  refuseOverwritingInput(args.map.path, args.out, "-o");
  StageProgress progress(old_path ? "update" : "build", !global.quiet);
  std::optional<RoadmapContent> old;
  if (old_path) {
    progress.report("load old roadmap", 0.0);
    old = loadRoadmapContent(*old_path);
  }
  progress.report("load", 0.0);
  std::vector<std::string> map_warnings;
  OccupancyGrid map = loadMap(args.map, &map_warnings);
  const VoxelFrame frame = map.frame();
  RoadmapOptions options = roadmapOptions(args.cover, args.threads);
  options.source = args.map.path.empty() ? mapName(args.map) : args.map.path;
  options.unknown_policy = unknownPolicy(args.map.unknown);
  if (frame.isPlanar() && args.min_free_volume_m3 > 0.0) {
    throwInputError(
        "--min-free-volume: a 2D map's free components are measured by area; use "
        "--min-free-area M2");
  }
  if (!frame.isPlanar() && args.min_free_area_m2 > 0.0) {
    throwInputError("--min-free-area: only 2D maps (--2d) use it; use --min-free-volume M3");
  }
  options.min_free_component_m3 = args.min_free_volume_m3;
  options.min_free_component_m2 = args.min_free_area_m2;
  RoadmapStats stats;
  UpdateStats update;
  const BuildProgress stage = [&progress](BuildStage st, double fraction) {
    progress.report(toString(st), fraction);
  };
  std::optional<Roadmap> built;
  if (old) {
    built.emplace(updateRoadmap(std::move(*old), map, options, &stats, &update, stage));
    old.reset();
  } else {
    built.emplace(buildRoadmap(std::move(map), options, &stats, stage, hooks.cover_tiles));
  }
  const Roadmap& rm = *built;
  progress.report("write", 0.0);
  saveRoadmap(rm, args.out, options.cover.threads);
  progress.report("coverage", 0.0);
  const double volume = volumeCoverage(rm, options.cover.threads);
  progress.end();
  std::cout << "map " << options.source << ": " << mapSizeText(frame) << "\n"
            << (old_path ? updateText(update) : std::string())
            << format("regions %d (%d from the cover, %d bridges), edges %lld\n", stats.regions,
                      stats.cover.regions, stats.bridge_regions,
                      static_cast<long long>(stats.edges))
            << format("coverage: grid %.4f %%, centres %.4f %%, volume %.3f %%\n",
                      100 * stats.grid_coverage, 100 * stats.centre_coverage, 100 * volume)
            << format("components: graph %d, free space %d (%s)\n", stats.graph_components,
                      stats.free_components, toString(stats.status))
            << (stats.dropped_free_components > 0
                    ? format("dropped %d free components below %g %s (%lld %s made "
                             "occupied)\n",
                             stats.dropped_free_components,
                             frame.isPlanar() ? args.min_free_area_m2 : args.min_free_volume_m3,
                             frame.isPlanar() ? "m^2" : "m^3",
                             static_cast<long long>(stats.dropped_free_voxels),
                             frame.isPlanar() ? "cells" : "voxels")
                    : std::string())
            << format("time: cover %.1f ms, graph %.1f ms, bridges %.1f ms, total %.1f ms\n",
                      stats.cover_ms, stats.graph_ms, stats.bridge_ms, stats.total_ms)
            << (hooks.summary ? hooks.summary(stats) : std::string()) << "wrote " << args.out
            << std::endl;
  if (!args.json.empty()) {
    json j = statsJson(stats, rm.frame(), volume, options.robot, map_warnings);
    j["file_bytes"] = std::filesystem::file_size(args.out);
    if (old_path) {
      j["update"] = {{"full_rebuild_reason", update.full_rebuild_reason},
                     {"tiles", update.tiles},
                     {"rebuilt_tiles", update.rebuilt_tiles},
                     {"regions_reused", update.regions_reused},
                     {"edges_reused", update.edges_reused}};
    }
    if (hooks.add_json) hooks.add_json(j, stats);
    writeJsonFile(j, args.json);
  }
  if (stats.status == RoadmapStatus::kNoFreeSpace) {
    std::cerr << "voxroad: warning: the map has no free voxel"
              << (args.map.unknown == "occupied" ? " (unknown cells count as occupied; "
                                                   "--unknown free treats them as free)"
                                                 : "")
              << "; the roadmap is empty\n";
  }
  if (stats.status == RoadmapStatus::kComponentMismatch) {
    throwInputError("the region graph has ", stats.graph_components,
                    " components but free space has ", stats.free_components);
  }
}

}  // namespace voxroad::cli
