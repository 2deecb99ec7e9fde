// `voxroad corridor` (one map) and `voxroad bench corridor` (the seed paper's Table I).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json_output.hpp"
#include "map_input.hpp"
#include "number_checks.hpp"
#include "option_alias.hpp"
#include "progress.hpp"
#include "stats_table.hpp"
#include "voxroad/decomp/region_checks.hpp"
#include "voxroad/decomp/safe_corridor.hpp"
#include "voxroad/error.hpp"
#include "voxroad/geometry/lattice_volume.hpp"
#include "voxroad/grid/forest_generator.hpp"
#include "voxroad/io/nrrd.hpp"
#include "voxroad/io/path_csv.hpp"

namespace voxroad::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Lattice cell of the volume metric (docs/benchmarks.md, Table I protocol).
constexpr double kVolumeLatticeM = 0.05;

// Reference figures of the authors' code on the shared forest paths, same machine class
// (docs/benchmarks.md): volume m^3, raw constraints per polytope, polytopes per corridor, us per
// polytope. Shape-aware is the variant with the three safety fixes.
struct ReferenceRow {
  double volume_m3, constraints, polys, us_per_poly;
};
const std::map<ExpansionMode, ReferenceRow> kReference = {
    {ExpansionMode::kLegacy, {446.0, 10.6, 29.0, 80.0}},
    {ExpansionMode::kShapeAware, {435.0, 6.45, 31.2, 78.0}},
};

struct CorridorMetrics {
  double volume_m3 = 0.0;
  double constraints_per_poly = 0.0;
  double constraints_per_poly_irredundant = 0.0;
  double max_constraints = 0.0;
  double polys_per_corridor = 0.0;
  double us_per_poly = 0.0;
  double us_per_corridor = 0.0;
  double penetrations = 0.0;
  double polys_outside_own_grid = 0.0;
  ExpansionStats stats;
};

CorridorMetrics measureCorridor(const OccupancyGrid& grid, const std::vector<Vec3>& path,
                                const CorridorOptions& options, int repetitions) {
  ConvexGridScratch scratch;
  std::vector<double> us_poly, us_corridor;
  SafeCorridor corridor;
  for (int r = 0; r < repetitions; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    corridor = buildSafeCorridor(grid, path, options, scratch);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double n = std::max<double>(1.0, static_cast<double>(corridor.regions.size()));
    us_poly.push_back(1e6 * corridor.decomposition_time_s / n);
    us_corridor.push_back(1e6 * total_s);
  }
  CorridorMetrics m;
  m.stats = corridor.stats;
  m.polys_per_corridor = static_cast<double>(corridor.regions.size());
  m.us_per_poly = median(us_poly);
  m.us_per_corridor = median(us_corridor);
  std::vector<const HPolytope*> polys;
  for (const Region& region : corridor.regions) {
    polys.push_back(&region.polytope);
    m.constraints_per_poly += region.rawConstraints();
    m.constraints_per_poly_irredundant += region.irredundantConstraints();
    m.max_constraints = std::max<double>(m.max_constraints, region.rawConstraints());
    m.penetrations += countPenetrations(grid, region);
    if (!regionInsideOwnGrid(grid, region)) m.polys_outside_own_grid += 1;
  }
  if (!corridor.regions.empty()) {
    m.constraints_per_poly /= m.polys_per_corridor;
    m.constraints_per_poly_irredundant /= m.polys_per_corridor;
  }
  m.volume_m3 =
      unionVolumeOnLattice(polys, AlignedBox{grid.cornerM(), grid.maxCornerM()}, kVolumeLatticeM);
  return m;
}

json toJson(const CorridorMetrics& m) {
  return {{"volume_m3", m.volume_m3},
          {"constraints_per_poly", m.constraints_per_poly},
          {"constraints_per_poly_irredundant", m.constraints_per_poly_irredundant},
          {"constraints_per_poly_max", m.max_constraints},
          {"polys_per_corridor", m.polys_per_corridor},
          {"us_per_poly", m.us_per_poly},
          {"us_per_corridor", m.us_per_corridor},
          {"penetrations", m.penetrations},
          {"polys_outside_own_grid", m.polys_outside_own_grid}};
}

