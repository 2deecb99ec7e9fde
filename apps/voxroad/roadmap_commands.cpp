// `voxroad build | update | info | locate | reachable` and `voxroad bench cover`.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "commands.hpp"
#include "internal/run_on_threads.hpp"
#include "json_output.hpp"
#include "map_input.hpp"
#include "number_checks.hpp"
#include "progress.hpp"
#include "roadmap_points.hpp"
#include "stats_table.hpp"
#include "voxroad/cover/cover_bound.hpp"
#include "voxroad/error.hpp"
#include "voxroad/geometry/lattice_volume.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Finest lattice cell of the volume-coverage metric (docs/benchmarks.md §2) and the most cells
// it may use; a larger map gets a proportionally coarser lattice.
constexpr double kVolumeLatticeM = 0.05;
constexpr double kMaxVolumeLatticeCells = 1.5e9;

double volumeCoverage(const OccupancyGrid& grid, const std::vector<Region>& regions, int threads) {
  const AlignedBox box{grid.cornerM(), grid.maxCornerM()};
  const Vec3 extent = box.hi - box.lo;
  double cell = std::min(kVolumeLatticeM, grid.resolutionM() / 2.0);
  const double cells = extent.prod() / (cell * cell * cell);
  if (cells > kMaxVolumeLatticeCells) cell *= std::cbrt(cells / kMaxVolumeLatticeCells);
  std::vector<const HPolytope*> polys;
  polys.reserve(regions.size());
  for (const Region& r : regions)
    polys.push_back(&r.polytope);
  const double covered = unionVolumeOnLattice(polys, box, cell, threads);
  const double res = grid.resolutionM();
  const double free_volume = static_cast<double>(grid.countFree()) * res * res * res;
  return free_volume > 0.0 ? covered / free_volume : 1.0;
}

// "nx x ny x nz voxels of R m", or for a 2D map "nx x ny cells of R m (2D)".
std::string mapSizeText(const VoxelFrame& frame) {
  const Vec3i& d = frame.dims();
  if (frame.isPlanar()) {
    return format("%d x %d cells of %g m (2D)", d.x(), d.y(), frame.resolutionM());
  }
  return format("%d x %d x %d voxels of %g m", d.x(), d.y(), d.z(), frame.resolutionM());
}

Vec3 toVec(const std::vector<double>& v) {
  return Vec3(v[0], v[1], v[2]);
}

// The cover options `build` and `bench cover` share.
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
};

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
  app.add_option("--tile-voxels", args.tile_voxels,
                 "Side of a tile's core in voxels (0: automatic, 256 on maps above 2^24 voxels, "
                 "else one tile; docs/cover.md)")
      ->capture_default_str()
      ->check(nonNegative());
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
  return o;
}

struct BuildArgs {
  MapArgs map;
  std::string out;
  CoverArgs cover;
  int threads = 0;
  std::string json;
  double min_free_volume_m3 = 0.0;
  double min_free_area_m2 = 0.0;
};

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

json statsJson(const RoadmapStats& s, const OccupancyGrid& grid, double volume_coverage,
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
          {"dims", {grid.nx(), grid.ny(), grid.nz()}},
          {"map_warnings", map_warnings},
          {"resolution_m", grid.resolutionM()}};
}

// The regions a query point belongs to: polytopes containing it, else (for a free voxel whose
// centre region set misses the point) the regions whose convex grid holds its voxel.
std::vector<int> queryRegions(const Roadmap& rm, const Vec3& p, const std::string& what) {
  const std::size_t voxel = queryVoxel(rm, p, what);
  std::vector<int> ids = rm.locate(p);
  if (!ids.empty()) return ids;
  return rm.regionsHolding(voxel);
}

// A roadmap for the queries that need only the polytopes, the graph and the occupancy: the
// grids and their index are most of a large roadmap.
Roadmap loadWithoutGrids(const std::string& path, std::uint32_t* version = nullptr) {
  RoadmapLoadOptions options;
  options.keep_voxels = false;
  return loadRoadmap(path, version, options);
}

struct PointArgs {
  std::string path;
  std::vector<double> p;
  std::vector<double> to;
};

