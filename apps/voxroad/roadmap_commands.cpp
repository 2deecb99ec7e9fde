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

#include "build_command.hpp"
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
#include "voxroad/grid/free_components.hpp"
#include "voxroad/roadmap/build_roadmap.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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
    std::size_t contacts = 0;
    for (auto [it, end] = boost::edges(rm.graph()); it != end; ++it)
      contacts += rm.graph()[*it].isContact() ? 1 : 0;
    std::string cover = version == 1 ? "not recorded (format version 1)" : "not recorded";
    if (rm.cover()) {
      const CoverOptions& c = *rm.cover();
      const std::string repair =
          c.centre_repair ? format("n = %d", c.centre_repair_expansions) : std::string("off");
      std::string tiles;
      if (c.tile_voxels >= rm.frame().dims().maxCoeff()) {
        tiles = ", one tile";
      } else if (rm.cubicTiles()) {
        tiles = format(", tiles: cubes of %d voxels", c.tile_voxels);
      } else if (c.tile_voxels > 0) {
        const Vec3i& d = rm.frame().dims();
        const auto along = [&](int k) { return (d[k] + c.tile_voxels - 1) / c.tile_voxels; };
        tiles = format(", %d x %d x %d tiles of at most %d voxels", along(0), along(1), along(2),
                       c.tile_voxels);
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
              << format("edges: %zu (%zu contacts), graph components: %d\n",
                        boost::num_edges(rm.graph()), contacts, rm.componentCount())
              << "build record: "
              << (rm.graphOptions() && rm.bridgeRegions()
                      ? format("%zu bridge regions, edges need an overlap radius > %g m%s",
                               *rm.bridgeRegions(), rm.graphOptions()->min_overlap_radius_m,
                               rm.graphOptions()->contact_edges
                                   ? " or a contact (a shared facet patch)"
                                   : "")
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
      const double volume = volumeCoverage(rm, resolveThreads(threads));
      json j = statsJson(one, rm.frame(), volume, rm.map().robot, map_warnings);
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