struct MapCase {
  std::string name;
  OccupancyGrid grid;
  std::vector<Vec3> path;
};

struct MethodResult {
  ExpansionMode mode;
  std::vector<CorridorMetrics> per_map;
};

std::vector<ExpansionMode> modesFrom(const std::string& mode) {
  if (mode == "both") return {ExpansionMode::kLegacy, ExpansionMode::kShapeAware};
  return {parseExpansionMode(mode)};
}

// Runs every method on every map, prints Table I and writes the JSON of docs/benchmarks.md.
void runCorridorBenchmark(const std::vector<MapCase>& cases,
                          const std::vector<ExpansionMode>& modes, int max_expansions,
                          int repetitions, const std::string& json_path,
                          bool compare_with_reference, bool quiet) {
  std::vector<MethodResult> results;
  ProgressBar bar("corridor", cases.size() * modes.size(), !quiet);
  std::size_t done = 0;
  for (ExpansionMode mode : modes) {
    MethodResult result{mode, {}};
    CorridorOptions options;
    options.decomposition.mode = mode;
    options.decomposition.max_expansions = max_expansions;
    for (const MapCase& c : cases) {
      result.per_map.push_back(measureCorridor(c.grid, c.path, options, repetitions));
      bar.update(++done);
    }
    results.push_back(std::move(result));
  }
  bar.finish();

  json out = {{"benchmark", "corridor"},
              {"threads", 1},
              {"repetitions", repetitions},
              {"max_expansions", max_expansions}};
  out["maps"] = json::array();
  for (const MapCase& c : cases)
    out["maps"].push_back(c.name);
  TextTable table({"method", "volume m3 (mean/max/std)", "constr/poly raw", "irredundant",
                   "poly/SC", "us/poly", "us/SC", "penetrations"});
  TextTable ratios(
      {"method vs reference", "volume", "constr/poly raw", "poly/SC", "speed-up (us/poly)"});
  for (const MethodResult& r : results) {
    auto column = [&](double CorridorMetrics::*field) {
      std::vector<double> v;
      for (const CorridorMetrics& m : r.per_map)
        v.push_back(m.*field);
      return aggregate(v);
    };
    const Aggregate vol = column(&CorridorMetrics::volume_m3);
    const Aggregate raw = column(&CorridorMetrics::constraints_per_poly);
    const Aggregate irr = column(&CorridorMetrics::constraints_per_poly_irredundant);
    const Aggregate cmax = column(&CorridorMetrics::max_constraints);
    const Aggregate polys = column(&CorridorMetrics::polys_per_corridor);
    const Aggregate usp = column(&CorridorMetrics::us_per_poly);
    const Aggregate usc = column(&CorridorMetrics::us_per_corridor);
    const Aggregate pen = column(&CorridorMetrics::penetrations);
    const Aggregate outside = column(&CorridorMetrics::polys_outside_own_grid);
    table.addRow(
        {toString(r.mode), format("%.1f / %.1f / %.1f", vol.mean, vol.max, vol.std),
         format("%.2f / %.0f / %.2f", raw.mean, cmax.max, raw.std), format("%.2f", irr.mean),
         format("%.1f / %.0f / %.1f", polys.mean, polys.max, polys.std), format("%.2f", usp.median),
         format("%.1f", usc.median), format("%.0f", pen.total)});
    const ReferenceRow& ref = kReference.at(r.mode);
    ratios.addRow({toString(r.mode), format("%+.1f %%", 100.0 * (vol.mean / ref.volume_m3 - 1.0)),
                   format("%+.1f %%", 100.0 * (raw.mean / ref.constraints - 1.0)),
                   format("%+.1f %%", 100.0 * (polys.mean / ref.polys - 1.0)),
                   format("%.1fx", ref.us_per_poly / usp.median)});

    json method;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      method["per_map"][cases[i].name] = toJson(r.per_map[i]);
    }
    method["summary"] = {{"volume_m3", toJson(vol)},
                         {"constraints_per_poly", toJson(raw)},
                         {"constraints_per_poly_irredundant", toJson(irr)},
                         {"constraints_per_poly_max", toJson(cmax)},
                         {"polys_per_corridor", toJson(polys)},
                         {"us_per_poly", toJson(usp, true)},
                         {"us_per_corridor", toJson(usc, true)},
                         {"penetrations", toJson(pen, false, true)},
                         {"polys_outside_own_grid", toJson(outside, false, true)}};
    json outcomes;
    static const char* kNames[] = {"accepted",
                                   "face_inactive",
                                   "no_seed",
                                   "soft_area_s1",
                                   "soft_first_cycle_s2",
                                   "soft_second_check_e2",
                                   "hard_first_check_s3",
                                   "hard_second_check_e1",
                                   "hard_l2",
                                   "hard_l3",
                                   "hard_l4",
                                   "hard_l6"};
    for (int o = 0; o < static_cast<int>(AttemptOutcome::kCount); ++o) {
      std::int64_t total = 0;
      for (const CorridorMetrics& m : r.per_map)
        total += m.stats.count[o];
      outcomes[kNames[o]] = total;
    }
    method["attempt_outcomes"] = outcomes;
    out["methods"][toString(r.mode)] = method;
  }
  std::cout << "Safe Corridor (seed paper Table I), " << cases.size()
            << " map(s), n = " << max_expansions << ", median of " << repetitions
            << " repetitions, 1 thread\n\n";
  table.print(std::cout);
  if (compare_with_reference) {
    std::cout << "\nAgainst the reference implementation's figures (shared forest maps and paths,"
                 " same machine class):\n\n";
    ratios.print(std::cout);
  }
  if (!json_path.empty()) {
    writeJsonFile(out, json_path);
  }
}