// `voxroad reachable` on a loaded roadmap (with or without its grids; without them, the query
// points must lie in some polytope).
void printReachable(const Roadmap& rm, const PointArgs& args) {
  const Vec3 p = pointOf(rm, args.p, "--from");
  const std::vector<int> from = queryRegions(rm, p, "--from");
  if (from.empty()) {
    throwInputError("--from ", pointText(rm, p),
                    ": the roadmap's grids do not hold its free voxel");
  }
  const int component = rm.componentOf(from.front());
  int regions = 0;
  for (std::size_t r = 0; r < rm.regions().size(); ++r) {
    if (rm.componentOf(static_cast<int>(r)) == component) ++regions;
  }
  const double res = rm.frame().resolutionM();
  const double cells = static_cast<double>(
      connectedFreeVoxels(rm.frame().dims(), rm.occupancyBits(), *rm.frame().linearAt(p)));
  if (rm.isPlanar()) {
    std::cout << format("component %d: %d regions, reachable free area %.3f m2\n", component,
                        regions, cells * res * res);
  } else {
    std::cout << format("component %d: %d regions, reachable free volume %.3f m3\n", component,
                        regions, cells * res * res * res);
  }
  if (!args.to.empty()) {
    const Vec3 q = pointOf(rm, args.to, "--to");
    const std::vector<int> to = queryRegions(rm, q, "--to");
    if (to.empty()) {
      throwInputError("--to ", pointText(rm, q),
                      ": the roadmap's grids do not hold its free voxel");
    }
    std::cout << "reachable: " << (rm.componentOf(to.front()) == component ? "yes" : "no") << "\n";
  }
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

// `build`, or with `old_path` `update`: the map read and built (from the old roadmap's tiles
// where its map did not change), the roadmap written, the figures printed.
void runBuild(const BuildArgs& args, const GlobalOptions& global, const std::string* old_path) {
  refuseOverwritingInput(args.map.path, args.out, "-o");
  StageProgress progress(old_path ? "update" : "build", !global.quiet);
  std::optional<RoadmapContent> old;
  if (old_path) {
    progress.report("load old roadmap", 0.0);
    old = loadRoadmapContent(*old_path);
  }
  progress.report("load", 0.0);
  std::vector<std::string> map_warnings;
  const OccupancyGrid map = loadMap(args.map, &map_warnings);
  RoadmapOptions options = roadmapOptions(args.cover, args.threads);
  options.source = args.map.path.empty() ? mapName(args.map) : args.map.path;
  options.unknown_policy = unknownPolicy(args.map.unknown);
  if (map.frame().isPlanar() && args.min_free_volume_m3 > 0.0) {
    throwInputError(
        "--min-free-volume: a 2D map's free components are measured by area; use "
        "--min-free-area M2");
  }
  if (!map.frame().isPlanar() && args.min_free_area_m2 > 0.0) {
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
    built.emplace(buildRoadmap(map, options, &stats, stage));
  }
  const Roadmap& rm = *built;
  progress.report("write", 0.0);
  saveRoadmap(rm, args.out);
  progress.report("coverage", 0.0);
  const OccupancyGrid grid = rm.occupancyGrid();
  const double volume = volumeCoverage(grid, rm.regions(), options.cover.threads);
  progress.end();
  std::cout << "map " << options.source << ": " << mapSizeText(map.frame()) << "\n"
            << (old_path ? updateText(update) : std::string())
            << format("regions %d (%d from the cover, %d bridges), edges %lld\n", stats.regions,
                      stats.cover.regions, stats.bridge_regions,
                      static_cast<long long>(stats.edges))
            << format("coverage: grid %.4f %%, centres %.4f %%, volume %.3f %%\n",
                      100 * stats.grid_coverage, 100 * stats.centre_coverage, 100 * volume)
            << format("components: graph %d, free space %d (%s)\n", stats.graph_components,
                      stats.free_components, toString(stats.status))
            << (stats.dropped_free_components > 0
                    ? format(
                          "dropped %d free components below %g %s (%lld %s made "
                          "occupied)\n",
                          stats.dropped_free_components,
                          map.frame().isPlanar() ? args.min_free_area_m2 : args.min_free_volume_m3,
                          map.frame().isPlanar() ? "m^2" : "m^3",
                          static_cast<long long>(stats.dropped_free_voxels),
                          map.frame().isPlanar() ? "cells" : "voxels")
                    : std::string())
            << format("time: cover %.1f ms, graph %.1f ms, bridges %.1f ms, total %.1f ms\n",
                      stats.cover_ms, stats.graph_ms, stats.bridge_ms, stats.total_ms)
            << "wrote " << args.out << std::endl;
  if (!args.json.empty()) {
    json j = statsJson(stats, grid, volume, options.robot, map_warnings);
    j["file_bytes"] = std::filesystem::file_size(args.out);
    if (old_path) {
      j["update"] = {{"full_rebuild_reason", update.full_rebuild_reason},
                     {"tiles", update.tiles},
                     {"rebuilt_tiles", update.rebuilt_tiles},
                     {"regions_reused", update.regions_reused},
                     {"edges_reused", update.edges_reused}};
    }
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

}  // namespace

void registerRoadmapCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global) {
  auto args = std::make_shared<BuildArgs>();
  CLI::App* build = app.add_subcommand("build", "Build a roadmap (regions + graph) of a map");
  addBuildOptions(*build, *args);
  build->callback([args, &global]() { runBuild(*args, global, nullptr); });

  auto update_args = std::make_shared<BuildArgs>();
  auto old_path = std::make_shared<std::string>();
  CLI::App* update = app.add_subcommand(
      "update",
      "Build the roadmap of a changed map from the roadmap of its earlier version: tiles whose "
      "occupancy did not change are reused; the result is the file `build` writes");
  update->add_option("old", *old_path, "Roadmap of the earlier map (.vrm)")->required();
  addBuildOptions(*update, *update_args);
  update->get_option("map")->required()->description("The changed map, read as `build` reads it");
  update->callback(
      [update_args, old_path, &global]() { runBuild(*update_args, global, old_path.get()); });

  auto info_path = std::make_shared<std::string>();
  CLI::App* info = app.add_subcommand("info", "Describe a roadmap file");
  info->add_option("roadmap", *info_path, "Roadmap file (.vrm)")->required();
  info->callback([info_path]() {
    std::uint32_t version = 0;
    const Roadmap rm = loadWithoutGrids(*info_path, &version);
    double raw = 0, irr = 0;
    for (const Region& r : rm.regions()) {
      raw += r.rawConstraints();
      irr += r.irredundantConstraints();
    }
    const double n = std::max<double>(1.0, static_cast<double>(rm.regions().size()));
    std::string cover = version == 1 ? "not recorded (format version 1)" : "not recorded";
    if (rm.cover()) {
      const CoverOptions& c = *rm.cover();
      const std::string repair =
          c.centre_repair ? format("n = %d", c.centre_repair_expansions) : std::string("off");
      std::string tiles;
      if (c.tile_voxels >= rm.frame().dims().maxCoeff()) {
        tiles = ", one tile";
      } else if (c.tile_voxels > 0) {
        tiles = format(", tiles of %d voxels", c.tile_voxels);
      }
      cover = format("seeding %s, %s, centre repair %s, centre goal %g%s%s", toString(c.seeding),
                     c.prune_redundant ? "selection" : "no selection", repair.c_str(),
                     c.centre_coverage_goal, c.legacy_candidates ? ", legacy candidates" : "",
                     tiles.c_str());
    }
    std::cout << "roadmap " << *info_path << " (format version " << version
              << (rm.writer().empty() ? std::string() : ", written by " + rm.writer()) << ")\n"
              << "source: " << rm.map().source << "\n"
              << "map: " << mapSizeText(rm.frame()) << ", box " << mapBoxText(rm) << "\n"
              << "robot: " << rm.map().robot.describe()
              << (rm.isPlanar() && !rm.map().robot.isPoint() ? " (2D map: its footprint)" : "")
              << (rm.map().robot_clearance_exact
                      ? ""
                      : " (centre-distance inflation of a version 1-2 file: not clear of the "
                        "obstacles, rebuild it)")
              << "\n"
              << format("unknown cells: %s\n", toString(rm.map().unknown_policy))
              << format("decomposition: %s, n = %d\n", toString(rm.decomposition().mode),
                        rm.decomposition().max_expansions)
              << "cover: " << cover << "\n"
              << format("regions: %zu (constraints per region: %.2f raw, %.2f irredundant)\n",
                        rm.regions().size(), raw / n, irr / n)
              << format("edges: %zu, graph components: %d\n", boost::num_edges(rm.graph()),
                        rm.componentCount())
              << "build record: "
              << (rm.graphOptions() && rm.bridgeRegions()
                      ? format("%zu bridge regions, edges need an overlap radius > %g m",
                               *rm.bridgeRegions(), rm.graphOptions()->min_overlap_radius_m)
                      : std::string(version < 6 ? "not recorded (format version 5 or older)"
                                                : "not recorded"))
              << "\n";
  });

  auto loc = std::make_shared<PointArgs>();
  CLI::App* locate = app.add_subcommand("locate", "Regions whose polytope contains a point");
  locate->add_option("roadmap", loc->path, "Roadmap file (.vrm)")->required();
  locate->add_option("point", loc->p, kPointHelp)->expected(2, 3)->required();
  locate->callback([loc]() {
    const QueryPoints points{{"point", loc->p}};
    const Roadmap rm = loadRoadmap(loc->path, nullptr, leanLoad(points));
    const Vec3 p = pointOf(rm, loc->p, "point");
    const std::vector<int> ids = rm.locate(p);
    if (ids.empty()) {
      std::cout << "no polytope contains the point (its free voxel is covered only by convex "
                   "grids)\n";
    }
    for (int id : ids) {
      const Region& r = rm.regions()[static_cast<std::size_t>(id)];
      std::cout << format(
          "region %d: component %d, interior point %s, radius %.3f m, %d "
          "constraints\n",
          id, rm.componentOf(id), pointText(rm, r.interior_point_m).c_str(), r.inscribed_radius_m,
          r.irredundantConstraints());
    }
  });

  auto reach = std::make_shared<PointArgs>();
  CLI::App* reachable =
      app.add_subcommand("reachable", "What can be reached from a point (and is --to reachable)");
  reachable->add_option("roadmap", reach->path, "Roadmap file (.vrm)")->required();
  reachable->add_option("--from", reach->p, kPointHelp)->expected(2, 3)->required();
  reachable->add_option("--to", reach->to, kPointHelp)->expected(2, 3);
  reachable->callback([reach]() {
    printReachable(loadForQueries(reach->path, {{"--from", reach->p}, {"--to", reach->to}}),
                   *reach);
  });

  struct CoverBenchArgs {
    std::vector<std::string> maps;
    std::string manifest;
    int threads = 0;
    CoverArgs cover;
    bool bound = false;
    std::string json;
    MapArgs map;
  };
  auto cb = std::make_shared<CoverBenchArgs>();
  CLI::App* bc = bench.add_subcommand("cover", "Full free-space cover and exact region graph");
  bc->add_option("--maps", cb->maps,
                 "Map files or folders of map files, all read with the options below");
  bc->add_option("--manifest", cb->manifest,
                 "Text file, one map per line: a path (relative to the file's folder) and that "
                 "map's read options (e.g. --resolution 0.1), optionally --name NAME; # comments")
      ->check(CLI::ExistingFile);
  addMapReadOptions(*bc, cb->map);
  bc->add_option("--threads", cb->threads, "Threads of the second run (0: all cores)")
      ->check(nonNegative())
      ->capture_default_str();
  addCoverOptions(*bc, cb->cover);
  bc->add_flag("--bound", cb->bound,
               "Also grow a region from every free voxel (all threads) for the lower bound on "
               "the regions of any cover and the largest reachable centre coverage "
               "(docs/cover.md; about 8 bytes of memory per grid voxel of all those regions)");
  bc->add_option("--json", cb->json, "Write the results as JSON");
  bc->callback([cb, &global]() {
    if (cb->maps.empty() && cb->manifest.empty()) {
      throwInputError("bench cover: give the maps with --maps and/or --manifest");
    }
    struct CoverMap {
      MapArgs map;
      std::string name;
      std::string options;  // manifest maps: the line's read options
      bool explicit_name = false;
      int line = 0;
    };
    std::vector<CoverMap> maps;
    if (!cb->maps.empty()) {
      for (const std::string& f : listMapFiles(cb->maps, isMapFile, "map")) {
        CoverMap m;
        m.map = cb->map;
        m.map.path = f;
        checkMapArgs(m.map);  // before any map is built
        maps.push_back(std::move(m));
      }
    }
    if (!cb->manifest.empty()) {
      for (ManifestMap& e : readMapManifest(cb->manifest)) {
        CoverMap m;
        m.map = std::move(e.map);
        m.name = std::move(e.name);
        m.explicit_name = !m.name.empty();
        m.options = std::move(e.options);
        m.line = e.line;
        maps.push_back(std::move(m));
      }
    }
    // Table and JSON names: the file stem; stems that clash (every ROS map called map.yaml) get
    // their folder in front, and what still clashes a number.
    std::map<std::string, std::set<std::string>> folders_of_stem;
    for (CoverMap& m : maps) {
      if (m.explicit_name) continue;
      m.name = mapName(m.map);
      std::error_code ec;
      const fs::path folder = fs::weakly_canonical(fs::absolute(m.map.path), ec).parent_path();
      folders_of_stem[m.name].insert(folder.string());
    }
    for (CoverMap& m : maps) {
      if (m.explicit_name || folders_of_stem[m.name].size() < 2) continue;
      const std::string folder = fs::path(m.map.path).parent_path().filename().string();
      if (!folder.empty()) m.name = folder + "/" + m.name;
    }
    std::map<std::string, int> seen;
    for (const CoverMap& m : maps) {
      if (m.explicit_name && ++seen[m.name] > 1) {
        throwInputError("manifest '", cb->manifest, "' line ", m.line, ": --name '", m.name,
                        "' is already used by another map");
      }
    }
    for (CoverMap& m : maps) {
      if (m.explicit_name) continue;
      const std::string base = m.name;
      for (int n = 2; seen[m.name] > 0; ++n)
        m.name = base + "_" + std::to_string(n);
      ++seen[m.name];
    }

    const int threads = resolveThreads(cb->threads);
    const bool per_map_rss = resetPeakRss();
    const bool log_lines = !global.quiet && !isatty(STDERR_FILENO);
    json out = {{"benchmark", "cover"}, {"threads", threads}, {"maps", json::array()}};
    json per_map;
    std::vector<std::string> columns{
        "map",         "voxels",      "res m",       "regions",         "edges",
        "grid %",      "centre %",    "volume %",    "constr raw/irr",  "cover ms 1T",
        "graph ms 1T", "cover ms NT", "graph ms NT", "comp graph/free", "RSS MB"};
    if (cb->bound) {
      columns.push_back("regions >=");
      columns.push_back("max centre %");
    }
    TextTable table(columns);
    std::vector<double> bounds, max_centre;
    std::vector<double> regions, grid_c, centre_c, volume_c, cover1, graph1, covern, graphn;
    ProgressBar bar("cover", maps.size(), !global.quiet);
    const auto run_start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < maps.size(); ++i) {
      const CoverMap& m = maps[i];
      resetPeakRss();
      const auto map_start = std::chrono::steady_clock::now();
      std::vector<std::string> map_warnings;
      const OccupancyGrid map = loadMap(m.map, &map_warnings);
      const double load_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - map_start)
              .count();
      RoadmapStats one, many;
      const Roadmap rm = buildRoadmap(map, roadmapOptions(cb->cover, 1), &one);
      (void)buildRoadmap(map, roadmapOptions(cb->cover, threads), &many);  // its stats only
      const OccupancyGrid grid = rm.occupancyGrid();
      const double volume = volumeCoverage(grid, rm.regions(), resolveThreads(threads));
      json j = statsJson(one, grid, volume, rm.map().robot, map_warnings);
      j["cover_ms_threads"] = many.cover_ms;
      j["graph_ms_threads"] = many.graph_ms + many.bridge_ms;
      j["graph_ms"] = one.graph_ms + one.bridge_ms;
      j["load_ms"] = load_ms;
      j["path"] = m.map.path;
      if (!cb->manifest.empty() && m.line > 0) j["read_options"] = m.options;
      const double rss_mb = peakRssMb();  // of the builds, before the bound's own memory
      if (cb->bound) {
        const CoverBound b =
            coverBound(grid, roadmapOptions(cb->cover, threads).cover.decomposition, threads);
        j["region_lower_bound"] = b.region_lower_bound;
        j["max_centre_coverage"] = b.max_centre_coverage;
        j["single_grid_voxels"] = b.single_grid_voxels;
        j["bound_ms"] = b.bound_ms;
        bounds.push_back(static_cast<double>(b.region_lower_bound));
        max_centre.push_back(b.max_centre_coverage);
      }
      per_map[m.name] = j;
      out["maps"].push_back(m.name);
      regions.push_back(one.regions);
      grid_c.push_back(one.grid_coverage);
      centre_c.push_back(one.centre_coverage);
      volume_c.push_back(volume);
      cover1.push_back(one.cover_ms);
      graph1.push_back(one.graph_ms + one.bridge_ms);
      covern.push_back(many.cover_ms);
      graphn.push_back(many.graph_ms + many.bridge_ms);
      std::vector<std::string> row{m.name,
                                   format("%d x %d x %d", grid.nx(), grid.ny(), grid.nz()),
                                   format("%g", grid.resolutionM()),
                                   std::to_string(one.regions),
                                   std::to_string(one.edges),
                                   format("%.3f", 100 * one.grid_coverage),
                                   format("%.3f", 100 * one.centre_coverage),
                                   format("%.3f", 100 * volume),
                                   format("%.2f / %.2f", one.cover.mean_raw_constraints,
                                          one.cover.mean_irredundant_constraints),
                                   format("%.1f", one.cover_ms),
                                   format("%.1f", one.graph_ms + one.bridge_ms),
                                   format("%.1f", many.cover_ms),
                                   format("%.1f", many.graph_ms + many.bridge_ms),
                                   format("%d / %d", one.graph_components, one.free_components),
                                   format("%.0f", rss_mb)};
      if (cb->bound) {
        row.push_back(std::to_string(static_cast<std::int64_t>(bounds.back())));
        row.push_back(format("%.3f", 100 * max_centre.back()));
      }
      table.addRow(row);
      if (log_lines) {
        const double map_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - map_start).count();
        const double run_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
        std::cerr << format(
                         "cover [%zu/%zu] %s: %d regions, components %d / %d, %.1f s "
                         "(%.0f s so far), RSS %.0f MB\n",
                         i + 1, maps.size(), m.name.c_str(), one.regions, one.graph_components,
                         one.free_components, map_s, run_s, peakRssMb())
                  << std::flush;
      }
      bar.update(i + 1);
    }
    bar.finish();
    const Aggregate r = aggregate(regions);
    std::vector<std::string> mean_row{"mean",
                                      "",
                                      "",
                                      format("%.0f", r.mean),
                                      "",
                                      format("%.3f", 100 * aggregate(grid_c).mean),
                                      format("%.3f", 100 * aggregate(centre_c).mean),
                                      format("%.3f", 100 * aggregate(volume_c).mean),
                                      "",
                                      format("%.1f", aggregate(cover1).mean),
                                      format("%.1f", aggregate(graph1).mean),
                                      format("%.1f", aggregate(covern).mean),
                                      format("%.1f", aggregate(graphn).mean),
                                      "",
                                      ""};
    if (cb->bound) {
      mean_row.push_back(format("%.0f", aggregate(bounds).mean));
      mean_row.push_back(format("%.3f", 100 * aggregate(max_centre).mean));
    }
    table.addRow(mean_row);
    std::cout << "Free-space cover + exact region graph, " << maps.size() << " map(s), mode "
              << cb->cover.mode << ", 1 thread (1T) and " << threads << " threads (NT); RSS: "
              << (per_map_rss ? "peak of each map's load and builds" : "peak of the process so far")
              << "\n\n";
    table.print(std::cout);
    out["methods"][cb->cover.mode]["per_map"] = per_map;
    out["methods"][cb->cover.mode]["summary"] = {
        {"regions", toJson(r)},
        {"grid_coverage", toJson(aggregate(grid_c))},
        {"centre_coverage", toJson(aggregate(centre_c))},
        {"volume_coverage", toJson(aggregate(volume_c))},
        {"cover_ms", toJson(aggregate(cover1), true)},
        {"graph_ms", toJson(aggregate(graph1), true)},
        {"cover_ms_threads", toJson(aggregate(covern), true)},
        {"graph_ms_threads", toJson(aggregate(graphn), true)}};
    if (cb->bound) {
      out["methods"][cb->cover.mode]["summary"]["region_lower_bound"] = toJson(aggregate(bounds));
      out["methods"][cb->cover.mode]["summary"]["max_centre_coverage"] =
          toJson(aggregate(max_centre));
    }
    if (!cb->json.empty()) writeJsonFile(out, cb->json);
  });
}

}  // namespace voxroad::cli