std::vector<Vec3> pathFor(const OccupancyGrid& grid, const std::string& path_file,
                          const Vec3& start, const Vec3& goal, const std::string& map_name) {
  if (!path_file.empty()) return readPathCsv(path_file);
  std::optional<std::vector<Vec3>> path = planCorridorPath(grid, start, goal);
  if (!path) {
    throwInputError(map_name, ": no path from (", start.x(), ", ", start.y(), ", ", start.z(),
                    ") to (", goal.x(), ", ", goal.y(), ", ", goal.z(),
                    ") on the map inflated by one voxel");
  }
  return *path;
}

struct CorridorArgs {
  std::string map;
  std::string path;
  std::string mode = "both";
  int max_expansions = 36;
  int repetitions = 21;
  std::vector<double> start = {3.0, 6.0, 6.0};
  std::vector<double> goal = {47.0, 6.0, 6.0};
  std::string json;
  std::uint64_t forest_seed = 0;
};

struct BenchArgs {
  std::vector<std::string> maps;
  std::string paths;
  std::string mode = "both";
  int max_expansions = 36;
  int repetitions = 21;
  std::string json;
};

}  // namespace

void registerCorridorCommands(CLI::App& app, CLI::App& bench, const GlobalOptions& global) {
  auto args = std::make_shared<CorridorArgs>();
  CLI::App* cmd = app.add_subcommand(
      "corridor", "Safe Corridor along a path on one map (a generated forest map by default)");
  cmd->add_option("map", args->map, "Map file (.nrrd); default: a generated forest map");
  cmd->add_option("--path", args->path,
                  "Path CSV (x,y,z); default: A* on the map inflated by 1 voxel");
  cmd->add_option("--mode", args->mode, "legacy | shape_aware | both")->capture_default_str();
  cmd->add_option("--max-expansions,-n", args->max_expansions, "Face attempts per polytope")
      ->capture_default_str()
      ->check(nonNegative());
  cmd->add_option("--repetitions", args->repetitions, "Timing repetitions (median reported)")
      ->capture_default_str()
      ->check(positive());
  CLI::Option* from = cmd->add_option("--from", args->start, "Start X Y Z (m) of the path")
                          ->expected(3)
                          ->capture_default_str();
  CLI::Option* to = cmd->add_option("--to", args->goal, "Goal X Y Z (m) of the path")
                        ->expected(3)
                        ->capture_default_str();
  addOldSpelling(*cmd, "--start", args->start, from);
  addOldSpelling(*cmd, "--goal", args->goal, to);
  cmd->add_option("--forest-seed", args->forest_seed, "Seed of the generated forest map")
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Write the metrics as JSON to this file");
  cmd->callback([args, &global]() {
    MapCase c;
    if (args->map.empty()) {
      ForestOptions forest;
      forest.seed = args->forest_seed;
      c.name = "forest_seed_" + std::to_string(args->forest_seed);
      c.grid = generateForest(forest);
      std::cout << "Map: built-in forest (50 x 12 x 12 m, 0.3 m voxels, 400 obstacles, seed "
                << args->forest_seed << ")\n";
    } else {
      c.name = fs::path(args->map).stem().string();
      c.grid = readNrrd(args->map);
      std::cout << "Map: " << args->map << "\n";
    }
    const Vec3 start(args->start[0], args->start[1], args->start[2]);
    const Vec3 goal(args->goal[0], args->goal[1], args->goal[2]);
    c.path = pathFor(c.grid, args->path, start, goal, c.name);
    std::cout << "Path: " << c.path.size() << " waypoints"
              << (args->path.empty() ? " (A* on the map inflated by one voxel)" : "") << "\n";
    runCorridorBenchmark({c}, modesFrom(args->mode), args->max_expansions, args->repetitions,
                         args->json, false, global.quiet);
  });

  auto bargs = std::make_shared<BenchArgs>();
  CLI::App* bc = bench.add_subcommand("corridor", "Table I of the seed paper over forest maps");
  bc->add_option("--maps", bargs->maps, "Map files or folders of .nrrd maps")->required();
  bc->add_option("--paths", bargs->paths,
                 "Folder with NAME.path.csv per map; default: A* from (3,6,6) to (47,6,6)");
  bc->add_option("--mode", bargs->mode, "legacy | shape_aware | both")->capture_default_str();
  bc->add_option("--max-expansions,-n", bargs->max_expansions, "Face attempts per polytope")
      ->capture_default_str()
      ->check(nonNegative());
  bc->add_option("--repetitions", bargs->repetitions, "Timing repetitions (median reported)")
      ->capture_default_str()
      ->check(positive());
  bc->add_option("--json", bargs->json, "Write the results as JSON to this file");
  bc->callback([bargs, &global]() {
    std::vector<MapCase> cases;
    const auto isNrrd = [](const std::string& f) { return fs::path(f).extension() == ".nrrd"; };
    for (const std::string& file : listMapFiles(bargs->maps, isNrrd, ".nrrd")) {
      MapCase c;
      c.name = fs::path(file).stem().string();
      c.grid = readNrrd(file);
      std::string path_file;
      if (!bargs->paths.empty()) {
        path_file = (fs::path(bargs->paths) / (c.name + ".path.csv")).string();
        if (!fs::exists(path_file)) throwInputError("--paths: missing '", path_file, "'");
      }
      c.path = pathFor(c.grid, path_file, Vec3(3, 6, 6), Vec3(47, 6, 6), c.name);
      cases.push_back(std::move(c));
    }
    runCorridorBenchmark(cases, modesFrom(bargs->mode), bargs->max_expansions, bargs->repetitions,
                         bargs->json, true, global.quiet);
  });
}

}  // namespace voxroad::cli
